//! A finished (or interrupted) batch, or one sweep cell: its settings, scenarios and rows.

use crate::error::BatchError;
use crate::row::{RunRow, ScenarioInfo};
use crate::settings::Settings;
use crate::store::Rows;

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
    /// Rows of the runs that finished or failed, sorted by scenario name, plan, run index
    /// (kept in a temporary file: [`crate::store`]).
    pub rows: Rows,
    /// Runs the batch was asked for (scenarios × plans × runs of its shard).
    pub planned: u64,
    /// Whether it was stopped before every run was done.
    pub interrupted: bool,
}

impl Batch {
    /// The batch of `rows` (in any order): they are sorted into record order and kept in a
    /// new temporary file.
    pub fn new(
        settings: Settings,
        scenarios: Vec<ScenarioInfo>,
        draws: Vec<String>,
        rows: Vec<RunRow>,
        planned: u64,
        interrupted: bool,
    ) -> Result<Batch, BatchError> {
        let rows = Rows::of(&rows, draws.clone(), &scenarios)?;
        Ok(Batch {
            settings,
            scenarios,
            draws,
            rows,
            planned,
            interrupted,
        })
    }

    /// The failed rows, in row order.
    pub fn failed(&self) -> Result<Vec<RunRow>, BatchError> {
        self.rows.failed()
    }
}
