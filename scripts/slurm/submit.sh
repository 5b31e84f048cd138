#!/usr/bin/env bash
# Submits a sharded `phantasis mc` or `sweep` to Slurm: an array of N tasks (one shard each,
# mc-array.sbatch / sweep-array.sbatch), then the merge (merge.sbatch) with
# --dependency=afterok on the whole array, so it runs only when every shard succeeded.
#
#   scripts/slurm/submit.sh mc|sweep N OUT [SBATCH_OPTION...] -- PHANTASIS_ARGS...
#
# OUT receives shard-1..N, merged/ and the jobs' logs (slurm-*.out). The binary is
# $PHANTASIS_BIN (default: target/release/phantasis of this checkout; build it first with
# `cargo build --release`); jobs run in the current directory, so relative scenario paths
# work. Options before `--` go to both sbatch calls (e.g. --partition=P, --time=2:00:00).
# Prints "ARRAY_JOB_ID MERGE_JOB_ID" on stdout.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)

usage() {
    echo "usage: $0 mc|sweep N OUT [SBATCH_OPTION...] -- PHANTASIS_ARGS..." >&2
    exit 2
}
[ $# -ge 3 ] || usage
command=$1 shards=$2 out=$3
shift 3
case "$command" in mc | sweep) ;; *) usage ;; esac
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || { echo "$0: N must be a positive integer, got \`$shards\`" >&2; exit 2; }
sbatch_options=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
    sbatch_options+=("$1")
    shift
done
[ "${1:-}" = "--" ] || usage
shift

bin=${PHANTASIS_BIN:-$root/target/release/phantasis}
[ -x "$bin" ] || { echo "$0: $bin is not an executable (cargo build --release)" >&2; exit 2; }
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
mkdir -p "$out"
out=$(cd "$out" && pwd)
export_vars="ALL,PHANTASIS_BIN=$bin,PHANTASIS_OUT=$out,PHANTASIS_SHARDS=$shards"

array=$(sbatch --parsable "${sbatch_options[@]}" --array="1-$shards" \
    --output="$out/slurm-%A_%a.out" --export="$export_vars" \
    "$here/$command-array.sbatch" "$@")
array=${array%%;*}
merge=$(sbatch --parsable "${sbatch_options[@]}" --dependency="afterok:$array" \
    --output="$out/slurm-merge-%j.out" --export="$export_vars" "$here/merge.sbatch")
merge=${merge%%;*}
echo "$0: array job $array ($shards shards of $command), merge job $merge -> $out/merged" >&2
echo "$0: re-run shard K alone: sbatch --array=K --output='$out/slurm-%A_%a.out' --export='$export_vars' $here/$command-array.sbatch $*" >&2
echo "$array $merge"
