#!/usr/bin/env python3
"""Figures of the tunnel-excavation study (DEM): plots/trough.png (the surface settlement
of each stage with its fitted Gaussian), plots/release.png (maximum settlement, crown
settlement, ground loss and tunnel loss against the release), plots/subsurface.png (the
subsurface line's settlement), plots/stress.png (the in-situ stress on the axis and K),
plots/stress_paths.png (radial and hoop stress at the crown and the springline through the
release; the vertical stress over the crown at the end over its value at no release),
plots/ground.png (the discs round the opening coloured by their displacement at the end, the
loosened column) and plots/force_chains.png (contact forces round the opening at no release
and at the end).

Usage: plot_tunnel.py RESULTS_FOLDER
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_common import results_of_command_line, plot_stress_profile, read_csv, read_rows, save  # noqa: E402


def read_circles(path):
    """circles.csv as {column: list}, numbers as floats and the circles' names as they are."""
    rows = read_rows(path)
    return {key: [r[key] if key == "circle" else float(r[key]) for r in rows] for key in rows[0]}


def by_stage(d, stage):
    """The rows of `d` (columns as lists) of one stage."""
    keep = [k for k, s in enumerate(d["stage"]) if int(s) == stage]
    return {key: [v[k] for k in keep] for key, v in d.items()}


def trough(out, summary, plots):
    d = read_csv(os.path.join(out, "trough.csv"))
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for k, s in enumerate(summary["stages"]):
        if k == 0:
            continue
        r = by_stage(d, k)
        line, = ax.plot(r["x [m]"], [1e3 * v for v in r["settlement [m]"]], "o", ms=3,
                        label="release %.0f %%" % (100 * s["release"]))
        ax.plot(r["x [m]"], [1e3 * v for v in r["fitted [m]"]], "-", color=line.get_color(), lw=1)
    ax.invert_yaxis()
    ax.set_xlabel("x from the axis [m]")
    ax.set_ylabel("surface settlement [mm]")
    last = summary["stages"][-1]
    ax.set_title("Surface settlement (points) and the fitted Gaussian (lines); at the end i = %.2f m, "
                 "K = %.2f" % (last["trough width i [m]"], last["trough width parameter K"]))
    ax.legend(fontsize=8)
    save(fig, os.path.join(plots, "trough.png"))


def release(summary, plots):
    st = summary["stages"]
    r = [100 * s["release"] for s in st]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    axes[0].plot(r, [1e3 * s["maximum settlement [m]"] for s in st], "o-", label="surface, largest")
    axes[0].plot(r, [1e3 * s["crown settlement [m]"] for s in st], "s-", label="crown")
    axes[0].plot(r, [1e3 * s["side settlement [m]"] for s in st], "^-", label="surface at the sides")
    axes[0].set_xlabel("release of the support [%]")
    axes[0].set_ylabel("settlement [mm]")
    axes[0].legend()
    axes[1].plot(r, [s["ground loss [%]"] for s in st], "o-", label="ground loss (trough area)")
    axes[1].plot(r, [s["tunnel loss [%]"] for s in st], "s-", label="tunnel loss (convergence)")
    axes[1].set_xlabel("release of the support [%]")
    axes[1].set_ylabel("of the tunnel's area [%]")
    axes[1].legend()
    fig.suptitle("Settlement and volume loss against the release")
    save(fig, os.path.join(plots, "release.png"))


def subsurface(out, summary, plots):
    d = read_csv(os.path.join(out, "subsurface.csv"))
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for k, s in enumerate(summary["stages"]):
        if k:
            r = by_stage(d, k)
            ax.plot(r["x [m]"], [1e3 * v for v in r["settlement [m]"]], "-",
                    label="release %.0f %%" % (100 * s["release"]))
    ax.invert_yaxis()
    ax.set_xlabel("x from the axis [m]")
    ax.set_ylabel("settlement of the subsurface line [mm]")
    ax.legend(fontsize=8)
    save(fig, os.path.join(plots, "subsurface.png"))


def stress(out, plots):
    plot_stress_profile(os.path.join(out, "stress_profile.csv"), "overburden [Pa]",
                        "In-situ stress on the axis before the excavation", os.path.join(plots, "stress.png"))


def stress_paths(out, summary, plots):
    d = read_circles(os.path.join(out, "circles.csv"))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for name in ("crown", "springline"):
        keep = [k for k, c in enumerate(d["circle"]) if c == name]
        axes[0].plot([d["radial stress [Pa]"][k] / 1e3 for k in keep],
                     [d["hoop stress [Pa]"][k] / 1e3 for k in keep], "o-", label=name)
    axes[0].set_xlabel("radial stress [kPa]")
    axes[0].set_ylabel("hoop stress [kPa]")
    axes[0].set_title("Stress paths through the release")
    axes[0].legend()
    last = len(summary["stages"]) - 1
    keep = [k for k, (c, s) in enumerate(zip(d["circle"], d["stage"]))
            if int(s) == last and (c == "crown" or c.startswith("above crown"))]
    crown = summary["axis depth [m]"] - summary["diameter [m]"] / 2
    height = [d["y [m]"][k] - (summary["ground height [m]"] - crown) for k in keep]
    axes[1].plot([d["radial stress over no release [-]"][k] for k in keep], height, "o-",
                 label="vertical stress / at no release")
    axes[1].plot([100 * d["porosity change [-]"][k] for k in keep], height, "s-",
                 label="porosity change [%]")
    axes[1].axvline(1, color="k", lw=0.5)
    axes[1].set_xlabel("at the end of the release")
    axes[1].set_ylabel("height of the circle over the crown [m]")
    axes[1].set_title("Over the crown: arching and loosening")
    axes[1].legend()
    save(fig, os.path.join(plots, "stress_paths.png"))


def ground(out, summary, plots):
    d = read_csv(os.path.join(out, "displacement.csv"))
    D = summary["diameter [m]"]
    axis = summary["ground height [m]"] - summary["axis depth [m]"]
    keep = [k for k, (x, y) in enumerate(zip(d["x [m]"], d["y [m]"])) if abs(x) < 2 * D]
    discs = [Circle((d["x [m]"][k], d["y [m]"][k]), d["radius [m]"][k]) for k in keep]
    value = [1e3 * d["displacement [m]"][k] for k in keep]
    fig, ax = plt.subplots(figsize=(10, 7))
    c = PatchCollection(discs, cmap="viridis")
    c.set_array(value)
    c.set_clim(0, sorted(value)[int(0.99 * (len(value) - 1))] or 1)
    ax.add_collection(c)
    ax.add_patch(Circle((0, axis), D / 2, fill=False, color="r", lw=1))
    fig.colorbar(c, ax=ax, label="displacement at the end of the release [mm]")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_title("Discs at the excavation by their displacement at the end; the outline in red")
    save(fig, os.path.join(plots, "ground.png"))


def force_chains(out, summary, plots):
    last = len(summary["stages"]) - 1
    files = [("no release", "force_chains_stage_00.csv"),
             ("release %.0f %%" % (100 * summary["stages"][-1]["release"]), "force_chains_stage_%02d.csv" % last)]
    fig, axes = plt.subplots(1, 2, figsize=(13, 6.5), sharey=True)
    largest = 0
    data = []
    for _, f in files:
        d = read_csv(os.path.join(out, f))
        data.append(d)
        largest = max([largest] + d["normal force [N]"])
    for ax, (title, _), d in zip(axes, files, data):
        segments = [((a, b), (c, e)) for a, b, c, e in zip(d["x1 [m]"], d["y1 [m]"], d["x2 [m]"], d["y2 [m]"])]
        widths = [3 * max(f, 0) / largest for f in d["normal force [N]"]]
        ax.add_collection(LineCollection(segments, linewidths=widths, colors="k"))
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_title("Contact forces, %s" % title)
    save(fig, os.path.join(plots, "force_chains.png"))


def main():
    out, plots, summary = results_of_command_line()
    trough(out, summary, plots)
    release(summary, plots)
    subsurface(out, summary, plots)
    stress(out, plots)
    stress_paths(out, summary, plots)
    ground(out, summary, plots)
    force_chains(out, summary, plots)


if __name__ == "__main__":
    main()
