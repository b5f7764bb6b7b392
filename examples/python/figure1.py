#!/usr/bin/env python3
"""The paper's figure 1 as one sweep on a sphdrop service: the four kernel settings of
examples/fig1-sweep.json run as the points of one sph-drop-sweep job; then the equivalent
radius R(t) of the four drops (from each point's energy.csv) is plotted with matplotlib and the
sweep's summary printed.

    build/app/sphdrop serve --data /tmp/sphdrop-data --workers 2 --threads-per-job 1 &
    python3 examples/python/figure1.py --url http://127.0.0.1:8080 --out figure1-radius.png

--steps N shortens every run (a quick look; the paper's runs have 130,000 steps, t = 650).
Uses the client from clients/python (installed, or straight from the source tree).
"""

import argparse
import json
import pathlib
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "clients" / "python"))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from sphdrop_client import Client  # noqa: E402


def caption(config):
    k = config["kernel"]
    return "D = %g, k = %g, \u03b5 = %g" % (k["dilation"], k["adke"]["k"], k["adke"]["sensitivity"])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--url", default="http://127.0.0.1:8080")
    parser.add_argument("--token", default=None, help="a bearer token of the service's --token-file")
    parser.add_argument("--steps", type=int, default=None, help="time steps per run (default: the preset's)")
    parser.add_argument("--out", default="figure1-radius.png", help="the R(t) plot (PNG)")
    parser.add_argument("--poll", type=float, default=2.0, help="seconds between status polls")
    args = parser.parse_args()

    sweep_doc = json.loads((HERE.parent / "fig1-sweep.json").read_text())
    base = sweep_doc["base"]
    if args.steps:
        base["time"]["steps"] = args.steps
        for key in ("energy_every", "frame_every", "snapshot_every", "checkpoint_every"):
            base["output"][key] = max(1, min(base["output"][key], args.steps // 10 or 1))

    t0 = time.monotonic()
    client = Client(args.url, token=args.token)
    sweep = client.sweep(base, points=sweep_doc["points"], tags={"figure": "1"})
    print("sweep %s: %d points" % (sweep.id, sweep.info["sweep"]["points"]), flush=True)

    def show(status):
        print("  %3d%%  %s" % (status["progress"], status.get("message", "")), flush=True)

    final = sweep.wait(progress=show, poll=args.poll)
    print("sweep %s: %s; %.0f s from submission to results (%.0f s of run time in all)"
          % (sweep.id, final["message"], time.monotonic() - t0, final.get("wall_seconds", 0)))

    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
    for child in sweep.children():
        info = child.refresh()
        run = json.loads(child.text("run.json"))
        energy = child.energy()
        ax.plot(energy["time"], energy["radius"], label=caption(run["config"]))
        print("  %s %-26s R(t_end) = %.3f  (%d steps, %s)" % (child.id, caption(run["config"]),
              energy["radius"].iloc[-1], info["sim"]["total_steps"], info["status"]))
    ax.set_xlabel("t")
    ax.set_ylabel("equivalent radius R = sqrt(2 <r\u00b2>)")
    ax.set_title("Figure 1: drop formation, four kernel settings")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out)
    print("R(t) plot: %s" % args.out)

    summary = sweep.summary()
    columns = [c for c in ("point", "kernel.dilation", "kernel.adke.k", "kernel.adke.sensitivity", "status",
                           "radius", "aspect_ratio", "surface_rings", "surface_tension_virial") if c in summary]
    print(summary[columns].to_string(index=False))
    sweep.download("sheet.png", to=pathlib.Path(args.out).with_name(pathlib.Path(args.out).stem + "-sheet.png"))
    print("sheet: %s" % pathlib.Path(args.out).with_name(pathlib.Path(args.out).stem + "-sheet.png"))


if __name__ == "__main__":
    main()
