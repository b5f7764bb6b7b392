#!/usr/bin/env bash
# CI check of deploy/compose.yaml with podman-compose (Debian's): PostgreSQL, one API node, two
# worker containers (SPHDROP_WORKERS=2) on the shared jobs volume, nginx in front; every health
# check run; a real job submitted through nginx to the API node, run by a worker container,
# its output downloaded back through the API node (the shared volume). Reuses the sphdrop image
# and the podman storage that container-smoke.sh left behind with SMOKE_KEEP=1 (same SMOKE_WORK,
# SMOKE_TAG, SMOKE_STORAGE_DRIVER), builds the Debian stand-ins for the postgres and nginx
# images (deploy/images/services.Dockerfile), and removes it all afterwards unless KEEP=1.
#   usage (root): SMOKE_KEEP=1 container-smoke.sh Dockerfile . && deploy/check-compose.sh
#                 deploy/check-compose.sh --cleanup   (only remove what the smoke test kept)
set -euo pipefail
cd "$(dirname "$0")/.."
WORK=${SMOKE_WORK:-/tmp/container-smoke}
TAG=${SMOKE_TAG:-localhost/smoke:latest}
DRIVER=${SMOKE_STORAGE_DRIVER:-overlay}
PORT=${CHECK_COMPOSE_PORT:-18091}
PROJECT=sphdrop-ci
export CONTAINERS_CONF=$WORK/containers.conf
P=(podman --root "$WORK/storage" --runroot "$WORK/runroot" --storage-driver "$DRIVER")
PC=(podman-compose --podman-args "--root $WORK/storage --runroot $WORK/runroot --storage-driver $DRIVER"
    -p "$PROJECT" -f deploy/compose.yaml)
log() { echo "check-compose: $*" >&2; }
T0=$(date +%s)

cleanup() {
  local rc=$?
  if [ $rc -ne 0 ]; then
    for c in $("${P[@]}" ps -a --format '{{.Names}}' 2>/dev/null | grep "^${PROJECT}_"); do
      echo "--- $c" >&2; "${P[@]}" logs --tail 25 "$c" 2>&1 | sed 's/^/    /' >&2 || true
    done
  fi
  "${PC[@]}" down -v >/dev/null 2>&1 || true
  if [ "${KEEP:-0}" != 1 ]; then
    "${P[@]}" rm -af -t 0 >/dev/null 2>&1 || true
    "${P[@]}" rmi -af >/dev/null 2>&1 || true
    awk -v w="$WORK/" 'index($2, w) == 1 {print $2}' /proc/mounts | sort -r | xargs -r umount -l 2>/dev/null || true
    rm -rf "$WORK/storage" "$WORK/runroot"
  fi
  if [ "${CLEANUP_ONLY:-0}" = 1 ]; then log "removed what the smoke test kept in $WORK"
  elif [ $rc -eq 0 ]; then log "PASS ($(( $(date +%s) - T0 )) s)"
  else log "FAIL rc=$rc"; fi
}
trap cleanup EXIT
if [ "${1:-}" = --cleanup ]; then CLEANUP_ONLY=1; exit 0; fi

command -v podman-compose >/dev/null || { apt-get install -y -qq podman-compose >/dev/null; }
# container names on the compose network resolve through the CNI dnsname plugin
if ! [ -x /usr/lib/cni/dnsname ]; then
  log "installing the CNI dnsname plugin (service names on the compose network)"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq golang-github-containernetworking-plugin-dnsname >/dev/null
fi
"${P[@]}" image exists "$TAG" || { log "no image $TAG: run container-smoke.sh with SMOKE_KEEP=1 first"; exit 1; }

t=$(date +%s)
for target in postgres nginx; do
  "${P[@]}" build -q --pull=never --format docker --layers --target "$target" \
    -t "localhost/sphdrop-$target:ci" -f deploy/images/services.Dockerfile . >/dev/null
done
log "stand-in images built in $(( $(date +%s) - t )) s"

export SPHDROP_IMAGE=$TAG SPHDROP_POSTGRES_IMAGE=localhost/sphdrop-postgres:ci \
       SPHDROP_NGINX_IMAGE=localhost/sphdrop-nginx:ci SPHDROP_PORT=$PORT \
       SPHDROP_DB_PASSWORD=ci-$RANDOM$RANDOM SPHDROP_WORKERS=2
t=$(date +%s)
# podman-compose 1.0.3 takes the worker count from deploy.replicas (it ignores --scale)
"${PC[@]}" up -d --no-build >"$WORK/compose-up.log" 2>&1 \
  || { tail -30 "$WORK/compose-up.log" >&2; exit 1; }
names=$("${P[@]}" ps --format '{{.Names}}' | grep "^${PROJECT}_" | sort)
log "up in $(( $(date +%s) - t )) s: $(echo $names)"
workers=$(grep -c "_worker_" <<<"$names" || true)
[ "$workers" = 2 ] || { log "expected 2 worker containers, found $workers"; exit 1; }

url=http://127.0.0.1:$PORT
for _ in $(seq 1 120); do
  curl -fsS --max-time 3 "$url/health" >/dev/null 2>&1 && break
  sleep 1
done
health=$(curl -fsS --max-time 5 "$url/health") || { log "no /health through nginx"; exit 1; }
log "health through nginx: $health"

# every health check of the compose file (podman runs them on demand here: no systemd timers);
# the proxy has none: the requests through it are its check
for c in $(grep -v _proxy_ <<<"$names"); do
  ok=0
  for _ in $(seq 1 20); do
    if "${P[@]}" healthcheck run "$c" >/dev/null 2>&1; then ok=1; break; fi
    sleep 1
  done
  [ $ok = 1 ] || { log "health check of $c fails"; exit 1; }
done
log "health checks pass: postgres, api, 2 workers"

body='{"inputs": {"initial": {"lattice": [10, 10]}, "time": {"steps": 400},
       "output": {"energy_every": 50, "snapshot_every": 200, "frame_every": 200}}}'
job=$(curl -fsS -H 'Content-Type: application/json' -d "$body" "$url/processes/sph-drop/execution" |
      python3 -c 'import json,sys; print(json.load(sys.stdin)["jobID"])')
log "submitted job $job through nginx"
status=accepted
for _ in $(seq 1 240); do
  status=$(curl -fsS "$url/jobs/$job" | python3 -c 'import json,sys; print(json.load(sys.stdin)["status"])')
  case $status in successful|failed|dismissed) break ;; esac
  sleep 0.5
done
[ "$status" = successful ] || { log "job ended $status"; curl -sS "$url/jobs/$job" >&2; exit 1; }
ran_on=""
for c in $names; do
  # (logs read whole first: with pipefail, grep -q closing the pipe early would fail it)
  case $c in *_worker_*) logs=$("${P[@]}" logs "$c" 2>&1); grep -q "job $job successful" <<<"$logs" && ran_on=$c ;; esac
done
[ -n "$ran_on" ] || { log "no worker container logged job $job"; exit 1; }
rows=$(curl -fsS "$url/jobs/$job/outputs/energy.csv" | wc -l)
[ "$rows" -gt 5 ] || { log "energy.csv from the API node has $rows lines"; exit 1; }
logs=$("${P[@]}" logs "${PROJECT}_api_1" 2>&1)
grep -q "store=postgresql://sphdrop@postgres" <<<"$logs" || { log "the API node does not use PostgreSQL"; exit 1; }
log "job $job successful, run by $ran_on; energy.csv ($rows lines) served by the API node from the shared volume"

t=$(date +%s)
"${PC[@]}" stop >/dev/null 2>&1
for c in $names; do
  case $c in *_worker_*)
    logs=$("${P[@]}" logs "$c" 2>&1)
    grep -q "worker stopped" <<<"$logs" || { log "$c did not drain on SIGTERM"; exit 1; } ;;
  esac
done
log "stopped in $(( $(date +%s) - t )) s; workers drained"
