#!/usr/bin/env bash
# Tries deploy/slurm/workers.sbatch on this one machine: a private single-node Slurm
# (slurmctld + slurmd of slurm-wlm, auth/none, its own ports and state in a temporary
# directory), a throwaway PostgreSQL, one API-only node; submits N jobs over HTTP, then
# `sbatch --array=1-N workers.sbatch` and waits until every job is successful and every array
# task has exited. Root only (slurmd launches the tasks). Leaves nothing running.
#   usage: deploy/slurm/single-node-trial.sh BUILD_DIR [N=4]
set -euo pipefail
build=$(readlink -f "${1:?usage: single-node-trial.sh BUILD_DIR [N]}")
n=${2:-4}
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
[ "$(id -u)" = 0 ] || { echo "single-node-trial: needs root (slurmd)" >&2; exit 1; }
d=$(mktemp -d /tmp/sphdrop-slurm-XXXXXX)
chmod 755 "$d"
mkdir -p "$d/state" "$d/spool" "$d/data" "$d/logs"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  bash "$repo/tests/jobs/pg_cluster.sh" stop "$d/pg" || true
  [ "${KEEP:-0}" = 1 ] && echo "kept $d" || rm -rf "$d"
}
trap cleanup EXIT

node=$(hostname -s)
cat > "$d/slurm.conf" <<CONF
ClusterName=sphdrop-trial
SlurmctldHost=$node
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/none
CredType=cred/none
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/logs/slurmctld.log
SlurmdLogFile=$d/logs/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
NodeName=$node CPUs=$(nproc) State=UNKNOWN
PartitionName=trial Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$d/slurm.conf
slurmctld -D -f "$SLURM_CONF" >"$d/logs/slurmctld.out" 2>&1 & pids+=($!)
slurmd -D -f "$SLURM_CONF" -N "$node" >"$d/logs/slurmd.out" 2>&1 & pids+=($!)
for _ in $(seq 1 60); do sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed)' && break; sleep 0.5; done
sinfo

bash "$repo/tests/jobs/pg_cluster.sh" start "$d/pg"
psql -X -q -h "$d/pg" -U sphdrop -d postgres -c "CREATE DATABASE trial"
export SPHDROP_STORE="postgresql://sphdrop@/trial?host=$d/pg"
"$build/app/sphdrop" serve --workers 0 --data "$d/data" --port 0 --port-file "$d/port" \
  >"$d/logs/api.log" 2>&1 & pids+=($!)
for _ in $(seq 1 60); do [ -s "$d/port" ] && break; sleep 0.5; done
api=http://127.0.0.1:$(cat "$d/port")
ids=()
for i in $(seq 1 "$n"); do
  ids+=("$(curl -fsS -H 'Content-Type: application/json' \
    -d '{"inputs": {"initial": {"lattice": [20, 20]}, "time": {"steps": 1000}}}' \
    "$api/processes/sph-drop/execution" | python3 -c 'import json,sys; print(json.load(sys.stdin)["jobID"])')")
done
echo "submitted ${ids[*]}"
t0=$(date +%s)
(cd "$d/logs" && SPHDROP_DATA=$d/data SPHDROP_BIN=$build/app/sphdrop SPHDROP_IDLE_EXIT=60 \
  sbatch --array=1-"$n" --cpus-per-task=1 --time=00:10:00 "$here/workers.sbatch")
for _ in $(seq 1 600); do
  left=$(squeue -h | wc -l)
  [ "$left" = 0 ] && break
  sleep 1
done
echo "array done in $(( $(date +%s) - t0 )) s"
ok=0
for id in "${ids[@]}"; do
  st=$(curl -fsS "$api/jobs/$id" | python3 -c 'import json,sys; print(json.load(sys.stdin)["status"])')
  echo "job $id: $st"
  [ "$st" = successful ] && ok=$((ok + 1))
done
for f in "$d"/logs/sphdrop-worker-*.log; do
  echo "$(basename "$f"): $(grep -cE 'job [0-9a-f]{16} successful' "$f") job(s); $(tail -1 "$f")"
done
[ "$ok" = "$n" ] && echo "single-node-trial: PASS ($n jobs by $n array tasks)" || { echo "single-node-trial: FAIL"; exit 1; }
