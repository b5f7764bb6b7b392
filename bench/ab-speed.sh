#!/usr/bin/env bash
# Side-by-side wall time of two or more sphdrop binaries on the same run, alternating between
# them so that a slow spell of the machine hits all alike; prints the best and the median of
# REPS runs per binary.
#
#   bench/ab-speed.sh THREADS STEPS REPS BINARY... [-- --set k=v ...]
#
# The run is examples/fig1-adke-d3.json for STEPS steps with files off and
# physics.energy_form=symmetric (the default before issue 11, so that old binaries run the same
# model). The time is run.json's summary.wall_seconds (the run, without the process's ~0.1 s
# start). Run it on a quiet machine. On this project's noisy 2-core machine many short runs
# resolve more than a few long ones: the same binary against itself came out 2 % apart in
# best-of-20 runs of 1000 steps, where single 5000-step runs of it differed by up to 50 %. Run
# it twice, with the binaries in either order: in one session the order alone put one binary
# 15 % ahead.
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
# the run's own wall time (run.json: set-up, time loop and files, not the process start)
run_seconds() { python3 -c "import json, sys; print(json.load(open(sys.argv[1] + '/run.json'))['summary']['wall_seconds'])" "$1"; }
declare -A times
for _ in $(seq "$reps"); do
  for b in "${bins[@]}"; do
    rm -rf "$work/out"
    "$b" run "$root/examples/fig1-adke-d3.json" --out "$work/out" "${args[@]}" "${extra[@]}" \
      --threads "$threads" >/dev/null 2>&1
    times[$b]="${times[$b]:-} $(run_seconds "$work/out")"
  done
done
for b in "${bins[@]}"; do
  python3 -c "import statistics, sys; t = [float(x) for x in sys.argv[1].split()]
print('| %s | %d threads | %d steps | best %.3f s | median %.3f s |' % (sys.argv[2], $threads, $steps, min(t), statistics.median(t)))" "${times[$b]}" "$b"
done
