#!/usr/bin/python3
"""Validation studies of sphdrop against the linear theory of drops (docs/validation.md,
docs/theory.md): one command runs a study's simulations with `sphdrop run`, measures each with
`sphdrop analyze`, fits and compares with theory, and writes

    OUT/STUDY/results.json   every number of the study, with its uncertainty and the run costs
    OUT/STUDY/table.md       the study's table (measured against theory)
    OUT/STUDY/figure.png     the study's figure
    OUT/runs/NAME/           each simulation (shared between studies: a run of the same name
                             is the same run, e.g. the equilibrated drop), NAME.log its output

STUDY is the SPEC file's name without .json.

usage: examples/studies/study.py SPEC.json [SPEC.json ...] --out OUT [--jobs N] [--threads N]
                                 [--analysis-only]

A SPEC.json names the study (`"study"`: capillary, damping, laplace, timestep, convergence,
drop3d, survey, structure), the runs it reads (keys named by each study function below) and its
runs, in order:

    "runs": {"NAME": {"config": "examples/....json",      a run configuration (repo-relative)
                      "from": "OTHER",                    optional: start from OTHER's checkpoint
                      "set": {"key.path": value, ...},    --set overrides
                      "threads": 2,                       optional: OpenMP threads of this run
                      "analyze": ["--window", "400:"]}}   optional sphdrop analyze options

Runs that already finished in OUT/runs (successfully, or with a numerical failure, which a
rerun repeats) are not run again; one that was interrupted (killed, the machine stopped)
continues from its last checkpoint (`sphdrop run --resume`; set `output.checkpoint_every` to
bound what is lost); a run whose definition differs from the one that made it is refused
(rename it in the spec). Needs python3-numpy, -pandas and -matplotlib (Debian:
scripts/install-deps.sh --studies), the system /usr/bin/python3.
"""
import argparse
import concurrent.futures
import json
import math
import os
import re
import subprocess
import sys
import time

import numpy as np

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


# ---- running ------------------------------------------------------------------------------

def completed(run_dir):
    """Finished for good: successful, or failed numerically (deterministic: a rerun fails alike)."""
    try:
        with open(os.path.join(run_dir, "run.json")) as f:
            r = json.load(f)
    except (OSError, ValueError):
        return False
    return r.get("status") == "successful" or (
        r.get("status") == "failed" and r.get("failure", {}).get("kind") == "numerical")


def successful(run_dir):
    try:
        with open(os.path.join(run_dir, "run.json")) as f:
            return json.load(f).get("status") == "successful"
    except (OSError, ValueError):
        return False


def run_command(binary, out, name, run, threads):
    cmd = [binary, "run", os.path.join(REPO, run["config"]), "--out", os.path.join(out, name),
           "--threads", str(run.get("threads", threads)), "--quiet", "--resume"]
    sets = dict(run.get("set", {}))
    if "from" in run:
        sets["initial.from_checkpoint"] = os.path.join(out, run["from"], "checkpoint.bin")
    for key, value in sets.items():
        cmd += ["--set", f"{key}={json.dumps(value)}"]
    return cmd


def execute(binary, out, runs, jobs, threads):
    """Runs every run whose dependencies are done, `jobs` at a time."""
    pending = {n: r for n, r in runs.items() if not completed(os.path.join(out, n))}
    for n in runs:
        if n not in pending:
            print(f"study: {n}: already done")
    failed = set()
    running = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        while pending or running:
            for name in list(pending):
                if len(running) >= jobs:
                    break
                dep = pending[name].get("from")
                if dep in failed:
                    print(f"study: {name}: skipped, {dep} failed")
                    failed.add(name)
                    del pending[name]
                elif dep is None or successful(os.path.join(out, dep)):
                    cmd = run_command(binary, out, name, pending.pop(name), threads)
                    log = os.path.join(out, name + ".log")
                    print(f"study: {name}: started")
                    running[pool.submit(run_logged, cmd, log)] = name
            if not running:
                for name in pending:  # waiting for a run that is neither pending nor done
                    print(f"study: {name}: skipped, {pending[name].get('from')} did not complete")
                    failed.add(name)
                break
            done, _ = concurrent.futures.wait(running, return_when=concurrent.futures.FIRST_COMPLETED)
            for fut in done:
                name = running.pop(fut)
                rc, last = fut.result()
                print(f"study: {name}: {'done' if rc == 0 else 'FAILED'}: {last}")
                if rc != 0:
                    failed.add(name)
    return failed


def run_logged(cmd, log):
    with open(log, "w") as f:
        try:
            rc = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT)
        except OSError as e:  # e.g. the binary is being rebuilt: the run failed to start
            f.write(f"study: cannot start {cmd[0]}: {e}\n")
            rc = 127
    with open(log) as f:
        lines = [l.strip() for l in f if l.strip()]
    return rc, lines[-1] if lines else ""


def analyze(binary, out, name, run, again=False):
    """sphdrop analyze on a run, unless its analysis.json is newer than the run and was made
    with the same options (recorded in NAME.analyze.json)."""
    run_dir = os.path.join(out, name)
    if not completed(run_dir) or not os.path.exists(os.path.join(run_dir, "energy.csv")):
        return None  # not run (yet), or failed before its first row
    options = run.get("analyze", [])
    stamp = os.path.join(out, name + ".analyze.json")
    result = os.path.join(run_dir, "analysis.json")
    fresh = (not again and os.path.exists(stamp) and os.path.exists(result)
             and os.path.getmtime(result) >= os.path.getmtime(os.path.join(run_dir, "run.json")))
    if fresh:
        with open(stamp) as f:
            fresh = json.load(f) == options
    if not fresh:
        subprocess.check_call([binary, "analyze", run_dir, "--quiet"] + options)
        with open(stamp, "w") as f:
            json.dump(options, f)
    with open(result) as f:
        a = json.load(f)
    with open(os.path.join(run_dir, "run.json")) as f:
        r = json.load(f)
    a["run_status"] = r.get("status")
    a["failure"] = r.get("failure")
    a["wall_seconds"] = r.get("summary", {}).get("wall_seconds")
    a["config"] = r.get("config")
    return a


def energy(out, name):
    """energy.csv of a run; its `deformation` is the liquid's where the run wrote that column
    (the D(t) sphdrop analyze fits), every particle's in `deformation_all`."""
    import pandas
    e = pandas.read_csv(os.path.join(out, name, "energy.csv"))
    e["deformation_all"] = e["deformation"]
    if "deformation_liquid" in e.columns:
        e["deformation"] = e["deformation_liquid"]
    return e


# ---- shared pieces ------------------------------------------------------------------------

def pm(value, error, digits=3):
    """'value ± error' with `digits` significant digits of the error."""
    if error is None or not np.isfinite(error) or error <= 0:
        return f"{value:.4g}"
    places = max(0, digits - 1 - int(math.floor(math.log10(error))))
    return f"{value:.{places}f} ± {error:.{places}f}"


def avg(a, key):
    """(mean, error) of a window average in an analysis."""
    w = a["window"][key]
    return w["mean"], w["error"]


def fit(a, envelope="exponential"):
    return a["history"]["deformation"]["fit"][envelope]


def weighted_line(x, y, sigma):
    """y = c0 + c1 x by weighted least squares: (c0, c1, err0, err1, chi2/dof)."""
    x, y, w = np.asarray(x, float), np.asarray(y, float), 1 / np.asarray(sigma, float) ** 2
    A = np.vstack([np.ones_like(x), x]).T
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    c = cov @ (A.T @ (w * y))
    chi2 = float(np.sum(w * (y - A @ c) ** 2))
    dof = max(len(x) - 2, 1)
    return c[0], c[1], math.sqrt(cov[0, 0]), math.sqrt(cov[1, 1]), chi2 / dof


def capillary_omega(dim, sigma, rho, R, n=2):
    k = n * (n * n - 1) if dim == 2 else n * (n - 1) * (n + 2)
    return math.sqrt(k * sigma / (rho * R ** 3))


def viscous_gamma(dim, nu, R, n=2):
    k = 2 * n * (n - 1) if dim == 2 else (n - 1) * (2 * n + 1)
    return k * nu / R ** 2


def theory_period(dim, a_drop):
    """n = 2 capillary period and its error from a drop's window sigma, rho, R."""
    s, se = avg(a_drop, "sigma_virial")
    rho, rhoe = avg(a_drop, "rho_core")
    R, Re = avg(a_drop, "radius")
    w = capillary_omega(dim, s, rho, R)
    rel = math.sqrt((0.5 * se / s) ** 2 + (0.5 * rhoe / rho) ** 2 + (1.5 * Re / R) ** 2)
    return 2 * math.pi / w, 2 * math.pi / w * rel


def plot_fits(ax, runs, name, a, label):
    e = energy(runs, name)
    ax.plot(e.time, e.deformation, lw=1.2, label=label)
    for env, style in (("exponential", "--"), ("linear", ":")):
        f = fit(a, env)
        if not f["ok"]:
            continue
        t = np.linspace(f["from"], f["to"], 800)
        s = t - f["from"]
        envelope = np.exp(-f["damping"] * s) if env == "exponential" else 1 - f["damping"] * s
        ax.plot(t, f["offset"] + f["amplitude"] * envelope * np.cos(f["omega"] * s + f["phase"]),
                "k" + style, lw=0.8)


def table(headers, rows):
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


# ---- studies -------------------------------------------------------------------------------

def study_capillary(spec, runs, out, res, plt):
    """Small-amplitude n = 2 oscillations against omega^2 = n (n^2 - 1) sigma / (rho R^3), and the
    spread of the period over releases from different microstates of the same drop."""
    drop = res[spec["drop"]]
    dim = drop["config"]["dimension"]
    T_th, T_th_err = theory_period(dim, drop)
    s, se = avg(drop, "sigma_virial")
    rho, R = avg(drop, "rho_core")[0], avg(drop, "radius")[0]
    rows, results = [], {}
    fig, axes = plt.subplots(2, 1, figsize=(9, 7.5))
    names = list(dict.fromkeys(spec["oscillations"] + spec.get("ensemble", [])))
    for name in names:
        a = res.get(name)
        if a is None:
            continue
        # theory from the drop the release started from, where the spec names it
        own = res.get(spec.get("from", {}).get(name) or "")
        if own is not None and "window" in own:
            T_th_r, T_th_err_r = theory_period(dim, own)
            rho_r, R_r = avg(own, "rho_core")[0], avg(own, "radius")[0]
        else:
            T_th_r, T_th_err_r, rho_r, R_r = T_th, T_th_err, rho, R
        ex, li = fit(a, "exponential"), fit(a, "linear")
        ext = a["history"]["deformation"]["extrema"]
        eta = a["config"]["fluid"]["shear_viscosity"]
        D0 = float(energy(runs, name).deformation[0])
        fitted = ex["ok"] and ex["period"] > 0  # a release that does not oscillate has no period
        ratio = T_th_r / ex["period"] if fitted else float("nan")
        r = {"aspect_ratio_start": a["config"]["initial"]["aspect_ratio"],
             "period": ex["period"], "period_error": ex["period_error"],
             "gamma": ex["damping"], "gamma_error": ex["damping_error"], "fit_ok": ex["ok"],
             "gamma_viscous_theory": viscous_gamma(dim, eta / rho_r, R_r),
             "period_theory": [T_th_r, T_th_err_r],
             "omega_over_theory": ratio,
             "omega_over_theory_error": ratio * math.hypot(ex["period_error"] / ex["period"], T_th_err_r / T_th_r)
             if fitted else float("nan"),
             "sigma_from_frequency": ex["omega"] ** 2 * rho_r * R_r ** 3 / (6 if dim == 2 else 8)
             if fitted else float("nan"),
             "rms_exponential": ex["rms_residual"], "rms_linear": li["rms_residual"],
             "first_extremum": ext[0] if ext else None,
             "first_half_period_amplitude_ratio": abs(ext[0]["deformation"] / D0) if ext else None,
             "period_from_extrema": 2 * (ext[1]["time"] - ext[0]["time"]) if len(ext) > 1 else None,
             "sigma_window_of_run": avg(a, "sigma_virial") if "window" in a else None}
        results[name] = r
        rows.append([name, r["aspect_ratio_start"],
                     f"{ext[0]['time']:.1f}: {ext[0]['aspect_ratio']:.3f} / {ext[0].get('aspect_ratio_extent', float('nan')):.3f}" if ext else "-",
                     f"{r['first_half_period_amplitude_ratio']:.2f}" if ext else "-",
                     pm(ex["period"], ex["period_error"]) if fitted else "fit failed",
                     f"{r['period_from_extrema']:.1f}" if r["period_from_extrema"] else "-",
                     pm(ratio, r["omega_over_theory_error"]) if fitted else "-",
                     pm(ex["damping"], ex["damping_error"]) if fitted else "-",
                     f"{ex['rms_residual']:.1e} / {li['rms_residual']:.1e}"])
        if name in spec["oscillations"]:
            plot_fits(axes[0], runs, name, a, f"{name} (a/b = {r['aspect_ratio_start']})")
        else:
            e = energy(runs, name)
            axes[0].plot(e.time, e.deformation, lw=0.7, alpha=0.7, label=name)
    summary = {"sigma": [s, se], "rho": rho, "radius": R, "period_theory": [T_th, T_th_err]}
    ens = [results[n] for n in spec.get("ensemble", []) if n in results]
    if len(ens) >= 2:
        P = np.array([e["period"] for e in ens])
        G = np.array([e["gamma"] for e in ens])
        summary["ensemble"] = {"runs": len(ens), "period_mean": float(P.mean()),
                               "period_sd": float(P.std(ddof=1)),
                               "period_error_of_mean": float(P.std(ddof=1) / math.sqrt(len(P))),
                               "gamma_mean": float(G.mean()), "gamma_sd": float(G.std(ddof=1)),
                               "omega_over_theory": T_th / float(P.mean())}
    axes[0].set_xlabel("t")
    axes[0].set_ylabel("D = (I_yy - I_xx)/(I_yy + I_xx)")
    axes[0].set_title("n = 2 oscillations (black: fits, dashed exponential, dotted linear envelope)")
    axes[0].legend(fontsize=7)
    ser = drop["window"]["series"]
    axes[1].plot(ser["time"], ser["sigma_virial"], ".", ms=3, label="virial")
    axes[1].plot(ser["time"], ser["sigma_eos"], ".", ms=3, label="EOS")
    axes[1].axhline(s, color="k", lw=0.8)
    axes[1].axhspan(s - se, s + se, color="k", alpha=0.15)
    axes[1].set_xlabel("t (equilibrated drop)")
    axes[1].set_ylabel("σ = P_core R / (d − 1)")
    axes[1].set_title(f"surface tension of the drop: {pm(s, se)} (window mean, blocking error)")
    axes[1].legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "figure.png"), dpi=90)
    md = table(["run", "a/b start", "1st extremum t: a/b (inertia / extent)", "|D₁/D₀|",
                "period (fit)", "2 × (t₂ − t₁)", "ω/ω_theory", "γ (fit)", "rms exp / lin"], rows)
    md += (f"\nTheory: period {pm(T_th, T_th_err)} from σ (Laplace, pair virial) = {pm(s, se)} over "
           f"t = {drop['window']['from']:.0f}–{drop['window']['to']:.0f} of `{spec['drop']}`, "
           f"ρ = {rho:.4f}, R = {R:.3f}; viscous damping " +
           ", ".join(f"{viscous_gamma(dim, eta / rho, R):.1e} at η = {eta:g}" for eta in sorted(
               {res[n]["config"]["fluid"]["shear_viscosity"] for n in names if n in res})) +
           f" ({'4ν/R²' if dim == 2 else '5ν/R²'}).\n")
    if spec.get("from"):
        md += "Each release's ω/ω_theory is against the drop it started from.\n"
    if "ensemble" in summary:
        e = summary["ensemble"]
        md += (f"\nEnsemble of {e['runs']} releases from a/b = 1.2 at different microstates: period "
               f"{e['period_mean']:.1f}, sd {e['period_sd']:.1f} (mean ± {e['period_error_of_mean']:.1f}); "
               f"ω/ω_theory = {e['omega_over_theory']:.3f}; γ {e['gamma_mean']:.4f}, sd {e['gamma_sd']:.4f}.\n")
    summary["runs"] = results
    return summary, md


def first_extremum(runs, name, a):
    """(t1, D1/D0, gamma1 = -ln|D1/D0| / t1) of a release, or None."""
    ext = a["history"]["deformation"]["extrema"]
    if not ext:
        return None
    D0 = float(energy(runs, name).deformation[0])
    r = ext[0]["deformation"] / D0
    return ext[0]["time"], r, -math.log(abs(r)) / ext[0]["time"]


def study_damping(spec, runs, out, res, plt):
    """gamma(eta) per kernel setting: slope against the viscous theory, intercept = floor.
    Two measures of the damping: the exponential fit of D(t) over the run, and the amplitude
    kept at the first extremum, gamma_1 = -ln|D1/D0| / t1 (half a period)."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    rows, results = [], {}
    slope_th = None
    for label, group in spec["kernels"].items():
        drop = res.get(group["drop"])
        if drop is None:
            continue
        dim = drop["config"]["dimension"]
        rho, R = avg(drop, "rho_core")[0], avg(drop, "radius")[0]
        slope_th = viscous_gamma(dim, 1 / rho, R)
        pts = []
        for name in group["runs"]:
            a = res.get(name)
            if a is None:
                continue
            f1 = first_extremum(runs, name, a)
            f = fit(a) if "fit" in a["history"]["deformation"] else None
            pts.append({"run": name, "eta": a["config"]["fluid"]["shear_viscosity"],
                        "gamma_fit": f["damping"] if f and f["ok"] else None,
                        "gamma_fit_error": max(f["damping_error"], 1e-6) if f and f["ok"] else None,
                        "period_fit": f["period"] if f and f["ok"] else None,
                        "t1": f1[0] if f1 else None, "D1_over_D0": f1[1] if f1 else None,
                        "gamma1": f1[2] if f1 else None,
                        "gamma_over_omega": (f["damping"] / f["omega"]) if f and f["ok"] else None})
        if not pts:
            continue
        r = {"points": pts, "rho": rho, "radius": R, "slope_theory": slope_th}
        color = None
        ok = [p for p in pts if p["gamma_fit"] is not None]
        if len(ok) >= 2:
            c0, c1, e0, e1, chi2 = weighted_line([p["eta"] for p in ok], [p["gamma_fit"] for p in ok],
                                                 [p["gamma_fit_error"] for p in ok])
            r["fit_line"] = {"intercept": c0, "intercept_error": e0, "slope": c1, "slope_error": e1,
                             "chi2_per_dof": chi2}
            line = axes[0].errorbar([p["eta"] for p in ok], [p["gamma_fit"] for p in ok],
                                    yerr=[p["gamma_fit_error"] for p in ok], fmt="o", capsize=3, label=label)
            color = line[0].get_color()
            xs = np.linspace(0, max(p["eta"] for p in ok) * 1.05, 50)
            axes[0].plot(xs, c0 + c1 * xs, "-", color=color, lw=0.8)
        h1 = [p for p in pts if p["gamma1"] is not None]
        if len(h1) >= 2:
            c1_, s1_ = np.polyfit([p["eta"] for p in h1], [p["gamma1"] for p in h1], 1, cov=True) if len(h1) > 2 else (np.polyfit([p["eta"] for p in h1], [p["gamma1"] for p in h1], 1), np.zeros((2, 2)))
            r["half_period_line"] = {"slope": float(c1_[0]), "slope_error": float(math.sqrt(max(s1_[0, 0], 0))),
                                     "intercept": float(c1_[1]), "intercept_error": float(math.sqrt(max(s1_[1, 1], 0)))}
            axes[1].plot([p["eta"] for p in h1], [p["gamma1"] for p in h1], "o-", color=color, label=label)
        results[label] = r
        fl, hl = r.get("fit_line"), r.get("half_period_line")
        rows.append([label,
                     pm(fl["slope"], fl["slope_error"]) if fl else "-",
                     pm(fl["slope"] / slope_th, fl["slope_error"] / slope_th) if fl else "-",
                     pm(fl["intercept"], fl["intercept_error"]) if fl else "-",
                     f"{fl['chi2_per_dof']:.1f}" if fl else "-",
                     pm(hl["slope"], hl["slope_error"]) if hl else "-",
                     pm(hl["intercept"], hl["intercept_error"]) if hl else "-",
                     ", ".join(f"{p['gamma_fit']:.4f}" if p["gamma_fit"] is not None else "-" for p in pts),
                     ", ".join(f"{p['t1']:.1f}" if p["t1"] else "-" for p in pts)])
    if slope_th:
        for ax in axes:
            xs = np.linspace(0, 4.2, 50)
            ax.plot(xs, slope_th * xs, "k--", lw=1, label="viscous theory 4ν/R² (n = 2)")
    axes[0].set_title("exponential fit of D(t), t = 0–150")
    axes[1].set_title("first half-period: γ₁ = −ln|D₁/D₀| / t₁")
    for ax in axes:
        ax.set_xlabel("shear viscosity η")
        ax.set_ylabel("amplitude damping rate")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "figure.png"), dpi=90)
    md = table(["kernel", "slope dγ/dη (fit)", "slope / theory 4/(ρR²)", "intercept (floor)", "χ²/dof",
                "slope dγ₁/dη", "intercept γ₁", "γ (fit) at η = 0.25, 0.5, 1, 2, 4",
                "t₁ at each η"], rows)
    if slope_th:
        md += f"\nTheory: dγ/dη = 4/(ρR²) = {slope_th:.5f} (weak damping, 2-D, n = 2).\n"
    return results, md


def study_laplace(spec, runs, out, res, plt):
    """P_core against 1/R for drops of several sizes: P R = sigma constant?"""
    dim = None
    Rs, Ps, Pe, Rerr, rows = [], [], [], [], []
    failed = []
    for name in spec["drops"]:
        a = res.get(name)
        if a is None or "window" not in a:  # not run, or failed before its window
            reason = (a or {}).get("failure") or {}
            failed.append(f"`{name}`: {reason.get('reason', 'not run')}")
            continue
        dim = a["config"]["dimension"]
        P, Perr = avg(a, "pressure_virial")
        R, Re = avg(a, "radius")
        s, se = avg(a, "sigma_virial")
        Rs.append(R), Ps.append(P), Pe.append(Perr), Rerr.append(Re)
        T_core = pm(*avg(a, "T_core"), digits=2) if "T_core" in a["window"] else "-"
        rows.append([name, a["final_state"]["particles"] if "final_state" in a else "-",
                     f"{R:.3f}", T_core, pm(P, Perr), pm(s / (1 if dim == 2 else 1), se),
                     pm(*avg(a, "sigma_eos")), f"{a['wall_seconds']:.0f}"])
    if len(Rs) < 2:
        md = table(["run", "N", "R", "T_core", "P_core", "σ = P R/(d−1) (virial)", "σ (EOS)", "run s"], rows)
        return {"radius": Rs, "pressure": Ps, "failed": failed}, md + "".join(
            f"\nFailed: {f}.\n" for f in failed)
    c0, c1, e0, e1, chi2 = weighted_line([1 / R for R in Rs], Ps, Pe)
    sigma_inf = c1 / (dim - 1)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    axes[0].errorbar([1 / R for R in Rs], Ps, yerr=Pe, fmt="o", capsize=3)
    xs = np.linspace(0, 1.1 / min(Rs), 50)
    axes[0].plot(xs, c0 + c1 * xs, "k-", lw=0.8,
                 label=f"P = {c0:.4f} + {c1:.3f}/R")
    axes[0].set_xlabel("1/R")
    axes[0].set_ylabel("P_core (pair virial)")
    axes[0].legend()
    axes[1].errorbar(Rs, [P * R / (dim - 1) for P, R in zip(Ps, Rs)],
                     yerr=[e * R / (dim - 1) for e, R in zip(Pe, Rs)], fmt="o", capsize=3)
    axes[1].set_xlabel("R")
    axes[1].set_ylabel("σ = P R / (d − 1)")
    fig.suptitle(f"Laplace law ({dim}-D)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "figure.png"), dpi=90)
    md = table(["run", "N", "R", "T_core", "P_core", "σ = P R/(d−1) (virial)", "σ (EOS)", "run s"], rows)
    md += (f"\nLinear fit P = P₀ + (d−1)σ∞/R: P₀ = {pm(c0, e0)}, σ∞ = {pm(sigma_inf, e1 / (dim - 1))}, "
           f"χ²/dof = {chi2:.1f}.\n") + "".join(f"\nFailed: {f}.\n" for f in failed)
    return {"radius": Rs, "pressure": Ps, "pressure_error": Pe, "P0": [c0, e0],
            "sigma_inf": [sigma_inf, e1 / (dim - 1)], "chi2_per_dof": chi2, "failed": failed}, md


def study_timestep(spec, runs, out, res, plt):
    """The same released state at dt, dt/2, dt/4: D(t) differences and the first extremum (half
    the period, and the amplitude kept) converge at the integrator's order."""
    rows, data = [], []
    fig, axes = plt.subplots(2, 1, figsize=(9, 7))
    for name in spec["runs_by_dt"]:
        a = res[name]
        dt = a["config"]["time"]["dt"]
        ext = a["history"]["deformation"]["extrema"]
        e = energy(runs, name)
        D0 = float(e.deformation[0])
        t1, D1 = (ext[0]["time"], ext[0]["deformation"]) if ext else (float("nan"), float("nan"))
        data.append({"dt": dt, "t1": t1, "ratio1": D1 / D0, "name": name, "wall": a["wall_seconds"]})
        axes[0].plot(e.time, e.deformation, lw=1, label=f"dt = {dt}")
    data.sort(key=lambda d: -d["dt"])
    result = {"dt": [d["dt"] for d in data], "first_extremum_time": [d["t1"] for d in data],
              "first_extremum_amplitude_ratio": [d["ratio1"] for d in data]}
    for key in ("t1", "ratio1"):
        if len(data) >= 3:
            d1, d2 = data[0][key] - data[1][key], data[1][key] - data[2][key]
            result[key + "_differences"] = [d1, d2]
            result[key + "_observed_order"] = math.log2(abs(d1 / d2)) if d1 and d2 else None
    # D(t) differences against the finest run on its sample times; an error C dt^p gives
    # (D_dt - D_dt/4) : (D_dt/2 - D_dt/4) = 2^p + 1
    fine = energy(runs, data[-1]["name"])
    diffs = []
    for d in data[:-1]:
        e = energy(runs, d["name"])
        diff = np.interp(fine.time, e.time, e.deformation) - fine.deformation
        diffs.append(diff)
        axes[1].semilogy(fine.time, np.abs(diff) + 1e-14, lw=0.8,
                         label=f"|D(dt = {d['dt']}) − D(dt = {data[-1]['dt']})|")
    windows = {}
    if len(diffs) >= 2:
        for t_end in spec.get("windows", [20, 40, 60]):
            m = fine.time <= t_end + 1e-9
            r = float(np.sqrt(np.mean(diffs[0][m] ** 2) / np.mean(diffs[1][m] ** 2)))
            windows[str(t_end)] = {"ratio": r, "observed_order": math.log2(r - 1) if r > 1 else None}
    result["rms_difference_ratio_by_window"] = windows
    for d in data:
        rows.append([d["dt"], f"{d['t1']:.4f}", f"{d['ratio1']:.5f}", f"{d['wall']:.0f}"])
    axes[0].legend()
    axes[0].set_ylabel("D")
    axes[1].legend()
    axes[1].set_xlabel("t")
    axes[1].set_ylabel("difference to the finest dt")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "figure.png"), dpi=90)
    md = table(["dt", "first extremum t₁ (half-period)", "D₁/D₀", "run s"], rows)
    if "t1_differences" in result:
        order = lambda v: f"{v:.2f}" if v is not None else "-"
        md += (f"\nSuccessive differences: t₁ {result['t1_differences'][0]:.3g}, "
               f"{result['t1_differences'][1]:.3g} (observed order {order(result['t1_observed_order'])}); "
               f"D₁/D₀ {result['ratio1_differences'][0]:.3g}, {result['ratio1_differences'][1]:.3g} "
               f"(order {order(result['ratio1_observed_order'])}).\n")
    for t_end, w in windows.items():
        md += (f"\nrms (D_dt − D_dt/4) : (D_dt/2 − D_dt/4) over t = 0–{t_end}: {w['ratio']:.2f} "
               f"(order {w['observed_order']:.2f}; second order gives 5, first 3).\n")
    return result, md


def study_convergence(spec, runs, out, res, plt):
    """sigma, R and the first half-period at fixed physics as the resolution increases."""
    rows, pts = [], []
    for level in spec["levels"]:
        drop, osc = res.get(level["drop"]), res.get(level.get("oscillation"))
        if drop is None:
            continue
        s, se = avg(drop, "sigma_virial")
        R, Re = avg(drop, "radius")
        rho = avg(drop, "rho_core")[0]
        f1 = first_extremum(runs, level["oscillation"], osc) if osc else None
        half_th = math.pi / capillary_omega(2, s, rho, R)
        p = {"spacing": level["spacing"], "particles": drop["final_state"]["particles"],
             "sigma": [s, se], "sigma_eos": list(avg(drop, "sigma_eos")), "radius": [R, Re],
             "rho": rho, "T": avg(drop, "T_core")[0], "half_period_theory": half_th,
             "t1": f1[0] if f1 else None, "D1_over_D0": f1[1] if f1 else None,
             "wall_seconds": [drop["wall_seconds"], osc["wall_seconds"] if osc else None]}
        pts.append(p)
        rows.append([level["spacing"], p["particles"], pm(s, se), pm(*p["sigma_eos"]), f"{R:.3f}",
                     f"{rho:.4f}", f"{p['T']:.4f}",
                     f"{p['t1']:.2f}" if p["t1"] else "-", f"{half_th:.2f}",
                     f"{p['D1_over_D0']:.3f}" if p["t1"] else "-",
                     " + ".join(f"{w:.0f}" for w in p["wall_seconds"] if w)])
    result = {"levels": pts}
    if len(pts) >= 3:  # observed order from the three finest levels (spacing ratios need not be 2)
        for key in ("sigma", "t1"):
            v = [p[key][0] if isinstance(p[key], list) else p[key] for p in pts[-3:]]
            if None in v:
                continue
            h = [p["spacing"] for p in pts[-3:]]
            # fit v = v_inf + C h^q through the three points (solve for q by bisection)
            def g(q):
                return (v[0] - v[1]) / (v[1] - v[2]) - (h[0] ** q - h[1] ** q) / (h[1] ** q - h[2] ** q)
            lo, hi = 0.05, 8.0
            if (v[1] - v[2]) != 0 and g(lo) * g(hi) < 0:
                for _ in range(100):
                    mid = 0.5 * (lo + hi)
                    lo, hi = (mid, hi) if g(lo) * g(mid) > 0 else (lo, mid)
                q = 0.5 * (lo + hi)
                C = (v[1] - v[2]) / (h[1] ** q - h[2] ** q)
                result[key + "_order"] = q
                result[key + "_extrapolated"] = v[2] - C * h[2] ** q
            else:
                result[key + "_order"] = None
    if len(pts) >= 4:  # sigma = sigma_inf - C h^q through every level, weighted by the errors
        result["sigma_fit"] = power_law_fit([p["spacing"] for p in pts],
                                            [p["sigma"][0] for p in pts],
                                            [p["sigma"][1] for p in pts])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    sp = [p["spacing"] for p in pts]
    axes[0].errorbar(sp, [p["sigma"][0] for p in pts], yerr=[p["sigma"][1] for p in pts], fmt="o-", label="virial")
    axes[0].plot(sp, [p["sigma_eos"][0] for p in pts], "s--", label="EOS")
    axes[0].set_xlabel("spacing Δs")
    axes[0].set_ylabel("σ")
    axes[0].legend()
    q = [p for p in pts if p["t1"]]
    axes[1].plot([p["spacing"] for p in q], [p["t1"] for p in q], "o-", label="first extremum t₁")
    axes[1].plot(sp, [p["half_period_theory"] for p in pts], "k--", label="capillary half-period (own σ)")
    axes[1].set_xlabel("spacing Δs")
    axes[1].set_ylabel("t")
    axes[1].legend()
    fig.suptitle("Convergence at fixed H = 4.5 (cohesion_length)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "figure.png"), dpi=90)
    md = table(["Δs", "N", "σ (virial)", "σ (EOS)", "R", "ρ", "T", "t₁", "capillary half-period",
                "D₁/D₀", "run s (drop + release)"], rows)
    for key in ("sigma", "t1"):
        if result.get(key + "_order") is not None:
            md += (f"\n{key}: observed order {result[key + '_order']:.2f}, extrapolated to Δs → 0: "
                   f"{result[key + '_extrapolated']:.4g} (the three finest levels).\n")
    if "sigma_fit" in result:
        f = result["sigma_fit"]
        md += (f"\nsigma = sigma_inf - C Δs^q through all {len(pts)} levels, weighted: sigma_inf = "
               f"{pm(f['limit'], f['limit_error'])}, q = {pm(f['order'], f['order_error'])}, "
               f"χ² = {f['chi2']:.2f} for {f['dof']} degree(s) of freedom (errors: Monte Carlo over "
               f"the levels' errors, 16th-84th percentiles {f['limit_range'][0]:.3f}-{f['limit_range'][1]:.3f} "
               f"and {f['order_range'][0]:.2f}-{f['order_range'][1]:.2f}).\n")
    return result, md


def power_law_fit(h, v, err, draws=2000, seed=1):
    """v = v_inf - C h^q by weighted least squares: for each q on a grid, v_inf and C are linear;
    the q of least chi^2 wins. Uncertainties by refitting Monte Carlo draws of v within err."""
    h, v, err = np.asarray(h, float), np.asarray(v, float), np.asarray(err, float)
    orders = np.arange(0.2, 8.0001, 0.01)

    def fit(values):
        best = None
        for q in orders:
            A = np.stack([np.ones_like(h), -h ** q], axis=1) / err[:, None]
            coef, *_ = np.linalg.lstsq(A, values / err, rcond=None)
            chi2 = float(np.sum((A @ coef - values / err) ** 2))
            if best is None or chi2 < best[0]:
                best = (chi2, float(coef[0]), float(q))
        return best

    chi2, limit, order = fit(v)
    rng = np.random.default_rng(seed)
    sims = np.array([fit(v + rng.normal(0.0, err))[1:] for _ in range(draws)])
    lo, hi = np.percentile(sims, [16, 84], axis=0)
    return {"limit": limit, "order": order, "chi2": chi2, "dof": len(h) - 3,
            "limit_error": float(np.std(sims[:, 0])), "order_error": float(np.std(sims[:, 1])),
            "limit_range": [float(lo[0]), float(hi[0])], "order_range": [float(lo[1]), float(hi[1])]}


def study_drop3d(spec, runs, out, res, plt):
    """3-D: Laplace 2 sigma / R over sizes, and the n = 2 frequency against Rayleigh."""
    lap, md = study_laplace({"drops": spec["drops"]}, runs, out, res, plt)
    if os.path.exists(os.path.join(out, "figure.png")):  # a Laplace figure needs two drops
        os.replace(os.path.join(out, "figure.png"), os.path.join(out, "figure-laplace.png"))
    cap, md2 = study_capillary({"drop": spec["drop"], "oscillations": spec["oscillations"],
                                "from": {n: spec["runs"][n].get("from") for n in spec["oscillations"]}},
                               runs, out, res, plt)
    return {"laplace": lap, "capillary": cap}, md + "\n" + md2


def run_settings(a):
    c = a["config"]
    k = c["kernel"]
    adke = k["adke"]
    kernel = ("fixed h = %.3g" % (adke["k"] * k["dilation"] * c["initial"]["spacing"])
              if adke["sensitivity"] == 0 else
              f"ADKE {adke['k']}/{adke['sensitivity']} {adke.get('sign', 'literal')}")
    f = c["fluid"]
    return (f"η {f['shear_viscosity']:g}, ζ {f['bulk_viscosity']:g}, κ {f['conductivity']:g}; "
            f"{kernel}; dt {c['time']['dt']:g}; {c.get('physics', {}).get('energy_form', '')}")


def energy_budget(runs, name, t_at):
    """Changes of the energies from t = 0 to t_at: the released cohesive (surface) energy and
    where it went."""
    e = energy(runs, name)
    i = int(np.argmin(np.abs(e.time - t_at)))
    d_co = e.e_cohesive[i] - e.e_cohesive[0]
    return {"time": float(e.time[i]), "released_cohesive": float(-d_co),
            "kinetic": float(e.e_kinetic[i] - e.e_kinetic[0]),
            "thermal": float(e.e_thermal[i] - e.e_thermal[0]),
            "total_drift": float(e.e_total[i] - e.e_total[0])}


def study_structure(spec, runs, out, res, plt):
    """Final drops: rings against density-deficit layers (V14), surface/bulk kernels (V5), where
    T is not uniform and whether it is a checkerboard (V11)."""
    rows, rows_t, results = [], [], {}
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for name in spec["drops"]:
        a = res.get(name)
        if a is None:
            continue  # not run yet
        f, w = a["final_state"], a["window"]
        ser = w["series"]
        tex = f["temperature_texture"]
        r = {"settings": run_settings(a), "threads": spec["runs"][name].get("threads", 1),
             "rings_final": f["rings"]["count"], "rings_window": avg(a, "rings"),
             "rings_range": [min(ser["rings"]), max(ser["rings"])],
             "layers_final": f["surface_layers"]["layers"], "layers_window": avg(a, "deficit_layers"),
             "layers_range": [min(ser["deficit_layers"]), max(ser["deficit_layers"])],
             "equivalent_layers_final": f["surface_layers"]["equivalent_layers"],
             "h_outer_over_h_core_final": f["h_outer_over_h_core"],
             "h_outer_over_h_core_window": float(np.mean(ser["h_outer_over_h_core"])),
             "anisotropy_final": a["history"]["final"]["anisotropy"],
             "T_uniformity_final": f["T_uniformity"], "temperature_texture": tex,
             "paired_fraction": f["pairing"]["core_paired_fraction"],
             "width_90_10": f["profile_coarse"]["width_90_10"]}
        results[name] = r
        rows.append([name, r["threads"], r["rings_final"], pm(*r["rings_window"], digits=2),
                     "%d–%d" % tuple(r["rings_range"]), r["layers_final"],
                     pm(*r["layers_window"], digits=2), "%d–%d" % tuple(r["layers_range"]),
                     f"{r['equivalent_layers_final']:.2f}", f"{r['h_outer_over_h_core_final']:.3f}",
                     f"{100 * r['paired_fraction']:.1f} %"])
        rows_t.append([name, f"{r['T_uniformity_final']:.3f}"] +
                      [f"{tex[k]['sd']:.4f} / {tex[k]['smoothed_sd']:.4f} / {tex[k]['neighbour_correlation']:+.2f} ({tex[k]['particles']})"
                       for k in ("core", "sub_surface", "surface_layer")])
        axes[0].step(ser["time"], ser["rings"], where="mid", lw=0.9, label=name)
        axes[1].step(ser["time"], np.array(ser["deficit_layers"]) + 0.04 * len(rows_t), where="mid",
                     lw=0.9, label=name)  # offset so that equal lines stay visible
    axes[0].set_title("concentric rings (whole drop)")
    axes[1].set_title("layers with ρ < 0.95 ρ_bulk (lines offset by 0.04 each)")
    for ax in axes:
        ax.set_xlabel("t")
        ax.set_ylim(0, 12)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "figure.png"), dpi=90)
    md = table(["drop", "threads", "rings (final)", "rings (window)", "rings range",
                "deficit layers (final)", "deficit layers (window)", "range",
                "equivalent layers", "h_outer/h_core", "core paired"], rows)
    md += "\nTemperature by region at the end (sd / smoothed sd / neighbour correlation (particles)):\n\n"
    md += table(["drop", "(T_max − T_min)/T_mean", "core r < R/2", "sub-surface", "surface layer"], rows_t)
    return results, md


def study_survey(spec, runs, out, res, plt):
    """A table of runs that decide a question: did each survive, its extrema, its energy."""
    rows, results = [], {}
    fig, ax = plt.subplots(figsize=(9, 5))
    for name in spec["runs"]:
        if name not in spec.get("survey", spec["runs"]):
            continue
        try:
            with open(os.path.join(runs, name, "run.json")) as f:
                status = json.load(f)
        except OSError:
            continue  # not run yet
        if status.get("status") not in ("successful", "failed"):
            continue  # still running
        a = res.get(name)
        r = {"settings": run_settings(a or status), "status": status.get("status")}
        if status.get("status") != "successful":
            r["failure"] = status.get("failure", {}).get("reason")
            step = re.search(r"at step (\d+)", r["failure"] or "")
            r["failed_at_step"] = int(step.group(1)) if step else None
        t_end = a["history"]["final"]["time"] if a else 0
        r["time_reached"] = t_end
        d = a["history"]["deformation"] if a else {}
        r["extrema"] = [{"time": x["time"], "aspect_ratio": x["aspect_ratio"],
                         "aspect_ratio_extent": x.get("aspect_ratio_extent"),
                         "deformation": x["deformation"]} for x in d.get("extrema", [])]
        if r["extrema"]:
            r["energy_at_first_extremum"] = energy_budget(runs, name, r["extrema"][0]["time"])
            D0 = energy(runs, name).deformation[0]
            amps = [abs(D0)] + [abs(x["deformation"]) for x in r["extrema"]]
            r["amplitude_loss_per_half_period"] = [amps[i] - amps[i + 1] for i in range(len(amps) - 1)]
        results[name] = r
        ext = r["extrema"]
        eb = r.get("energy_at_first_extremum")
        if r["status"] == "successful":
            state = "completed"
        elif a is None:
            state = f"failed in the release (step {r.get('failed_at_step')})"
        else:
            state = f"failed at t = {t_end:.1f} (step {r.get('failed_at_step')})"
        rows.append([name, r["settings"], state,
                     ", ".join(f"{x['time']:.1f}: {x['aspect_ratio']:.3f}" for x in ext[:3]) or "-",
                     ", ".join(f"{v:.3f}" for v in r.get("amplitude_loss_per_half_period", [])[:3]) or "-",
                     f"{eb['thermal'] / eb['released_cohesive']:.2f}" if eb and eb["released_cohesive"] > 0 else "-"])
        if a:
            e = energy(runs, name)
            line = ax.plot(e.time, e.deformation, lw=1, label=name)
            if r["status"] != "successful":  # where it stopped
                ax.plot(e.time.iloc[-1], e.deformation.iloc[-1], "x", ms=9, mew=2,
                        color=line[0].get_color())
    ax.set_xlabel("t")
    ax.set_ylabel("D = (I_yy - I_xx)/(I_yy + I_xx)")
    ax.set_title(spec.get("title", "") + " (x: numerical failure; runs that failed in the release are not drawn)",
                 fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "figure.png"), dpi=90)
    md = table(["run", "settings", "status", "extrema (t: a/b inertia)", "|D| lost per half-period",
                "ΔE_thermal / released E_cohesive at 1st extremum"], rows)
    for name, r in results.items():
        if r.get("failure"):
            md += f"\n- `{name}`: {r['failure']}\n"
    return results, md + "\n"


STUDIES = {"capillary": study_capillary, "damping": study_damping, "laplace": study_laplace,
           "timestep": study_timestep, "convergence": study_convergence, "drop3d": study_drop3d,
           "survey": study_survey, "structure": study_structure}


def check_definition(runs_dir, name, run):
    """A run name means one run: refuse a spec that reuses a name for another definition."""
    path = os.path.join(runs_dir, name + ".run.json")
    text = json.dumps({k: run.get(k) for k in ("config", "from", "set")} |
                      ({"threads": run["threads"]} if "threads" in run else {}), sort_keys=True)
    if os.path.exists(path):
        with open(path) as f:
            if f.read() != text:
                sys.exit(f"study: run {name} exists in {runs_dir} with another definition "
                         f"({path}); rename the run or remove it")
    else:
        with open(path, "w") as f:
            f.write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("specs", nargs="+", metavar="SPEC.json")
    ap.add_argument("--out", required=True)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="simulations at a time")
    ap.add_argument("--threads", type=int, default=1, help="OpenMP threads per simulation")
    ap.add_argument("--bin", default=os.environ.get("SPHDROP", os.path.join(REPO, "build/app/sphdrop")),
                    help="the sphdrop binary that runs the simulations")
    ap.add_argument("--analyze-bin", help="the sphdrop binary that analyses them (default: --bin); "
                    "pin --bin to a copy during a long study and analyse with the newest build")
    ap.add_argument("--analysis-only", action="store_true", help="do not run missing simulations")
    ap.add_argument("--reanalyze", action="store_true", help="run sphdrop analyze on every run again")
    args = ap.parse_args()
    args.analyze_bin = args.analyze_bin or args.bin
    for binary in {args.bin, args.analyze_bin}:
        if not os.access(binary, os.X_OK):
            sys.exit(f"study: {binary} not found: build first (scripts/build.sh)")
    runs_dir = os.path.join(args.out, "runs")
    os.makedirs(runs_dir, exist_ok=True)
    specs, all_runs = [], {}
    for path in args.specs:
        with open(path) as f:
            spec = json.load(f)
        if spec.get("study") not in STUDIES:
            sys.exit(f"study: {path}: unknown study {spec.get('study')!r} (one of {', '.join(STUDIES)})")
        for name, run in spec["runs"].items():
            check_definition(runs_dir, name, run)
            all_runs[name] = run
        specs.append((path, spec))
    t0 = time.time()
    failed = set()
    if not args.analysis_only:
        failed = execute(args.bin, runs_dir, all_runs, args.jobs, args.threads)
    t_runs = time.time() - t0
    res = {}
    for name, run in all_runs.items():  # failed runs too: how they failed is a result
        try:
            res[name] = analyze(args.analyze_bin, runs_dir, name, run, args.reanalyze)
        except (subprocess.CalledProcessError, OSError, ValueError) as e:
            print(f"study: {name}: not analysed: {e}")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    status = 0
    for path, spec in specs:
        study_dir = os.path.join(args.out, os.path.splitext(os.path.basename(path))[0])
        os.makedirs(study_dir, exist_ok=True)
        mine = {n: res.get(n) for n in spec["runs"] if res.get(n)}
        results, md = STUDIES[spec["study"]](spec, runs_dir, study_dir, mine, plt)
        plt.close("all")
        cost = {n: a["wall_seconds"] for n, a in mine.items()}
        lost = sorted(n for n in spec["runs"] if n in failed)
        summary = {"study": spec["study"], "title": spec.get("title", ""), "spec": path,
                   "results": results, "failed_runs": lost, "run_wall_seconds": cost,
                   "run_wall_seconds_total": sum(v or 0 for v in cost.values()),
                   "elapsed_seconds_of_invocation": time.time() - t0,
                   "elapsed_running_seconds_of_invocation": t_runs,
                   "note": "wall times on the machine the study ran on (a shared 2-core machine "
                           "unless stated otherwise)"}
        with open(os.path.join(study_dir, "results.json"), "w") as f:
            json.dump(summary, f, indent=1)
        header = f"# {spec.get('title', spec['study'])}\n\n{spec.get('description', '')}\n\n"
        footer = (f"\nRun time: {summary['run_wall_seconds_total']:.0f} s of simulation "
                  f"({len(cost)} runs: " + ", ".join(f"{n} {v:.0f} s" for n, v in cost.items() if v) + ").\n")
        if lost:
            footer += f"\nFailed runs: {', '.join(lost)} (see {runs_dir}/NAME.log).\n"
            if spec["study"] != "survey":  # a survey's runs may fail: that is what it records
                status = 1
        with open(os.path.join(study_dir, "table.md"), "w") as f:
            f.write(header + md + footer)
        print(header + md + footer)
    return status


if __name__ == "__main__":
    sys.exit(main())
