#!/usr/bin/env python3
"""Figures of a demfem direct shear study: plot_direct_shear.py RESULTS_DIR.

Writes RESULTS_DIR/plots/shear_curves.png (shear stress and vertical displacement
against horizontal displacement, every normal stress), mohr_coulomb.png (peak and
residual strength against normal stress with the fitted lines) and
gradation.png (the specimen's gradation curve).
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import read_csv, save  # noqa: E402


def main(out):
    summary = json.load(open(os.path.join(out, "summary.json")))
    plots = os.path.join(out, "plots")
    os.makedirs(plots, exist_ok=True)

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 8), sharex=True)
    for test in summary["tests"]:
        h = read_csv(os.path.join(out, test["history"]))
        label = "%g kPa" % (test["normal stress [Pa]"] / 1e3)
        dx = [x * 1e3 for x in h["shear displacement [m]"]]
        top.plot(dx, [t / 1e3 for t in h["shear stress [Pa]"]], label=label)
        bottom.plot(dx, [y * 1e3 for y in h["vertical displacement [m]"]], label=label)
    top.set_ylabel("shear stress [kPa]")
    bottom.set_ylabel("vertical displacement [mm]\n(compression +, dilation -)")
    bottom.set_xlabel("horizontal displacement [mm]")
    top.legend(title="normal stress")
    top.grid(True, alpha=0.3)
    bottom.grid(True, alpha=0.3)
    top.set_title("Direct shear, %dD, %d particles" % (summary["dimension"], summary["particles"]))
    save(fig, os.path.join(plots, "shear_curves.png"))

    fig, ax = plt.subplots(figsize=(6, 5))
    sigma = [t["normal stress [Pa]"] / 1e3 for t in summary["tests"]]
    for key, marker, name in (("peak", "o", "peak"), ("residual", "s", "residual")):
        tau = [t[key + " shear stress [Pa]"] / 1e3 for t in summary["tests"]]
        phi = summary[key + " friction angle [deg]"]
        c = summary[key + " cohesion [Pa]"]
        ax.plot(sigma, tau, marker, label=name)
        if phi is not None and c is not None:
            xs = [0, max(sigma) * 1.1]
            ax.plot(xs, [c / 1e3 + x * math.tan(math.radians(phi)) for x in xs], "--",
                    label="%s: phi = %.1f deg, c = %.1f kPa" % (name, phi, c / 1e3))
    ax.set_xlabel("normal stress [kPa]")
    ax.set_ylabel("shear stress [kPa]")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend()
    save(fig, os.path.join(plots, "mohr_coulomb.png"))

    g = read_csv(os.path.join(out, "gradation.csv"))
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot([d * 1e3 for d in g["diameter [m]"]], [100 * p for p in g["passing [-]"]])
    ax.set_xlabel("particle diameter [mm]")
    ax.set_ylabel("mass passing [%]")
    ax.grid(True, alpha=0.3)
    save(fig, os.path.join(plots, "gradation.png"))
    print("figures in %s/" % plots)


if __name__ == "__main__":
    main(sys.argv[1])
