#!/usr/bin/env bash
# The preset x thread-count survival table: every preset of examples/ and the inviscid,
# non-conducting checks (eta = zeta = kappa = 0) run to the end on 1 and 2 threads, with the
# defaults or with extra settings; prints one Markdown row per run (status, steps, energy error
# max|E - E0| / KE_max, final T and a/b) and keeps the runs under OUT.
#
#   bench/survival.sh OUT [--bin SPHDROP] [--cases "NAME ..."] [--threads "1 2"] [--max-steps N]
#                         [-- --set k=v ...]
#
# --max-steps N runs only the first N steps of each case (the whole case where it is shorter).
#
# Cases: the presets (quick-demo, fig1-fixed, fig1-adke-d3, fig1-adke-d4, fig1-adke-d5,
# drop-eta0.012, fig2-oscillation (from drop-eta0.012's final state), drop3d), drop-42 (the
# drop-eta0.012 settings on a 42 x 42 lattice, 30,000 steps), and inviscid-2d (12 x 12, ADKE,
# 20,000 steps), inviscid-3d (6^3, ADKE, 20,000 steps), inviscid-order and inviscid-order-fine
# (10 x 10 fixed kernel, dt = 0.02 and 0.01 to t = 50). Full runs: about an hour of one core for all of them.
# OMP_WAIT_POLICY=passive keeps 2-thread runs usable on a busy machine; it changes no result.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:?usage: survival.sh OUT [--bin SPHDROP] [--cases "..."] [--threads "1 2"] [-- --set ...]}
shift
bin="$root/build/app/sphdrop"
cases="quick-demo fig1-fixed fig1-adke-d3 fig1-adke-d4 fig1-adke-d5 drop-eta0.012 fig2-oscillation drop3d drop-42 inviscid-2d inviscid-3d inviscid-order inviscid-order-fine"
threads="1 2"
max_steps=0
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin=$(realpath "$2"); shift 2 ;;
    --cases) cases=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --max-steps) max_steps=$2; shift 2 ;;
    --) shift; break ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
extra=("$@")
mkdir -p "$out"
export OMP_WAIT_POLICY=passive
quiet=(--set output.frames=false --set output.snapshot_every=0 --set output.checkpoint_every=0 --quiet)
inviscid=(--set fluid.shear_viscosity=0 --set fluid.bulk_viscosity=0 --set fluid.conductivity=0)

config_of() {  # prints: CONFIG ARGS...
  case "$1" in
    drop-42) echo "$root/examples/drop-eta0.012.json --set initial.lattice=[42,42] --set time.steps=30000" ;;
    inviscid-2d) echo "- --set initial.lattice=[12,12] --set kernel.adke.k=0.9 --set kernel.adke.sensitivity=0.6 ${inviscid[*]} --set time.steps=20000" ;;
    inviscid-3d) echo "- --set dimension=3 --set initial.lattice=[6,6,6] --set initial.spacing=0.85 --set fluid.dof=3 --set kernel.adke.k=0.9 --set kernel.adke.sensitivity=0.6 ${inviscid[*]} --set time.steps=20000" ;;
    inviscid-order) echo "- --set initial.lattice=[10,10] ${inviscid[*]} --set time.dt=0.02 --set time.steps=2500" ;;
    inviscid-order-fine) echo "- --set initial.lattice=[10,10] ${inviscid[*]} --set time.dt=0.01 --set time.steps=5000" ;;
    fig2-oscillation) echo "$root/examples/fig2-oscillation.json --set initial.from_checkpoint=$out/drop-eta0.012-T/checkpoint.bin" ;;
    *) echo "$root/examples/$1.json" ;;
  esac
}

steps_of() {  # CONFIG ARGS...: the case's step count (the last time.steps=, else the file's, else the default)
  local cfg=$1 steps=""; shift
  for a in "$@"; do case "$a" in time.steps=*) steps=${a#time.steps=} ;; esac; done
  if [ -z "$steps" ] && [ "$cfg" != - ]; then
    steps=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1])).get("time",{}).get("steps",""))' "$cfg")
  fi
  echo "${steps:-130000}"
}

echo "| case | threads | status | steps | energy error / KE_max | T final | a/b final |"
echo "|---|---|---|---|---|---|---|"
for name in $cases; do
  for t in $threads; do
    dir="$out/$name-$t"
    # shellcheck disable=SC2046
    set -- $(config_of "$name")
    cfg=$1; shift
    cfg=${cfg//-T\//-$t/}
    args=("$@")
    for i in "${!args[@]}"; do args[$i]=${args[$i]//-T\//-$t/}; done
    if [ "$max_steps" -gt 0 ]; then
      steps=$(steps_of "$cfg" "${args[@]}")
      [ "$steps" -gt "$max_steps" ] && args+=(--set "time.steps=$max_steps")
    fi
    nice -n 10 "$bin" run "$cfg" --out "$dir" "${quiet[@]}" "${args[@]}" "${extra[@]}" --threads "$t" \
      >"$dir.log" 2>&1 || true
    python3 - "$name" "$t" "$dir" <<'PY'
import csv, json, sys
name, threads, d = sys.argv[1:4]
try:
    run = json.load(open(f"{d}/run.json"))
except Exception as e:
    print(f"| {name} | {threads} | no run.json ({e}) | | | | |"); sys.exit()
rows = list(csv.DictReader(open(f"{d}/energy.csv")))
status = run.get("status")
if status == "failed":
    status = "**failed**: " + run["failure"]["reason"].replace("numerical failure at ", "")
try:
    e = [float(r["e_total"]) for r in rows]
    ke = max(float(r["e_kinetic"]) for r in rows)
    err = max(abs(x - e[0]) for x in e) / ke
    last = rows[-1]
    print(f"| {name} | {threads} | {status} | {last['step']} | {err:.2e} | {float(last['t_mean']):.4f} | {float(last['aspect_ratio']):.3f} |")
except Exception as ex:
    print(f"| {name} | {threads} | {status} | | | | |")
PY
  done
done
