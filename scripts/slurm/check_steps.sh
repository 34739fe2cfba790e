#!/usr/bin/env bash
# CI check of campaign.sbatch and merge.sbatch without a Slurm cluster: runs each array task's
# step with the variables Slurm sets (SLURM_ARRAY_TASK_ID/MIN/MAX/COUNT, SLURM_CPUS_PER_TASK),
# then the merge step, and compares the result with the unsharded campaign byte for byte. Also:
# an array starting at 0, a requeued (rerun) task, a non-contiguous array, a missing shard.
# Usage: scripts/slurm/check_steps.sh QUADSIM_BINARY
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
export QUADSIM="$(realpath "${1:?usage: check_steps.sh QUADSIM_BINARY}")"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
args=(--runs 7 --seed 3)   # the default campaign (fb_perturbed at time scale 2), 7 runs

"$QUADSIM" campaign "${args[@]}" --threads 2 --out "$work/whole" >/dev/null

array() { # OUT MIN MAX [TASK...]: run the tasks (default all) of array MIN-MAX
  local out="$1" min="$2" max="$3"
  shift 3
  local tasks=("$@")
  [ ${#tasks[@]} -gt 0 ] || tasks=($(seq "$min" "$max"))
  for id in "${tasks[@]}"; do
    SLURM_ARRAY_TASK_ID=$id SLURM_ARRAY_TASK_MIN=$min SLURM_ARRAY_TASK_MAX=$max \
      SLURM_ARRAY_TASK_COUNT=$((max - min + 1)) SLURM_CPUS_PER_TASK=1 \
      "$here/campaign.sbatch" "$out" "${args[@]}" >/dev/null
  done
}
same() { # OUT: OUT/merged's campaign.json and summary equal the unsharded ones
  cmp "$1/merged/campaign.json" "$work/whole/campaign.json"
  cmp "$1/merged/campaign_summary.md" "$work/whole/campaign_summary.md"
}

array "$work/a" 1 3
ls "$work/a" | grep -qx shard-3
"$here/merge.sbatch" "$work/a" >/dev/null
same "$work/a"
echo "ok: array 1-3, merged = unsharded"

array "$work/b" 0 3
array "$work/b" 0 3 2           # task 2 requeued: resumes its complete stream, runs nothing
"$here/merge.sbatch" "$work/b" >/dev/null
same "$work/b"
echo "ok: array 0-3 with a requeued task, merged = unsharded"

if SLURM_ARRAY_TASK_ID=3 SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_MAX=5 SLURM_ARRAY_TASK_COUNT=3 \
  SLURM_ARRAY_TASK_STEP=2 "$here/campaign.sbatch" "$work/c" "${args[@]}" 2>/dev/null; then
  echo "a non-contiguous array was accepted"; exit 1
fi
echo "ok: non-contiguous array refused"

array "$work/d" 1 3 1 3         # task 2 never ran
if "$here/merge.sbatch" "$work/d" 2>"$work/err"; then
  echo "merge of an incomplete campaign succeeded"; exit 1
fi
grep -q "runs missing (indices 1, 4)" "$work/err" || { cat "$work/err"; exit 1; }
test ! -e "$work/d/merged/campaign.json"
echo "ok: missing shard reported, nothing written"
