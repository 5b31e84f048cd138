//! Overrides of a scenario file from the command line (`--set PATH=VALUE`, a sweep's cells):
//! a value written into the parsed document before the file is validated, so an override is
//! checked exactly as the file is.
//!
//! A path is the dotted path of the problems and of `[random]` (`sensor.tp`,
//! `objects[1].speed.at_s`, `random."suspect.s_m".max`): names joined by dots (a name that is
//! not letters, digits, `_` and `-` is quoted), array elements by their index in brackets.
//! A value is a TOML value (`1.3`, `"existence"`, `true`, `{ kind = "stopped" }`); a bare
//! word that is not one (`existence`) is taken as a string. Values are kept in a normal form
//! (`0.80` is `0.8`), so two spellings of one value are one override.
//!
//! Applying an override sets the value at its path, creating the tables on the way that the
//! file leaves out (`[intention]`, `[tracker.assumed_rates]`); an array element must exist.
//! A `[tracker.assumed_rates]` table the file does not have is created holding the sensor's
//! `tp` and `fp` as written (or their defaults), the rates it defaults to, so overriding one
//! assumed rate leaves the other equal to the true one.
//!
//! The overrides of one scenario are applied in the order of their paths (those inside
//! `[tracker.assumed_rates]` last, so that it is created from the sensor's overridden
//! rates), and the effective text ends with a comment naming every override:
//! the same overrides, in any order on the command line, give the same text, and the text
//! (and so the content hash) of every set of overrides differs from the file's.

use std::fmt;

use toml_edit::{DocumentMut, ImDocument, InlineTable, Item, Table, Value};

use crate::error::{Problem, ScenarioError};
use crate::locate::Locator;

/// One segment of a path.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Segment {
    Name(String),
    Index(usize),
}

fn bare(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

fn render(segments: &[Segment]) -> String {
    let mut out = String::new();
    for seg in segments {
        match seg {
            Segment::Name(name) => {
                if !out.is_empty() {
                    out.push('.');
                }
                if bare(name) {
                    out.push_str(name);
                } else {
                    out.push_str(&Value::from(name.as_str()).to_string());
                }
            }
            Segment::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

/// The segments of a path, or what is wrong with it.
fn segments(path: &str) -> Result<Vec<Segment>, String> {
    let chars: Vec<char> = path.trim().chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    let malformed = |why: &str| format!("`{path}` is not a field path ({why})");
    while i < chars.len() {
        if !out.is_empty() {
            match chars[i] {
                '.' => i += 1,
                '[' => {}
                _ => return Err(malformed("names are joined by `.`")),
            }
        }
        if chars.get(i) == Some(&'"') {
            let mut name = String::new();
            i += 1;
            loop {
                match chars.get(i) {
                    None => return Err(malformed("a quoted name is not closed")),
                    Some('"') => break,
                    Some('\\') if matches!(chars.get(i + 1), Some('"' | '\\')) => {
                        name.push(chars[i + 1]);
                        i += 2;
                    }
                    Some(&c) => {
                        name.push(c);
                        i += 1;
                    }
                }
            }
            i += 1;
            out.push(Segment::Name(name));
        } else if chars.get(i) != Some(&'[') {
            let start = i;
            while i < chars.len() && !matches!(chars[i], '.' | '[') {
                i += 1;
            }
            let name: String = chars[start..i].iter().collect();
            if !bare(&name) {
                return Err(malformed(
                    "a name is letters, digits, `_` and `-`, or quoted",
                ));
            }
            out.push(Segment::Name(name));
        }
        while chars.get(i) == Some(&'[') {
            let close = chars[i..]
                .iter()
                .position(|&c| c == ']')
                .ok_or_else(|| malformed("an index is not closed"))?;
            let digits: String = chars[i + 1..i + close].iter().collect();
            let index = digits
                .parse::<usize>()
                .map_err(|_| malformed("an index is a whole number"))?;
            out.push(Segment::Index(index));
            i += close + 1;
        }
    }
    match out.first() {
        None => Err(malformed("it is empty")),
        Some(Segment::Index(_)) => Err(malformed("it starts with a name")),
        Some(Segment::Name(_)) => Ok(out),
    }
}

/// The normal form of `path` (`"sensor" . tp` is `sensor.tp`), or what is wrong with it.
pub fn canonical_path(path: &str) -> Result<String, String> {
    segments(path).map(|s| render(&s))
}

/// Whether one of two canonical paths is the other or lies inside it.
pub fn paths_overlap(a: &str, b: &str) -> bool {
    let inside = |inner: &str, outer: &str| {
        inner
            .strip_prefix(outer)
            .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
    };
    inside(a, b) || inside(b, a)
}

/// A value in its normal form: numbers, strings and booleans rebuilt from what they hold,
/// arrays and tables as written (without surrounding space).
fn normal(value: Value) -> Value {
    match &value {
        Value::Float(f) => Value::from(*f.value()),
        Value::Integer(n) => Value::from(*n.value()),
        Value::String(s) => Value::from(s.value().as_str()),
        Value::Boolean(b) => Value::from(*b.value()),
        _ => {
            let mut v = value;
            v.decor_mut().clear();
            v
        }
    }
}

/// The value of `text`: a TOML value, or a bare word as a string.
fn parse_value(text: &str) -> Result<Value, String> {
    let text = text.trim();
    match text.parse::<Value>() {
        Ok(v) => Ok(normal(v)),
        Err(_) if bare(text) => Ok(Value::from(text)),
        Err(e) => Err(format!(
            "`{text}` is not a TOML value ({})",
            e.message().trim().replace('\n', "; ")
        )),
    }
}

/// The items of a comma-separated list of values (`0.6,0.8`, `paper,existence`); commas
/// inside brackets, braces or quotes do not separate. An empty item is an error.
pub fn split_list(text: &str) -> Result<Vec<String>, String> {
    let mut items = Vec::new();
    let mut current = String::new();
    let (mut depth, mut quote): (i32, Option<char>) = (0, None);
    let mut escaped = false;
    for c in text.chars() {
        match quote {
            Some(q) => {
                if escaped {
                    escaped = false;
                } else if c == '\\' && q == '"' {
                    escaped = true;
                } else if c == q {
                    quote = None;
                }
            }
            None => match c {
                '"' | '\'' => quote = Some(c),
                '[' | '{' => depth += 1,
                ']' | '}' => depth -= 1,
                ',' if depth == 0 => {
                    items.push(std::mem::take(&mut current));
                    continue;
                }
                _ => {}
            },
        }
        current.push(c);
    }
    items.push(current);
    let items: Vec<String> = items.iter().map(|s| s.trim().to_string()).collect();
    if items.iter().all(String::is_empty) {
        return Err("empty list (expected values, e.g. 0.6,0.8)".to_string());
    }
    if items.iter().any(String::is_empty) {
        return Err(format!("`{text}` has an empty item"));
    }
    Ok(items)
}

/// The `--set` flags of `assignments` (`PATH=VALUE` each), shell-quoted and separated by
/// spaces: `--set 'sensor.tp=0.8' --set 'planner.weighting="existence"'`, what a command
/// line takes to apply them again.
pub fn set_flags(assignments: &[String]) -> String {
    assignments
        .iter()
        .map(|a| format!("--set '{}'", a.replace('\'', "'\\''")))
        .collect::<Vec<_>>()
        .join(" ")
}

/// One value written at one path of a scenario file, and how problems name it.
#[derive(Debug, Clone)]
pub struct Override {
    label: String,
    path: String,
    segments: Vec<Segment>,
    value: Value,
}

/// Two overrides are equal when they write the same value at the same path, however they
/// are named.
impl PartialEq for Override {
    fn eq(&self, other: &Self) -> bool {
        self.assignment() == other.assignment()
    }
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.label)
    }
}

impl Override {
    /// The override `--set PATH=VALUE` of `text` (`PATH=VALUE`), named `--set PATH=VALUE` in
    /// problems (with its normal form).
    pub fn assign(text: &str) -> Result<Override, String> {
        let (path, value) = text
            .split_once('=')
            .ok_or_else(|| format!("`{text}` is not PATH=VALUE"))?;
        let o = Override::new("", path, value)?;
        let label = format!("--set {}", o.assignment());
        Ok(o.named(&label))
    }

    /// The value of `value_text` at `path`, named `label` in problems (a flag and a value,
    /// such as `--tp 0.8` or `--grid planner.p_confirm=0.8`).
    pub fn new(label: &str, path: &str, value_text: &str) -> Result<Override, String> {
        let segments = segments(path)?;
        if segments == [Segment::Name("name".to_string())] {
            return Err(
                "`name` seeds the runs and cannot be overridden (copy the file to \
                 rename the scenario)"
                    .to_string(),
            );
        }
        let value = parse_value(value_text)?;
        Ok(Override {
            label: label.to_string(),
            path: render(&segments),
            segments,
            value,
        })
    }

    /// The same override named `label`.
    pub fn named(mut self, label: &str) -> Override {
        self.label = label.to_string();
        self
    }

    /// How problems name it.
    pub fn label(&self) -> &str {
        &self.label
    }

    /// Its path, in normal form.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// Its value as TOML text, in normal form (`0.8`, `"existence"`).
    pub fn value_text(&self) -> String {
        self.value.to_string()
    }

    /// Its value as a reader reads it: a string without its quotes, anything else as TOML.
    pub fn value_shown(&self) -> String {
        match &self.value {
            Value::String(s) => s.value().clone(),
            v => v.to_string(),
        }
    }

    /// Its value as a number, if it is one.
    pub fn number(&self) -> Option<f64> {
        match &self.value {
            Value::Float(f) => Some(*f.value()),
            Value::Integer(n) => Some(*n.value() as f64),
            _ => None,
        }
    }

    /// `PATH=VALUE`, in normal form: what `--set` takes to reproduce it.
    pub fn assignment(&self) -> String {
        format!("{}={}", self.path, self.value_text())
    }

    /// Whether it sets a field inside `[tracker.assumed_rates]` (not the whole table).
    fn in_assumed_rates(&self) -> bool {
        self.path.starts_with("tracker.assumed_rates.")
    }
}

/// The overrides of one scenario: no path given twice or inside another's, in the order
/// they are applied.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Overrides(Vec<Override>);

impl Overrides {
    /// No override: the file as written.
    pub fn none() -> Overrides {
        Overrides(Vec::new())
    }

    /// The overrides `list`, in the order of their paths; a path given twice, or inside the
    /// path of another, is a problem naming both.
    pub fn new(list: Vec<Override>) -> Result<Overrides, Problem> {
        let mut list = list;
        list.sort_by(|a, b| (a.in_assumed_rates(), &a.path).cmp(&(b.in_assumed_rates(), &b.path)));
        for (i, a) in list.iter().enumerate() {
            if let Some(b) = list[i + 1..]
                .iter()
                .find(|b| paths_overlap(&a.path, &b.path))
            {
                let shorter = if a.path.len() <= b.path.len() { a } else { b };
                return Err(Problem {
                    file: a.label.clone(),
                    line: None,
                    col: None,
                    field: String::new(),
                    message: format!("sets {}, as {b} does", shorter.path),
                });
            }
        }
        Ok(Overrides(list))
    }

    /// These overrides and `more`, checked as [`Overrides::new`].
    pub fn with(&self, more: &[Override]) -> Result<Overrides, Problem> {
        Overrides::new(self.0.iter().chain(more).cloned().collect())
    }

    /// The overrides, in the order they are applied.
    pub fn iter(&self) -> std::slice::Iter<'_, Override> {
        self.0.iter()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Every `PATH=VALUE`, in order.
    pub fn assignments(&self) -> Vec<String> {
        self.0.iter().map(Override::assignment).collect()
    }

    /// The `--set` flags that apply them again ([`set_flags`]; empty for none).
    pub fn flags(&self) -> String {
        set_flags(&self.assignments())
    }

    /// The override whose path is `field`, contains it or lies inside it (a problem's field).
    pub(crate) fn naming(&self, field: &str) -> Option<&Override> {
        let field = field.trim();
        self.0
            .iter()
            .filter(|o| paths_overlap(&o.path, field))
            .max_by_key(|o| o.path.len())
    }

    /// The effective text of the file `text` (valid TOML) with these overrides: the
    /// document with every value set, and a comment naming them. `Err` with one
    /// `(override, message)` per path that cannot be set.
    pub(crate) fn apply(&self, text: &str) -> Result<String, Vec<(&Override, String)>> {
        let mut doc: DocumentMut = text.parse().map_err(|e: toml_edit::TomlError| {
            let message = format!("the file is not valid TOML: {}", e.message().trim());
            self.0
                .iter()
                .map(|o| (o, message.clone()))
                .collect::<Vec<_>>()
        })?;
        let mut problems = Vec::new();
        let mut created = false;
        for o in &self.0 {
            if o.in_assumed_rates() && !created {
                created = true;
                assumed_rates_from_sensor(&mut doc);
            }
            if let Err(message) = set(Place::Item(doc.as_item_mut()), &o.segments, &o.value, 0) {
                problems.push((o, message));
            }
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        let mut out = doc.to_string();
        if !out.ends_with('\n') {
            out.push('\n');
        }
        out.push_str("\n# Overridden on the command line (phantasis run FILE --set ...):\n");
        for o in &self.0 {
            out.push_str(&format!("# --set {}\n", o.assignment()));
        }
        Ok(out)
    }
}

/// The problems of the effective file of `text` with `overrides`, as the command line names
/// them: a problem of an overridden field by its override, any other at its place in `text`
/// (the file as written) with the overrides it involves (those its message names, else all).
pub(crate) fn relabel(error: ScenarioError, text: &str, overrides: &Overrides) -> ScenarioError {
    let doc = ImDocument::parse(text.to_string()).ok();
    let problems = error
        .problems
        .into_iter()
        .map(|p| match overrides.naming(&p.field) {
            Some(o) => Problem {
                file: o.label.clone(),
                line: None,
                col: None,
                ..p
            },
            None => {
                let named: Vec<&str> = overrides
                    .iter()
                    .filter(|o| p.message.contains(o.path.as_str()))
                    .map(Override::label)
                    .collect();
                let involved = if named.is_empty() {
                    overrides.iter().map(Override::label).collect()
                } else {
                    named
                };
                let position = doc
                    .as_ref()
                    .and_then(|doc| Locator::new(text, doc).position(&p.field));
                Problem {
                    line: position.map(|p| p.0),
                    col: position.map(|p| p.1),
                    message: format!("{} (with {})", p.message, involved.join(", ")),
                    ..p
                }
            }
        })
        .collect();
    ScenarioError { problems }
}

/// Creates `[tracker.assumed_rates]` with the sensor's `tp` and `fp` when the file has none.
fn assumed_rates_from_sensor(doc: &mut DocumentMut) {
    let has = doc
        .get("tracker")
        .and_then(|t| t.as_table_like())
        .is_some_and(|t| t.contains_key("assumed_rates"));
    if has {
        return;
    }
    let defaults = phantasis_model::SensorSettings::default().rates;
    let rate = |name: &str, default: f64| {
        doc.get("sensor")
            .and_then(|s| s.as_table_like())
            .and_then(|s| s.get(name))
            .and_then(Item::as_value)
            .cloned()
            .map_or_else(|| Value::from(default), normal)
    };
    let (tp, fp) = (rate("tp", defaults.tp), rate("fp", defaults.fp));
    let segments = |name: &str| {
        [
            Segment::Name("tracker".into()),
            Segment::Name("assumed_rates".into()),
            Segment::Name(name.into()),
        ]
    };
    // Both paths are tables the file may leave out, which `set` creates.
    let _ = set(Place::Item(doc.as_item_mut()), &segments("tp"), &tp, 0);
    let _ = set(Place::Item(doc.as_item_mut()), &segments("fp"), &fp, 0);
}

/// A place in the document an override walks through.
enum Place<'a> {
    Item(&'a mut Item),
    Table(&'a mut Table),
    Value(&'a mut Value),
}

/// Sets `value` at `segments` below `place` (`at` segments of the path are walked).
fn set(place: Place<'_>, segments: &[Segment], value: &Value, at: usize) -> Result<(), String> {
    let walked = |n: usize| render(&segments[..n]);
    let here = walked(at);
    let Some(seg) = segments.get(at) else {
        return Err(format!("{here} cannot be replaced"));
    };
    let last = at + 1 == segments.len();
    match seg {
        Segment::Name(name) => {
            let (table, inline): (&mut dyn toml_edit::TableLike, bool) = match place {
                Place::Item(item) => {
                    let inline = item.is_inline_table();
                    match item.as_table_like_mut() {
                        Some(t) => (t, inline),
                        None => return Err(format!("{here} is not a table")),
                    }
                }
                Place::Table(t) => (t, false),
                Place::Value(Value::InlineTable(t)) => (t, true),
                Place::Value(_) => return Err(format!("{here} is not a table")),
            };
            if last {
                let item = match (value, inline) {
                    (Value::InlineTable(t), false) if table_header(&*table, name) => {
                        Item::Table(t.clone().into_table())
                    }
                    _ => Item::Value(value.clone()),
                };
                table.insert(name, item);
                return Ok(());
            }
            if table.get(name).is_none() {
                if let Some(Segment::Index(i)) = segments.get(at + 1) {
                    return Err(format!(
                        "{} has no element [{i}] (it has 0)",
                        walked(at + 1)
                    ));
                }
                let child = if inline {
                    Item::Value(Value::InlineTable(InlineTable::new()))
                } else {
                    let mut t = Table::new();
                    t.set_implicit(true);
                    Item::Table(t)
                };
                table.insert(name, child);
            }
            match table.get_mut(name) {
                Some(child) => set(Place::Item(child), segments, value, at + 1),
                None => Err(format!("{} cannot be created", walked(at + 1))),
            }
        }
        Segment::Index(i) => {
            let count = |n: usize| format!("{here} has no element [{i}] (it has {n})");
            match place {
                Place::Item(Item::ArrayOfTables(array)) => {
                    let n = array.len();
                    let table = array.get_mut(*i).ok_or_else(|| count(n))?;
                    if last {
                        let Value::InlineTable(t) = value else {
                            return Err(format!("{} is a table", walked(at + 1)));
                        };
                        *table = t.clone().into_table();
                        return Ok(());
                    }
                    set(Place::Table(table), segments, value, at + 1)
                }
                Place::Item(Item::Value(Value::Array(array)))
                | Place::Value(Value::Array(array)) => {
                    let n = array.len();
                    if *i >= n {
                        return Err(count(n));
                    }
                    if last {
                        array.replace(*i, value.clone());
                        return Ok(());
                    }
                    match array.get_mut(*i) {
                        Some(element) => set(Place::Value(element), segments, value, at + 1),
                        None => Err(count(n)),
                    }
                }
                _ => Err(format!("{here} is not an array")),
            }
        }
    }
}

/// Whether `table` writes its child `name` as a `[table]` of its own (so a table given
/// for it stays one).
fn table_header(table: &dyn toml_edit::TableLike, name: &str) -> bool {
    table.get(name).is_some_and(Item::is_table)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_take_the_forms_of_the_problems() {
        assert_eq!(canonical_path("sensor.tp").as_deref(), Ok("sensor.tp"));
        assert_eq!(
            canonical_path("objects[1].speed.at_s").as_deref(),
            Ok("objects[1].speed.at_s")
        );
        assert_eq!(
            canonical_path("random.\"suspect.s_m\".max").as_deref(),
            Ok("random.\"suspect.s_m\".max")
        );
        assert_eq!(
            canonical_path("road.path.points[2][0]").as_deref(),
            Ok("road.path.points[2][0]")
        );
        assert_eq!(canonical_path("\"sensor\".tp").as_deref(), Ok("sensor.tp"));
        for bad in ["", "sensor..tp", "[0]", "sensor.t p", "objects[x]", "a\"b"] {
            assert!(canonical_path(bad).is_err(), "{bad}");
        }
        assert!(paths_overlap("road.path", "road.path.length_m"));
        assert!(paths_overlap("objects[1]", "objects[1].s_m"));
        assert!(!paths_overlap("sensor.tp", "sensor.tpx"));
        assert!(!paths_overlap("objects[1]", "objects[10]"));
    }

    #[test]
    fn values_are_toml_in_normal_form() {
        let o = |v: &str| Override::new("x", "a.b", v).map(|o| o.value_text());
        assert_eq!(o("0.80").as_deref(), Ok("0.8"));
        assert_eq!(o(" 4 ").as_deref(), Ok("4"));
        assert_eq!(o("existence").as_deref(), Ok("\"existence\""));
        assert_eq!(o("\"paper\"").as_deref(), Ok("\"paper\""));
        assert_eq!(o("true").as_deref(), Ok("true"));
        assert_eq!(o("inf").as_deref(), Ok("inf"));
        assert!(o("0,9").is_err());
        assert!(Override::new("x", "name", "y").is_err());
        let set = Override::assign("planner.weighting = existence").expect("valid");
        assert_eq!(set.label(), "--set planner.weighting=\"existence\"");
        assert_eq!(set.value_shown(), "existence");
        assert!(Override::assign("sensor.tp").is_err());
    }

    #[test]
    fn flags_are_quoted_for_a_shell() {
        let flags = set_flags(&["a.b=\"it's\"".to_string(), "c=1".to_string()]);
        assert_eq!(flags, "--set 'a.b=\"it'\\''s\"' --set 'c=1'");
        assert_eq!(set_flags(&[]), "");
    }

    #[test]
    fn lists_split_at_top_level_commas() {
        assert_eq!(
            split_list("0.6, 0.8,0.9").expect("valid"),
            ["0.6", "0.8", "0.9"]
        );
        assert_eq!(
            split_list("{ kind = \"a\", x = 1 },\"b,c\",[1, 2]").expect("valid"),
            ["{ kind = \"a\", x = 1 }", "\"b,c\"", "[1, 2]"]
        );
        assert!(split_list(" ").is_err());
        assert!(split_list("1,,2").is_err());
    }

    #[test]
    fn applied_overrides_set_create_and_refuse() {
        let text = "name = \"x\"\n[sensor]\ntp = 0.9\nfp = 0.5\n\n[[objects]]\nid = 1\n\
                    speed = { kind = \"constant\", speed_mps = 4.0 }\n";
        let o = |path: &str, v: &str| Override::new(&format!("--set {path}"), path, v).unwrap();
        let set = Overrides::new(vec![
            o("tracker.assumed_rates.fp", "0.1"),
            o("sensor.tp", "0.7"),
            o("objects[0].speed.speed_mps", "6"),
            o("intention.prior_go", "0.3"),
        ])
        .expect("distinct");
        let out = set.apply(text).expect("applies");
        let doc: DocumentMut = out.parse().expect("valid TOML");
        let num = |item: &Item| item.as_float().or(item.as_integer().map(|n| n as f64));
        assert_eq!(num(&doc["sensor"]["tp"]), Some(0.7));
        assert_eq!(num(&doc["objects"][0]["speed"]["speed_mps"]), Some(6.0));
        assert_eq!(num(&doc["intention"]["prior_go"]), Some(0.3));
        // The assumed table is created from the overridden sensor tp.
        assert_eq!(num(&doc["tracker"]["assumed_rates"]["tp"]), Some(0.7));
        assert_eq!(num(&doc["tracker"]["assumed_rates"]["fp"]), Some(0.1));
        assert!(out.ends_with("# --set tracker.assumed_rates.fp=0.1\n"));
        // Order on the command line does not matter.
        let again = Overrides::new(set.iter().rev().cloned().collect()).expect("distinct");
        assert_eq!(again.apply(text).expect("applies"), out);
        // An element that does not exist, a field below a number, a path given twice.
        let bad = Overrides::new(vec![o("objects[2].s_m", "1"), o("sensor.tp.x", "1")])
            .expect("distinct");
        let problems: Vec<String> = bad
            .apply(text)
            .expect_err("refused")
            .into_iter()
            .map(|(o, m)| format!("{o}: {m}"))
            .collect();
        assert_eq!(
            problems,
            [
                "--set objects[2].s_m: objects has no element [2] (it has 1)",
                "--set sensor.tp.x: sensor.tp is not a table"
            ]
        );
        let overlap = Overrides::new(vec![o("road.path", "1"), o("road.path.length_m", "2")]);
        assert_eq!(
            overlap.expect_err("overlap").to_string(),
            "--set road.path: sets road.path, as --set road.path.length_m does"
        );
    }
}
