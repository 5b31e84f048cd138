//! The plain data of a batch: one row per run and the scenarios as the results name them.

use phantasis_model::Policy;
use phantasis_runner::meaning::ScenarioKind;
use phantasis_runner::metrics::Metrics;
use phantasis_scenario::Scenario;
use serde::{Deserialize, Serialize};

use crate::error::BatchError;

/// How one run ended.
// Nearly every row holds metrics: boxing them would cost an allocation per run to save
// memory in the rare failed row.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// It ran; its metrics.
    Ok(Metrics),
    /// It returned an error or panicked; the message.
    Failed(String),
}

/// One row of a batch: one scenario × plan × run index.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// Scenario name.
    pub scenario: String,
    /// Plan.
    pub plan: Policy,
    /// Run index within the scenario.
    pub run_index: u64,
    /// Run seed.
    pub seed: u64,
    /// Ground truth of the suspect (from the metrics, or from drawing the instance again
    /// for a failed run; `None` if even that failed).
    pub suspect_real: Option<bool>,
    /// The run's `[random]` draws, `(field path, value)` sorted by path (for a failed run
    /// too; empty if even drawing failed).
    pub drawn: Vec<(String, f64)>,
    /// Metrics or failure.
    pub outcome: Outcome,
}

impl RunRow {
    /// The metrics of a run that finished.
    pub fn metrics(&self) -> Option<&Metrics> {
        match &self.outcome {
            Outcome::Ok(m) => Some(m),
            Outcome::Failed(_) => None,
        }
    }

    /// The message of a run that failed.
    pub fn failure(&self) -> Option<&str> {
        match &self.outcome {
            Outcome::Ok(_) => None,
            Outcome::Failed(message) => Some(message),
        }
    }
}

/// A failed run as the command line reports it: `  <scenario> plan P run R seed S: message`,
/// or within a sweep cell `  <cell's PATH=VALUE ...> plan P run R seed S: message`.
#[derive(Debug, Clone, Copy)]
pub struct FailureLine<'a> {
    /// The sweep cell of the run in words, if any.
    pub cell: Option<&'a str>,
    /// The run.
    pub row: &'a RunRow,
}

impl std::fmt::Display for FailureLine<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = self.row;
        match self.cell {
            Some(cell) => write!(f, "  {cell}")?,
            None => write!(f, "  {}", r.scenario)?,
        }
        write!(
            f,
            " plan {} run {} seed {}: {}",
            r.plan,
            r.run_index,
            r.seed,
            r.failure().unwrap_or_default()
        )
    }
}

/// A scenario as the results name it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ScenarioInfo {
    /// Its name.
    pub name: String,
    /// The file as given.
    pub file: String,
    /// [`Scenario::content_hash`]: of the effective text, its overrides included.
    pub content_hash: String,
    /// What the scenario is about, and so what its plan letters and suspect mean to a
    /// reader ([`ScenarioKind`]).
    #[serde(default)]
    pub kind: ScenarioKind,
    /// Its `--set` overrides, as `PATH=VALUE` ([`Scenario::overrides`]).
    pub set: Vec<String>,
}

/// The scenarios of a batch, sorted by name, no two of one name (their seeds and rows would
/// collide).
#[derive(Debug, Clone)]
pub struct ScenarioSet {
    scenarios: Vec<Scenario>,
    infos: Vec<ScenarioInfo>,
}

impl ScenarioSet {
    /// The set of `scenarios`; two files with one name are an error.
    pub fn new(mut scenarios: Vec<Scenario>) -> Result<ScenarioSet, BatchError> {
        scenarios.sort_by(|a, b| a.name().cmp(b.name()).then(a.origin().cmp(b.origin())));
        for pair in scenarios.windows(2) {
            if pair[0].name() == pair[1].name() {
                return Err(BatchError::DuplicateScenario {
                    name: pair[0].name().to_string(),
                    first: pair[0].origin().to_string(),
                    second: pair[1].origin().to_string(),
                });
            }
        }
        let infos = scenarios
            .iter()
            .map(|s| ScenarioInfo {
                name: s.name().to_string(),
                file: s.origin().to_string(),
                content_hash: s.content_hash(),
                kind: ScenarioKind::of(&s.nominal()),
                set: s.overrides().assignments(),
            })
            .collect();
        Ok(ScenarioSet { scenarios, infos })
    }

    /// The scenarios, sorted by name.
    pub fn scenarios(&self) -> &[Scenario] {
        &self.scenarios
    }

    /// Their names, files and content hashes, sorted by name.
    pub fn infos(&self) -> &[ScenarioInfo] {
        &self.infos
    }

    /// The scenario called `name`.
    pub fn find(&self, name: &str) -> Option<&Scenario> {
        self.scenarios.iter().find(|s| s.name() == name)
    }
}
