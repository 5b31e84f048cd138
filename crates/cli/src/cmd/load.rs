//! Loading a scenario for a command: every problem of the file on its own line.

use std::path::Path;

use phantasis_runner::scenario::Scenario;

/// Loads and validates `path`; the error lists every problem, one per line.
pub fn scenario(path: &Path) -> anyhow::Result<Scenario> {
    Scenario::load(path).map_err(|e| anyhow::anyhow!("{e}"))
}
