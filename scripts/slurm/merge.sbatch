#!/usr/bin/env bash
# Merges the shards of a campaign run by campaign.sbatch into OUT/merged/campaign.json and
# OUT/merged/campaign_summary.md; submit it with --dependency=afterok:<the array's job id>.
#
#   sbatch --dependency=afterok:$jid scripts/slurm/merge.sbatch OUT
#
# Takes every OUT/shard-* directory; `quadsim merge` refuses shards of different campaigns and
# names missing or repeated runs (e.g. a shard directory that is absent), writing nothing then.
#SBATCH --job-name=quadsim-merge
#SBATCH --output=quadsim-merge-%j.out
#SBATCH --cpus-per-task=1
set -euo pipefail

out="${1:?usage: merge.sbatch OUT}"
shopt -s nullglob
shards=("$out"/shard-*)
if [ ${#shards[@]} -eq 0 ]; then
  echo "merge.sbatch: no $out/shard-* directories" >&2
  exit 1
fi
exec "${QUADSIM:-quadsim}" merge "${shards[@]}" --out "$out/merged"
