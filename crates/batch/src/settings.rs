//! What a batch runs, checked once where it is built: a [`Settings`] (and its [`Plans`]) can
//! only be made valid, so nothing downstream checks it again.
//!
//! Every problem names the flag that sets it, as the command line does, and all problems are
//! reported at once.

use phantasis_model::limits::MAX_THREADS;
use phantasis_model::Policy;

use crate::error::BatchError;

/// Runs per scenario when none is asked for: the shipped scenarios × three plans finish in a
/// few minutes on two cores.
pub const DEFAULT_RUNS: u64 = 500;

/// The worker count when none is asked for: every core.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The plans a batch compares: some of A, B and C, each once, sorted.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Plans(Vec<Policy>);

impl Default for Plans {
    fn default() -> Self {
        Plans(vec![Policy::A, Policy::B, Policy::C])
    }
}

impl Plans {
    /// The plans `plans`: every problem (none given, plan Z, a plan twice) names `--plans`.
    pub fn new(plans: impl IntoIterator<Item = Policy>) -> Result<Plans, Vec<BatchError>> {
        Plans::collect(plans.into_iter().map(Ok))
    }

    /// The plans named `names` (`A`, `b`, ...), each problem naming `--plans`, in the order of
    /// the names.
    pub fn parse<'a>(names: impl IntoIterator<Item = &'a str>) -> Result<Plans, Vec<BatchError>> {
        Plans::collect(names.into_iter().map(|name| {
            name.trim().parse::<Policy>().map_err(|_| {
                BatchError::setting(
                    "--plans",
                    format!("`{name}` is not a plan (expected A, B or C)"),
                )
            })
        }))
    }

    fn collect(
        items: impl Iterator<Item = Result<Policy, BatchError>>,
    ) -> Result<Plans, Vec<BatchError>> {
        let mut plans = Vec::new();
        let mut problems = Vec::new();
        let mut given = false;
        for item in items {
            given = true;
            match item {
                Ok(Policy::Z) => problems.push(BatchError::setting(
                    "--plans",
                    "plan Z is the fallback, not a policy to run (expected A, B or C)",
                )),
                Ok(p) if plans.contains(&p) => problems.push(BatchError::setting(
                    "--plans",
                    format!("plan {p} is given twice"),
                )),
                Ok(p) => plans.push(p),
                Err(e) => problems.push(e),
            }
        }
        if !given {
            problems.push(BatchError::setting(
                "--plans",
                "no plan given (expected some of A, B, C)",
            ));
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        plans.sort_unstable();
        Ok(Plans(plans))
    }

    /// The plans, sorted.
    pub fn as_slice(&self) -> &[Policy] {
        &self.0
    }

    /// How many.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Never: a [`Plans`] holds at least one plan (for clippy's `len` rule).
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Whether `plan` is among them.
    pub fn contains(&self, plan: Policy) -> bool {
        self.0.contains(&plan)
    }
}

/// What a batch runs, valid by construction: see [`SettingsBuilder`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Settings {
    runs: u64,
    plans: Plans,
    threads: usize,
    base_seed: u64,
    log_worst: usize,
}

/// The settings of a batch as asked for; [`SettingsBuilder::build`] checks them.
#[derive(Debug, Clone)]
pub struct SettingsBuilder {
    /// Runs per scenario (and sweep cell); each run index is one seed, driven by every plan.
    pub runs: u64,
    /// The plans compared.
    pub plans: Plans,
    /// Worker threads (at least 1).
    pub threads: usize,
    /// Base seed of the run seeds (`phantasis_runner::seeds::run_seed`).
    pub base_seed: u64,
    /// Worst runs logged as MCAP per plan per scenario (0 for none).
    pub log_worst: usize,
}

impl Default for SettingsBuilder {
    fn default() -> Self {
        SettingsBuilder {
            runs: DEFAULT_RUNS,
            plans: Plans::default(),
            threads: default_threads(),
            base_seed: 0,
            log_worst: 2,
        }
    }
}

impl SettingsBuilder {
    /// The settings, or every problem, each naming its flag.
    pub fn build(self) -> Result<Settings, Vec<BatchError>> {
        let mut problems = Vec::new();
        if self.runs == 0 {
            problems.push(BatchError::setting("--runs", "0 runs: must be at least 1"));
        }
        if self.threads == 0 {
            problems.push(BatchError::setting(
                "--threads",
                "0 threads: must be at least 1",
            ));
        }
        if self.threads > MAX_THREADS {
            problems.push(BatchError::setting(
                "--threads",
                format!(
                    "{} threads: above the limit of {MAX_THREADS} (each worker holds an \
                     episode's memory)",
                    self.threads
                ),
            ));
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        Ok(Settings {
            runs: self.runs,
            plans: self.plans,
            threads: self.threads,
            base_seed: self.base_seed,
            log_worst: self.log_worst,
        })
    }
}

impl Settings {
    /// Runs per scenario (and sweep cell).
    pub fn runs(&self) -> u64 {
        self.runs
    }

    /// The plans compared, sorted.
    pub fn plans(&self) -> &[Policy] {
        self.plans.as_slice()
    }

    /// Worker threads.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Base seed of the run seeds.
    pub fn base_seed(&self) -> u64 {
        self.base_seed
    }

    /// Worst runs logged per plan per scenario.
    pub fn log_worst(&self) -> usize {
        self.log_worst
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn messages(problems: Vec<BatchError>) -> Vec<String> {
        problems.iter().map(|e| e.to_string()).collect()
    }

    #[test]
    fn plans_are_checked_in_the_order_given() {
        let plans = Plans::parse(["c", " A"]).expect("valid");
        assert_eq!(plans.as_slice(), [Policy::A, Policy::C]);
        let problems = Plans::parse(["Z", "x", "B", "b"]).expect_err("invalid");
        assert_eq!(
            messages(problems),
            [
                "--plans: plan Z is the fallback, not a policy to run (expected A, B or C)",
                "--plans: `x` is not a plan (expected A, B or C)",
                "--plans: plan B is given twice",
            ]
        );
        let none = Plans::new([]).expect_err("empty");
        assert_eq!(
            messages(none),
            ["--plans: no plan given (expected some of A, B, C)"]
        );
    }

    #[test]
    fn settings_name_every_bad_flag() {
        let bad = SettingsBuilder {
            runs: 0,
            threads: 0,
            ..SettingsBuilder::default()
        };
        assert_eq!(
            messages(bad.build().expect_err("invalid")),
            [
                "--runs: 0 runs: must be at least 1",
                "--threads: 0 threads: must be at least 1"
            ]
        );
        let good = SettingsBuilder {
            runs: 3,
            threads: 1,
            ..SettingsBuilder::default()
        }
        .build()
        .expect("valid");
        assert_eq!((good.runs(), good.threads(), good.log_worst()), (3, 1, 2));
    }
}
