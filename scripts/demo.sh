#!/usr/bin/env bash
# The main job: sets up (Debian packages), builds, and runs the paper's figure-1 drop with
# adaptive kernels (D = 3, k = 0.9, eps = 0.6; 130,000 steps), then prints where the frames,
# plots, particle files and energy log landed.  usage: scripts/demo.sh [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-runs/demo}
bash scripts/build.sh
rm -rf "$OUT"
build/app/sphdrop run examples/fig1-adke-d3.json --out "$OUT"
build/app/sphdrop analyze "$OUT"
echo
echo "demo: outputs in $OUT/"
echo "  frames:    $OUT/frames/frame_*.png (last: $(ls "$OUT"/frames/*.png 2>/dev/null | tail -1))"
echo "  plots:     $OUT/energy.png, $OUT/shape.png"
echo "  particles: $OUT/particles.pvd (open in ParaView), $OUT/particles/*.vtp"
echo "  energies:  $OUT/energy.csv;  configuration and summary: $OUT/run.json"
