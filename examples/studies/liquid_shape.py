#!/usr/bin/env python3
"""The n = 2 deformation D = (I_yy - I_xx)/(I_yy + I_xx) of a run's snapshots, of all particles and
of the liquid alone (density above half the median density of the particles denser than 0.5).
Hot drops evaporate: particles that leave keep moving outwards, and their growing moments of
inertia dominate energy.csv's D(t), which counts every particle. Prints one row per snapshot.

    examples/studies/liquid_shape.py RUN_DIR [RUN_DIR ...] [--every K] [--plot FIGURE.png]
"""
import argparse
import glob
import os
import re

import numpy as np


def read_vtp(path):
    text = open(path).read()

    def array(name):
        m = re.search(r'Name="%s"[^>]*>(.*?)</DataArray>' % name, text, re.S)
        return np.array(m.group(1).split(), dtype=float)

    time = float(re.search(r'Name="TIME"[^>]*>(.*?)</DataArray>', text, re.S).group(1))
    points = re.search(r"<Points>.*?<DataArray[^>]*>(.*?)</DataArray>", text, re.S).group(1)
    x = np.array(points.split(), dtype=float).reshape(-1, 3)
    return time, array("density"), x


def deformation(x):
    d = x - x.mean(axis=0)
    ixx, iyy = (d[:, 0] ** 2).sum(), (d[:, 1] ** 2).sum()
    return (iyy - ixx) / (iyy + ixx)


def liquid(rho):
    dense = rho[rho > 0.5]
    return rho > 0.5 * np.median(dense) if dense.size else np.ones_like(rho, dtype=bool)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--every", type=int, default=1, help="every K-th snapshot")
    ap.add_argument("--plot", help="also draw D(t), all particles (dashed) and liquid (solid)")
    args = ap.parse_args()
    print("run,time,particles,liquid,D_all,D_liquid")
    series = {}
    for run in args.runs:
        name = os.path.basename(run.rstrip("/"))
        files = sorted(glob.glob(os.path.join(run, "particles", "particles_*.vtp")))[:: args.every]
        rows = series.setdefault(name, [])
        for path in files:
            t, rho, x = read_vtp(path)
            keep = liquid(rho)
            rows.append((t, deformation(x), deformation(x[keep])))
            print(f"{name},{t:.3f},{len(rho)},{int(keep.sum())},{rows[-1][1]:.5f},{rows[-1][2]:.5f}")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(8, 4.5))
        for k, (name, rows) in enumerate(series.items()):
            t, d_all, d_liq = (np.array(c) for c in zip(*rows)) if rows else ([], [], [])
            colour = f"C{k}"
            ax.plot(t, d_liq, "-", color=colour, label=f"{name}: liquid")
            ax.plot(t, d_all, "--", color=colour, label=f"{name}: all particles")
        ax.axhline(0, color="grey", lw=0.5)
        ax.set_xlabel("t")
        ax.set_ylabel("D = (I_yy - I_xx)/(I_yy + I_xx)")
        ax.set_title("n = 2 deformation of the snapshots: the liquid alone and every particle")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=100)


if __name__ == "__main__":
    main()
