//! A batch's memory does not grow with its runs: its rows live in its temporary file, and
//! every record, summary and figure streams them. Measured with dhat (`dhat::Alloc` as this
//! test binary's global allocator): the peak of the live heap over a whole `mc` (the runs,
//! the summary, every record file and figure) of ten times the runs grows by no more than
//! the one thing that must grow, the values the figures' distribution curves draw, and by far
//! less than the rows themselves would take.

mod common;

use phantasis_batch::output::write_tables;
use phantasis_batch::plots::{Panel, PANELS};
use phantasis_batch::row::RunRow;
use phantasis_model::Policy;

use common::{scenarios, settings, stand_in_run, VERSION};

#[global_allocator]
static ALLOC: dhat::Alloc = dhat::Alloc;

const ABC: [Policy; 3] = [Policy::A, Policy::B, Policy::C];

/// The peak of the live heap so far, after an `mc` of `runs` runs per plan of one scenario
/// with its records, summaries and figures written.
fn peak_after(runs: u64) -> usize {
    let set = scenarios(&["free_road"]);
    let dir = tempfile::tempdir().expect("tmp");
    let batch = common::mc(&set, &settings(runs, &ABC, 1, 5, 0), stand_in_run);
    assert_eq!(batch.rows.len() as u64, 3 * runs);
    write_tables(&batch, dir.path(), VERSION).expect("written");
    drop(batch);
    dhat::HeapStats::get().max_bytes
}

#[test]
fn the_peak_heap_of_a_batch_does_not_grow_with_its_runs() {
    let _profiler = dhat::Profiler::builder().testing().build();
    let (few, many) = (400_u64, 4000_u64);
    let small = peak_after(few);
    let large = peak_after(many);
    let more = (ABC.len() as u64 * (many - few)) as usize;
    // What may grow: per distribution panel and plan, a (ground truth, value) pair per run
    // (16 bytes, in a vector of up to twice its length), and the sorted copy of one curve.
    let curves = PANELS
        .iter()
        .filter(|p| matches!(p, Panel::Distribution { .. }))
        .count();
    let allowed = 2 * 16 * curves * more + 2 * 8 * more / ABC.len() + 64 * 1024;
    // What holding the rows would take at least: their inline size alone.
    let rows = more * std::mem::size_of::<RunRow>();
    assert!(
        allowed * 4 < rows,
        "the bound ({allowed} bytes) must be far below the rows' size ({rows} bytes)"
    );
    assert!(
        large <= small + allowed,
        "the peak heap grew from {small} to {large} bytes with {more} more rows (allowed: \
         {allowed} bytes; the rows alone: {rows} bytes)"
    );
}
