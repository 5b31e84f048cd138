//! Tables are written with their field names, never as positional arrays.
//!
//! serde reads a struct from a sequence as readily as from a map, so without this check
//! `episode = [2.0, 0.01]`, `speed = ["constant", 5.0]` or `path = ["straight", 400.0]` were
//! read field by field in declaration order: a file whose meaning depends on the order of the
//! fields in the source code. A scenario file has exactly two kinds of arrays: the lists of
//! tables (`[[objects]]`, `[[phantoms]]`, `[[occluders]]`, `[[crossings]]`, also written inline
//! as arrays of `{ ... }`) and the lists of numbers `road.path.points` (of `[x, y]` pairs) and
//! a choice's `values` in `[random]` (checked with `[random]`). Any other array is refused,
//! naming its field, before the tables are read.

use toml_edit::{ImDocument, Item, Value};

use crate::parse::{table_of, Report};

/// The top-level keys whose value is a list of tables.
const TABLE_LISTS: [&str; 4] = ["objects", "phantoms", "occluders", "crossings"];

/// The one field (besides `[random]`) whose value is a list of numbers (`[x, y]` pairs).
const NUMBER_LISTS: [&str; 1] = ["road.path.points"];

/// Reports every array of the document outside the places arrays belong (module docs), and
/// marks its top-level table as failed.
pub(crate) fn check_shapes(doc: &ImDocument<String>, report: &mut Report<'_>) {
    for (key, item) in doc.as_table().iter() {
        if key == "random" {
            continue;
        }
        walk_item(key.to_string(), item, report);
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn walk_item(path: String, item: &Item, report: &mut Report<'_>) {
    match item {
        Item::Table(t) => {
            for (k, v) in t.iter() {
                walk_item(join(&path, k), v, report);
            }
        }
        Item::ArrayOfTables(list) => {
            if !TABLE_LISTS.contains(&path.as_str()) {
                refuse(&path, report);
                return;
            }
            for (i, t) in list.iter().enumerate() {
                for (k, v) in t.iter() {
                    walk_item(join(&format!("{path}[{i}]"), k), v, report);
                }
            }
        }
        Item::Value(v) => walk_value(path, v, report),
        Item::None => {}
    }
}

fn walk_value(path: String, value: &Value, report: &mut Report<'_>) {
    match value {
        Value::InlineTable(t) => {
            for (k, v) in t.iter() {
                walk_value(join(&path, k), v, report);
            }
        }
        Value::Array(list) => {
            if TABLE_LISTS.contains(&path.as_str()) && list.iter().all(Value::is_inline_table) {
                for (i, v) in list.iter().enumerate() {
                    walk_value(format!("{path}[{i}]"), v, report);
                }
            } else if !NUMBER_LISTS.contains(&path.as_str()) {
                refuse(&path, report);
            }
        }
        _ => {}
    }
}

fn refuse(path: &str, report: &mut Report<'_>) {
    let position = report.loc.position(path);
    let message = if TABLE_LISTS.contains(&path) {
        "is an array of something else than tables; write each entry as [[".to_string()
            + path
            + "]] or { field = value, ... }"
    } else {
        "is an array, where a table or a value is expected; write a table with its field names \
         ({ kind = \"...\", field = value, ... } or a [table]), not positional values"
            .to_string()
    };
    report.push_at(position, path, message);
    report.failed.insert(table_of(path).to_string());
}
