#!/usr/bin/env python3
"""Figures of the coupled wave bar: plot_coupled_wave_bar.py RESULTS_DIR.

plots/reflection.png: energy reflected at each band (over the pulse's) against
the band's width, one line per alpha_min, with what the all-FE strip sends back
to the same probe; plots/pulse.png: the probe velocities behind the pulse and
past the DEM zone, coupled and all FE; plots/ledger.png: the energy ledger over
ten transits between fixed ends, each part and the balance's change.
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
    t = read_csv(os.path.join(out, "reflection.csv"))
    width, alpha = t["band width [elements]"], t["alpha min [-]"]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for a in sorted({x for x in alpha if x > 0}):
        rows = [k for k in range(len(width)) if alpha[k] == a and width[k] > 0]
        rows.sort(key=lambda k: width[k])
        ax.plot([width[k] for k in rows], [t["reflected first band [-]"][k] for k in rows], "o-",
                label="first band, alpha_min %g" % a)
        ax.plot([width[k] for k in rows], [t["reflected second band [-]"][k] for k in rows], "s--",
                label="second band, alpha_min %g" % a)
    ref = [k for k in range(len(width)) if width[k] == 0]
    if ref:
        k = ref[0]
        ax.axhline(t["reflected first band [-]"][k] + t["reflected second band [-]"][k], color="k", lw=0.8,
                   label="all FE (no band)")
    ax.axhline(0.01, color="r", lw=0.8, ls=":", label="1 % (COUPLING.md, T-C3)")
    ax.set_yscale("log")
    ax.set_xlabel("band width [elements]")
    ax.set_ylabel("reflected energy / pulse energy")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, os.path.join(plots, "reflection.png"))

    h = read_csv(os.path.join(out, "history.csv"))
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    a1.plot(h["time [s]"], h["through velocity [m/s]"], label="coupled")
    a1.plot(h["time [s]"], h["all-FE through velocity [m/s]"], "--", label="all FE")
    a1.set_ylabel("velocity past the DEM zone [m/s]")
    a1.legend()
    a1.grid(True, alpha=0.3)
    a2.plot(h["time [s]"], h["back velocity [m/s]"], label="coupled")
    a2.plot(h["time [s]"], h["all-FE back velocity [m/s]"], "--", label="all FE")
    a2.set_ylabel("velocity behind the pulse [m/s]")
    a2.set_xlabel("time [s]")
    a2.legend()
    a2.grid(True, alpha=0.3)
    save(fig, os.path.join(plots, "pulse.png"))

    g = read_csv(os.path.join(out, "ledger.csv"))
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    for key, label in (("FE kinetic [-]", "FE kinetic"), ("FE strain [-]", "FE strain"),
                       ("DEM kinetic [-]", "DEM kinetic"), ("DEM potential [-]", "DEM potential")):
        a1.plot(g["time [s]"], g[key], lw=0.9, label=label)
    a1.set_ylabel("energy / pulse energy")
    a1.legend(fontsize=8, ncol=2)
    a1.grid(True, alpha=0.3)
    a2.plot(g["time [s]"], g["balance change [-]"], label="balance change")
    a2.plot(g["time [s]"], g["coupling dissipation [-]"], "--", label="coupling dissipation")
    a2.set_ylabel("/ pulse energy")
    a2.set_xlabel("time [s]")
    a2.legend(fontsize=8)
    a2.grid(True, alpha=0.3)
    save(fig, os.path.join(plots, "ledger.png"))


if __name__ == "__main__":
    main(sys.argv[1])
