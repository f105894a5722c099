#!/usr/bin/env python3
"""Figures of the slope-sliding study (DEM): plots/mechanism.png (the discs coloured by
their displacement at the first trial factor that failed, with Bishop's critical circle
where the deck gave a continuum strength), plots/strength_reduction.png (the surface
layer's displacement at each trial factor) and, after a slide, plots/slide.png (the
deposit against the slope, the sliding mass's path, the energies against time).

Usage: plot_slope_sliding.py RESULTS_FOLDER
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_common import draw_bishop_circle, read_csv, read_rows, save  # noqa: E402


def mechanism(out, summary, plots):
    name = "failure_particles.csv" if os.path.exists(os.path.join(out, "failure_particles.csv")) \
        else "slope_particles.csv"
    d = read_csv(os.path.join(out, name))
    fig, ax = plt.subplots(figsize=(10, 4.5))
    discs = [Circle((x, y), r) for x, y, r in zip(d["x [m]"], d["y [m]"], d["radius [m]"])]
    moved = d["displacement [m]"]
    top = sorted(moved)[int(0.98 * (len(moved) - 1))] or 1
    pc = PatchCollection(discs, cmap="viridis", linewidths=0)
    pc.set_array(moved)
    pc.set_clim(0, top)
    ax.add_collection(pc)
    fig.colorbar(pc, ax=ax, label="displacement [m]")
    draw_bishop_circle(ax, summary, "r--")
    ax.autoscale_view()
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Discs at F = %.3f, the first factor that failed (factor of safety %.3f)"
                 % (summary["smallest unstable factor"], summary["factor of safety"]))
    save(fig, os.path.join(plots, "mechanism.png"))


def trials(out, summary, plots):
    h = read_rows(os.path.join(out, "history.csv"))
    fig, ax = plt.subplots(figsize=(6, 4))
    for stable, marker, label in [("1", "o", "equilibrium"), ("0", "x", "failed")]:
        sel = [r for r in h if r["stable [-]"] == stable]
        ax.plot([float(r["factor [-]"]) for r in sel], [float(r["surface displacement [m]"]) for r in sel],
                marker, label=label)
    ax.axvline(summary["factor of safety"], color="k", lw=0.8, ls=":", label="factor of safety")
    if "bishop factor of safety" in summary:
        ax.axvline(summary["bishop factor of safety"], color="r", lw=0.8, ls="--", label="Bishop")
    ax.set_xlabel("trial factor F")
    ax.set_ylabel("mean displacement of the surface layer [m]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    save(fig, os.path.join(plots, "strength_reduction.png"))


def slide(out, summary, plots):
    h = read_csv(os.path.join(out, "slide_history.csv"))
    dep = read_csv(os.path.join(out, "deposit.csv"))
    fig, (a, b) = plt.subplots(1, 2, figsize=(13, 4))
    start = read_csv(os.path.join(out, "slope_particles.csv"))
    a.scatter(start["x [m]"], start["y [m]"], s=1, c="0.8", label="the slope before the slide")
    a.plot(dep["x [m]"], dep["y [m]"], "k-", lw=1.5, label="ground surface after the slide")
    a.plot(h["centre x [m]"], h["centre y [m]"], "r.-", ms=3, label="centre of the sliding mass")
    a.set_aspect("equal")
    a.set_xlabel("x [m]")
    a.set_ylabel("y [m]")
    a.set_title("Slide at F = %.2f: run-out %.2f m beyond the toe" % (summary["sliding factor"],
                                                                       summary["run-out beyond the toe [m]"]))
    a.legend(fontsize=8, loc="lower right")
    b.plot(h["time [s]"], h["gravity work [J/m]"], label="work of gravity")
    b.plot(h["time [s]"], h["dissipated [J/m]"], label="dissipated (friction, dashpots, damping)")
    b.plot(h["time [s]"], h["kinetic energy [J/m]"], label="kinetic energy")
    b.set_xlabel("time since the trigger [s]")
    b.set_ylabel("energy [J/m]")
    b.grid(True, alpha=0.3)
    b.legend(fontsize=8)
    save(fig, os.path.join(plots, "slide.png"))


def main(out):
    summary = json.load(open(os.path.join(out, "summary.json")))
    plots = os.path.join(out, "plots")
    os.makedirs(plots, exist_ok=True)
    if "factor of safety" in summary:
        mechanism(out, summary, plots)
        trials(out, summary, plots)
    if "sliding factor" in summary:
        slide(out, summary, plots)


if __name__ == "__main__":
    main(sys.argv[1])
