#!/usr/bin/env python3
"""Combined figures of a demfem sweep.

plot_sweep.py RESULTS_DIR X Y: reads RESULTS_DIR/sweep.json and the history.csv
of every case, and draws column Y against column X (history column names
without their unit, e.g. "time"), one line per value of the swept entry, into
RESULTS_DIR/plots/sweep.png.

plot_sweep.py RESULTS_DIR --summary "KEY; KEY": draws each summary number KEY
(a column of RESULTS_DIR/sweep.csv) against the swept value, one panel each,
into RESULTS_DIR/plots/sweep_summary.png (the values in order when they are
not numbers).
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


def save(fig, out, name):
    """Write out/plots/name atomically."""
    plots = os.path.join(out, "plots")
    os.makedirs(plots, exist_ok=True)
    path = os.path.join(plots, name)
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=150, bbox_inches="tight")
    os.replace(tmp, path)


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
    save(fig, out, "sweep.png")


def summary(out, keys):
    with open(os.path.join(out, "sweep.csv")) as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    header, rows = rows[0], rows[1:]
    keys = [k.strip() for k in keys.split(";") if k.strip()]
    missing = [k for k in keys if k not in header]
    if missing:
        raise SystemExit(f"plot_sweep.py: no summary number '{missing[0]}' in sweep.csv "
                         f"(columns: {', '.join(header[1:])})")
    labels = [r[0] for r in rows]
    try:
        xs = [float(v) for v in labels]
        numeric = True
    except ValueError:
        xs, numeric = list(range(len(labels))), False
    entry = json.load(open(os.path.join(out, "sweep.json")))["entry"]
    fig, axes = plt.subplots(len(keys), 1, figsize=(6, 3 * len(keys)), sharex=True, squeeze=False)
    for ax, key in zip(axes[:, 0], keys):
        k = header.index(key)
        pts = [(x, float(r[k])) for x, r in zip(xs, rows) if r[k] != ""]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-")
        ax.set_ylabel(key)
        ax.grid(True, alpha=0.3)
    if not numeric:
        axes[-1, 0].set_xticks(xs)
        axes[-1, 0].set_xticklabels(labels, rotation=30, ha="right")
    axes[-1, 0].set_xlabel(entry)
    save(fig, out, "sweep_summary.png")


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[2] == "--summary":
        summary(sys.argv[1], sys.argv[3])
    elif len(sys.argv) == 4:
        main(*sys.argv[1:])
    else:
        raise SystemExit(__doc__)
