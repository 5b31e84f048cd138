//! The buffers of returned plans, kept for the next plan: [`plan_into`](crate::plan_into)
//! hands the previous result's vectors and strings back, and the next result is built in
//! them, so that a steady stream of replans allocates nothing for its results.

use phantasis_model::{Branch, PlanResult, Policy};

/// At most this many buffers of each kind are kept.
const KEEP: usize = 16;

/// Reusable vectors and strings of plan results.
#[derive(Debug, Default)]
pub(crate) struct Pool {
    numbers: Vec<Vec<f64>>,
    words: Vec<String>,
    branches: Vec<Vec<Branch>>,
    ids: Vec<Vec<u64>>,
}

fn keep<T>(store: &mut Vec<T>, item: T) {
    if store.len() < KEEP {
        store.push(item);
    }
}

impl Pool {
    /// Takes the buffers of `result` (its capacity, not its contents).
    pub fn recycle(&mut self, result: PlanResult) {
        let PlanResult {
            status,
            fallback,
            confirmed,
            mut branches,
            ..
        } = result;
        for b in branches.drain(..) {
            keep(&mut self.words, b.name);
            for v in [b.s, b.v, b.a, b.j] {
                keep(&mut self.numbers, v);
            }
        }
        keep(&mut self.branches, branches);
        keep(&mut self.words, status);
        if let Some(f) = fallback {
            keep(&mut self.words, f);
        }
        keep(&mut self.ids, confirmed);
    }

    /// An empty vector of numbers.
    pub fn numbers(&mut self) -> Vec<f64> {
        let mut v = self.numbers.pop().unwrap_or_default();
        v.clear();
        v
    }

    /// A string holding `text`.
    pub fn word(&mut self, text: &str) -> String {
        let mut w = self.words.pop().unwrap_or_default();
        w.clear();
        w.push_str(text);
        w
    }

    /// An empty vector of branches.
    pub fn branches(&mut self) -> Vec<Branch> {
        let mut b = self.branches.pop().unwrap_or_default();
        b.clear();
        b
    }

    /// An empty vector of ids.
    pub fn ids(&mut self) -> Vec<u64> {
        let mut i = self.ids.pop().unwrap_or_default();
        i.clear();
        i
    }
}

/// A result that holds no buffer (what `plan_into` leaves when the request is malformed).
pub(crate) fn empty_result(policy: Policy) -> PlanResult {
    PlanResult {
        policy,
        fallback: None,
        status: String::new(),
        iterations: 0,
        weights: None,
        confirmed: Vec::new(),
        relaxed_m: 0.0,
        maneuver: None,
        cost: 0.0,
        branches: Vec::new(),
        solve_time_us: 0,
    }
}
