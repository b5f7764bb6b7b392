#!/usr/bin/env bash
# 2 threads on a busy machine: wall time of a 1000-step fig1-adke-d3 run (frames and files off)
# on 1 and 2 threads while BUSY CPU-bound loops (default: one per core) run beside it, each
# measured REPEATS times (median printed). Env settings to compare can be given as extra
# arguments, each one "NAME=VALUE ..." or "default" (the environment as it is).
#
#   bench/busy-machine.sh [--bin SPHDROP] [--busy N] [--repeats R] [--steps S] [SETTING ...]
#
# Example: bench/busy-machine.sh --bin /work/baseline/build/app/sphdrop default OMP_WAIT_POLICY=passive
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$root/build/app/sphdrop"
busy=$(nproc)
repeats=3
steps=1000
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin=$(realpath "$2"); shift 2 ;;
    --busy) busy=$2; shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    *) break ;;
  esac
done
[ $# -gt 0 ] || set -- default
work=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$work"; }
trap cleanup EXIT
for _ in $(seq "$busy"); do (while :; do :; done) & pids+=($!); done

one_run() {  # THREADS SETTING -> seconds
  local t=$1 setting=$2 envs=()
  [ "$setting" = default ] || read -r -a envs <<<"$setting"
  local s0 s1
  s0=$(date +%s.%N)
  env "${envs[@]}" "$bin" run "$root/examples/fig1-adke-d3.json" --out "$work/run" --quiet --threads "$t" \
    --set time.steps="$steps" --set output.frames=false --set output.snapshot_every=0 \
    --set output.checkpoint_every=0 >/dev/null
  s1=$(date +%s.%N)
  python3 -c "print(f'{$s1 - $s0:.2f}')"
}

echo "| setting | busy loops | 1 thread (s) | 2 threads (s) | ratio 2/1 |"
echo "|---|---|---|---|---|"
for setting in "$@"; do
  declare -A med=()
  for t in 1 2; do
    times=()
    for _ in $(seq "$repeats"); do times+=("$(one_run "$t" "$setting")"); done
    med[$t]=$(printf '%s\n' "${times[@]}" | sort -n | sed -n "$(( (repeats + 1) / 2 ))p")
  done
  ratio=$(python3 -c "print(f'{${med[2]} / ${med[1]}:.2f}')")
  echo "| $setting | $busy | ${med[1]} | ${med[2]} | $ratio |"
  unset med
done
