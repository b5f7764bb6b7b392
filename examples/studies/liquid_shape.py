#!/usr/bin/env python3
"""The n = 2 deformation D = (I_yy - I_xx)/(I_yy + I_xx) of a run's snapshots, of every particle
and of the liquid alone, as `sphdrop analyze` measures them (the liquid: core/diagnostics.h).
Hot drops evaporate: particles that leave keep moving outwards, and their growing moments of
inertia dominate every particle's D(t). Runs written since energy.csv has the liquid's columns
have both in energy.csv; for older runs this re-reads the snapshots. Prints one row per snapshot.

    examples/studies/liquid_shape.py RUN_DIR [RUN_DIR ...] [--bin SPHDROP] [--plot FIGURE.png]
"""
import argparse
import json
import os
import subprocess


def series(run, sphdrop):
    """{time, deformation, deformation_liquid, ...} of every snapshot of the run."""
    subprocess.run([sphdrop, "analyze", run, "--window", "0:", "--quiet"], check=True)
    with open(os.path.join(run, "analysis.json")) as f:
        return json.load(f)["window"]["series"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--bin", default="build/app/sphdrop", help="the sphdrop binary")
    ap.add_argument("--plot", help="also draw D(t), all particles (dashed) and liquid (solid)")
    args = ap.parse_args()
    print("run,time,D_all,D_liquid")
    curves = {}
    for run in args.runs:
        name = os.path.basename(run.rstrip("/"))
        s = curves[name] = series(run, args.bin)
        for t, d_all, d_liq in zip(s["time"], s["deformation"], s["deformation_liquid"]):
            print(f"{name},{t:.3f},{d_all:.5f},{d_liq:.5f}")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(8, 4.5))
        for k, (name, s) in enumerate(curves.items()):
            ax.plot(s["time"], s["deformation_liquid"], "-", color=f"C{k}", label=f"{name}: liquid")
            ax.plot(s["time"], s["deformation"], "--", color=f"C{k}", label=f"{name}: all particles")
        ax.axhline(0, color="grey", lw=0.5)
        ax.set_xlabel("t")
        ax.set_ylabel("D = (I_yy - I_xx)/(I_yy + I_xx)")
        ax.set_title("n = 2 deformation of the snapshots: the liquid alone and every particle")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=100)


if __name__ == "__main__":
    main()
