#!/usr/bin/env bash
# Runs the README's two sbatch lines on a real single-node Slurm cluster started here (Debian's
# slurm-wlm and munge; needs root), and checks the merged campaign against the unsharded one.
# The daemons run in the foreground-less debug mode with their state and logs in a temporary
# directory, and are stopped (by their pids) on exit. Usage:
#   scripts/slurm/local_cluster.sh QUADSIM_BINARY        (installs slurm-wlm munge if missing)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
export QUADSIM="$(realpath "${1:?usage: local_cluster.sh QUADSIM_BINARY}")"
[ "$(id -u)" = 0 ] || { echo "local_cluster.sh: needs root (slurmd, munged)"; exit 1; }
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null
fi
work="$(mktemp -d)"
chmod 755 "$work"
pids=()
cleanup() {
  # The daemons are not our children: stop them by pid and wait until they are gone (slurmctld
  # saves its state while stopping), then remove their directory.
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for _ in $(seq 100); do
    alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && break
    sleep 0.1
  done
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  [ "${KEEP:-}" ] || rm -rf "$work"
}
trap cleanup EXIT

# munge: its own key and socket in $work, run as root.
mkdir -p "$work/munge"
dd if=/dev/urandom of="$work/munge/key" bs=1 count=1024 status=none
chmod 400 "$work/munge/key"
munged --force --key-file="$work/munge/key" --socket="$work/munge/socket" \
  --pid-file="$work/munge/pid" --log-file="$work/munge/log" --seed-file="$work/munge/seed"
pids+=("$(cat "$work/munge/pid")")

host="$(hostname -s)"
cpus="$(nproc)"
mkdir -p "$work/state" "$work/spool"
cat > "$work/slurm.conf" <<CONF
ClusterName=quadsim-ci
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=ci Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -i
slurmd
for _ in $(seq 100); do
  [ -s "$work/slurmctld.pid" ] && [ -s "$work/slurmd.pid" ] && break
  sleep 0.1
done
pids+=("$(cat "$work/slurmctld.pid")" "$(cat "$work/slurmd.pid")")
for _ in $(seq 100); do
  sinfo -h -o %T 2>/dev/null | grep -qx idle && break
  sleep 0.2
done
sinfo -h -o '%P %D %T %c' | grep -q idle || { sinfo; tail -20 "$work/slurmctld.log" "$work/slurmd.log"; exit 1; }
echo "single-node Slurm up: $(sinfo -h -o '%D node(s), %c CPUs, %T')"

# The README's two lines, with the job's own outputs in $work.
out="$work/campaign"
args=(--runs 7 --seed 3)
cd "$work"
jid=$(sbatch --parsable --array=1-3 --cpus-per-task=1 "$here/campaign.sbatch" "$out" "${args[@]}")
mid=$(sbatch --parsable --dependency=afterok:"$jid" "$here/merge.sbatch" "$out")
echo "submitted array $jid and merge $mid"
for _ in $(seq 600); do
  [ -z "$(squeue -h -j "$jid,$mid" 2>/dev/null)" ] && break
  sleep 0.5
done
[ -z "$(squeue -h -j "$jid,$mid")" ] || { squeue; echo "jobs still queued after 5 minutes"; exit 1; }
for f in quadsim-*.out; do echo "== $f"; cat "$f"; done
test -e "$out/merged/campaign.json" || { echo "no campaign.json: the merge job did not run or failed"; exit 1; }
"$QUADSIM" campaign "${args[@]}" --threads 2 --out "$work/whole" >/dev/null
cmp "$out/merged/campaign.json" "$work/whole/campaign.json"
cmp "$out/merged/campaign_summary.md" "$work/whole/campaign_summary.md"
echo "ok: Slurm array of 3 shards + afterok merge = unsharded campaign"
