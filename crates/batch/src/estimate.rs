//! Estimates of metrics over a set of runs, driven by the metric table: a rate with its
//! Wilson interval per yes/no metric, a mean with its Student t interval per number (over
//! the finite values only: an infinite gap, a time to cross a run does not have, are left
//! out), and the same for pairs of runs on one seed; and the rates split by another yes/no
//! metric ([`SPLITS`]).
//!
//! The runs are streamed, not held: a batch's rows are read from its temporary file
//! ([`crate::store`]) twice, once for the counts and sums, once for the squared deviations
//! of the means ([`TwoPass`]), in run order both times, so the estimates are those of the
//! values in run order, bit for bit.

use phantasis_runner::metrics::Metrics;
use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;

use crate::metric::{Metric, SPLITS};
use crate::stats::{Mean, PairTable, PairedRate, Rate, TwoPass};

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

/// Which pass over the runs an estimate is given (a mean takes two: [`TwoPass`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    /// The first: counts and sums.
    First,
    /// The second, over the same runs in the same order: squared deviations.
    Second,
}

/// Both passes, in order.
pub const PASSES: [Pass; 2] = [Pass::First, Pass::Second];

/// The estimates of `metrics` over a set of runs that is streamed twice, not held: the rate
/// of each yes/no metric (with its Wilson interval), the mean of the finite values of each
/// number (with its Student t interval), and the split rates of [`SPLITS`].
#[derive(Debug, Clone)]
pub struct Runs {
    metrics: Vec<Metric>,
    counts: Vec<(u64, u64)>,
    means: Vec<TwoPass>,
    splits: Vec<[(u64, u64); 2]>,
    n: u64,
}

/// The means of the numbers among `metrics`, each from its two passes in `twos`.
fn means(metrics: &[Metric], twos: &[TwoPass]) -> Estimates<Mean> {
    Estimates(
        metrics
            .iter()
            .zip(twos)
            .filter(|(m, _)| !m.is_rate())
            .map(|(&m, two)| (m, two.mean()))
            .collect(),
    )
}

/// `(count, n)` with one more outcome `o`.
fn count(c: &mut (u64, u64), o: bool) {
    c.0 += u64::from(o);
    c.1 += 1;
}

impl Runs {
    /// No runs yet, of `metrics` (in their order).
    pub fn new(metrics: impl IntoIterator<Item = Metric>) -> Runs {
        let metrics: Vec<Metric> = metrics.into_iter().collect();
        Runs {
            counts: vec![(0, 0); metrics.len()],
            means: vec![TwoPass::default(); metrics.len()],
            splits: vec![[(0, 0); 2]; SPLITS.len()],
            metrics,
            n: 0,
        }
    }

    /// One run, in pass `pass`.
    pub fn add(&mut self, pass: Pass, m: &Metrics) {
        for (i, metric) in self.metrics.iter().enumerate() {
            if metric.is_rate() {
                if let (Pass::First, Some(o)) = (pass, metric.outcome(m)) {
                    count(&mut self.counts[i], o);
                }
                continue;
            }
            let v = metric.number(m);
            if v.is_finite() {
                match pass {
                    Pass::First => self.means[i].first(v),
                    Pass::Second => self.means[i].second(v),
                }
            }
        }
        if pass == Pass::First {
            self.n += 1;
            for (split, &(metric, by)) in self.splits.iter_mut().zip(SPLITS.iter()) {
                if let (Some(holds), Some(o)) = (by.outcome(m), metric.outcome(m)) {
                    count(&mut split[usize::from(!holds)], o);
                }
            }
        }
    }

    /// Runs counted.
    pub fn n(&self) -> u64 {
        self.n
    }

    /// The rate of every yes/no metric.
    pub fn rates(&self) -> Estimates<Rate> {
        Estimates(
            self.metrics
                .iter()
                .zip(&self.counts)
                .filter(|(m, _)| m.is_rate())
                .map(|(&m, &(k, n))| (m, Rate::from_counts(k, n)))
                .collect(),
        )
    }

    /// The mean of every number.
    pub fn means(&self) -> Estimates<Mean> {
        means(&self.metrics, &self.means)
    }

    /// Every split rate of [`SPLITS`].
    pub fn splits(&self) -> Estimates<Split> {
        Estimates(
            SPLITS
                .iter()
                .zip(&self.splits)
                .map(|(&(metric, by), &[(ky, ny), (kn, nn)])| {
                    let split = Split {
                        by: by.name(),
                        yes: Rate::from_counts(ky, ny),
                        no: Rate::from_counts(kn, nn),
                    };
                    (metric, split)
                })
                .collect(),
        )
    }
}

/// The paired differences of `metrics` over pairs of runs on one seed (first, second),
/// streamed twice: the difference of the rates with McNemar's test per yes/no metric (over
/// the pairs where both have it), the mean of the per-seed differences per number (where
/// both values are finite).
#[derive(Debug, Clone)]
pub struct Pairs {
    metrics: Vec<Metric>,
    tables: Vec<PairTable>,
    means: Vec<TwoPass>,
    n: u64,
}

impl Pairs {
    /// No pairs yet, of `metrics` (in their order).
    pub fn new(metrics: impl IntoIterator<Item = Metric>) -> Pairs {
        let metrics: Vec<Metric> = metrics.into_iter().collect();
        Pairs {
            tables: vec![PairTable::default(); metrics.len()],
            means: vec![TwoPass::default(); metrics.len()],
            metrics,
            n: 0,
        }
    }

    /// One pair, in pass `pass`.
    pub fn add(&mut self, pass: Pass, x: &Metrics, y: &Metrics) {
        for (i, metric) in self.metrics.iter().enumerate() {
            if metric.is_rate() {
                if let (Pass::First, Some(a), Some(b)) =
                    (pass, metric.outcome(x), metric.outcome(y))
                {
                    self.tables[i].add((a, b));
                }
                continue;
            }
            let (a, b) = (metric.number(x), metric.number(y));
            if a.is_finite() && b.is_finite() {
                match pass {
                    Pass::First => self.means[i].first(a - b),
                    Pass::Second => self.means[i].second(a - b),
                }
            }
        }
        if pass == Pass::First {
            self.n += 1;
        }
    }

    /// Pairs counted.
    pub fn n(&self) -> u64 {
        self.n
    }

    /// The paired difference of every yes/no metric.
    pub fn rates(&self) -> Estimates<PairedRate> {
        Estimates(
            self.metrics
                .iter()
                .zip(&self.tables)
                .filter(|(m, _)| m.is_rate())
                .map(|(&m, &t)| (m, PairedRate::from_table(t)))
                .collect(),
        )
    }

    /// The mean difference of every number.
    pub fn means(&self) -> Estimates<Mean> {
        means(&self.metrics, &self.means)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 37 runs with numbers of many magnitudes, infinite gaps and unknown avoidability.
    fn runs() -> Vec<Metrics> {
        (0..37)
            .map(|i| {
                let mut m = Metrics {
                    max_decel: (i as f64 * 0.37).sin() * 3.0 + 1e-3 * i as f64,
                    collision: i % 5 == 1,
                    min_gap: if i % 4 == 0 {
                        f64::INFINITY
                    } else {
                        i as f64 / 7.0
                    },
                    ..Metrics::default()
                };
                m.diagnostics.avoidable = (i % 3 != 0).then_some(i % 2 == 0);
                m
            })
            .collect()
    }

    /// The mean and sample standard deviation, written out: sum in order, divide; sum the
    /// squared deviations in order, divide by n - 1.
    fn by_hand(values: &[f64]) -> (f64, f64) {
        let mut sum = 0.0;
        for v in values {
            sum += v;
        }
        let mean = sum / values.len() as f64;
        let mut ss = 0.0;
        for v in values {
            ss += (v - mean) * (v - mean);
        }
        (mean, (ss / (values.len() - 1) as f64).sqrt())
    }

    /// Both passes of `runs` through a [`Runs`] of `metrics`.
    fn streamed(runs: &[Metrics], metrics: &[Metric]) -> Runs {
        let mut e = Runs::new(metrics.iter().copied());
        for pass in PASSES {
            for m in runs {
                e.add(pass, m);
            }
        }
        e
    }

    #[test]
    fn two_passes_give_the_means_rates_and_splits_written_out() {
        let runs = runs();
        let e = streamed(
            &runs,
            &[Metric::Collision, Metric::MaxDecel, Metric::MinGap],
        );
        assert_eq!(e.n(), 37);
        for (metric, finite) in [(Metric::MaxDecel, 37), (Metric::MinGap, 27)] {
            let values: Vec<f64> = runs
                .iter()
                .map(|m| metric.number(m))
                .filter(|v| v.is_finite())
                .collect();
            assert_eq!(values.len(), finite);
            let (mean, sd) = by_hand(&values);
            let got = e.means().get(metric).copied().expect("estimated");
            assert_eq!(got.n, finite as u64);
            assert_eq!(got.mean.map(f64::to_bits), Some(mean.to_bits()));
            assert_eq!(got.sd.map(f64::to_bits), Some(sd.to_bits()));
        }
        let collisions = e
            .rates()
            .get(Metric::Collision)
            .copied()
            .expect("estimated");
        assert_eq!((collisions.count, collisions.n), (8, 37));
        // The collision rate split by avoidability: runs 1, 6, 11, ... collide; avoidable
        // where i % 3 != 0 and i is even.
        let split = e.splits().get(Metric::Collision).cloned().expect("split");
        let among = |holds: bool| {
            let with: Vec<&Metrics> = runs
                .iter()
                .filter(|m| m.diagnostics.avoidable == Some(holds))
                .collect();
            (
                with.iter().filter(|m| m.collision).count() as u64,
                with.len() as u64,
            )
        };
        assert_eq!((split.yes.count, split.yes.n), among(true));
        assert_eq!((split.no.count, split.no.n), among(false));
    }

    #[test]
    fn two_passes_over_pairs_give_the_mean_difference_written_out() {
        let first = runs();
        let second: Vec<Metrics> = first
            .iter()
            .enumerate()
            .map(|(i, m)| Metrics {
                max_decel: m.max_decel * 0.5 - 0.25,
                min_gap: if i % 6 == 1 { f64::INFINITY } else { m.min_gap },
                collision: i % 7 == 1,
                ..m.clone()
            })
            .collect();
        let mut e = Pairs::new([Metric::Collision, Metric::MinGap]);
        for pass in PASSES {
            for (x, y) in first.iter().zip(&second) {
                e.add(pass, x, y);
            }
        }
        let diffs: Vec<f64> = first
            .iter()
            .zip(&second)
            .filter(|(x, y)| x.min_gap.is_finite() && y.min_gap.is_finite())
            .map(|(x, y)| x.min_gap - y.min_gap)
            .collect();
        let (mean, sd) = by_hand(&diffs);
        let got = e.means().get(Metric::MinGap).copied().expect("estimated");
        assert_eq!(got.n, diffs.len() as u64);
        assert_eq!(got.mean.map(f64::to_bits), Some(mean.to_bits()));
        assert_eq!(got.sd.map(f64::to_bits), Some(sd.to_bits()));
        let t = e.rates().get(Metric::Collision).expect("estimated").table;
        let count = |f: &dyn Fn(bool, bool) -> bool| {
            first
                .iter()
                .zip(&second)
                .filter(|(x, y)| f(x.collision, y.collision))
                .count() as u64
        };
        assert_eq!(t.first_only, count(&|a, b| a && !b));
        assert_eq!(t.second_only, count(&|a, b| !a && b));
        assert_eq!(t.both, count(&|a, b| a && b));
        assert_eq!(e.n(), 37);
    }
}
