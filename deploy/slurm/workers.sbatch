#!/bin/bash
# Slurm pilot for sphdrop: an array of worker tasks on the compute nodes, each claiming one job
# from the shared PostgreSQL queue (--max-jobs 1), running it and exiting, so that a task's
# allocation lasts one simulation. Size the array to the queue (or resubmit it from cron):
#
#   export SPHDROP_STORE=postgresql://sphdrop@dbhost:5432/sphdrop   (password in ~/.pgpass)
#   export SPHDROP_DATA=/shared/sphdrop                             (the API node's --data)
#   sbatch --array=1-8 deploy/slurm/workers.sbatch
#
# Every compute node needs the sphdrop binary (SPHDROP_BIN, default: sphdrop on PATH), the
# shared data directory mounted at the same path as the API node's, and a route to PostgreSQL.
# A task that finds no job within SPHDROP_IDLE_EXIT seconds (default 300) exits. Two minutes
# before the time limit Slurm sends SIGTERM: the running job stops at a checkpoint and goes
# back to the queue, to be resumed by the next worker that claims it.
#SBATCH --job-name=sphdrop-worker
#SBATCH --cpus-per-task=2
#SBATCH --time=06:00:00
#SBATCH --output=sphdrop-worker-%A_%a.log
#SBATCH --signal=B:TERM@120
set -euo pipefail
: "${SPHDROP_STORE:?set SPHDROP_STORE=postgresql://user@host:port/db}"
: "${SPHDROP_DATA:?set SPHDROP_DATA to the shared data directory}"
# the worker's wall-time limit stays inside the allocation's
exec "${SPHDROP_BIN:-sphdrop}" worker --data "$SPHDROP_DATA" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --max-jobs 1 \
  --idle-exit-seconds "${SPHDROP_IDLE_EXIT:-300}" ${SPHDROP_WORKER_ARGS:-}
