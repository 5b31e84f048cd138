//! A small valid scenario that the tests vary, and helpers to read their outcome.

#![allow(dead_code)]

use phantasis_scenario::Scenario;

/// A valid file with every required field and a few others.
pub const BASE: &str = r#"name = "base"

[sensor]
tp = 0.9
fp = 0.6

[suspect]
id = 1
p_real = 0.5
ghost_duration_s = 0.5
s_m = 40.0
d_m = 0.0
length_m = 4.5
width_m = 1.8
speed = { kind = "stopped" }
lateral = { kind = "keep" }
"#;

/// `BASE` with `from` replaced by `to` (which must occur).
pub fn edit(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "{from:?} is not in BASE");
    BASE.replacen(from, to, 1)
}

/// 1-based number of the line of `text` that contains `needle` (the first one).
pub fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .map(|i| i + 1)
        .unwrap_or_else(|| panic!("{needle:?} not found"))
}

/// The problems of `text` (parsed as `x.toml`) as printed lines; empty when it is valid.
pub fn problems(text: &str) -> Vec<String> {
    match Scenario::parse(text, "x.toml") {
        Ok(_) => Vec::new(),
        Err(e) => e.problems.iter().map(|p| p.to_string()).collect(),
    }
}

/// Parses a text that must be valid.
pub fn valid(text: &str) -> Scenario {
    Scenario::parse(text, "x.toml").unwrap_or_else(|e| panic!("unexpected problems:\n{e}"))
}
