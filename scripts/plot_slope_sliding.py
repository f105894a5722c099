#!/usr/bin/env python3
"""Figures of the slope-sliding study (DEM): plots/mechanism.png (the discs coloured by
their displacement and by their shear strain at the first trial factor that failed, the
slip surface where the strain localises, Bishop's critical circle where the deck gave a
continuum strength), plots/strength_reduction.png (the surface
layer's displacement at each trial factor) and, after a slide, plots/slide.png (the
deposit against the slope, the sliding mass's path, the energies against time) and,
after a heap test, plots/heap.png (the heap's surface and the line fitted to its face) and,
after a calibration, plots/calibration.png (friction angles against the contact friction).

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
    fields = [("displacement [m]", "displacement [m]")]
    if "shear strain [-]" in d:
        fields.append(("shear strain [-]", "largest shear strain [-]"))
    fig, axes = plt.subplots(len(fields), 1, figsize=(10, 4.2 * len(fields)), squeeze=False)
    slip = os.path.join(out, "slip_surface.csv")
    for ax, (key, label) in zip(axes[:, 0], fields):
        discs = [Circle((x, y), r) for x, y, r in zip(d["x [m]"], d["y [m]"], d["radius [m]"])]
        value = d[key]
        top = sorted(value)[int(0.98 * (len(value) - 1))] or 1
        pc = PatchCollection(discs, cmap="viridis", linewidths=0)
        pc.set_array(value)
        pc.set_clim(0, top)
        ax.add_collection(pc)
        fig.colorbar(pc, ax=ax, label=label)
        draw_bishop_circle(ax, summary, "r--")
        if key.startswith("shear") and os.path.exists(slip):
            p = read_csv(slip)
            if p.get("x [m]"):
                ax.plot(p["x [m]"], p["y [m]"], "w.-", lw=1, ms=4,
                        label="DEM slip surface (depth %.2f m)" % summary["slip surface depth [m]"])
                ax.legend(fontsize=8, loc="lower right")
        ax.autoscale_view()
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    axes[0, 0].set_title("Discs at F = %.3f, the first factor that failed (factor of safety %.3f)"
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


def heap(out, summary, plots):
    d = read_csv(os.path.join(out, "heap_surface.csv"))
    fig, ax = plt.subplots(figsize=(9, 3.5))
    ax.plot(d["x [m]"], d["y [m]"], "k.-", lw=1, ms=3, label="highest disc tops")
    (x0, y0), (x1, y1) = summary["heap face line [m]"]
    ax.plot([x0, x1], [y0, y1], "r-", lw=2,
            label="fitted face: %.1f +- %.1f deg" % (summary["angle of repose [deg]"],
                                                      summary["angle of repose standard error [deg]"]))
    foot = max([x for x, y in zip(d["x [m]"], d["y [m]"]) if y > 0] or [x1])
    ax.set_xlim(0, 1.15 * foot)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Heap test: a column of %d discs against the wall at x = 0, its gate lifted"
                 % summary["heap discs"])
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    save(fig, os.path.join(plots, "heap.png"))


def calibration(out, summary, plots):
    t = read_csv(os.path.join(out, "calibration.csv"))
    fig, ax = plt.subplots(figsize=(6, 4))
    mu = t["contact friction [-]"]
    ax.plot(mu, t["peak friction angle [deg]"], "o-", label="peak (Mohr-Coulomb fit)")
    ax.plot(mu, t["critical state friction angle [deg]"], "s--", label="critical state")
    if "angle of repose [deg]" in summary:
        ax.axhline(summary["angle of repose [deg]"], color="0.4", lw=0.8, ls=":", label="angle of repose (heap)")
    if "calibrated contact friction" in summary and "factor of safety" in summary:
        at_failure = summary["calibrated contact friction"] / summary["factor of safety"]
        ax.axvline(at_failure, color="r", lw=0.8, ls="--",
                   label="contact friction at the DEM factor of safety")
    ax.set_xlabel("contact friction [-] (rolling friction in proportion)")
    ax.set_ylabel("friction angle [deg]")
    ax.set_title("Calibration: biaxial tests of the slope's discs")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, os.path.join(plots, "calibration.png"))


def main(out):
    summary = json.load(open(os.path.join(out, "summary.json")))
    plots = os.path.join(out, "plots")
    os.makedirs(plots, exist_ok=True)
    if "factor of safety" in summary:
        mechanism(out, summary, plots)
        trials(out, summary, plots)
    if "sliding factor" in summary:
        slide(out, summary, plots)
    if "angle of repose [deg]" in summary:
        heap(out, summary, plots)
    if "calibration" in summary:
        calibration(out, summary, plots)


if __name__ == "__main__":
    main(sys.argv[1])
