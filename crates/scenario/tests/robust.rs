//! Whatever the text, parsing returns a scenario or problems that name the file and a line
//! of it; it never panics.

mod common;

use common::BASE;
use phantasis_scenario::Scenario;
use proptest::prelude::*;

fn check(text: &str) -> Result<(), TestCaseError> {
    if let Err(e) = Scenario::parse(text, "x.toml") {
        prop_assert!(!e.problems.is_empty());
        let lines = text.split('\n').count();
        for p in &e.problems {
            prop_assert_eq!(&p.file, "x.toml");
            prop_assert_eq!(p.line.is_some(), p.col.is_some());
            if let Some(line) = p.line {
                prop_assert!((1..=lines).contains(&line), "line {} of {}", line, lines);
            }
            prop_assert_eq!(p.to_string().lines().count(), 1);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn arbitrary_text(text in "\\PC{0,300}") {
        check(&text)?;
    }

    #[test]
    fn a_stray_line_anywhere(
        at in 0usize..20,
        key in "[a-z_\\[\\]\\.\"]{1,12}",
        value in prop::sample::select(vec!["1", "-1.5", "\"s\"", "true", "[1, [2]]", "{ kind = \"x\" }", "nan", "{ dist = \"choice\", values = [] }"]),
    ) {
        let mut lines: Vec<&str> = BASE.lines().collect();
        let stray = format!("{key} = {value}");
        lines.insert(at.min(lines.len()), &stray);
        check(&lines.join("\n"))?;
        let random = format!("{BASE}\n[random]\n{stray}\n");
        check(&random)?;
    }

    #[test]
    fn any_number_in_any_timing_or_speed_field(
        field in prop::sample::select(vec![
            ("episode", "dt_s"), ("episode", "duration_s"), ("sensor", "cycle_s"),
            ("planner", "ts"), ("planner", "pin"), ("planner", "n"), ("planner", "v_max"),
            ("ego", "desired_speed_mps"), ("road", "lane_width_m"),
        ]),
        float in prop::num::f64::ANY,
        int in prop::num::i64::ANY,
        as_int in any::<bool>(),
    ) {
        let value = if as_int {
            int.to_string()
        } else if float.is_nan() {
            "nan".to_string()
        } else if float.is_infinite() {
            if float > 0.0 { "inf".to_string() } else { "-inf".to_string() }
        } else {
            format!("{float:e}")
        };
        let (table, key) = field;
        let text = format!("{BASE}\n[{table}]\n{key} = {value}\n");
        check(&text)?;
    }
}
