#!/usr/bin/env python3
"""Combined figure of a demfem sweep: plot_sweep.py RESULTS_DIR X Y.

Reads RESULTS_DIR/sweep.json and the history.csv of every case, and draws
column Y against column X (history column names without their unit, e.g.
"time"), one line per value of the swept entry, into RESULTS_DIR/plots/sweep.png.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_history(path):
    with open(path) as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    return rows[0], rows[1:]


def column(header, name):
    """Index of the column called `name` (with or without its '[unit]')."""
    for k, h in enumerate(header):
        if h == name or h.split(" [")[0] == name:
            return k
    raise SystemExit(f"plot_sweep.py: no history column '{name}' (columns: {', '.join(header)})")


def main(out, x_name, y_name):
    sweep = json.load(open(os.path.join(out, "sweep.json")))
    fig, ax = plt.subplots(figsize=(7, 5))
    x_label = y_label = None
    for case in sweep["cases"]:
        history = os.path.join(out, case["folder"], "history.csv")
        if not os.path.exists(history):
            continue
        header, rows = read_history(history)
        ix, iy = column(header, x_name), column(header, y_name)
        x_label, y_label = header[ix], header[iy]
        ax.plot([float(r[ix]) for r in rows], [float(r[iy]) for r in rows], label=case["value"])
    ax.set_xlabel(x_label or x_name)
    ax.set_ylabel(y_label or y_name)
    ax.set_title(f"sweep of {sweep['entry']}")
    ax.grid(True, alpha=0.3)
    ax.legend(title=sweep["entry"], fontsize="small")
    plots = os.path.join(out, "plots")
    os.makedirs(plots, exist_ok=True)
    path = os.path.join(plots, "sweep.png")
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=150, bbox_inches="tight")
    os.replace(tmp, path)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    main(*sys.argv[1:])
