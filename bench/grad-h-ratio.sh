#!/usr/bin/env bash
# The cost of kernel.adke.grad_h against the same run without it, under each energy form (the
# product's default, asymmetric, and symmetric, which bench/ab-speed.sh pins): fig1-adke-d3 for
# STEPS steps with no files, the four runs alternating so that a slow spell of the machine hits
# all alike; prints the best of REPS of each (run.json's summary.wall_seconds: the run without
# the process start) and the ratio. Run it on a quiet machine.
#
#   bench/grad-h-ratio.sh [SPHDROP_BINARY] [THREADS] [STEPS] [REPS]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$(realpath "${1:-$root/build/app/sphdrop}")
threads=${2:-2}; steps=${3:-10000}; reps=${4:-4}
work=$(mktemp -d /tmp/sphdrop-gradh.XXXXXX)
trap 'rm -rf "$work"' EXIT
args=(--set "time.steps=$steps" --set output.frames=false --set output.snapshot_every=0
      --set output.checkpoint_every=0 --quiet --threads "$threads")
declare -A best
for _ in $(seq "$reps"); do
  for form in asymmetric symmetric; do
    for grad_h in false true; do
      rm -rf "$work/out"
      "$bin" run "$root/examples/fig1-adke-d3.json" --out "$work/out" "${args[@]}" \
        --set physics.energy_form=$form --set kernel.adke.grad_h=$grad_h >/dev/null 2>&1
      t=$(python3 -c "import json, sys; print(json.load(open(sys.argv[1]))['summary']['wall_seconds'])" "$work/out/run.json")
      key=$form/$grad_h
      best[$key]=$(python3 -c "b='${best[$key]:-}'; t=$t; print(t if not b else min(t, float(b)))")
    done
  done
done
for form in asymmetric symmetric; do
  python3 -c "d, g = ${best[$form/false]}, ${best[$form/true]}
print('| %d threads | %s | default %.3f s | grad_h %.3f s | ratio %.3f |' % ($threads, '$form', d, g, g / d))"
done
