//! What receives the runs of a batch as they finish: the journal, a progress display. One
//! trait, pushed to by the engine's workers, instead of callbacks wired per command.

use crate::error::BatchError;
use crate::row::RunRow;

/// What receives the runs of a batch as they finish (from any worker).
pub trait Sink: Sync {
    /// Run `row` of cell `cell` finished (or failed).
    fn finished(&self, cell: usize, row: &RunRow);

    /// The batch ended (every worker is done): write what is buffered; the first error the
    /// sink met, if any.
    fn finish(&self) -> Result<(), BatchError> {
        Ok(())
    }

    /// Whether the sink can no longer take rows (a journal whose write failed): the batch
    /// then takes no new runs, so a full disk ends it at once instead of after every run.
    fn broken(&self) -> bool {
        false
    }
}
