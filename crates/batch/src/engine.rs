//! The engine: every (cell, scenario, run, plan) job of a batch on one pool of workers, into
//! rows. The Monte Carlo of `mc` is a batch of one cell; a sweep's cells are its grid.
//!
//! Determinism is the design constraint. Run `i` of scenario `s` has the seed
//! `run_seed(base, s, i)` whatever the thread count, the order of the scenario arguments or
//! the cell: scenarios are sorted by name, jobs are enumerated in a fixed order (cell, then
//! scenario, run index and plan), each worker thread keeps one planner [`Workspace`] for the
//! whole batch (scratch only: a reused workspace gives the same plan as a fresh one), and
//! results are collected in job order and sorted before anything is summed. All plans of one
//! run index share its seed and every cell sees the same seeds, so plans and cells are
//! compared on common random numbers.
//!
//! Memory: an episode's frames live only while its metrics are computed, and the jobs
//! are made and run a window at a time ([`WINDOW_PER_THREAD`] per worker); each window's
//! rows go, in job order, to the batch's temporary file ([`crate::store`]), so the memory
//! of a batch does not grow with its runs. The row files stream to disk from that file.
//!
//! Robustness: the per-run function is a parameter of [`run_batch`] (the command line passes
//! [`simulate`]); a run that returns an error or panics becomes a failed row with its seed
//! and message while the others go on. A stop flag (set on Ctrl-C) makes workers skip the
//! runs they have not started; what finished is kept and the batch is marked interrupted.
//!
//! Scale-out and restarts: a [`Selection`] restricts the batch to the run indices of one
//! shard and to the runs a journal has not recorded yet; each new row goes to every
//! [`Sink`] (the journal, a progress display) as soon as it is done. The rows are sorted
//! before anything is written, so a batch assembled from a journal, from shards or from one
//! uninterrupted run is the same batch.

use std::collections::BTreeSet;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, TryLockError};

use phantasis_model::Policy;
use phantasis_planner::Workspace;
use phantasis_runner::metrics::{self, Metrics};
use phantasis_runner::seeds::run_seed;
use phantasis_runner::{draw_instance, episode, Driver, RunError};
use phantasis_scenario::Scenario;
use rayon::prelude::*;

use crate::batch::Batch;
use crate::error::BatchError;
use crate::partition::Shard;
use crate::row::{Outcome, RunRow};
use crate::sink::Sink;
use crate::store::{RowsBuilder, Spill};
use crate::work::Work;

/// One run of a batch, as handed to the per-run function.
#[derive(Debug, Clone, Copy)]
pub struct Job<'a> {
    /// The index of its cell (0 for `mc`).
    pub cell: usize,
    /// The scenario (a sweep's: with the cell's values written into it).
    pub scenario: &'a Scenario,
    /// The plan that drives.
    pub plan: Policy,
    /// The run index within the scenario.
    pub run_index: u64,
    /// The run seed, `run_seed(base, scenario name, run index)`.
    pub seed: u64,
}

/// Which runs of a batch this process does: the run indices of one shard (in every cell),
/// minus the runs recorded earlier.
#[derive(Debug, Clone, Default)]
pub struct Selection {
    /// The shard of run indices (the whole batch by default).
    pub shard: Shard,
    /// Rows recorded earlier (by a run that was stopped), as `(cell, row)`: these runs are
    /// not run again, and their rows join the batch as they are.
    pub recorded: Vec<(usize, RunRow)>,
}

/// The real per-run function: draw the instance of the seed, run the episode with the plan,
/// compute its metrics; the episode is dropped here. `phantasis run FILE --plan P --seed S
/// --set ...` (with the `--set` of the row, a sweep cell's values included) runs exactly
/// this.
pub fn simulate(job: &Job<'_>, workspace: &mut Workspace) -> Result<Metrics, RunError> {
    let instance = draw_instance(job.scenario, job.seed);
    let record = episode(&instance, Driver::Planner(job.plan), job.seed, workspace)?;
    Ok(metrics::compute(&instance, &record))
}

/// Jobs run per worker thread between two hand-overs of rows to the store: the window
/// bounds the rows held in memory (a few hundred kilobytes per thread), and is long
/// enough that the workers' idle time at its end is a fraction of a percent.
pub const WINDOW_PER_THREAD: usize = 512;

/// Runs every job of `work` in `selection` with `run` on a pool of `settings.threads()`
/// workers, each with its own planner workspace; every new row goes to each of `sinks`, in
/// order, and each sink is finished at the end. Returns one batch per cell, in grid order:
/// its recorded and new rows, sorted; `planned` counts every run of the shard in the cell.
pub fn run_batch<F>(
    work: &Work<'_>,
    selection: Selection,
    sinks: &[&dyn Sink],
    stop: &AtomicBool,
    run: F,
) -> Result<Vec<Batch>, BatchError>
where
    F: Fn(&Job<'_>, &mut Workspace) -> Result<Metrics, RunError> + Sync,
{
    let settings = work.settings;
    let shard = selection.shard;
    let recorded: BTreeSet<(usize, &str, Policy, u64)> = selection
        .recorded
        .iter()
        .map(|(cell, r)| (*cell, r.scenario.as_str(), r.plan, r.run_index))
        .collect();
    let spill = Spill::new()?;
    let draws = work.draws();
    let mut cells: Vec<RowsBuilder> = (0..work.cells())
        .map(|_| RowsBuilder::new(spill.clone(), draws.clone()))
        .collect();
    // The recorded rows in run order (a journal holds them in the order they finished), so
    // that each group's recorded and new rows are two sorted runs.
    let mut earlier: Vec<&(usize, RunRow)> = selection.recorded.iter().collect();
    earlier.sort_by(|(ca, a), (cb, b)| {
        (ca, &a.scenario, a.plan, a.run_index).cmp(&(cb, &b.scenario, b.plan, b.run_index))
    });
    for (cell, row) in earlier {
        if let Some(c) = cells.get_mut(*cell) {
            c.push(row)?;
        }
    }
    let pool = thread_pool(settings.threads())?;
    // One workspace per worker thread for the whole batch (rayon's `map_init` would start a
    // new one at every split of the job list, and with it cold buffers and no warm start).
    let workspaces: Vec<Mutex<Workspace>> = (0..pool.current_num_threads())
        .map(|_| Mutex::new(Workspace::new()))
        .collect();
    let window = WINDOW_PER_THREAD * pool.current_num_threads();
    let mut planned = vec![0_u64; work.cells()];
    let mut interrupted = vec![false; work.cells()];
    // Cell-major, then run-major: an interrupted batch holds mostly complete cells and
    // complete sets of plans per seed. The jobs are made and run a window at a time; each
    // window's rows go to the store in job order.
    let mut run_jobs = || -> Result<(), BatchError> {
        let mut jobs: Vec<Job<'_>> = Vec::with_capacity(window);
        for (cell, planned) in planned.iter_mut().enumerate() {
            for scenario in work.scenarios_of(cell) {
                for run_index in (0..settings.runs()).filter(|&i| shard.contains(i)) {
                    let seed = run_seed(settings.base_seed(), scenario.name(), run_index);
                    for &plan in settings.plans() {
                        *planned += 1;
                        if recorded.contains(&(cell, scenario.name(), plan, run_index)) {
                            continue;
                        }
                        jobs.push(Job {
                            cell,
                            scenario,
                            plan,
                            run_index,
                            seed,
                        });
                    }
                    if jobs.len() >= window {
                        let rows = run_window(&pool, &jobs, &workspaces, sinks, stop, &run);
                        store(&jobs, rows, &mut cells, &mut interrupted)?;
                        jobs.clear();
                    }
                }
            }
        }
        let rows = run_window(&pool, &jobs, &workspaces, sinks, stop, &run);
        store(&jobs, rows, &mut cells, &mut interrupted)
    };
    let stored = run_jobs();
    let mut finished = Ok(());
    for sink in sinks {
        let result = sink.finish();
        finished = finished.and(result);
    }
    finished?;
    stored?;
    let infos = work.scenarios.infos();
    cells
        .into_iter()
        .zip(planned.into_iter().zip(interrupted))
        .map(|(rows, (planned, interrupted))| {
            Ok(Batch {
                settings: settings.clone(),
                scenarios: infos.to_vec(),
                draws: draws.clone(),
                rows: rows.finish(infos)?,
                planned,
                interrupted,
            })
        })
        .collect()
}

/// Runs `jobs` on `pool`: a row per job, in job order, `None` for a job skipped by the stop
/// flag or a broken sink.
fn run_window<F>(
    pool: &rayon::ThreadPool,
    jobs: &[Job<'_>],
    workspaces: &[Mutex<Workspace>],
    sinks: &[&dyn Sink],
    stop: &AtomicBool,
    run: &F,
) -> Vec<Option<RunRow>>
where
    F: Fn(&Job<'_>, &mut Workspace) -> Result<Metrics, RunError> + Sync,
{
    // One job per task: a worker that runs out of jobs takes the next one from another's
    // share at once, so the window ends within one episode of its last job.
    pool.install(|| {
        jobs.par_iter()
            .with_max_len(1)
            .map(|job| {
                if stop.load(Ordering::Relaxed) || sinks.iter().any(|s| s.broken()) {
                    return None;
                }
                let thread = rayon::current_thread_index().unwrap_or(0);
                let row = match workspaces[thread % workspaces.len()].try_lock() {
                    Ok(mut workspace) => run_one(job, &mut workspace, run),
                    Err(TryLockError::Poisoned(held)) => run_one(job, &mut held.into_inner(), run),
                    // Only a per-run function that waits on the pool itself could meet its
                    // thread's workspace in use: it gets a fresh one.
                    Err(TryLockError::WouldBlock) => run_one(job, &mut Workspace::new(), run),
                };
                for sink in sinks {
                    sink.finished(job.cell, &row);
                }
                Some(row)
            })
            .collect()
    })
}

/// Hands the rows of a window to the store of their cells; a skipped job marks its cell
/// interrupted.
fn store(
    jobs: &[Job<'_>],
    rows: Vec<Option<RunRow>>,
    cells: &mut [RowsBuilder],
    interrupted: &mut [bool],
) -> Result<(), BatchError> {
    for (job, row) in jobs.iter().zip(rows) {
        match row {
            Some(row) => cells[job.cell].push(&row)?,
            None => interrupted[job.cell] = true,
        }
    }
    Ok(())
}

/// The pool of `threads` workers of a batch (`--threads`).
pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, BatchError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| {
            BatchError::setting("--threads", format!("cannot start {threads} threads: {e}"))
        })
}

/// [`run_batch`] of a Monte Carlo (`work` without a grid): its one batch.
pub fn run_mc<F>(
    work: &Work<'_>,
    selection: Selection,
    sinks: &[&dyn Sink],
    stop: &AtomicBool,
    run: F,
) -> Result<Batch, BatchError>
where
    F: Fn(&Job<'_>, &mut Workspace) -> Result<Metrics, RunError> + Sync,
{
    let mut cells = run_batch(work, selection, sinks, stop, run)?;
    Ok(cells.swap_remove(0))
}

/// One run, with its panic or error turned into a failed row.
fn run_one<F>(job: &Job<'_>, workspace: &mut Workspace, run: &F) -> RunRow
where
    F: Fn(&Job<'_>, &mut Workspace) -> Result<Metrics, RunError>,
{
    let result = catch_unwind(AssertUnwindSafe(|| run(job, workspace)));
    let outcome = match result {
        Ok(Ok(m)) => Outcome::Ok(m),
        Ok(Err(e)) => Outcome::Failed(e.to_string()),
        Err(payload) => {
            // The workspace may hold a half-built problem: start the next run afresh.
            *workspace = Workspace::new();
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic payload".to_string());
            Outcome::Failed(format!("panicked: {message}"))
        }
    };
    // The run's world, drawn again for its records (a failed run has no metrics).
    let world = catch_unwind(AssertUnwindSafe(|| draw_instance(job.scenario, job.seed))).ok();
    let suspect_real = match &outcome {
        Outcome::Ok(m) => Some(m.suspect_real),
        Outcome::Failed(_) => world.as_ref().map(|w| w.suspect.real),
    };
    RunRow {
        scenario: job.scenario.name().to_string(),
        plan: job.plan,
        run_index: job.run_index,
        seed: job.seed,
        suspect_real,
        drawn: world.map_or(Vec::new(), |w| w.drawn),
        outcome,
    }
}
