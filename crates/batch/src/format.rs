//! Numbers as the result files write them: one formatting for every file.
//!
//! A float is Rust's shortest round-trip text (`{:?}` of `f64`: `0.5`, `12.0`, `2.5e-13`), so
//! reading the text back gives the same bits; the non-finite ones are `inf`, `-inf` and `NaN`.
//! A number that does not exist is an empty field.
//!
//! For reading (`summary.md`, the report page, the lines a command prints) numbers are
//! rounded to a fixed number of decimals, and a number that rounds to zero is written
//! without a sign: `0.000`, never `-0.000`.

/// A float as its shortest round-trip text (`0.5`, `12.0`, `2.5e-13`, `inf`).
pub fn fmt_f64(x: f64) -> String {
    format!("{x:?}")
}

/// [`fmt_f64`] of a number that may not exist; empty when it does not.
pub fn fmt_opt(x: Option<f64>) -> String {
    x.map_or(String::new(), fmt_f64)
}

/// `x` rounded to `decimals` decimals for reading, without a sign when it rounds to zero
/// (`fixed(-0.0001, 3)` is `0.000`).
pub fn fixed(x: f64, decimals: usize) -> String {
    unsigned_zero(format!("{x:.decimals$}"))
}

/// `x` rounded to `decimals` decimals with its sign (`+0.120`, `-0.040`), and no sign when
/// it rounds to zero (`0.000`): a difference for reading.
pub fn signed(x: f64, decimals: usize) -> String {
    unsigned_zero(format!("{x:+.decimals$}"))
}

/// `text` without its sign when every digit is 0.
fn unsigned_zero(text: String) -> String {
    let digits = text.trim_start_matches(['-', '+']);
    if digits.chars().all(|c| c == '0' || c == '.') {
        digits.to_string()
    } else {
        text
    }
}

/// `text` with its first letter upper case (a caption, a sentence).
pub fn capitalized(text: &str) -> String {
    let mut chars = text.chars();
    chars.next().map_or(String::new(), |first| {
        first.to_uppercase().chain(chars).collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reading_numbers_have_no_negative_zero() {
        assert_eq!(fixed(-0.0, 3), "0.000");
        assert_eq!(fixed(-0.0004, 3), "0.000");
        assert_eq!(fixed(-1e-13, 2), "0.00");
        assert_eq!(fixed(-0.0006, 3), "-0.001");
        assert_eq!(fixed(2.5, 0), "2");
        assert_eq!(signed(0.12, 3), "+0.120");
        assert_eq!(signed(-0.04, 2), "-0.04");
        assert_eq!(signed(-0.0001, 3), "0.000");
        assert_eq!(signed(0.0, 1), "0.0");
        assert_eq!(fixed(f64::INFINITY, 2), "inf");
    }

    #[test]
    fn numbers_read_back_to_the_same_bits() {
        for x in [0.1, 1.0 / 3.0, 2.5e-13, 12.0, 1e300, f64::INFINITY, -0.0] {
            let text = fmt_f64(x);
            let back: f64 = text.parse().expect("parses");
            assert_eq!(back.to_bits(), x.to_bits(), "{text}");
        }
        assert_eq!(fmt_f64(12.0), "12.0");
        assert_eq!(fmt_opt(None), "");
        assert_eq!(capitalized("max decel"), "Max decel");
        assert_eq!(capitalized(""), "");
    }
}
