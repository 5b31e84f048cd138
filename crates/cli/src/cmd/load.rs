//! What the commands share: the `--set` flags, loading scenarios with them (every problem of
//! every file on its own line), the worker count, the stop flag set by Ctrl-C or SIGTERM, the
//! `--shard` flag, the code version, the report of failed runs, and the free drive of `sim`
//! and `sense`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::anyhow;
use phantasis_batch::partition::Shard;
use phantasis_batch::row::{FailureLine, ScenarioSet};
use phantasis_batch::settings::default_threads;
use phantasis_batch::BatchError;
use phantasis_runner::frame::Episode;
use phantasis_runner::planner::Workspace;
use phantasis_runner::scenario::{Instance, Override, Overrides, Scenario};
use phantasis_runner::{drive, Driver};

/// The code version of this build (see `build.rs`): the package version and the git commit,
/// marked when the tree was modified. Shards, journals and the merge compare it.
pub const CODE_VERSION: &str = env!("PHANTASIS_CODE_VERSION");

/// The `--set PATH=VALUE` flag of the commands that run a scenario.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct SetArgs {
    /// Override a field of the scenario file, checked as the file is (repeatable):
    /// `--set sensor.tp=0.8`, `--set planner.weighting=existence`,
    /// `--set 'suspect.speed={ kind = "stopped" }'`.
    #[arg(long = "set", value_name = "PATH=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
}

/// The overrides of the `--set` flags `flags`; each bad one is a problem naming its flag.
pub fn overrides(flags: &[String], problems: &mut Vec<String>) -> Overrides {
    let mut list = Vec::new();
    for flag in flags {
        match Override::assign(flag) {
            Ok(o) => list.push(o),
            Err(m) => problems.push(format!("--set {flag}: {m}")),
        }
    }
    Overrides::new(list).unwrap_or_else(|p| {
        problems.push(p.to_string());
        Overrides::none()
    })
}

/// Loads and validates `path` with the `--set` flags `set`; the error lists every problem,
/// one per line.
pub fn scenario(path: &Path, set: &[String]) -> anyhow::Result<Scenario> {
    let mut problems = Vec::new();
    let overrides = overrides(set, &mut problems);
    if !problems.is_empty() {
        return Err(anyhow!(problems.join("\n")));
    }
    Scenario::load_with(path, &overrides).map_err(|e| anyhow!("{e}"))
}

/// Loads every file of `files` with `overrides` into a set, adding each problem to
/// `problems` (and two files of one scenario name, when there is no other problem); `None`
/// when there is a problem.
pub fn scenarios(
    files: &[PathBuf],
    overrides: &Overrides,
    problems: &mut Vec<String>,
) -> Option<ScenarioSet> {
    let mut scenarios = Vec::new();
    for file in files {
        match Scenario::load_with(file, overrides) {
            Ok(s) => scenarios.push(s),
            Err(e) => problems.push(e.to_string()),
        }
    }
    if !problems.is_empty() {
        return None;
    }
    ScenarioSet::new(scenarios)
        .map_err(|e| problems.push(e.to_string()))
        .ok()
}

/// Adds every problem of `result` to `problems`; its value, if it has one.
pub fn checked<T>(result: Result<T, Vec<BatchError>>, problems: &mut Vec<String>) -> Option<T> {
    result
        .map_err(|errors| problems.extend(errors.iter().map(ToString::to_string)))
        .ok()
}

/// The worker count of `--threads` (default: all cores; 0 is left for the settings' check
/// to name).
pub fn threads(flag: Option<usize>) -> usize {
    flag.unwrap_or_else(default_threads)
}

/// The shard of `--shard K/N` (default: the whole batch); a bad value is a problem.
pub fn shard(flag: Option<&str>, problems: &mut Vec<String>) -> Shard {
    match flag.map(Shard::parse) {
        None => Shard::WHOLE,
        Some(Ok(shard)) => shard,
        Some(Err(e)) => {
            problems.push(format!("--shard: {e}"));
            Shard::WHOLE
        }
    }
}

/// Checks, before any work, that the file `path` of the flag `flag` can be written: its
/// directory exists and takes a new file, and the path is not a directory. The error names
/// the flag and the path (exit 2).
pub fn writable_file(flag: &str, path: &Path) -> anyhow::Result<()> {
    let shown = path.display();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(anyhow!(
            "{flag} {shown}: the directory {} does not exist",
            dir.display()
        ));
    }
    if path.is_dir() {
        return Err(anyhow!("{flag} {shown}: is a directory"));
    }
    let Some(name) = path.file_name() else {
        return Err(anyhow!("{flag} {shown}: names no file"));
    };
    let probe = dir.join(format!(
        ".{}.{}.probe",
        name.to_string_lossy(),
        std::process::id()
    ));
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|e| {
            anyhow!(
                "{flag} {shown}: cannot be written in {}: {e}",
                dir.display()
            )
        })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Says on stderr that `--resume` found no journal in `out`, when it did not.
pub fn note_fresh_start(resumed_nothing: bool, out: &Path) {
    if resumed_nothing {
        eprintln!(
            "phantasis: --resume: no journal in {}; starting afresh",
            out.display()
        );
    }
}

/// Reports the failed runs on stderr, one line each; whether there were any.
pub fn report_failures<'a>(failures: impl IntoIterator<Item = FailureLine<'a>>) -> bool {
    let lines: Vec<String> = failures.into_iter().map(|f| f.to_string()).collect();
    if !lines.is_empty() {
        eprintln!(
            "phantasis: {} runs failed:\n{}",
            lines.len(),
            lines.join("\n")
        );
    }
    !lines.is_empty()
}

/// A flag set on Ctrl-C, SIGTERM or SIGHUP (a batch scheduler's time limit or a closed
/// terminal): the batch takes no new runs, finishes the ones in progress and writes what
/// finished. A second signal exits at once with status 130.
pub fn stop_flag() -> anyhow::Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    let handler_stop = Arc::clone(&stop);
    ctrlc::set_handler(move || {
        if handler_stop.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        // On a terminal the progress bar's line is cleared first; elsewhere the message is the
        // first thing on its line (no empty line before it).
        let clear = if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            "\r\x1b[2K"
        } else {
            ""
        };
        eprintln!(
            "{clear}phantasis: stopping after the runs in progress, without the worst-run \
             logs (Ctrl-C again to quit now)"
        );
    })
    .map_err(|e| anyhow!("cannot install the Ctrl-C handler: {e}"))?;
    Ok(stop)
}

/// A scenario file, its overrides and a run seed: what `sim` and `sense` take.
#[derive(Debug, clap::Args)]
pub struct DriveArgs {
    /// The scenario file.
    pub file: PathBuf,
    /// Seed of the run (its `[random]` draws and the sensor's).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub set: SetArgs,
}

/// Runs the scenario of `args` with no planner: the ego holds its desired speed.
pub fn free_drive(args: &DriveArgs) -> anyhow::Result<(Instance, Episode)> {
    let scenario = scenario(&args.file, &args.set.set)?;
    Ok(drive(
        &scenario,
        Driver::Free,
        args.seed,
        &mut Workspace::default(),
    )?)
}

/// A batch's size as the user gave it: `20 runs x 3 plans x 7 scenarios` (`unit` the last
/// factor's name, singular), and what finished of its `planned` runs (`= 420 runs, all
/// finished` or `233 of 420 runs finished`).
pub fn batch_size(
    runs: u64,
    plans: usize,
    units: usize,
    unit: &str,
    done: u64,
    planned: u64,
) -> String {
    let plural = |n: u64, word: &str| {
        if n == 1 {
            format!("{n} {word}")
        } else {
            format!("{n} {word}s")
        }
    };
    let finished = if done == planned {
        format!("{}, all finished", plural(planned, "run"))
    } else {
        format!("{done} of {} finished", plural(planned, "run"))
    };
    format!(
        "{} x {} x {} = {finished}",
        plural(runs, "run"),
        plural(plans as u64, "plan"),
        plural(units as u64, unit)
    )
}
