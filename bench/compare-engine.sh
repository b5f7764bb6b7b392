#!/usr/bin/env bash
# Proof of (no) change: runs the same short simulations with the `sphdrop` of a reference commit
# and with this checkout's build, and compares the final states bit for bit
# (bench/compare_states.py): 2-D and 3-D, fixed kernel and ADKE, both integrators, both energy
# forms, 1 and 2 threads.
#
#   bench/compare-engine.sh REF [BUILD_DIR] [-- extra --set arguments for both]
#
# REF is a commit (its `sphdrop` is built in a temporary git worktree; ccache makes that cheap)
# or the path of a `sphdrop` binary. Prints one line per case; exit status 1 if any differs.
# OMP_WAIT_POLICY=passive only keeps 2-thread runs fast on a busy machine; it changes no result.
set -euo pipefail
cd "$(dirname "$0")/.."
ref=${1:?usage: compare-engine.sh REF_COMMIT [BUILD_DIR]}
build=${2:-build}
shift $(( $# >= 2 ? 2 : 1 ))
[ "${1:-}" = "--" ] && shift
extra=("$@")
export CMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}
work=$(mktemp -d /tmp/sphdrop-compare.XXXXXX)
trap 'git worktree remove --force "$work/src" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
if [ -x "$ref" ] && [ -f "$ref" ]; then
  old=$(realpath "$ref")
else
  git worktree add --detach "$work/src" "$ref" >/dev/null 2>&1
  cmake -S "$work/src" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DSPHDROP_TESTS=OFF \
    -DSPHDROP_BENCH=OFF >/dev/null
  cmake --build "$work/build" -j2 --target sphdrop >/dev/null
  old="$work/build/app/sphdrop"
fi
cmake --build "$build" -j2 --target sphdrop >/dev/null
export OMP_WAIT_POLICY=passive
new="$build/app/sphdrop"

# physics.energy_form is named (the default changed from symmetric to asymmetric after b6b9958;
# a later --set of a case wins)
common=(--set time.steps=200 --set output.frames=false --set output.energy_every=50
        --set output.snapshot_every=0 --set output.checkpoint_every=0 --quiet
        --set physics.energy_form=symmetric)
run() { "$@" >/dev/null 2>&1 || true; }
cases=(
  "2d-fixed-kdk      --set initial.lattice=[14,14] --set kernel.adke.k=1 --set kernel.adke.sensitivity=0"
  "2d-adke-kdk       --set initial.lattice=[14,14] --set kernel.adke.k=0.9 --set kernel.adke.sensitivity=0.6"
  "2d-fixed-midpoint --set initial.lattice=[14,14] --set kernel.adke.k=1 --set kernel.adke.sensitivity=0 --set time.integrator=midpoint"
  "2d-adke-midpoint  --set initial.lattice=[14,14] --set kernel.adke.k=0.9 --set kernel.adke.sensitivity=0.6 --set time.integrator=midpoint"
  "2d-adke-asym      --set initial.lattice=[14,14] --set kernel.adke.k=0.9 --set kernel.adke.sensitivity=0.6 --set physics.energy_form=asymmetric"
  "2d-adke-inverted  --set initial.lattice=[14,14] --set kernel.adke.k=0.9 --set kernel.adke.sensitivity=0.6 --set kernel.adke.sign=inverted"
  "3d-fixed-kdk      --set dimension=3 --set initial.lattice=[6,6,6] --set initial.spacing=0.85 --set fluid.dof=3 --set kernel.adke.k=1 --set kernel.adke.sensitivity=0"
  "3d-adke-kdk       --set dimension=3 --set initial.lattice=[6,6,6] --set initial.spacing=0.85 --set fluid.dof=3 --set kernel.adke.k=0.9 --set kernel.adke.sensitivity=0.6"
  "3d-fixed-midpoint --set dimension=3 --set initial.lattice=[6,6,6] --set initial.spacing=0.85 --set fluid.dof=3 --set kernel.adke.k=1 --set kernel.adke.sensitivity=0 --set time.integrator=midpoint"
  "3d-adke-midpoint  --set dimension=3 --set initial.lattice=[6,6,6] --set initial.spacing=0.85 --set fluid.dof=3 --set kernel.adke.k=0.9 --set kernel.adke.sensitivity=0.6 --set time.integrator=midpoint"
)
status=0
for entry in "${cases[@]}"; do
  read -r name args <<<"$entry"
  for threads in 1 2; do
    # shellcheck disable=SC2086
    run "$old" run - --out "$work/old-$name-$threads" "${common[@]}" $args "${extra[@]}" --threads "$threads"
    # shellcheck disable=SC2086
    run "$new" run - --out "$work/new-$name-$threads" "${common[@]}" $args "${extra[@]}" --threads "$threads"
    result=$(python3 bench/compare_states.py "$work/old-$name-$threads/checkpoint.bin" \
             "$work/new-$name-$threads/checkpoint.bin") || status=1
    printf '%-18s %d thread(s): %s\n' "$name" "$threads" "$result"
  done
done
exit $status
