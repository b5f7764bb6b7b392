#!/usr/bin/env bash
# Instruction count (valgrind callgrind, 1 thread) of a short fig1-adke-d3 run: a figure that a
# busy machine does not disturb, for comparing engine versions.
#
#   bench/count-instructions.sh [SPHDROP_BINARY] [STEPS] [-- extra --set arguments]
#
# Prints "instructions: N" (the whole process: set-up, 2 snapshots, STEPS steps).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/app/sphdrop}
steps=${2:-2000}
shift $(( $# >= 2 ? 2 : $# ))
[ "${1:-}" = "--" ] && shift
work=$(mktemp -d /tmp/sphdrop-instructions.XXXXXX)
trap 'rm -rf "$work"' EXIT
OMP_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$work/callgrind.out" \
  "$bin" run examples/fig1-adke-d3.json --out "$work/run" --set time.steps="$steps" \
  --set output.frames=false --set output.snapshot_every=0 --set output.checkpoint_every=0 \
  --quiet --threads 1 "$@" >"$work/log" 2>&1 || { cat "$work/log"; exit 1; }
grep -o 'Collected : [0-9]*' "$work/log" | awk '{print "instructions: " $3}'
