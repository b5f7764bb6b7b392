#!/usr/bin/env bash
# What frames cost in the paper's run (examples/fig1-adke-d3.json: 130 000 steps, a frame every
# 1000, 131 frames, energy.png and shape.png at the end), measured two ways:
#  1. instructions per frame (callgrind on `render_bench --frames N` for two N): does not depend
#     on the machine's load; skipped without valgrind;
#  2. the run with and without frames (`--set output.frames=false`), side by side, REPEATS
#     times: wall-clock and CPU (user + sys) seconds, and the frames' share of each. Wall
#     clock only means something on a quiet machine; CPU seconds are steadier under load.
# usage: scripts/frame-cost.sh [--threads N] [--repeats R] [--steps S] [--no-callgrind]
# env:   SPHDROP=path/to/sphdrop RENDER_BENCH=path/to/render_bench (default: build/...)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${SPHDROP:-build/app/sphdrop}
BENCH=${RENDER_BENCH:-build/bench/render_bench}
threads=2 repeats=2 steps=130000 callgrind=1
while [ $# -gt 0 ]; do
  case "$1" in
    --threads) threads=$2; shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --no-callgrind) callgrind=0; shift ;;
    *) echo "frame-cost: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -x "$BIN" ] || { echo "frame-cost: $BIN not built" >&2; exit 2; }

if [ "$callgrind" = 1 ] && command -v valgrind >/dev/null && [ -x "$BENCH" ]; then
  refs() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$BENCH" --frames "$1" 2>&1 |
           sed -n 's/.*I *refs: *//p' | tr -d ,; }
  one=$(refs 1) many=$(refs 21)
  echo "instructions: $(( (many - one) / 20 )) per frame, $(( one - (many - one) / 20 )) once (context, shaders, font)"
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
TIMEFORMAT='%R %U %S'
declare -a wall_on wall_off cpu_on cpu_off
for ((r = 1; r <= repeats; r++)); do
  for mode in off on; do
    set_frames=()
    [ "$mode" = off ] && set_frames=(--set output.frames=false)
    out="$work/$mode-$r"
    t=$( { time "$BIN" run examples/fig1-adke-d3.json --out "$out" --threads "$threads" --quiet \
             --set time.steps="$steps" "${set_frames[@]}" >/dev/null 2>&1; } 2>&1 )
    read -r real user sys <<<"$t"
    cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { print u + s }')
    frames=$(ls "$out/frames" 2>/dev/null | grep -c '^frame_' || true)
    printf "run %d, frames %-3s: %7.2f s wall, %7.2f s CPU, %d frames\n" "$r" "$mode" "$real" "$cpu" "$frames"
    if [ "$mode" = on ]; then wall_on+=("$real"); cpu_on+=("$cpu"); else wall_off+=("$real"); cpu_off+=("$cpu"); fi
    rm -rf "$out"
  done
done
median() { printf "%s\n" "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
won=$(median "${wall_on[@]}") woff=$(median "${wall_off[@]}")
con=$(median "${cpu_on[@]}") coff=$(median "${cpu_off[@]}")
awk -v won="$won" -v woff="$woff" -v con="$con" -v coff="$coff" -v t="$threads" 'BEGIN {
  printf "median of the runs (%d threads): frames cost %.2f s wall (%.1f %%), %.2f s CPU (%.1f %%)\n",
         t, won - woff, 100 * (won - woff) / woff, con - coff, 100 * (con - coff) / coff }'
