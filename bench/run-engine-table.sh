#!/usr/bin/env bash
# The engine's speed table for one sphdrop binary, as Markdown rows: the paper's full run
# (fig1-adke-d3, 130,000 steps, frames on) on 1 and 2 threads with its energy error,
# particle-steps/s from 10^3 to 10^6 particles in 2-D (1 and 2 threads), peak memory per particle
# of a 3-D run of 10^6 particles, the cost ratios of kernel.adke.grad_h and
# physics.second_derivatives=one_pass (from whole runs, and in one process where the build has
# bench_engine --versus), and 1 vs 2 threads beside busy loops. Run it on a quiet
# machine, once per binary, e.g. for the baseline and this build:
#
#   bench/run-engine-table.sh /work/baseline/build/app/sphdrop > before.md
#   bench/run-engine-table.sh build/app/sphdrop > after.md
#
# Options: --quick (steps and sizes cut ~20x, to check the script itself), --skip-full,
# --skip-memory, --skip-busy. Rates use two run lengths (S and 2S steps, the better of two runs
# each) and their difference,
# so set-up and output do not count. A binary that lacks an option prints "n/a" for its row.
# About 15 minutes per binary on 2 idle cores (the full runs ~2 min, the 3-D 10^6 run ~4 min).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$(realpath "${1:?usage: run-engine-table.sh SPHDROP [--quick] [--skip-full] [--skip-memory] [--skip-busy]}")
shift
quick=0 full=1 mem=1 busy=1
for a in "$@"; do
  case "$a" in
    --quick) quick=1 ;; --skip-full) full=0 ;; --skip-memory) mem=0 ;; --skip-busy) busy=0 ;;
    *) echo "unknown option $a" >&2; exit 2 ;;
  esac
done
work=$(mktemp -d /tmp/sphdrop-engine-table.XXXXXX)
trap 'rm -rf "$work"' EXIT
# The energy form is named: the default changed (symmetric -> asymmetric) after b6b9958, and the
# table compares binaries on one model. FORM=asymmetric gives the new default's figures.
form=(--set physics.energy_form="${FORM:-symmetric}")
model=("${form[@]}" --set kernel.dilation=3 --set kernel.adke.k=0.9 --set kernel.adke.sensitivity=0.6)
files_off=(--set output.frames=false --set output.snapshot_every=0 --set output.checkpoint_every=0
           --set output.energy_every=1000000)

wall() {  # ARGS... -> seconds of one `sphdrop run`, or "fail"
  local s0 s1
  s0=$(date +%s.%N)
  "$bin" run "$@" --out "$work/run" --quiet >"$work/log" 2>&1 || { echo fail; return; }
  s1=$(date +%s.%N)
  rm -rf "$work/run"
  python3 -c "print($s1 - $s0)"
}
best_of_2() {  # ARGS... -> the shorter wall time of two runs
  local a b
  a=$(wall "$@"); b=$(wall "$@")
  if [ "$a" = fail ] || [ "$b" = fail ]; then echo fail; return; fi
  python3 -c "print(min($a, $b))"
}
rate() {  # N STEPS THREADS ARGS... -> particle-steps/s from runs of STEPS and 2 STEPS steps
  local n=$1 steps=$2 t=$3; shift 3
  local t1 t2
  t1=$(best_of_2 - "${model[@]}" "${files_off[@]}" --threads "$t" --set time.steps="$steps" "$@")
  t2=$(best_of_2 - "${model[@]}" "${files_off[@]}" --threads "$t" --set time.steps=$((2 * steps)) "$@")
  if [ "$t1" = fail ] || [ "$t2" = fail ]; then echo n/a; return; fi
  python3 -c "d = $t2 - $t1; print(f'{$n * $steps / d:.3g}' if d > 0 else 'n/a')"
}

echo "binary: $bin ($("$bin" --version 2>/dev/null || echo '?')), $(date -u +%FT%TZ), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo
# frames on, as in the paper's run; a movie.mp4 (newer binaries) is left out: it is not the engine
no_movie=()
"$bin" schema --markdown 2>/dev/null | grep -q 'output.movie' && no_movie=(--set output.movie=false)
if [ "$full" = 1 ]; then
  steps=130000; [ "$quick" = 1 ] && steps=6500
  echo "| paper's full run (fig1-adke-d3, $steps steps, frames on) | threads | wall (s) | energy error / KE_max |"
  echo "|---|---|---|---|"
  for t in 1 2; do
    s0=$(date +%s.%N)
    "$bin" run "$root/examples/fig1-adke-d3.json" --out "$work/full" --quiet --threads "$t" \
      --set time.steps=$steps "${form[@]}" "${no_movie[@]}" >"$work/log" 2>&1 || true
    s1=$(date +%s.%N)
    err=$(python3 - "$work/full/energy.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
e = [float(r["e_total"]) for r in rows]
ke = max(float(r["e_kinetic"]) for r in rows)
print(f"{max(abs(x - e[0]) for x in e) / ke:.2e}")
PY
)
    echo "| fig1-adke-d3 | $t | $(python3 -c "print(f'{$s1 - $s0:.1f}')") | $err |"
    rm -rf "$work/full"
  done
  echo
fi

echo "| 2-D, particles | steps | particle-steps/s, 1 thread | particle-steps/s, 2 threads |"
echo "|---|---|---|---|"
for side in 32 100 316 1000; do
  n=$((side * side))
  steps=$((3000000 / n)); [ "$steps" -lt 10 ] && steps=10  # the 10^6 rate from 10 extra steps, not 3
  [ "$quick" = 1 ] && steps=$(( steps / 20 > 2 ? steps / 20 : 2 ))
  [ "$quick" = 1 ] && [ "$side" = 1000 ] && continue
  echo "| $n | $steps | $(rate $n $steps 1 --set "initial.lattice=[$side,$side]") | $(rate $n $steps 2 --set "initial.lattice=[$side,$side]") |"
done
echo

steps=2000; [ "$quick" = 1 ] && steps=200
echo "| option (fig1-adke-d3 model, 900 particles, 2 threads) | particle-steps/s | cost / default |"
echo "|---|---|---|"
base=$(rate 900 $steps 2)
echo "| defaults | $base | 1 |"
for opt in kernel.adke.grad_h=true physics.second_derivatives=one_pass physics.second_derivatives=two_pass; do
  r=$(rate 900 $steps 2 --set "$opt")
  ratio=n/a; [ "$r" != n/a ] && [ "$base" != n/a ] && ratio=$(python3 -c "print(f'{$base / $r:.2f}')")
  echo "| $opt | $r | $ratio |"
done
echo
# The same ratios measured in one process, alternating bursts of both configurations, where the
# binary's build has bench_engine --versus (whole runs one after the other spread by ±20 % on a
# noisy machine; the bursts' ratio by about ±2 %).
versus=$(dirname "$bin")/../bench/bench_engine
if [ -x "$versus" ] && "$versus" --versus "$root/examples/fig1-adke-d3.json" --set time.steps=1 \
     --bursts 2 --burst-steps 1 >/dev/null 2>&1; then
  bursts=20; [ "$quick" = 1 ] && bursts=2
  echo "| option against the defaults, in one process (bench_engine --versus, $bursts bursts of 200 steps) | 1 thread | 2 threads |"
  echo "|---|---|---|"
  for opt in kernel.adke.grad_h=true physics.second_derivatives=one_pass; do
    row="| $opt |"
    for t in 1 2; do
      r=$("$versus" --versus "$root/examples/fig1-adke-d3.json" --set "$opt" --threads "$t" \
            --bursts "$bursts" 2>/dev/null | grep -o 'median of burst ratios [0-9.]*' | awk '{print $5}')
      row="$row ${r:-n/a} |"
    done
    echo "$row"
  done
  echo
fi

if [ "$mem" = 1 ]; then
  side=100; [ "$quick" = 1 ] && side=20
  n=$((side * side * side))
  memory() {  # THREADS LABEL ARGS... -> one line: the peak resident memory of 2 steps
    local threads=$1 label=$2; shift 2
    if /usr/bin/time -f "%M" -o "$work/rss" "$bin" run - --out "$work/m" --quiet --threads "$threads" \
        "${model[@]}" "${files_off[@]}" --set dimension=3 --set "initial.lattice=[$side,$side,$side]" \
        --set initial.spacing=0.85 --set fluid.dof=3 --set time.steps=2 "$@" >"$work/log" 2>&1; then
      local kb; kb=$(tail -1 "$work/rss")
      echo "3-D, $n particles, 2 steps, $threads threads, $label: peak resident $(python3 -c "print(f'{$kb / 1024:.0f} MiB, {$kb * 1024 / $n:.0f} bytes per particle')")"
    else
      echo "3-D, $n particles, $threads threads, $label: n/a ($(tail -1 "$work/log"))"
    fi
    rm -rf "$work/m"
  }
  memory 2 defaults
  # the memory-saving storage (kernel.neighbor_list, kernel.pair_records; binaries before
  # 2026-12-24 do not have them)
  for t in 1 2; do
    memory "$t" "coded lists, marked pairs" --set kernel.neighbor_list=coded --set kernel.pair_records=marked
  done
  echo
fi

if [ "$busy" = 1 ]; then
  bash "$root/bench/busy-machine.sh" --bin "$bin" --repeats 3 default
fi
