"""What the figure scripts share: reading demfem's CSV files, saving a figure atomically."""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_rows(path):
    """The rows of a CSV file (comment lines start with '#') as dicts of strings."""
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    return [dict(zip(rows[0], r)) for r in rows[1:]]


def read_csv(path):
    """A numeric CSV file as {column: list of floats}."""
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    header, data = rows[0], rows[1:]
    return {name: [float(r[k]) for r in data] for k, name in enumerate(header)}


def save(fig, path, dpi=150):
    """Write the figure to path through a temporary file, then close it."""
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
    os.replace(tmp, path)
    plt.close(fig)


def draw_bishop_circle(ax, summary, style):
    """Bishop's critical circle of a slope study's summary, its arc between the ends on the
    ground, if the summary has one."""
    if "bishop circle centre [m]" not in summary:
        return
    (xc, yc), r = summary["bishop circle centre [m]"], summary["bishop circle radius [m]"]
    (xa, _), (xb, _) = summary["bishop circle ends [m]"]
    xs = [xa + (xb - xa) * i / 200 for i in range(201)]
    ys = [yc - math.sqrt(max(0.0, r * r - (x - xc) ** 2)) for x in xs]
    ax.plot(xs, ys, style, lw=1.5, label="Bishop, F = %.3f" % summary["bishop factor of safety"])
    ax.legend(loc="lower right")


def plot_stress_profile(path, overburden, title, out_png):
    """A stress profile CSV (y, sxx, syy, the overburden column `overburden`, K) as two panels:
    the stresses against y beside the overburden, and K = sxx / syy."""
    d = read_csv(path)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5), sharey=True)
    y = d["y [m]"]
    axes[0].plot([s / 1e3 for s in d["syy [Pa]"]], y, "o-", label="vertical, DEM")
    axes[0].plot([s / 1e3 for s in d["sxx [Pa]"]], y, "s-", label="horizontal, DEM")
    axes[0].plot([s / 1e3 for s in d[overburden]], y, "k--", label="overburden")
    axes[0].set_xlabel("stress [kPa]")
    axes[0].set_ylabel("y [m]")
    axes[0].legend()
    axes[1].plot(d["K [-]"], y, "o-")
    axes[1].set_xlabel("K = sxx / syy")
    fig.suptitle(title)
    save(fig, out_png)


def results_of_command_line():
    """The results folder named on the command line, its plots/ folder (made) and its summary."""
    out = sys.argv[1]
    plots = os.path.join(out, "plots")
    os.makedirs(plots, exist_ok=True)
    with open(os.path.join(out, "summary.json")) as f:
        return out, plots, json.load(f)
