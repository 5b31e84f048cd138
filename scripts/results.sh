#!/usr/bin/env bash
# Regenerates every committed result from the current code, in the order README cites them:
#
#   results/headline/                   mc of every shipped scenario, 2000 runs
#   results/occlusion/{uncompliant,mixed,blind_curve}/, results/intentions/unprotected_crossing/
#                                       mc of the visibility and intention scenarios, 2000 runs
#   results/occlusion/reserve/          scripts/reserve_sweep.sh
#   results/sweep/                      scripts/sweep.sh
#   results/sweep-planner/              scripts/sweep-planner.sh
#   results/ablation/                   scripts/ablation.sh
#   results/baseline.json               phantasis regress --update (the regression gate)
#
# README's numbers are then restated from these files by hand. About 5 minutes on 2 cores
# with --threads 2.
#
# Usage: scripts/results.sh [extra flags for every `phantasis mc` and `sweep`, e.g. --threads 2]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

cargo build --release --locked -p phantasis
bin="${CARGO_TARGET_DIR:-target}/release/phantasis"

step() { echo "== $*" >&2; }

step headline
"$bin" mc --runs 2000 --out results/headline "$@"
step occlusion and intentions
"$bin" mc scenarios/variants/occluded_intersection_uncompliant.toml --runs 2000 --log-worst 0 \
    --out results/occlusion/uncompliant "$@"
"$bin" mc scenarios/occluded_intersection.toml --runs 2000 --log-worst 0 \
    --out results/occlusion/mixed "$@"
"$bin" mc scenarios/blind_curve.toml --runs 2000 --log-worst 0 \
    --out results/occlusion/blind_curve "$@"
"$bin" mc scenarios/unprotected_crossing.toml --runs 2000 --log-worst 0 \
    --out results/intentions/unprotected_crossing "$@"
step reserve sweep
scripts/reserve_sweep.sh "$@"
step detector-rate sweep
scripts/sweep.sh "$@"
step planner-parameter sweeps
scripts/sweep-planner.sh "$@"
step ablation
scripts/ablation.sh "$@"
step regression baseline
"$bin" regress --baseline results/baseline.json --update
