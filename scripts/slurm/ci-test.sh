#!/usr/bin/env bash
# The cluster test: starts the local single-node Slurm (local-cluster.sh), submits a 4-shard
# `phantasis mc` (2 scenarios × 40 runs) through submit.sh, waits for the array and the
# merge, checks that every job COMPLETED, and compares the merged directory with a
# single-machine run of the same command, byte for byte (all but the wall-clock timing.csv and
# replans.csv).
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

# Waits until none of the jobs $1 (comma-separated) is listed by squeue.
wait_jobs() {
    local deadline=$(( $(date +%s) + 600 ))
    while [ -n "$(squeue -h -j "$1" 2>/dev/null)" ]; do
        if [ "$(date +%s)" -gt "$deadline" ]; then
            echo "ci-test: jobs $1 still queued after 600 s" >&2
            squeue >&2
            exit 1
        fi
        sleep 0.2
    done
}

# Checks that job $1 has $2 tasks and every one COMPLETED.
check_completed() {
    local lines ok
    lines=$(scontrol -o show job "$1" | wc -l)
    ok=$(scontrol -o show job "$1" | grep -c 'JobState=COMPLETED' || true)
    echo "ci-test: job $1: $ok of $2 tasks COMPLETED"
    if [ "$lines" != "$2" ] || [ "$ok" != "$2" ]; then
        scontrol -o show job "$1" | grep -o 'JobState=[A-Z_]*' >&2 || true
        tail -n 20 "$work"/cluster/slurm-*.out >&2 || true
        exit 1
    fi
}

args=(scenarios/cut_in.toml scenarios/free_road.toml --runs 40 --seed 7 --log-worst 1)
t1=$(now)
ids=$(scripts/slurm/submit.sh mc 4 "$work/cluster" -- "${args[@]}")
read -r array merge <<<"$ids"
wait_jobs "$array,$merge"
echo "ci-test: 4-task array and merge done in $(since "$t1") s"
check_completed "$array" 4
check_completed "$merge" 1

t2=$(now)
"$bin" mc "${args[@]}" --threads 2 --out "$work/single" >/dev/null
echo "ci-test: single-machine run in $(since "$t2") s"
diff -r -x timing.csv -x replans.csv "$work/single" "$work/cluster/merged"
files=$(find "$work/cluster/merged" -type f ! -name timing.csv ! -name replans.csv | wc -l)
echo "ci-test: merged result of 4 shards equals the single-machine run byte for byte ($files files)"

# A lost or failed task is re-run alone by resubmitting its index, then the merge again.
rm -rf "$work/cluster/shard-2" "$work/cluster/merged"
vars="ALL,PHANTASIS_BIN=$bin,PHANTASIS_OUT=$work/cluster,PHANTASIS_SHARDS=4"
t3=$(now)
again=$(sbatch --parsable --array=2 --output="$work/cluster/slurm-%A_%a.out" \
    --export="$vars" scripts/slurm/mc-array.sbatch "${args[@]}")
again=${again%%;*}
remerge=$(sbatch --parsable --dependency="afterok:$again" \
    --output="$work/cluster/slurm-merge-%j.out" --export="$vars" scripts/slurm/merge.sbatch)
remerge=${remerge%%;*}
wait_jobs "$again,$remerge"
echo "ci-test: task 2 alone and the merge done in $(since "$t3") s"
check_completed "$again" 1
check_completed "$remerge" 1
diff -r -x timing.csv -x replans.csv "$work/single" "$work/cluster/merged"
echo "ci-test: after re-running task 2 alone, the merge still equals the single-machine run"
