#!/usr/bin/env bash
# Regenerates results/sweep/: the detector-rate sweep of phantom_ahead.
#
# Grid: true detector rates tp {0.7, 0.8, 0.9, 0.95} x fp {0.2, 0.4, 0.6, 0.8} (16 cells),
# the scenario's birth prior (0.2) and assumed rates equal to the true ones; 200 runs per
# cell, plans A, B and C, base seed 0. Every cell runs the same 200 seeds, so the cells are
# paired. Writes sweep.csv, collision.svg, harsh_brake.svg, advantage.svg and runs.csv (see
# results/sweep/README.md; runs.csv is not committed); the README itself is kept. About 2
# minutes on 2 cores.
#
# Usage: scripts/sweep.sh [extra flags for `phantasis sweep`, e.g. --threads 2]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

cargo build --release --locked -p phantasis
target_dir="${CARGO_TARGET_DIR:-target}"
"$target_dir/release/phantasis" sweep scenarios/phantom_ahead.toml \
    --tp 0.7,0.8,0.9,0.95 \
    --fp 0.2,0.4,0.6,0.8 \
    --runs 200 \
    --plans A,B,C \
    --seed 0 \
    --out results/sweep \
    "$@"
