#!/usr/bin/env bash
# Regenerates results/ablation/: what each part of the closed loop's fidelity does to the
# numbers, each turned off alone (and all together) against the defaults, on the five
# existence scenarios, plans A, B and C, $RUNS runs per scenario (default 400), base seed 0.
# Every row runs the same seeds, so rows are paired run for run.
#
#   default          the shipped defaults
#   extrapolate      tracker.prediction = "extrapolate" (no significance gate of the motion)
#   cv               tracker.motion_model = "cv" (one constant-velocity model, no IMM)
#   presence_0       tracker.presence_z = 0 (present on the path by the lateral mean alone)
#   publish_1_of_1   tracker.publish_hits = tracker.publish_cycles = 1 (every track listed)
#   delete_0         tracker.delete_misses = 0 (a listed track leaves on its existence alone)
#   b_z_6            planner.b_z = 6 (plan Z brakes at the reserve's b_safe, not the full brake)
#   tracked_z        controller.full_brake = false (plan Z tracked like any plan)
#   noise_tol_0      planner.noise_tol = 0 (no relaxation within the noise, no grading)
#   no_standstill_hold planner.standstill_hold = false (a standing ego inside a bound: plan Z)
#   no_hysteresis    planner.p_release = planner.p_confirm = 0.9
#   no_comfort       planner.b_comfort = 0 (tails without the comfortable-deceleration bound)
#   all_off          all of the above at once
#
# Each row is a directory results/ablation/<row>/ as `phantasis mc` writes it (runs.csv is
# not committed: the script writes it). The table of results/ablation/README.md between its
# two markers is written from the runs.csv files; the text around it is kept (TABLE_ONLY=1
# rewrites only the table). About 12 minutes on 2 cores at 400 runs.
#
# Usage: [RUNS=N] [TABLE_ONLY=1] scripts/ablation.sh [extra flags for `phantasis mc`]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
# shellcheck source=scripts/readme-table.sh
source scripts/readme-table.sh

runs="${RUNS:-400}"
out=results/ablation
scenarios=(crosswalk cut_in free_road lead_vehicle_clutter phantom_ahead)
rows=(default extrapolate cv presence_0 publish_1_of_1 delete_0 b_z_6 tracked_z noise_tol_0
    no_standstill_hold no_hysteresis no_comfort all_off)

flags() { # row -> its --set flags, one per line
    case "$1" in
    default) ;;
    extrapolate) echo 'tracker.prediction="extrapolate"' ;;
    cv) echo 'tracker.motion_model="cv"' ;;
    presence_0) echo tracker.presence_z=0 ;;
    publish_1_of_1) printf '%s\n' tracker.publish_hits=1 tracker.publish_cycles=1 ;;
    delete_0) echo tracker.delete_misses=0 ;;
    b_z_6) echo planner.b_z=6 ;;
    tracked_z) echo controller.full_brake=false ;;
    noise_tol_0) echo planner.noise_tol=0 ;;
    no_standstill_hold) echo planner.standstill_hold=false ;;
    no_hysteresis) echo planner.p_release=0.9 ;;
    no_comfort) echo planner.b_comfort=0 ;;
    all_off)
        for row in "${rows[@]:1:${#rows[@]}-2}"; do flags "$row"; done
        ;;
    esac
}

if [[ -z "${TABLE_ONLY:-}" ]]; then
    cargo build --release --locked -p phantasis
    bin="${CARGO_TARGET_DIR:-target}/release/phantasis"
    files=()
    for s in "${scenarios[@]}"; do files+=("scenarios/$s.toml"); done
    for row in "${rows[@]}"; do
        set_flags=()
        while IFS= read -r f; do [[ -n "$f" ]] && set_flags+=(--set "$f"); done < <(flags "$row")
        "$bin" mc "${files[@]}" --runs "$runs" --seed 0 --log-worst 0 "${set_flags[@]}" \
            --out "$out/$row" "$@" >/dev/null
        echo "$row: ${set_flags[*]:-(defaults)}"
    done
fi

# The table: one line per row and scenario; rates in % of the runs with a real (phantom)
# suspect, plan Z and time lost per run; A / B / C.
table() {
    echo "| row | scenario | collision % (real) | harsh brake % (phantom) | harsh brake % (real) | plan Z per run (real) | plan Z per run (phantom) | time lost s (phantom) |"
    echo "|---|---|---|---|---|---|---|---|"
    for row in "${rows[@]}"; do
        awk -F, -v row="$row" '
            NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
            $(col["status"]) != "ok" { next }
            {
                k = $(col["scenario"]) SUBSEP $(col["plan"]) SUBSEP $(col["suspect_real"])
                if (!($(col["scenario"]) in seen)) { seen[$(col["scenario"])] = 1; order[++n] = $(col["scenario"]) }
                runs[k]++
                coll[k] += $(col["collision"]) == "true"
                harsh[k] += $(col["harsh_brake"]) == "true"
                z[k] += $(col["plan_z_count"])
                lost[k] += $(col["time_lost"])
            }
            function plans(s, real, what, scale, fmt,    out, p, i, k, x) {
                split("A B C", p, " ")
                out = ""
                for (i = 1; i <= 3; i++) {
                    k = s SUBSEP p[i] SUBSEP real
                    if (!(k in runs)) x = "–"
                    else if (what == "coll") x = sprintf(fmt, scale * coll[k] / runs[k])
                    else if (what == "harsh") x = sprintf(fmt, scale * harsh[k] / runs[k])
                    else if (what == "z") x = sprintf(fmt, scale * z[k] / runs[k])
                    else x = sprintf(fmt, scale * lost[k] / runs[k])
                    out = out (i > 1 ? " / " : "") x
                }
                return out
            }
            END {
                for (i = 1; i <= n; i++) {
                    s = order[i]
                    printf "| %s | %s | %s | %s | %s | %s | %s | %s |\n", row, s, \
                        plans(s, "true", "coll", 100, "%.1f"), plans(s, "false", "harsh", 100, "%.1f"), \
                        plans(s, "true", "harsh", 100, "%.1f"), plans(s, "true", "z", 1, "%.2f"), \
                        plans(s, "false", "z", 1, "%.2f"), plans(s, "false", "lost", 1, "%.2f")
                }
            }' "$out/$row/runs.csv"
    done
}

table > "$out/table.md.tmp"
readme_table "$out/README.md" "Ablation of the closed loop's fidelity" "$out/table.md.tmp" scripts/ablation.sh
echo "wrote $out (table in $out/README.md, $runs runs per scenario)"
