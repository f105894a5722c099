#!/usr/bin/env python3
"""Figures of the trapdoor study (DEM): plots/load.png (the vertical stress on the trapdoor
over gamma H against its travel for each layer, Terzaghi's value dashed) and plots/arching.png
(the least and the final stress over gamma H against H / B beside Terzaghi's curve).

Usage: plot_trapdoor.py RESULTS_FOLDER
"""
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_common import results_of_command_line, read_csv, save  # noqa: E402


def name(ratio):
    return "h_over_b_%.1f" % ratio


def load(out, summary, plots):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    B = summary["half width [m]"]
    for layer in summary["layers"]:
        d = read_csv(os.path.join(out, name(layer["height over half width"]) + ".csv"))
        line, = ax.plot([100 * x / B for x in d["travel [m]"]], d["trapdoor over gamma H [-]"], lw=1,
                        label="H / B = %g" % layer["height over half width"])
        ax.axhline(layer["terzaghi over gamma H"], ls="--", color=line.get_color(), lw=0.8)
    ax.set_xlabel("travel of the trapdoor [% of B]")
    ax.set_ylabel("stress on the trapdoor / gamma H")
    ax.set_ylim(bottom=0)
    ax.set_title("Load on the trapdoor (lines) and Terzaghi's arching stress (dashed); K = %s, phi = %.1f deg"
                 % (summary["arching k"], summary["friction angle [deg]"]))
    ax.legend()
    save(fig, os.path.join(plots, "load.png"))


def arching(summary, plots):
    layers = summary["layers"]
    r = [l["height over half width"] for l in layers]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(r, [l["least stress over gamma H"] for l in layers], "o", label="DEM, least")
    ax.plot(r, [l["final stress [Pa]"] / (l["unit weight [N/m^3]"] * l["height [m]"]) for l in layers], "s",
            label="DEM, at the end of the travel")
    kt = [l["k"] * math.tan(math.radians(summary["friction angle [deg]"])) for l in layers]
    ax.plot(r, [l["terzaghi over gamma H"] for l in layers], "k--", label="Terzaghi")
    ax.set_xlabel("H / B")
    ax.set_ylabel("stress on the trapdoor / gamma H")
    ax.set_ylim(bottom=0)
    ax.set_title("Arching: K tan(phi) = %s" % ", ".join("%.2f" % k for k in kt))
    ax.legend()
    save(fig, os.path.join(plots, "arching.png"))


def main():
    out, plots, summary = results_of_command_line()
    load(out, summary, plots)
    arching(summary, plots)


if __name__ == "__main__":
    main()
