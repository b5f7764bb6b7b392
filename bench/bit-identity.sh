#!/usr/bin/env bash
# Whether two sphdrop binaries give bit-identical results: energy.csv columns 1-28 (all but the
# wall clock) and every other output file (snapshots, checkpoint) of
#   fig1-adke-d3, 2000 steps, on 1 and 2 threads; with kernel.adke.grad_h=true (2 threads);
#   1000 steps with physics.second_derivatives=one_pass and with time.integrator=midpoint;
#   drop3d on a 12^3 lattice, 100 steps (2 threads).
# Prints one line a case; exits 1 if any differs or produced no output.
#
#   bench/bit-identity.sh OLD_BINARY NEW_BINARY
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
old=$(realpath "${1:?usage: bit-identity.sh OLD NEW}"); new=$(realpath "${2:?}")
w=$(mktemp -d /tmp/sphdrop-bits.XXXXXX); trap 'rm -rf "$w"' EXIT
ex=$root/examples; rc=0
run() {  # NAME BINARY THREADS CONFIG ARGS...
  local name=$1 bin=$2 t=$3 cfg=$4; shift 4
  OMP_WAIT_POLICY=passive "$bin" run "$cfg" --out "$w/$name" --threads "$t" --quiet \
    --set output.frames=false --set output.checkpoint_every=0 "$@" >/dev/null 2>&1
}
compare() {  # TAG THREADS CONFIG ARGS...
  local tag=$1 t=$2 cfg=$3; shift 3
  run "$tag-old" "$old" "$t" "$cfg" "$@"; run "$tag-new" "$new" "$t" "$cfg" "$@"
  if ! [ -s "$w/$tag-new/energy.csv" ] || ! find "$w/$tag-new" -name '*.vtp' | grep -q .; then
    echo "NO OUTPUT: $tag"; rc=1; return
  fi
  if cmp -s <(cut -d, -f1-28 "$w/$tag-old/energy.csv") <(cut -d, -f1-28 "$w/$tag-new/energy.csv") &&
     diff -rq -x energy.csv -x run.json -x '*.log' "$w/$tag-old" "$w/$tag-new" >/dev/null; then
    echo "identical: $tag"
  else
    echo "DIFFERENT: $tag"; rc=1
  fi
}
compare fig1-1-thread 1 "$ex/fig1-adke-d3.json" --set time.steps=2000 --set output.snapshot_every=2000
compare fig1-2-threads 2 "$ex/fig1-adke-d3.json" --set time.steps=2000 --set output.snapshot_every=2000
compare grad_h 2 "$ex/fig1-adke-d3.json" --set time.steps=2000 --set output.snapshot_every=2000 \
  --set kernel.adke.grad_h=true
compare one_pass 2 "$ex/fig1-adke-d3.json" --set time.steps=1000 --set output.snapshot_every=1000 \
  --set physics.second_derivatives=one_pass
compare midpoint 2 "$ex/fig1-adke-d3.json" --set time.steps=1000 --set output.snapshot_every=1000 \
  --set time.integrator=midpoint
compare drop3d-12 2 "$ex/drop3d.json" --set 'initial.lattice=[12,12,12]' --set time.steps=100 \
  --set output.snapshot_every=100
exit $rc
