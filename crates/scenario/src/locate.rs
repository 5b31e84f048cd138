//! Positions in the file: from a dotted field path to the line and column of its key, and
//! from a byte offset (a serde error's span) back to the dotted path of the field there.
//!
//! Paths are written `sensor.tp`, `objects[1].speed.at_s`, `road.path.points[2][0]`: names
//! joined by dots, array elements by their index in brackets.

use std::ops::Range;

use toml_edit::{ImDocument, Item, Value};

/// The parsed text with its spans.
pub(crate) struct Locator<'t> {
    text: &'t str,
    doc: &'t ImDocument<String>,
}

/// One segment of a dotted path.
enum Segment<'p> {
    Name(&'p str),
    Index(usize),
}

fn segments(path: &str) -> Vec<Segment<'_>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !name.is_empty() {
            out.push(Segment::Name(name));
        }
        while let Some(inner) = rest.strip_prefix('[') {
            let Some(close) = inner.find(']') else { break };
            if let Ok(i) = inner[..close].parse() {
                out.push(Segment::Index(i));
            }
            rest = &inner[close + 1..];
        }
    }
    out
}

/// 1-based line and column (in characters) of a byte offset of `text`.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let col = before[line_start..].chars().count() + 1;
    (line, col)
}

fn contains(span: &Range<usize>, offset: usize) -> bool {
    span.start <= offset && (offset < span.end || span.start == span.end)
}

impl<'t> Locator<'t> {
    pub fn new(text: &'t str, doc: &'t ImDocument<String>) -> Self {
        Self { text, doc }
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        line_col(self.text, offset)
    }

    /// Whether the file writes the field at `path` itself.
    pub fn has(&self, path: &str) -> bool {
        self.walk(path).1
    }

    /// Line and column of the key of the field at `path`; of its nearest written ancestor
    /// when the file leaves the field to its default; `None` when not even its table is
    /// written.
    pub fn position(&self, path: &str) -> Option<(usize, usize)> {
        self.walk(path).0.map(|span| self.line_col(span.start))
    }

    /// The span of the deepest part of `path` found, and whether the whole path was found.
    fn walk(&self, path: &str) -> (Option<Range<usize>>, bool) {
        let mut node = Node::Item(self.doc.as_item());
        let mut best = None;
        for seg in segments(path) {
            let next = match seg {
                Segment::Name(name) => {
                    node.table_like()
                        .and_then(|t| t.get_key_value(name))
                        .map(|(key, value)| {
                            // A `[table]` is located at its header, other fields at their key.
                            let header = value.as_table().and_then(|t| t.span());
                            let span = header.or_else(|| key.span()).or_else(|| value.span());
                            (span, Node::Item(value))
                        })
                }
                Segment::Index(i) => node.index(i),
            };
            match next {
                Some((span, child)) => {
                    if span.is_some() {
                        best = span;
                    }
                    node = child;
                }
                None => return (best, false),
            }
        }
        (best, true)
    }

    /// The dotted path of the innermost field whose key or value spans `offset`, and the
    /// span of that key (or value), searched over the whole document.
    pub fn path_at(&self, offset: usize) -> Option<(String, Range<usize>)> {
        find_in(self.doc.as_item(), "", offset)
    }
}

/// A place in the document: arrays of tables hold `Table`s and arrays hold `Value`s, not
/// `Item`s.
#[derive(Clone, Copy)]
enum Node<'a> {
    Item(&'a Item),
    Table(&'a toml_edit::Table),
    Value(&'a Value),
}

impl<'a> Node<'a> {
    fn table_like(self) -> Option<&'a dyn toml_edit::TableLike> {
        match self {
            Node::Item(item) => item.as_table_like(),
            Node::Table(t) => Some(t),
            Node::Value(v) => v.as_inline_table().map(|t| t as &dyn toml_edit::TableLike),
        }
    }

    fn index(self, i: usize) -> Option<(Option<Range<usize>>, Node<'a>)> {
        let array = match self {
            Node::Item(Item::ArrayOfTables(a)) => {
                return a.get(i).map(|t| (t.span(), Node::Table(t)));
            }
            Node::Item(Item::Value(v)) | Node::Value(v) => v.as_array()?,
            _ => return None,
        };
        array.get(i).map(|v| (v.span(), Node::Value(v)))
    }
}

fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

fn find_table(t: &toml_edit::Table, prefix: &str, offset: usize) -> Option<(String, Range<usize>)> {
    for (name, child) in t.iter() {
        let path = join(prefix, name);
        if let Some(found) = find_entry(t.get_key_value(name), &path, child, offset) {
            return Some(found);
        }
    }
    t.span()
        .filter(|s| contains(s, offset))
        .map(|s| (prefix.to_string(), s))
}

fn find_in(item: &Item, prefix: &str, offset: usize) -> Option<(String, Range<usize>)> {
    match item {
        Item::Table(t) => find_table(t, prefix, offset),
        Item::ArrayOfTables(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, t)| find_table(t, &format!("{prefix}[{i}]"), offset)),
        Item::Value(v) => find_value(v, prefix, offset),
        Item::None => None,
    }
}

fn find_entry(
    kv: Option<(&toml_edit::Key, &Item)>,
    path: &str,
    child: &Item,
    offset: usize,
) -> Option<(String, Range<usize>)> {
    if let Some(span) = kv
        .and_then(|(k, _)| k.span())
        .filter(|s| contains(s, offset))
    {
        return Some((path.to_string(), span));
    }
    find_in(child, path, offset)
}

fn find_value(v: &Value, path: &str, offset: usize) -> Option<(String, Range<usize>)> {
    let span = v.span()?;
    let inner = match v {
        Value::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, e)| find_value(e, &format!("{path}[{i}]"), offset)),
        Value::InlineTable(t) => t.iter().find_map(|(name, _)| {
            let (key, child) = t.get_key_value(name)?;
            find_entry(Some((key, child)), &join(path, name), child, offset)
        }),
        _ => None,
    };
    inner.or_else(|| contains(&span, offset).then(|| (path.to_string(), span)))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "name = \"x\"\n\n[sensor]\ntp = 1.3\nfp = 0.2\n\n[[objects]]\nid = 1\n\n[[objects]]\nid = 2\nspeed = { kind = \"constant\", speed_mps = 4.0 }\n\n[road]\npath = { kind = \"polyline\", points = [[0, 0], [10, 0]] }\n";

    fn with<F: FnOnce(&Locator<'_>)>(f: F) {
        let doc = ImDocument::parse(TEXT.to_string()).unwrap();
        f(&Locator::new(TEXT, &doc));
    }

    #[test]
    fn field_paths_map_to_their_keys() {
        with(|l| {
            assert_eq!(l.position("sensor.tp"), Some((4, 1)));
            assert_eq!(l.position("sensor.fp"), Some((5, 1)));
            assert_eq!(l.position("objects[1].id"), Some((11, 1)));
            assert_eq!(l.position("objects[1].speed.speed_mps"), Some((12, 30)));
            // An omitted field points at its table.
            assert_eq!(l.position("sensor.tn"), Some((3, 1)));
            assert!(!l.has("sensor.tn") && l.has("sensor.tp"));
            assert_eq!(l.position("tracker.p_survive"), None);
            assert_eq!(l.position("road.path.points[1][0]"), Some((15, 48)));
        });
    }

    #[test]
    fn offsets_map_back_to_field_paths() {
        with(|l| {
            let at = |line: usize, col: usize| {
                let start: usize = TEXT.split('\n').take(line - 1).map(|s| s.len() + 1).sum();
                l.path_at(start + col - 1).map(|(p, _)| p)
            };
            assert_eq!(at(4, 6).as_deref(), Some("sensor.tp"));
            assert_eq!(at(11, 1).as_deref(), Some("objects[1].id"));
            assert_eq!(at(12, 42).as_deref(), Some("objects[1].speed.speed_mps"));
            assert_eq!(at(15, 48).as_deref(), Some("road.path.points[1][0]"));
        });
    }
}
