//! The plain data of a batch: one row per run, the scenarios as the results name them, and
//! the rows of a finished (or interrupted) batch.

use phantasis_model::Policy;
use phantasis_runner::meaning::ScenarioKind;
use phantasis_runner::metrics::Metrics;
use phantasis_scenario::Scenario;
use serde::{Deserialize, Serialize};

use crate::error::BatchError;
use crate::settings::Settings;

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
    /// The empty row of a run that was not run (its place in the engine's job order).
    pub(crate) fn skipped(plan: Policy) -> RunRow {
        RunRow {
            scenario: String::new(),
            plan,
            run_index: 0,
            seed: 0,
            suspect_real: None,
            drawn: Vec::new(),
            outcome: Outcome::Failed(String::new()),
        }
    }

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

/// The rows of a finished (or interrupted) batch, or of one sweep cell.
#[derive(Debug, Clone)]
pub struct Batch {
    /// The settings it ran with.
    pub settings: Settings,
    /// Its scenarios, sorted by name.
    pub scenarios: Vec<ScenarioInfo>,
    /// The field paths its scenarios draw from `[random]`, sorted: the draw columns of its
    /// rows.
    pub draws: Vec<String>,
    /// Rows of the runs that finished or failed, sorted by scenario name, plan, run index.
    pub rows: Vec<RunRow>,
    /// Runs the batch was asked for (scenarios × plans × runs of its shard).
    pub planned: u64,
    /// Whether it was stopped before every run was done.
    pub interrupted: bool,
}

impl Batch {
    /// The rows of `scenarios` sorted into record order ([`sort_rows`]).
    pub fn new(
        settings: Settings,
        scenarios: Vec<ScenarioInfo>,
        draws: Vec<String>,
        mut rows: Vec<RunRow>,
        planned: u64,
        interrupted: bool,
    ) -> Batch {
        sort_rows(&mut rows, &scenarios);
        Batch {
            settings,
            scenarios,
            draws,
            rows,
            planned,
            interrupted,
        }
    }

    /// The failed rows, in row order.
    pub fn failed(&self) -> impl Iterator<Item = &RunRow> {
        self.rows.iter().filter(|r| r.metrics().is_none())
    }
}

/// Sorts rows by scenario (in the order of `scenarios`), plan, run index: the row order of
/// every record.
pub fn sort_rows(rows: &mut [RunRow], scenarios: &[ScenarioInfo]) {
    let rank = |name: &str| scenarios.iter().position(|s| s.name == name);
    rows.sort_by(|a, b| {
        (rank(&a.scenario), a.plan, a.run_index).cmp(&(rank(&b.scenario), b.plan, b.run_index))
    });
}
