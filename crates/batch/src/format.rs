//! Numbers as the result files write them: one formatting for every file.
//!
//! A float is Rust's shortest round-trip text (`{:?}` of `f64`: `0.5`, `12.0`, `2.5e-13`), so
//! reading the text back gives the same bits; the non-finite ones are `inf`, `-inf` and `NaN`.
//! A number that does not exist is an empty field.

/// A float as its shortest round-trip text (`0.5`, `12.0`, `2.5e-13`, `inf`).
pub fn fmt_f64(x: f64) -> String {
    format!("{x:?}")
}

/// [`fmt_f64`] of a number that may not exist; empty when it does not.
pub fn fmt_opt(x: Option<f64>) -> String {
    x.map_or(String::new(), fmt_f64)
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
