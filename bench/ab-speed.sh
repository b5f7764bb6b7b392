#!/usr/bin/env bash
# Side-by-side wall time of two or more sphdrop binaries on the same run, alternating between
# them so that a slow spell of the machine hits all alike; prints the best of REPS per binary.
#
#   bench/ab-speed.sh THREADS STEPS REPS BINARY... [-- --set k=v ...]
#
# The run is examples/fig1-adke-d3.json for STEPS steps with files off and
# physics.energy_form=symmetric (the default before issue 11, so that old binaries run the same
# model). Run it on a quiet machine; it measures the whole process.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
threads=${1:?usage: ab-speed.sh THREADS STEPS REPS BINARY... [-- --set k=v ...]}
steps=${2:?}; reps=${3:?}
shift 3
bins=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do bins+=("$(realpath "$1")"); shift; done
[ "${1:-}" = "--" ] && shift
extra=("$@")
work=$(mktemp -d /tmp/sphdrop-ab.XXXXXX)
trap 'rm -rf "$work"' EXIT
args=(--set "time.steps=$steps" --set output.frames=false --set output.snapshot_every=0
      --set output.checkpoint_every=0 --set physics.energy_form=symmetric --quiet)
declare -A best
for _ in $(seq "$reps"); do
  for b in "${bins[@]}"; do
    rm -rf "$work/out"
    s=$(date +%s.%N)
    "$b" run "$root/examples/fig1-adke-d3.json" --out "$work/out" "${args[@]}" "${extra[@]}" \
      --threads "$threads" >/dev/null 2>&1
    e=$(date +%s.%N)
    t=$(python3 -c "print($e - $s)")
    if [ -z "${best[$b]:-}" ] || python3 -c "import sys; sys.exit(0 if $t < ${best[$b]} else 1)"; then
      best[$b]=$t
    fi
  done
done
for b in "${bins[@]}"; do printf '| %s | %d threads | %d steps | %.2f s |\n' "$b" "$threads" "$steps" "${best[$b]}"; done
