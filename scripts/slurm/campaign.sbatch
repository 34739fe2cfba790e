#!/usr/bin/env bash
# One shard of a quadsim campaign per task of a Slurm job array (README, "Campaigns on a cluster").
#
#   jid=$(sbatch --parsable --array=1-100 --cpus-per-task=32 scripts/slurm/campaign.sbatch \
#         OUT [CAMPAIGN.toml] [--runs N] [--seed S])
#   sbatch --dependency=afterok:$jid scripts/slurm/merge.sbatch OUT
#
# Task i of an array MIN-MAX (contiguous, no step) runs shard K = i - MIN + 1 of N = MAX - MIN + 1
# into OUT/shard-K with SLURM_CPUS_PER_TASK threads (merge.sbatch then writes OUT/merged).
# Always --resume: a requeued or rerun task continues its shard's stream instead of starting
# over. QUADSIM names the binary (default: `quadsim` on PATH).
#SBATCH --job-name=quadsim-campaign
#SBATCH --output=quadsim-campaign-%A_%a.out
set -euo pipefail

: "${SLURM_ARRAY_TASK_ID:?not a Slurm array task (submit with sbatch --array=1-N)}"
: "${SLURM_ARRAY_TASK_MIN:?not a Slurm array task}"
: "${SLURM_ARRAY_TASK_MAX:?not a Slurm array task}"
count=$((SLURM_ARRAY_TASK_MAX - SLURM_ARRAY_TASK_MIN + 1))
if [ "${SLURM_ARRAY_TASK_COUNT:-$count}" != "$count" ] || [ "${SLURM_ARRAY_TASK_STEP:-1}" != 1 ]; then
  echo "campaign.sbatch: the array must be contiguous (--array=1-N), got MIN=$SLURM_ARRAY_TASK_MIN MAX=$SLURM_ARRAY_TASK_MAX COUNT=${SLURM_ARRAY_TASK_COUNT:-} STEP=${SLURM_ARRAY_TASK_STEP:-}" >&2
  exit 2
fi
shard=$((SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1))
out="${1:?usage: campaign.sbatch OUT [CAMPAIGN.toml] [--runs N] [--seed S]}"
shift
threads="${SLURM_CPUS_PER_TASK:-1}"

echo "quadsim campaign shard $shard/$count, $threads threads, on $(hostname), into $out/shard-$shard"
exec "${QUADSIM:-quadsim}" campaign "$@" --shard "$shard/$count" --threads "$threads" \
  --out "$out/shard-$shard" --resume
