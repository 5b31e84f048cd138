//! Tables are written with their field names: a positional array where a table is expected
//! is refused naming its field and line (serde alone reads a struct from an array, field by
//! field in declaration order).

mod common;

use common::{edit, line_of, problems, valid};

#[test]
fn positional_arrays_for_tables_are_refused_naming_the_field() {
    let cases = [
        (
            "[sensor]",
            "episode = [2.0, 0.01]\n\n[sensor]",
            "episode = [",
            "episode is an array",
        ),
        (
            "speed = { kind = \"stopped\" }",
            "speed = [\"constant\", 5.0]",
            "speed = [",
            "suspect.speed is an array",
        ),
        (
            "[sensor]",
            "[road]\npath = [\"straight\", 400.0]\n\n[sensor]",
            "path = [",
            "road.path is an array",
        ),
        (
            "[sensor]",
            "[ego]\nvehicle = [2.7, 4.5, 1.8]\n\n[sensor]",
            "vehicle = [",
            "ego.vehicle is an array",
        ),
        (
            "[sensor]",
            "objects = [[1, 30.0, 0.0, 4.5, 1.8]]\n\n[sensor]",
            "objects = [",
            "objects is an array of something else than tables",
        ),
    ];
    for (from, to, at, needle) in cases {
        let text = edit(from, to);
        let found = problems(&text);
        assert_eq!(found.len(), 1, "{to}: {found:?}");
        assert!(
            found[0].starts_with(&format!("x.toml:{}:", line_of(&text, at))),
            "{found:?}"
        );
        assert!(found[0].contains(needle), "{found:?}");
    }
}

#[test]
fn the_arrays_of_the_format_stay_accepted() {
    let objects = "name = \"base\"\nobjects = [{ id = 2, s_m = 30.0, d_m = 3.5, length_m = 4.5, width_m = 1.8, speed = { kind = \"stopped\" }, lateral = { kind = \"keep\" } }]\n";
    let scenario = valid(&edit("name = \"base\"\n", objects));
    assert_eq!(scenario.nominal().objects.len(), 2);
    let polyline = edit(
        "[sensor]",
        "[road]\npath = { kind = \"polyline\", points = [[0, 0], [600, 0]] }\n\n[sensor]",
    );
    valid(&polyline);
    let choice = format!(
        "{}\n[random]\n\"suspect.s_m\" = {{ dist = \"choice\", values = [30.0, 40.0] }}\n",
        common::BASE
    );
    valid(&choice);
}
