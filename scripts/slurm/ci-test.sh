#!/usr/bin/env bash
# The cluster test: starts the local single-node Slurm (local-cluster.sh), submits a 4-shard
# `phantasis mc` (2 scenarios × 40 runs) through submit.sh, waits for the array and the
# merge, checks that every job COMPLETED, and compares the merged directory with a
# single-machine run of the same command, byte for byte (all but the wall-clock timing.csv).
# Stops the cluster on exit. Uses $PHANTASIS_BIN (default target/release/phantasis; built
# here if missing). Needs root.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
bin=${PHANTASIS_BIN:-$root/target/release/phantasis}
if [ ! -x "$bin" ]; then
    cargo build --release --locked -p phantasis
fi
export PHANTASIS_BIN=$bin
export PHANTASIS_SLURM_STATE=${PHANTASIS_SLURM_STATE:-/tmp/phantasis-slurm}

now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

work=$(mktemp -d /tmp/phantasis-slurm-ci.XXXXXX)
cleanup() {
    status=$?
    scripts/slurm/local-cluster.sh stop || status=1
    if [ "$status" = 0 ]; then rm -rf "$work"; else echo "ci-test: kept $work" >&2; fi
    exit "$status"
}
t0=$(now)
scripts/slurm/local-cluster.sh start
trap cleanup EXIT
echo "ci-test: cluster ready in $(since "$t0") s"
export SLURM_CONF=$PHANTASIS_SLURM_STATE/slurm.conf

args=(scenarios/cut_in.toml scenarios/free_road.toml --runs 40 --seed 7 --log-worst 1)
t1=$(now)
read -r array merge < <(scripts/slurm/submit.sh mc 4 "$work/cluster" -- "${args[@]}")
deadline=$(( $(date +%s) + 600 ))
while [ -n "$(squeue -h -j "$array,$merge" 2>/dev/null)" ]; do
    if [ "$(date +%s)" -gt "$deadline" ]; then
        echo "ci-test: jobs still queued after 600 s" >&2
        squeue >&2
        exit 1
    fi
    sleep 0.2
done
echo "ci-test: 4-task array and merge done in $(since "$t1") s"

failed=0
for job in "$array" "$merge"; do
    states=$(scontrol -o show job "$job" | grep -o 'JobState=[A-Z_]*' | sort | uniq -c)
    echo "ci-test: job $job: $(echo "$states" | tr -s ' \n' ' ')"
    tasks=$(scontrol -o show job "$job" | wc -l)
    done_ok=$(scontrol -o show job "$job" | grep -c 'JobState=COMPLETED' || true)
    [ "$tasks" -gt 0 ] && [ "$tasks" = "$done_ok" ] || failed=1
done
tasks=$(scontrol -o show job "$array" | wc -l)
if [ "$failed" != 0 ] || [ "$tasks" != 4 ]; then
    echo "ci-test: not every job COMPLETED ($tasks array tasks); logs in $work/cluster" >&2
    tail -n 20 "$work"/cluster/slurm-*.out >&2 || true
    exit 1
fi

t2=$(now)
"$bin" mc "${args[@]}" --threads 2 --out "$work/single" >/dev/null
echo "ci-test: single-machine run in $(since "$t2") s"
diff -r -x timing.csv "$work/single" "$work/cluster/merged"
files=$(find "$work/cluster/merged" -type f ! -name timing.csv | wc -l)
echo "ci-test: merged result of 4 shards equals the single-machine run byte for byte ($files files)"
