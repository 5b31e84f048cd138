#!/usr/bin/env bash
# The merge of the N shard directories $PHANTASIS_OUT/shard-1..N into $PHANTASIS_OUT/merged
# (`phantasis merge`); submit.sh queues it with --dependency=afterok on the array.
#SBATCH --job-name=phantasis-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
: "${PHANTASIS_BIN:?set PHANTASIS_BIN to the phantasis binary}"
: "${PHANTASIS_OUT:?set PHANTASIS_OUT to the results directory}"
: "${PHANTASIS_SHARDS:?set PHANTASIS_SHARDS to the number of shards}"
dirs=()
for k in $(seq 1 "$PHANTASIS_SHARDS"); do
    dirs+=("$PHANTASIS_OUT/shard-$k")
done
exec "$PHANTASIS_BIN" merge "${dirs[@]}" --out "$PHANTASIS_OUT/merged"
