#!/usr/bin/env python3
"""Figures of a demfem calibration.

plot_calibration.py RESULTS_DIR: reads RESULTS_DIR/calibration.csv and
summary.json and draws into RESULTS_DIR/plots/
- misfit.png: the misfit of every point, design and search, the best marked;
- targets.png: each target's result (mean and standard error over the seeds)
  against the point, with its value and tolerance band;
- sensitivity.png: each target's change over each parameter's range, relative
  to its value (a least-squares fit of the points);
- best_curves.png: the stress-strain curves of the best point's lab-test runs
  (the history.csv files of its first seed), with each target and its result.
"""
import glob
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_common import plt, read_rows, save  # noqa: E402


def number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def main(out):
    rows = read_rows(os.path.join(out, "calibration.csv"))
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    plots = os.path.join(out, "plots")
    os.makedirs(plots, exist_ok=True)
    points = [int(r["point"]) for r in rows]
    design = [r["phase"] == "design" for r in rows]
    best = summary["best point"]

    fig, ax = plt.subplots(figsize=(7, 4))
    misfit = [number(r["misfit"]) for r in rows]
    ax.semilogy([p for p, d in zip(points, design) if d], [m for m, d in zip(misfit, design) if d], "o",
                label="design (Latin hypercube)")
    ax.semilogy([p for p, d in zip(points, design) if not d], [m for m, d in zip(misfit, design) if not d],
                ".-", label="search (BOBYQA)")
    ax.semilogy([best], [summary["best misfit"]], "r*", ms=14, label="best point %d" % best)
    ax.set_xlabel("point")
    ax.set_ylabel("misfit")
    ax.set_title("%s: %d points, %d lab-test runs" % (summary["status"], summary["points"], summary["runs"]))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    save(fig, os.path.join(plots, "misfit.png"))

    targets = summary["targets"]
    fig, axes = plt.subplots(len(targets), 1, figsize=(7, 2.6 * len(targets)), sharex=True, squeeze=False)
    for ax, t in zip(axes[:, 0], targets):
        mean = [number(r[t["name"]]) for r in rows]
        error = [number(r[t["name"] + " standard error"]) for r in rows]
        ax.errorbar(points, mean, yerr=error, fmt=".", capsize=2, label="result")
        ax.axhline(t["value"], color="k", lw=1, label="target")
        band = t["absolute tolerance"] if t.get("absolute tolerance", 0) > 0 else abs(t["value"]) * t["tolerance"]
        finite = [m for m in mean if math.isfinite(m)]
        if finite and min(finite) > 0 and max(finite) > 20 * min(finite):
            ax.set_yscale("log")  # results over decades (moduli)
        ax.axhspan(t["value"] - band, t["value"] + band, color="g", alpha=0.2, label="tolerance")
        ax.plot([best], [t["result"]], "r*", ms=12)
        ax.set_ylabel(t["name"])
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("point")
    save(fig, os.path.join(plots, "targets.png"))

    names = [p["name"] for p in summary["parameters"]]
    fig, ax = plt.subplots(figsize=(7, 4))
    width = 0.8 / max(1, len(targets))
    for k, t in enumerate(targets):
        s = [t["sensitivity"].get(n) for n in names]
        ax.bar([j + k * width for j in range(len(names))], [v if v is not None else 0 for v in s], width,
               label=t["name"])
    ax.set_xticks([j + 0.4 - width / 2 for j in range(len(names))])
    ax.set_xticklabels(names)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_ylabel("change over the range / target value")
    ax.set_title("sensitivity of each target to each parameter")
    ax.legend(fontsize=8)
    save(fig, os.path.join(plots, "sensitivity.png"))

    folder = os.path.join(out, "points", "%04d" % best)
    # The first seed's run of each lab test: its history.csv, or one per
    # test case in its subfolders (the biaxial study's confining pressures).
    runs = {}
    for run in sorted(glob.glob(os.path.join(folder, "*_seed_*"))):
        if os.path.isdir(run):
            runs.setdefault(os.path.basename(run).rsplit("_seed_", 1)[0], run)
    panels = []
    for test, run in sorted(runs.items()):
        histories = sorted(glob.glob(os.path.join(run, "history.csv")) +
                           glob.glob(os.path.join(run, "*", "history.csv")))
        if histories:
            panels.append((test, run, histories))
    if panels:
        fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 4.5), squeeze=False)
        for ax, (test, run, histories) in zip(axes[0], panels):
            for h in histories:
                d = read_rows(h)
                keys = list(d[0].keys()) if d else []
                x = next((k for k in keys if k.startswith("axial strain")),
                         next((k for k in keys if "displacement" in k), None))
                y = next((k for k in keys if k.startswith(("deviator stress", "axial stress", "splitting stress"))),
                         None)
                if x is None or y is None:
                    continue
                scale = 1e3 if x.endswith("[m]") else 1
                label = os.path.relpath(os.path.dirname(h), run)
                ax.plot([number(r[x]) * scale for r in d], [number(r[y]) / 1e3 for r in d],
                        label=os.path.basename(run) if label == "." else label)
                ax.set_xlabel(x.replace("[m]", "[mm]"))
                ax.set_ylabel(y.replace("[Pa]", "[kPa]"))
            mine = [t for t in targets if t["test"] == test]
            text = "\n".join("%s: target %.4g, result %.4g%s" % (t["name"], t["value"], t["result"] or math.nan,
                                                                 "" if t["met"] else " (not met)") for t in mine)
            if text:
                ax.text(0.98, 0.04, text, transform=ax.transAxes, ha="right", va="bottom", fontsize=8,
                        bbox=dict(facecolor="white", alpha=0.8))
            ax.set_title("best point %d: %s" % (best, test))
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8, loc="upper left")
        save(fig, os.path.join(plots, "best_curves.png"))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(sys.argv[1])
