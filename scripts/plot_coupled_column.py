#!/usr/bin/env python3
"""Figures of the coupled soil column: plot_coupled_column.py RESULTS_DIR.

plots/amplification.png: surface over incident velocity against frequency for the
pulse, coupled, all FE and the closed form of a layer on an elastic half-space;
plots/surface_motion.png: the surface velocity under the record (and the pulse),
coupled and all FE.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import read_csv, save  # noqa: E402


def main(out):
    plots = os.path.join(out, "plots")
    os.makedirs(plots, exist_ok=True)
    a = read_csv(os.path.join(out, "amplification.csv"))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    f = a["frequency [Hz]"]
    ax.plot(f, a["closed-form amplification [-]"], "k-", lw=1, label="closed form (layer on half-space)")
    ax.plot(f, a["all-FE amplification [-]"], "--", label="all FE")
    ax.plot(f, a["coupled amplification [-]"], ":", lw=2, label="coupled (middle third DEM)")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("|surface / incident velocity|")
    ax.grid(True, alpha=0.3)
    ax.legend()
    save(fig, os.path.join(plots, "amplification.png"))

    names = [n for n in ("history_record.csv", "history_pulse.csv") if os.path.exists(os.path.join(out, n))]
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 3.2 * len(names)), squeeze=False)
    for ax, name in zip(axes[:, 0], names):
        h = read_csv(os.path.join(out, name))
        ax.plot(h["time [s]"], h["all-FE surface velocity [m/s]"], lw=1, label="all FE")
        ax.plot(h["time [s]"], h["coupled surface velocity [m/s]"], "--", lw=1, label="coupled")
        ax.plot(h["time [s]"], h["incident velocity [m/s]"], color="0.6", lw=0.8, label="incident wave")
        ax.set_title("record (El Centro 1940 NS, scaled)" if "record" in name else "Gaussian pulse", fontsize=9)
        ax.set_ylabel("velocity [m/s]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    save(fig, os.path.join(plots, "surface_motion.png"))


if __name__ == "__main__":
    main(sys.argv[1])
