#!/usr/bin/env bash
# Regenerates results/sweep-planner/: what the planner's own parameters do to collisions,
# harsh braking and time lost, on phantom_ahead and lead_vehicle_clutter.
#
# Sweeps, each on both scenarios, plans A, B and C, $RUNS runs per cell (default 500), base
# seed 0; every cell of a sweep runs the same seeds, so cells and plans are paired:
#
#   confirm   planner.p_confirm {0.6, 0.8, 0.9, 0.95} x planner.weighting {paper, existence}
#   b_safe    planner.b_safe {4, 6, 8} (m/s², the deceleration every plan's Plan-Z reserve
#             keeps possible)
#   risk      planner.risk_weight {10, 100, 1000} (the paper's erf-based soft cost, 0 in
#             every other result)
#
# Each sweep writes results/sweep-planner/<scenario>/<sweep>/ (sweep.csv, heat maps or a line
# plot, runs.csv; see `phantasis sweep`). The table of results/sweep-planner/README.md between
# its two table markers is written from the sweep.csv files; the text around it is kept
# (TABLE_ONLY=1 rewrites only the table). About 8 minutes on 2 cores at 500 runs.
#
# Usage: [RUNS=N] [TABLE_ONLY=1] scripts/sweep-planner.sh [extra flags for `phantasis sweep`,
# e.g. --threads 2]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
# shellcheck source=scripts/readme-table.sh
source scripts/readme-table.sh

runs="${RUNS:-500}"
out=results/sweep-planner
cargo build --release --locked -p phantasis
target_dir="${CARGO_TARGET_DIR:-target}"
bin="$target_dir/release/phantasis"

sweep() { # scenario name grid...
    local scenario=$1 name=$2
    shift 2
    local grid=()
    for axis in "$@"; do grid+=(--grid "$axis"); done
    "$bin" sweep "scenarios/$scenario.toml" "${grid[@]}" \
        --runs "$runs" --plans A,B,C --seed 0 --out "$out/$scenario/$name" "${extra[@]}"
}

extra=("$@")
if [[ -z "${TABLE_ONLY:-}" ]]; then
    for scenario in phantom_ahead lead_vehicle_clutter; do
        sweep "$scenario" confirm planner.p_confirm=0.6,0.8,0.9,0.95 planner.weighting=paper,existence
        sweep "$scenario" b_safe planner.b_safe=4,6,8
        sweep "$scenario" risk planner.risk_weight=10,100,1000
    done
fi

# The table: one row per cell; rates in %, differences of C − B on the same seeds in
# percentage points with their 95 % intervals, times lost in s.
table() {
    echo "| scenario | sweep | cell | collision % (real): A / B / C | C − B collision pp (real) | harsh brake % (phantom): A / B / C | C − B harsh brake pp (phantom) | harsh brake % (real): A / B / C | time lost s (phantom): A / B / C | time lost s (real): A / B / C |"
    echo "|---|---|---|---|---|---|---|---|---|---|"
    for scenario in phantom_ahead lead_vehicle_clutter; do
        for name in confirm b_safe risk; do
            awk -F, -v scenario="$scenario" -v sweep="$name" '
                NR == 1 {
                    for (i = 1; i <= NF; i++) col[$i] = i
                    first = 3; last = col["runs"] - 1
                    next
                }
                {
                    cell = ""
                    for (i = first; i <= last; i++) cell = cell (i > first ? ", " : "") $i
                    if (!(cell in seen)) { seen[cell] = 1; order[++cells] = cell }
                    for (name in col) value[cell, $2, name] = $(col[name])
                }
                function v(cell, plan, name) { return value[cell, plan, name] }
                function pct(cell, plan, name) {
                    x = v(cell, plan, name)
                    return x == "" ? "–" : sprintf("%.1f", 100 * x)
                }
                function plans(cell, name, scale, fmt,    out, p, k, x) {
                    out = ""
                    split("A B C", p, " ")
                    for (k = 1; k <= 3; k++) {
                        x = v(cell, p[k], name)
                        out = out (k > 1 ? " / " : "") (x == "" ? "–" : sprintf(fmt, scale * x))
                    }
                    return out
                }
                function pp(cell, name,    x) {
                    x = v(cell, "C", name)
                    if (x == "") return "–"
                    return sprintf("%+.1f [%+.1f, %+.1f]", 100 * x, 100 * v(cell, "C", name "_lo"), 100 * v(cell, "C", name "_hi"))
                }
                END {
                    for (c = 1; c <= cells; c++) {
                        cell = order[c]
                        printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", \
                            scenario, sweep, cell, \
                            plans(cell, "real_collision", 100, "%.1f"), pp(cell, "real_collision_minus_B"), \
                            plans(cell, "phantom_harsh_brake", 100, "%.1f"), pp(cell, "phantom_harsh_brake_minus_B"), \
                            plans(cell, "real_harsh_brake", 100, "%.1f"), \
                            plans(cell, "phantom_time_lost", 1, "%.2f"), plans(cell, "real_time_lost", 1, "%.2f")
                    }
                }' "$out/$scenario/$name/sweep.csv"
        done
    done
}

table > "$out/table.md.tmp"
readme_table "$out/README.md" "Planner-parameter sweeps" "$out/table.md.tmp" scripts/sweep-planner.sh
echo "wrote $out (table in $out/README.md, $runs runs per cell)"
