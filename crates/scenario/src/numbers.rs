//! The numbers of a checked file as the checks between fields see them: each valid number's
//! value, or the support of its draw.

use std::collections::BTreeMap;

/// A number's value, or the support of its draw.
#[derive(Clone, Copy)]
pub(crate) struct Span {
    /// The smallest value.
    pub lo: f64,
    /// The largest value.
    pub hi: f64,
    /// Whether `[random]` draws it.
    pub drawn: bool,
}

pub(crate) struct Numbers {
    /// The valid values as written, by field path.
    pub values: BTreeMap<String, f64>,
    /// The supports of the valid `[random]` draws, by field path.
    pub supports: BTreeMap<String, (f64, f64)>,
}

impl Numbers {
    /// The value or support of the number at `path`, if it is valid.
    pub fn get(&self, path: &str) -> Option<Span> {
        if let Some(&(lo, hi)) = self.supports.get(path) {
            return Some(Span {
                lo,
                hi,
                drawn: true,
            });
        }
        self.values.get(path).map(|&v| Span {
            lo: v,
            hi: v,
            drawn: false,
        })
    }
}
