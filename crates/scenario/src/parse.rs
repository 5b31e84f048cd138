//! From text to a [`FileSpec`] and the `[random]` entries, collecting every problem.
//!
//! The text is parsed once into a spanned `toml_edit` document. Each top-level table is then
//! deserialized on its own (serde with `deny_unknown_fields`), from the whole document so
//! that serde's errors keep their spans; a table that fails is reported and replaced by its
//! default, and the checks that involve it are skipped, so one bad table does not hide the
//! problems of the others.

use std::collections::BTreeSet;
use std::marker::PhantomData;

use serde::de::{
    DeserializeOwned, DeserializeSeed, IgnoredAny, IntoDeserializer, MapAccess, Visitor,
};
use serde::Deserialize;
use toml_edit::{ImDocument, Item};

use crate::error::Problem;
use crate::locate::Locator;
use crate::random::Distribution;
use crate::spec::FileSpec;

/// The top-level keys of a scenario file.
pub(crate) const TABLES: [&str; 17] = [
    "name",
    "description",
    "episode",
    "road",
    "ego",
    "controller",
    "sensor",
    "tracker",
    "planner",
    "objects",
    "phantoms",
    "suspect",
    "occluders",
    "crossings",
    "occlusion",
    "intention",
    "random",
];

/// One entry of `[random]`: the dotted path of the number it draws and its distribution.
pub(crate) struct RandomEntry {
    pub key: String,
    pub position: Option<(usize, usize)>,
    pub dist: Option<Distribution>,
}

/// Problems found so far, and the tables that failed to deserialize.
pub(crate) struct Report<'a> {
    pub origin: &'a str,
    pub loc: &'a Locator<'a>,
    pub failed: BTreeSet<String>,
    pub problems: Vec<Problem>,
}

/// The top-level table of a dotted path (`objects[1].s_m` is in `objects`).
pub(crate) fn table_of(path: &str) -> &str {
    let end = path.find(['.', '[']).unwrap_or(path.len());
    &path[..end]
}

impl Report<'_> {
    /// Records a problem at a known position.
    pub fn push_at(&mut self, position: Option<(usize, usize)>, field: &str, message: String) {
        self.problems.push(Problem {
            file: self.origin.to_string(),
            line: position.map(|p| p.0),
            col: position.map(|p| p.1),
            field: field.to_string(),
            message,
        });
    }

    /// Records a problem of the field at `path`, located at its key, unless one of the
    /// `involved` tables failed to deserialize (its values are placeholders then).
    pub fn field(&mut self, involved: &[&str], path: &str, message: String) {
        if involved
            .iter()
            .chain([&table_of(path)])
            .any(|t| self.failed.contains(*t))
        {
            return;
        }
        let position = self.loc.position(path);
        self.push_at(position, path, message);
    }

    fn serde_error(&mut self, table: &str, err: &toml_edit::de::Error) {
        let (mut path, mut position) = match err.span() {
            Some(span) => {
                let path = self
                    .loc
                    .path_at(span.start)
                    .map_or_else(|| table.to_string(), |p| p.0);
                (path, Some(self.loc.line_col(span.start)))
            }
            None => (table.to_string(), self.loc.position(table)),
        };
        let raw = err.message().trim();
        let message = if let Some((name, rest)) = quoted_after(raw, "unknown field ") {
            // Inside a tagged enum serde loses the key's span: point at the key itself.
            if !path.ends_with(&format!(".{name}")) && path != name {
                let refined = format!("{path}.{name}");
                if self.loc.has(&refined) {
                    position = self.loc.position(&refined);
                    path = refined;
                }
            }
            format!("is unknown{rest}")
        } else if let Some((name, _)) = quoted_after(raw, "missing field ") {
            path = if path.is_empty() {
                name.to_string()
            } else {
                format!("{path}.{name}")
            };
            "is missing".to_string()
        } else if let Some((name, rest)) = quoted_after(raw, "unknown variant ") {
            for tag in ["kind", "dist"] {
                let refined = format!("{path}.{tag}");
                if self.loc.has(&refined) {
                    position = self.loc.position(&refined);
                    path = refined;
                    break;
                }
            }
            format!("= \"{name}\" is unknown{rest}")
        } else if let Some(rest) = raw.strip_prefix("invalid type: ") {
            match rest.split_once(", expected ") {
                Some((found, expected)) => {
                    format!("has the wrong type: expected {expected}, found {found}")
                }
                None => format!("has the wrong type: {rest}"),
            }
        } else if let Some(rest) = raw.strip_prefix("invalid value: ") {
            format!("has an invalid value: {rest}")
        } else {
            format!("is invalid: {raw}")
        };
        self.push_at(position, &path, message);
    }
}

/// For `"unknown field `x`, expected ..."` and a prefix `"unknown field "`: `("x", ", expected ...")`.
fn quoted_after<'m>(message: &'m str, prefix: &str) -> Option<(&'m str, &'m str)> {
    let rest = message.strip_prefix(prefix)?.strip_prefix('`')?;
    let end = rest.find('`')?;
    Some((&rest[..end], &rest[end + 1..]))
}

/// Deserializes the value of one top-level key from the whole document, ignoring the others.
struct Pick<T> {
    key: &'static str,
    out: PhantomData<T>,
}

impl<'de, T: DeserializeOwned> DeserializeSeed<'de> for Pick<T> {
    type Value = Option<T>;

    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<Option<T>, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de, T: DeserializeOwned> Visitor<'de> for Pick<T> {
    type Value = Option<T>;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a scenario file")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Option<T>, A::Error> {
        let mut out = None;
        while let Some(key) = map.next_key::<String>()? {
            if key == self.key {
                out = Some(map.next_value::<T>()?);
            } else {
                map.next_value::<IgnoredAny>()?;
            }
        }
        Ok(out)
    }
}

fn pick<T: DeserializeOwned>(
    doc: &ImDocument<String>,
    key: &'static str,
    report: &mut Report<'_>,
) -> Option<T> {
    // A table already refused (a positional array in it) is not read.
    if report.failed.contains(key) {
        return None;
    }
    let de = toml_edit::de::Deserializer::from(doc.clone());
    match (Pick {
        key,
        out: PhantomData,
    })
    .deserialize(de)
    {
        Ok(value) => value,
        Err(err) => {
            report.serde_error(key, &err);
            report.failed.insert(key.to_string());
            None
        }
    }
}

/// `value`, or a problem when a required key is absent (and did not already fail).
fn required<T>(value: Option<T>, key: &str, why: &str, report: &mut Report<'_>) -> Option<T> {
    if value.is_none() && !report.failed.contains(key) {
        report.push_at(None, key, format!("is missing: {why}"));
        report.failed.insert(key.to_string());
    }
    value
}

/// Deserializes every table; unknown top-level keys and failed tables are reported.
pub(crate) fn read_tables(doc: &ImDocument<String>, report: &mut Report<'_>) -> FileSpec {
    for (key, _) in doc.as_table().iter() {
        if !TABLES.contains(&key) {
            let position = report.loc.position(key);
            let known = TABLES.map(|t| format!("`{t}`")).join(", ");
            report.push_at(
                position,
                key,
                format!("is unknown, expected one of {known}"),
            );
        }
    }
    let mut file = FileSpec::placeholder();
    if let Some(name) = required(
        pick(doc, "name", report),
        "name",
        "every scenario has a name",
        report,
    ) {
        file.name = name;
    }
    if let Some(d) = pick(doc, "description", report) {
        file.description = d;
    }
    macro_rules! table {
        ($field:ident) => {
            if let Some(v) = pick(doc, stringify!($field), report) {
                file.$field = v;
            }
        };
    }
    table!(episode);
    table!(road);
    table!(ego);
    table!(controller);
    table!(sensor);
    table!(tracker);
    table!(planner);
    table!(objects);
    table!(phantoms);
    table!(occluders);
    table!(crossings);
    table!(occlusion);
    if let Some(v) = pick(doc, "intention", report) {
        file.intention = Some(v);
    }
    let why = "every scenario names its one uncertain object in [suspect]";
    if let Some(s) = required(pick(doc, "suspect", report), "suspect", why, report) {
        file.suspect = s;
    }
    file.v_ref_given = report.loc.has("planner.v_ref");
    file
}

/// The entries of `[random]`, sorted by key. A key may be written quoted
/// (`"suspect.s_m" = {...}`), dotted (`suspect.s_m = {...}`) or as a sub-table
/// (`[random.suspect] s_m = {...}`): a table with a `dist` key is a distribution, any other
/// table nests.
pub(crate) fn read_random(doc: &ImDocument<String>, report: &mut Report<'_>) -> Vec<RandomEntry> {
    let mut entries = Vec::new();
    let Some(item) = doc.as_table().get("random") else {
        return entries;
    };
    if item.as_table_like().is_none() {
        let position = report.loc.position("random");
        report.push_at(
            position,
            "random",
            "must be a table of distributions".into(),
        );
        report.failed.insert("random".into());
        return entries;
    }
    collect_random(item, "", report, &mut entries);
    entries.sort_by(|a, b| a.key.cmp(&b.key));
    let mut seen = BTreeSet::new();
    entries.retain(|e| {
        seen.insert(e.key.clone()) || {
            report.push_at(
                e.position,
                &format!("random.\"{}\"", e.key),
                "is given twice".into(),
            );
            false
        }
    });
    entries
}

fn collect_random(item: &Item, prefix: &str, report: &mut Report<'_>, out: &mut Vec<RandomEntry>) {
    let Some(table) = item.as_table_like() else {
        return;
    };
    for (name, child) in table.iter() {
        let key = if prefix.is_empty() {
            name.to_string()
        } else {
            format!("{prefix}.{name}")
        };
        let position = table
            .get_key_value(name)
            .and_then(|(k, v)| k.span().or_else(|| v.span()))
            .map(|s| report.loc.line_col(s.start));
        let shown = format!("random.\"{key}\"");
        match child.as_table_like() {
            Some(t) if t.contains_key("dist") => {
                let dist = child
                    .clone()
                    .into_value()
                    .ok()
                    .map(|v| Distribution::deserialize(v.into_deserializer()));
                let dist = match dist {
                    Some(Ok(d)) => Some(d),
                    Some(Err(err)) => {
                        let raw = err.message().trim().to_string();
                        let message = match quoted_after(&raw, "unknown variant ") {
                            Some((v, rest)) => {
                                format!("has dist = \"{v}\", which is unknown{rest}")
                            }
                            None => format!("is not a valid distribution: {raw}"),
                        };
                        report.push_at(position, &shown, message);
                        None
                    }
                    None => None,
                };
                out.push(RandomEntry {
                    key,
                    position,
                    dist,
                });
            }
            Some(_) => collect_random(child, &key, report, out),
            None => report.push_at(
                position,
                &shown,
                "is not a distribution (a table such as { dist = \"uniform\", min = 0, max = 1 })"
                    .into(),
            ),
        }
    }
}
