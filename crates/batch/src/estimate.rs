//! Estimates of metrics over a set of runs, driven by the metric table: a rate with its
//! Wilson interval per yes/no metric, a mean with its Student t interval per number (over
//! the finite values only: an infinite gap, a time to cross a run does not have, are left
//! out), and the same for pairs of runs on one seed; and the rates split by another yes/no
//! metric ([`SPLITS`]).

use phantasis_runner::metrics::Metrics;
use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;

use crate::metric::{Metric, SPLITS};
use crate::stats::{Mean, PairedRate, Rate};

/// Estimates of metrics, in the order they were taken; serialized as an object keyed by
/// metric name.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimates<T>(Vec<(Metric, T)>);

impl<T> Estimates<T> {
    /// The estimate of `metric`, if it was taken.
    pub fn get(&self, metric: Metric) -> Option<&T> {
        self.0.iter().find(|(m, _)| *m == metric).map(|(_, t)| t)
    }

    /// Every estimate, in order.
    pub fn iter(&self) -> impl Iterator<Item = &(Metric, T)> {
        self.0.iter()
    }

    /// Every estimate, in order, to change in place.
    pub fn iter_mut(&mut self) -> impl Iterator<Item = (Metric, &mut T)> {
        self.0.iter_mut().map(|(m, t)| (*m, t))
    }
}

impl<T: Serialize> Serialize for Estimates<T> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (metric, estimate) in &self.0 {
            map.serialize_entry(metric.name(), estimate)?;
        }
        map.end()
    }
}

/// A rate split by another yes/no metric: among the runs where it holds and where it does
/// not (runs that do not have it are in neither).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Split {
    /// The metric that splits (its name).
    pub by: &'static str,
    /// The rate among the runs where it holds.
    pub yes: Rate,
    /// The rate among the runs where it does not.
    pub no: Rate,
}

/// Every split rate of [`SPLITS`] over `runs`.
pub fn splits(runs: &[&Metrics]) -> Estimates<Split> {
    Estimates(
        SPLITS
            .iter()
            .map(|&(metric, by)| {
                let among = |holds: bool| {
                    Rate::of(
                        runs.iter()
                            .filter(|m| by.outcome(m) == Some(holds))
                            .filter_map(|m| metric.outcome(m)),
                    )
                };
                let split = Split {
                    by: by.name(),
                    yes: among(true),
                    no: among(false),
                };
                (metric, split)
            })
            .collect(),
    )
}

/// The rates and the means of `metrics` (in their order) over `runs`.
pub fn of_runs(
    runs: &[&Metrics],
    metrics: impl IntoIterator<Item = Metric>,
) -> (Estimates<Rate>, Estimates<Mean>) {
    let (mut rates, mut means) = (Vec::new(), Vec::new());
    for metric in metrics {
        if metric.is_rate() {
            let outcomes = runs.iter().filter_map(|m| metric.outcome(m));
            rates.push((metric, Rate::of(outcomes)));
        } else {
            let values: Vec<f64> = runs
                .iter()
                .map(|m| metric.number(m))
                .filter(|v| v.is_finite())
                .collect();
            means.push((metric, Mean::of(&values)));
        }
    }
    (Estimates(rates), Estimates(means))
}

/// The paired differences of `metrics` over `pairs` (first, second) of runs on one seed: the
/// difference of the rates with McNemar's test per yes/no metric, the mean of the per-seed
/// differences (where both values are finite) per number.
pub fn of_pairs(
    pairs: &[(&Metrics, &Metrics)],
    metrics: impl IntoIterator<Item = Metric>,
) -> (Estimates<PairedRate>, Estimates<Mean>) {
    let (mut rates, mut means) = (Vec::new(), Vec::new());
    for metric in metrics {
        if metric.is_rate() {
            let outcomes = pairs
                .iter()
                .filter_map(|(x, y)| Some((metric.outcome(x)?, metric.outcome(y)?)));
            rates.push((metric, PairedRate::of(outcomes)));
        } else {
            let diffs: Vec<f64> = pairs
                .iter()
                .map(|(x, y)| (metric.number(x), metric.number(y)))
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|(x, y)| x - y)
                .collect();
            means.push((metric, Mean::of(&diffs)));
        }
    }
    (Estimates(rates), Estimates(means))
}
