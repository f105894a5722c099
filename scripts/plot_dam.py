#!/usr/bin/env python3
"""Figures of the rockfill-dam study (DEM): plots/record.png (the scaled record, its
velocity and displacement before and after the baseline correction), plots/stress.png (the
stress on the axis after the build against the geostatic one, and K), plots/crest.png (the
crest's settlement and horizontal displacement against time, and the settlement at the end
against the peak acceleration), plots/amplification.png (peak acceleration over the base's
against the height), plots/displacement.png (the discs coloured by their displacement after
the strongest shaking), plots/transfer.png (crest over base spectral ratios of the sweep and
of the record, the shear-beam frequency) and, after a down-hole test, plots/pulse.png.

Usage: plot_dam.py RESULTS_FOLDER
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_common import results_of_command_line, plot_stress_profile, read_csv, save  # noqa: E402


def folder(pga):
    return "pga_%.2fg" % pga


def record(out, plots):
    d = read_csv(os.path.join(out, "record.csv"))
    t = d["time [s]"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    axes[0].plot(t, d["acceleration [g]"], lw=0.6, label="scaled record")
    axes[0].set_ylabel("acceleration [g]")
    for ax, key, unit in ((axes[1], "velocity", "m/s"), (axes[2], "displacement", "m")):
        ax.plot(t, d["uncorrected %s [%s per g]" % (key, unit)], "--", lw=0.8, label="uncorrected")
        ax.plot(t, d["corrected %s [%s per g]" % (key, unit)], lw=1, label="baseline corrected")
        ax.set_ylabel("%s per g of peak [%s]" % (key, unit))
        ax.legend()
    axes[2].set_xlabel("time [s]")
    axes[0].set_title("The base motion, per g of peak acceleration")
    save(fig, os.path.join(plots, "record.png"))


def stress(out, plots):
    plot_stress_profile(os.path.join(out, "stress_profile.csv"), "geostatic [Pa]",
                        "Stress on the dam's axis after the build", os.path.join(plots, "stress.png"))


def crest(out, summary, plots):
    shakings = summary["shakings"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for s in shakings:
        d = read_csv(os.path.join(out, folder(s["target peak acceleration [g]"]), "history.csv"))
        dy = [k for k in d if k.endswith(" dy [m]")][-1]
        dx = [k for k in d if k.endswith(" dx [m]")][-1]
        label = "%.2f g" % s["target peak acceleration [g]"]
        axes[0].plot(d["time [s]"], [-v * 100 for v in d[dy]], label=label)
        axes[1].plot(d["time [s]"], [v * 100 for v in d[dx]], label=label)
    axes[0].set_ylabel("crest settlement [cm]")
    axes[1].set_ylabel("crest horizontal displacement [cm]")
    for ax in axes[:2]:
        ax.set_xlabel("time [s]")
        ax.legend()
    pga = [s["target peak acceleration [g]"] for s in shakings]
    axes[2].plot(pga, [s["crest settlement [% of height]"] for s in shakings], "o-")
    axes[2].set_xlabel("peak base acceleration [g]")
    axes[2].set_ylabel("crest settlement [% of the height]")
    save(fig, os.path.join(plots, "crest.png"))


def amplification(summary, plots):
    fig, ax = plt.subplots(figsize=(6, 5))
    for s in summary["shakings"]:
        p = s["amplification profile"]
        ax.plot([1] + [q["over base"] for q in p], [0] + [q["height [m]"] for q in p], "o-",
                label="%.2f g" % s["target peak acceleration [g]"])
    ax.set_xlabel("peak acceleration / base peak acceleration")
    ax.set_ylabel("height on the axis [m]")
    ax.legend()
    ax.set_title("Amplification up the axis")
    save(fig, os.path.join(plots, "amplification.png"))


def displacement(out, summary, plots):
    s = max(summary["shakings"], key=lambda s: s["target peak acceleration [g]"])
    d = read_csv(os.path.join(out, folder(s["target peak acceleration [g]"]), "displacement.csv"))
    discs = [Circle((x, y), r) for x, y, r in zip(d["x [m]"], d["y [m]"], d["radius [m]"])]
    value = [100 * v for v in d["displacement [m]"]]
    fig, ax = plt.subplots(figsize=(12, 4.5))
    c = PatchCollection(discs, cmap="viridis")
    c.set_array(value)
    c.set_clim(0, sorted(value)[int(0.99 * (len(value) - 1))] or 1)
    ax.add_collection(c)
    fig.colorbar(c, ax=ax, label="displacement relative to the base [cm]")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_title("After the shaking at %.2f g (discs at their start)" % s["target peak acceleration [g]"])
    save(fig, os.path.join(plots, "displacement.png"))


def trusted(d):
    """The frequencies where the input had energy (the study writes 0 elsewhere)."""
    pairs = [(f, r) for f, r in zip(d["frequency [Hz]"], d["crest over base [-]"]) if r > 0]
    return [f for f, _ in pairs], [r for _, r in pairs]


def transfer(out, summary, plots):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    sweep = os.path.join(out, "sweep_transfer.csv")
    if os.path.exists(sweep):
        ax.plot(*trusted(read_csv(sweep)), "k", lw=1.5, label="sine sweep")
    for s in summary["shakings"]:
        d = read_csv(os.path.join(out, folder(s["target peak acceleration [g]"]), "transfer.csv"))
        ax.plot(*trusted(d), lw=0.8, label="record at %.2f g" % s["target peak acceleration [g]"])
    if "shear-beam period [s]" in summary:
        ax.axvline(1 / summary["shear-beam period [s]"], ls="--", color="r",
                   label="shear beam, V_s of the down-hole test")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("crest / base amplitude spectrum")
    ax.legend()
    save(fig, os.path.join(plots, "transfer.png"))


def pulse(out, summary, plots):
    d = read_csv(os.path.join(out, "pulse_arrivals.csv"))
    fig, ax = plt.subplots(figsize=(5, 4.5))
    ax.plot([1e3 * t for t in d["arrival [s]"]], d["height [m]"], "o", label="arrivals")
    v = summary["shear wave velocity [m/s]"]
    t0 = d["arrival [s]"][0]
    ts = [t0, t0 + max(d["height [m]"]) / v]
    ax.plot([1e3 * t for t in ts], [0, max(d["height [m]"])], "--", label="V_s = %.1f m/s" % v)
    ax.set_xlabel("arrival of the pulse [ms]")
    ax.set_ylabel("height [m]")
    ax.legend()
    save(fig, os.path.join(plots, "pulse.png"))


def main():
    out, plots, summary = results_of_command_line()
    record(out, plots)
    stress(out, plots)
    if summary["shakings"]:
        crest(out, summary, plots)
        amplification(summary, plots)
        displacement(out, summary, plots)
    if summary["shakings"] or os.path.exists(os.path.join(out, "sweep_transfer.csv")):
        transfer(out, summary, plots)
    if "shear wave velocity [m/s]" in summary:
        pulse(out, summary, plots)


if __name__ == "__main__":
    main()
