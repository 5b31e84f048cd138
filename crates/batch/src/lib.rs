//! Batches of closed-loop runs: the Monte Carlo comparison of plans, detector-rate sweeps,
//! journals and resume, shards and their merge, the record files, figures and worst-run
//! logs, and the regression gate. Each run is one episode of `phantasis-runner`; this crate
//! runs many and writes what they measured.
//!
//! Key design decision: one batch, one schema, one table. `mc` is a sweep of one cell, so
//! both run through one engine ([`engine`]: every (cell, scenario, run, plan) job on one pool)
//! and one session ([`session`]: configuration, journal, run, results, manifest); a run row
//! has one schema for `runs.csv`, the journal and a sweep shard's rows ([`codec`]); and every
//! metric is listed once, in the metric table ([`metric`]), which the summaries, the
//! markdown, the figures, the sweep estimates and the regression gate all read.
//!
//! Determinism: a run's seed is a function of (base seed, scenario name, run index), every
//! worker thread has its own planner workspace, and rows are sorted before anything is summed
//! or written (they are kept in a temporary file, not in memory: [`store`]), so the same
//! command gives byte-identical files (all but the wall-clock `timing.csv` and `replans.csv`)
//! on any thread count, after a resume, and from the merge of its shards.
//!
//! # Layers
//!
//! Each module imports only the modules listed before it here (within its layer too), so no
//! module imports one that imports it back:
//!
//! | layer | modules |
//! |---|---|
//! | plain types | [`error`], [`format`](mod@format), [`stats`], [`metric`], [`partition`], [`settings`], [`grid`], [`row`], [`work`], [`sink`] |
//! | file helpers | [`files`] |
//! | row codec, configuration identity, estimates | [`codec`], [`config`], [`estimate`] |
//! | the rows' store, the batch | [`store`], [`batch`](mod@batch) |
//! | engine, summaries, tables, journal | [`engine`], [`summary`], [`sweep`], [`tables`], [`journal`] |
//! | writers | [`replans`], [`records`], [`markdown`], [`plots`], [`worst`], [`sweep_csv`], [`heatmap`], [`manifest`], [`baseline`], [`report`], [`headline`] |
//! | the gate's rule, result directories | [`regress`], [`output`] |
//! | merge, session | [`merge`], [`session`] |

pub mod baseline;
pub mod batch;
pub mod codec;
pub mod config;
pub mod engine;
pub mod error;
pub mod estimate;
pub mod files;
pub mod format;
pub mod grid;
pub mod headline;
pub mod heatmap;
pub mod journal;
pub mod lock;
pub mod manifest;
pub mod markdown;
pub mod merge;
pub mod metric;
pub mod output;
pub mod partition;
pub mod plots;
pub mod records;
pub mod regress;
pub mod replans;
pub mod report;
pub mod row;
pub mod session;
pub mod settings;
pub mod sink;
pub mod stats;
pub mod store;
pub mod summary;
pub mod sweep;
pub mod sweep_csv;
pub mod tables;
pub mod work;
pub mod worst;

pub use error::BatchError;
