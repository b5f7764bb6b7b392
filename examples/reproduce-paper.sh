#!/usr/bin/env bash
# Reproduces the paper's two tests with sphdrop alone (docs/validation.md):
#   1. figure 1: the four formation runs (130,000 steps each) and the literal vs inverted ADKE
#      sign for (D, k, eps) = (3, 0.9, 0.6);
#   2. figure 2: equilibrium drops for eta = 0.012, 0.12, 1.2, 12 (ADKE 0.9/0.6), each released
#      from a/b = 3 (eq. 16 in 60 increments with relaxation; the one-go mapping is run too and
#      fails at the van der Waals limit, as documented) and followed to t = 250; a dt-halving check of the eta = 0.012 run;
#      the eta = 0, kappa = 0 runs with ADKE and with the fixed kernel (numerical dissipation);
#   3. sphdrop analyze on every run, the figure sheets and the energy/shape plots.
# Runs JOBS simulations at a time on one thread each (default: the number of cores).
#   usage: examples/reproduce-paper.sh [OUT_DIR]      (default OUT_DIR = runs)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-runs}
JOBS=${JOBS:-$(nproc)}
BIN=${SPHDROP:-build/app/sphdrop}
[ -x "$BIN" ] || bash scripts/build.sh
mkdir -p "$OUT"
t0=$(date +%s)

# one line per run: NAME CONFIG [--set key=value ...]
run_all() {
  xargs -P "$JOBS" -L 1 bash -c '
    name=$1; shift
    if [ -f "'"$OUT"'/$name/run.json" ] && grep -q "\"status\": \"successful\"" "'"$OUT"'/$name/run.json"; then
      echo "reproduce: $name already done"; exit 0; fi
    "'"$BIN"'" run "$@" --out "'"$OUT"'/$name" --threads 1 --quiet > "'"$OUT"'/$name.log" 2>&1 \
      && echo "reproduce: $name: $(tail -1 "'"$OUT"'/$name.log")" \
      || { echo "reproduce: $name FAILED: $(tail -1 "'"$OUT"'/$name.log")"; exit 0; }
  ' _
}

# The formation runs of docs/validation.md were made with the symmetric energy form, the default
# before issue 11 (now asymmetric, docs/physics.md); it is named so that they reproduce.
FORM="--set physics.energy_form=symmetric"
echo "reproduce: stage 1/3: formation runs (figure 1 and the equilibrium drops)"
run_all <<LIST
fig1-fixed examples/fig1-fixed.json $FORM
fig1-adke-d3 examples/fig1-adke-d3.json $FORM
fig1-adke-d4 examples/fig1-adke-d4.json $FORM
fig1-adke-d5 examples/fig1-adke-d5.json $FORM
fig1-adke-d3-inverted examples/fig1-adke-d3.json --set kernel.adke.sign=inverted $FORM
drop-eta0.012 examples/drop-eta0.012.json $FORM
drop-eta0.12 examples/drop-eta0.012.json --set fluid.shear_viscosity=0.12 $FORM
drop-eta1.2 examples/drop-eta0.012.json --set fluid.shear_viscosity=1.2 $FORM
drop-eta12 examples/drop-eta0.012.json --set fluid.shear_viscosity=12 $FORM
LIST

echo "reproduce: stage 2/3: oscillations released from a/b = 3"
osc="examples/fig2-oscillation.json"
run_all <<LIST
osc-eta0.012 $osc --set initial.from_checkpoint=$OUT/drop-eta0.012/checkpoint.bin
osc-eta0.012-dt0.0025 $osc --set initial.from_checkpoint=$OUT/drop-eta0.012/checkpoint.bin --set time.dt=0.0025 --set time.steps=100000 --set output.energy_every=40 --set output.snapshot_every=800 --set output.frame_every=800
osc-eta0.12 $osc --set initial.from_checkpoint=$OUT/drop-eta0.12/checkpoint.bin --set fluid.shear_viscosity=0.12
osc-eta1.2 $osc --set initial.from_checkpoint=$OUT/drop-eta1.2/checkpoint.bin --set fluid.shear_viscosity=1.2
osc-eta12 $osc --set initial.from_checkpoint=$OUT/drop-eta12/checkpoint.bin --set fluid.shear_viscosity=12
osc-inviscid-adke $osc --set initial.from_checkpoint=$OUT/drop-eta0.012/checkpoint.bin --set fluid.shear_viscosity=0 --set fluid.bulk_viscosity=0 --set fluid.conductivity=0
osc-eta0.012-impulse $osc --set initial.from_checkpoint=$OUT/drop-eta0.012/checkpoint.bin --set initial.deformation=impulse
osc-eta0.012-instant $osc --set initial.from_checkpoint=$OUT/drop-eta0.012/checkpoint.bin --set initial.deformation=instant --set time.steps=100
osc-inviscid-fixed $osc --set initial.from_checkpoint=$OUT/fig1-fixed/checkpoint.bin --set fluid.shear_viscosity=0 --set fluid.bulk_viscosity=0 --set fluid.conductivity=0 --set kernel.adke.k=1 --set kernel.adke.sensitivity=0
LIST

echo "reproduce: stage 3/3: analysis, sheets and plots"
for d in "$OUT"/*/; do
  [ -f "$d/energy.csv" ] || continue
  "$BIN" analyze "$d" --quiet || true
  [ -f "$d/energy.png" ] || "$BIN" plot "$d" >/dev/null || true
  [ -d "$d/frames" ] || "$BIN" render "$d" >/dev/null || true
done
"$BIN" sheet "$OUT/fig1-fixed" "$OUT/fig1-adke-d3" "$OUT/fig1-adke-d4" "$OUT/fig1-adke-d5" \
  --layout fig1 --out "$OUT/figure1.png" || echo "reproduce: figure-1 sheet not made"
"$BIN" sheet "$OUT/fig1-adke-d3" "$OUT/fig1-adke-d3-inverted" --layout fig1 \
  --out "$OUT/adke-sign.png" || echo "reproduce: ADKE-sign sheet not made"
"$BIN" sheet "$OUT/osc-eta0.012" --layout fig2 --times 0,14,28,45,62,80,95,114 \
  --out "$OUT/figure2.png" || echo "reproduce: figure-2 sheet not made"
echo "reproduce: done in $(( $(date +%s) - t0 )) s; results in $OUT/:"
echo "  figure1.png, figure2.png, adke-sign.png; each run's energy.png, shape.png, frames/,"
echo "  analysis.json (sphdrop analyze); logs in $OUT/*.log"
