#!/usr/bin/env bash
# Regenerates results/occlusion/reserve/: the price of the reserve kept for hypothetical
# objects on occluded_intersection.
#
# For each reserve deceleration b (planner.b_hypothetical) in 3, 4, 5, 6 (b_safe, the
# default), 7 and 8 m/s² (b_z), a copy of scenarios/occluded_intersection.toml with that one
# setting added runs the Monte Carlo of plans A, B and C: 2000 runs, base seed 0, the same
# seeds in every cell (the copies keep the scenario's name, which seeds the runs). Writes
# sweep.csv (one row per b, plan and suspect: runs, collision rate, harsh-brake rate, mean
# max deceleration, mean plan-Z fallbacks, mean time to cross over the runs that crossed, all
# with their 95 % intervals) and README.md's table from it; each cell's summary.md is kept
# as b<B>.md. About 3 minutes on 2 cores.
#
# Usage: scripts/reserve_sweep.sh [extra flags for `phantasis mc`, e.g. --threads 2]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

cargo build --release --locked -p phantasis
target_dir="${CARGO_TARGET_DIR:-target}"
bin="$target_dir/release/phantasis"
out=results/occlusion/reserve
# The scenario copies live under the build directory, at a fixed path (the summaries name it).
work="$target_dir/reserve_sweep"
rm -rf "$work"
mkdir -p "$out"

decels=(3 4 5 6 7 8)
for b in "${decels[@]}"; do
    mkdir -p "$work/b$b"
    # The one setting, as its own [planner] table before [random].
    awk -v b="$b" '/^\[random\]/ { print "[planner]\nb_hypothetical = " b ".0\n" } { print }' \
        scenarios/occluded_intersection.toml > "$work/b$b/occluded_intersection.toml"
    "$bin" mc "$work/b$b/occluded_intersection.toml" --runs 2000 --plans A,B,C --seed 0 \
        --log-worst 0 --out "$work/b$b/out" "$@" > /dev/null
    cp "$work/b$b/out/summary.md" "$out/b$b.md"
done

python3 - "$work" "$out" "${decels[@]}" <<'EOF'
import json, sys

work, out, decels = sys.argv[1], sys.argv[2], sys.argv[3:]
rows = []
for b in decels:
    summary = json.load(open(f"{work}/b{b}/out/summary.json"))
    for g in summary["scenarios"][0]["groups"]:
        rate = lambda k: g["rates"][k]
        mean = lambda k: g["means"][k]
        rows.append({
            "b_hypothetical_mps2": b,
            "plan": g["plan"],
            "suspect": "real" if g["suspect_real"] else "phantom",
            "runs": g["runs"],
            "collision": rate("collision")["rate"],
            "collision_lo": rate("collision")["ci"]["lo"],
            "collision_hi": rate("collision")["ci"]["hi"],
            "harsh_brake": rate("harsh_brake")["rate"],
            "harsh_brake_lo": rate("harsh_brake")["ci"]["lo"],
            "harsh_brake_hi": rate("harsh_brake")["ci"]["hi"],
            "max_decel_mps2": mean("max_decel")["mean"],
            "max_decel_lo": mean("max_decel")["ci"]["lo"],
            "max_decel_hi": mean("max_decel")["ci"]["hi"],
            "plan_z_per_run": mean("plan_z_count")["mean"],
            "time_to_cross_s": mean("time_to_cross")["mean"],
            "time_to_cross_lo": mean("time_to_cross")["ci"]["lo"],
            "time_to_cross_hi": mean("time_to_cross")["ci"]["hi"],
            "crossed": mean("time_to_cross")["n"],
        })
keys = list(rows[0].keys())
with open(f"{out}/sweep.csv", "w") as f:
    f.write(",".join(keys) + "\n")
    for r in rows:
        f.write(",".join("" if r[k] is None else (f"{r[k]:.6g}" if isinstance(r[k], float) else str(r[k])) for k in keys) + "\n")

def pct(x):
    return f"{100 * x:.1f} %"

def num(x, digits=2):
    return "–" if x is None else f"{x:.{digits}f}"

lines = [
    "| b m/s² | suspect | plan | runs | collision | harsh brake | mean max decel m/s² | plan Z per run | mean time to cross s (crossed) |",
    "|---|---|---|---|---|---|---|---|---|",
]
for r in sorted(rows, key=lambda r: (r["suspect"], r["plan"], float(r["b_hypothetical_mps2"]))):
    lines.append(
        f"| {r['b_hypothetical_mps2']} | {r['suspect']} | {r['plan']} | {r['runs']} "
        f"| {pct(r['collision'])} [{pct(r['collision_lo'])}, {pct(r['collision_hi'])}] "
        f"| {pct(r['harsh_brake'])} | {num(r['max_decel_mps2'])} | {num(r['plan_z_per_run'])} "
        f"| {num(r['time_to_cross_s'])} [{num(r['time_to_cross_lo'])}, {num(r['time_to_cross_hi'])}] ({r['crossed']}) |"
    )
table = "\n".join(lines)
readme = f"""# The price of the reserve for hypothetical objects

`scripts/reserve_sweep.sh` regenerates this directory: occluded_intersection with the
reserve deceleration of hypothetical objects (`planner.b_hypothetical`) at 3 to 8 m/s²,
2000 runs of plans A, B and C on the same seeds in every row (base seed 0). Plan C keeps a
stop at that deceleration possible before the hidden cross street's conflict zone; plan B
treats the hypothetical car as real (its gap rows do not depend on b, its Plan-Z rows do);
plan A ignores it. Rates with Wilson 95 % intervals, means with Student-t 95 % intervals
(full tables per row in `b<B>.md`, every number in `sweep.csv`).

{table}
"""
open(f"{out}/README.md", "w").write(readme)
EOF
