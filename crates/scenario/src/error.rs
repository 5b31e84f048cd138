//! The problems of a scenario file and the error that carries all of them.

use std::fmt;

/// One problem of a scenario file, printed on one line:
/// `scenarios/x.toml:14:1: sensor.tp = 1.3 is outside [0, 1]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// The file, as the caller named it.
    pub file: String,
    /// 1-based line of the field's key (or value), when the file has one for it.
    pub line: Option<usize>,
    /// 1-based column (in characters) on that line.
    pub col: Option<usize>,
    /// Dotted path of the field (`sensor.tp`, `objects[1].speed.at_s`,
    /// `random."suspect.s_m"`); empty for a problem of the whole file.
    pub field: String,
    /// What is wrong, as it follows the field on the line (`= 1.3 is outside [0, 1]`).
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:", self.file)?;
        if let (Some(line), Some(col)) = (self.line, self.col) {
            write!(f, "{line}:{col}:")?;
        }
        if self.field.is_empty() {
            write!(f, " {}", self.message)
        } else {
            write!(f, " {} {}", self.field, self.message)
        }
    }
}

/// Everything wrong with one scenario file: never empty.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct ScenarioError {
    /// The problems, in the order of the file's tables.
    pub problems: Vec<Problem>,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, p) in self.problems.iter().enumerate() {
            if i > 0 {
                f.write_str("\n")?;
            }
            write!(f, "{p}")?;
        }
        Ok(())
    }
}

impl ScenarioError {
    /// An error of the whole file (it cannot be read, it is not text).
    pub(crate) fn whole_file(file: &str, message: String) -> Self {
        Self {
            problems: vec![Problem {
                file: file.to_string(),
                line: None,
                col: None,
                field: String::new(),
                message,
            }],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn problems_print_in_the_documented_form() {
        let p = Problem {
            file: "scenarios/x.toml".into(),
            line: Some(14),
            col: Some(1),
            field: "sensor.tp".into(),
            message: "= 1.3 is outside [0, 1]".into(),
        };
        assert_eq!(
            p.to_string(),
            "scenarios/x.toml:14:1: sensor.tp = 1.3 is outside [0, 1]"
        );
        let q = Problem {
            line: None,
            col: None,
            field: "sensor.tn".into(),
            ..p.clone()
        };
        assert_eq!(
            q.to_string(),
            "scenarios/x.toml: sensor.tn = 1.3 is outside [0, 1]"
        );
        let e = ScenarioError {
            problems: vec![p, q],
        };
        assert_eq!(e.to_string().lines().count(), 2);
        let w = ScenarioError::whole_file("a.toml", "cannot be read: gone".into());
        assert_eq!(w.to_string(), "a.toml: cannot be read: gone");
    }
}
