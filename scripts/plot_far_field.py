#!/usr/bin/env python3
"""Figures of a demfem far-field study: plot_far_field.py RESULTS_DIR.

tunnel: plots/convergence.png (errors against Kirsch's closed form against the
number of unknowns) and plots/stress_profiles.png (radial and hoop stress along
the sidewall and crown axes with the closed form); slope: plots/mechanism.png
(plastic strain at the largest stable factor) and plots/strength_reduction.png
(crest displacement of every trial factor); site response:
plots/amplification.png (surface / incident motion against frequency with the
closed form) and plots/surface_motion.png; shallow tunnel: plots/trough.png
(surface settlement of every stage with the Gaussian of the same volume and
maximum), plots/displacements.png (crown, invert, sidewall and surface against
the release) and plots/plastic_zone.png; embankment: plots/amplification.png
(every monitored point and the closed form of the layered ground) and
plots/surface_motion.png (accelerations).
"""
import math
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import draw_bishop_circle, read_csv, read_rows, save  # noqa: E402


def tunnel(out, summary, plots):
    h = read_csv(os.path.join(out, "history.csv"))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    dofs = h["degrees of freedom [-]"]
    ax.loglog(dofs, h["displacement error [-]"], "o-", label="wall displacement")
    ax.loglog(dofs, h["stress error [-]"], "s-", label="stress (r < 5a, of p)")
    ax.axhline(0.02, color="k", ls=":", lw=1, label="2 %")
    ax.set_xlabel("degrees of freedom")
    ax.set_ylabel("largest error against Kirsch")
    ax.set_title("Circular opening, Q%d, K0 = %g" % (summary["element degree"], summary["k0"]))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    save(fig, os.path.join(plots, "convergence.png"))

    rows = read_rows(os.path.join(out, "profile.csv"))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    p = summary["vertical stress [Pa]"]
    a = summary["radius [m]"]
    for ax, axis in zip(axes, ["sidewall", "crown"]):
        sel = sorted(((float(r["radius [m]"]), r) for r in rows if r["axis"] == axis), key=lambda x: x[0])
        r_ = [x / a for x, _ in sel]
        for key, label, c in [("radial stress [Pa]", "radial", "C0"), ("hoop stress [Pa]", "hoop", "C3")]:
            ax.plot(r_, [-float(r[key]) / p for _, r in sel], ".", color=c, ms=3, label=label + " (FE)")
            ax.plot(r_, [-float(r["closed-form " + key]) / p for _, r in sel], "-", color=c, lw=1,
                    label=label + " (Kirsch)")
        ax.set_xlabel("r / a")
        ax.set_title(axis + " axis")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("stress / p (compression positive)")
    axes[0].legend()
    save(fig, os.path.join(plots, "stress_profiles.png"))


def slope(out, summary, plots):
    pts = read_csv(os.path.join(out, "plastic_strain.csv"))
    fig, ax = plt.subplots(figsize=(9, 4))
    e = pts["plastic strain [-]"]
    # The scale stops at the 95th percentile: the corner at the toe would hide the band.
    top = sorted(e)[int(0.95 * (len(e) - 1))] or max(e) or 1
    sc = ax.scatter(pts["x [m]"], pts["y [m]"], c=e, s=6, cmap="magma_r", vmin=0, vmax=top)
    fig.colorbar(sc, ax=ax, label="plastic strain")
    draw_bishop_circle(ax, summary, "c--")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Plastic strain at F = %.3f (factor of safety %.3f)"
                 % (summary["largest stable factor"], summary["factor of safety"]))
    save(fig, os.path.join(plots, "mechanism.png"))

    h = read_rows(os.path.join(out, "history.csv"))
    fig, ax = plt.subplots(figsize=(6, 4))
    for stable, marker, label in [("1", "o", "equilibrium"), ("0", "x", "no equilibrium")]:
        sel = [r for r in h if r["equilibrium [-]"] == stable]
        ax.plot([float(r["factor [-]"]) for r in sel], [float(r["crest displacement [m]"]) * 1e3 for r in sel],
                marker, label=label)
    ax.axvline(summary["factor of safety"], color="k", ls=":", lw=1)
    ax.set_xlabel("strength reduction factor F")
    ax.set_ylabel("crest displacement [mm]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    save(fig, os.path.join(plots, "strength_reduction.png"))


def site_response(out, summary, plots):
    s = read_csv(os.path.join(out, "amplification.csv"))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(s["frequency [Hz]"], s["amplification [-]"], label="FE column")
    ax.plot(s["frequency [Hz]"], s["closed-form amplification [-]"], "--", label="closed form")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("surface / incident motion")
    ax.set_title("H = %g m, Vs = %g m/s, impedance ratio %.3g" % (
        summary["layer thickness [m]"], summary["shear wave speed [m/s]"],
        summary["impedance ratio rho Vs / (rho_r Vr)"]))
    ax.grid(True, alpha=0.3)
    ax.legend()
    save(fig, os.path.join(plots, "amplification.png"))

    h = read_csv(os.path.join(out, "history.csv"))
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(h["time [s]"], h["incident velocity [m/s]"], label="incident")
    ax.plot(h["time [s]"], h["surface velocity [m/s]"], label="surface")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("velocity [m/s]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    save(fig, os.path.join(plots, "surface_motion.png"))


def shallow_tunnel(out, summary, plots):
    rows = read_rows(os.path.join(out, "trough.csv"))
    hist = read_rows(os.path.join(out, "history.csv"))
    fig, ax = plt.subplots(figsize=(8, 4.5))
    stages = sorted({float(r["release [-]"]) for r in rows})
    for k, rel in enumerate(stages):
        sel = sorted((float(r["x [m]"]), float(r["settlement [m]"])) for r in rows if float(r["release [-]"]) == rel)
        xs = [x for x, _ in sel]
        ax.plot(xs, [1e3 * s_ for _, s_ in sel], "-", color=plt.cm.viridis(k / max(1, len(stages) - 1)),
                label="%g %% released" % (100 * rel))
    last = hist[-1]
    smax, i = float(last["surface settlement [m]"]), float(last["trough width i [m]"])
    if smax > 0 and i > 0:
        xs = [summary["axis depth [m]"] * 5 * k / 200 for k in range(201)]
        ax.plot(xs, [1e3 * smax * math.exp(-x * x / (2 * i * i)) for x in xs], "k--", lw=1,
                label="Gaussian, i = %.2f m (K = %.2f)" % (i, i / summary["axis depth [m]"]))
    ax.set_xlim(0, 5 * summary["axis depth [m]"])
    ax.invert_yaxis()
    ax.set_xlabel("distance from the tunnel axis [m]")
    ax.set_ylabel("surface settlement [mm]")
    ax.set_title("Shallow tunnel: a = %g m, z0 = %g m, volume loss %.2f %%" % (
        summary["radius [m]"], summary["axis depth [m]"], summary["volume loss [%]"]))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, os.path.join(plots, "trough.png"))

    fig, ax = plt.subplots(figsize=(6, 4.5))
    rel = [100 * float(r["release [-]"]) for r in hist]
    for key, label, sign in [("crown displacement [m]", "crown (down)", -1), ("invert displacement [m]", "invert (up)", 1),
                             ("sidewall displacement [m]", "sidewall (in)", -1),
                             ("surface settlement [m]", "surface above the axis", 1)]:
        ax.plot(rel, [sign * 1e3 * float(r[key]) for r in hist], "o-", label=label)
    ax.set_xlabel("released [%]")
    ax.set_ylabel("displacement [mm]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    save(fig, os.path.join(plots, "displacements.png"))

    pts = read_csv(os.path.join(out, "plastic_strain.csv"))
    fig, ax = plt.subplots(figsize=(7, 5))
    a, z0 = summary["radius [m]"], summary["axis depth [m]"]
    if pts and pts.get("x [m]"):
        e = pts["plastic strain [-]"]
        top = sorted(e)[int(0.95 * (len(e) - 1))] or max(e) or 1
        sc = ax.scatter(pts["x [m]"], pts["y [m]"], c=e, s=4, cmap="magma_r", vmin=0, vmax=top)
        fig.colorbar(sc, ax=ax, label="plastic strain")
    t = [math.pi * k / 100 - math.pi / 2 for k in range(101)]
    ax.plot([a * math.cos(x) for x in t], [-z0 + a * math.sin(x) for x in t], "k-", lw=1)
    ax.axhline(0, color="k", lw=1)
    ax.set_xlim(0, 3 * z0)
    ax.set_ylim(-z0 - 3 * a, 1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Plastic zone at %g %% release" % (100 * summary["released"]))
    save(fig, os.path.join(plots, "plastic_zone.png"))


def embankment(out, summary, plots):
    s = read_csv(os.path.join(out, "amplification.csv"))
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    f = s["frequency [Hz]"]
    for key in s:
        if key.endswith(" [-]") and not key.startswith("closed-form"):
            ax.plot(f, s[key], label=key[:-4])
    ax.plot(f, s["closed-form layered ground [-]"], "k--", lw=1, label="closed form (layered ground)")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("surface / incident horizontal motion")
    ax.set_title("Embankment %g m on %g m of layered ground" % (summary["height [m]"], summary["foundation depth [m]"]))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, os.path.join(plots, "amplification.png"))

    h = read_csv(os.path.join(out, "history.csv"))
    fig, ax = plt.subplots(figsize=(8, 4))
    for key in h:
        if key.endswith(" acceleration [m/s^2]"):
            ax.plot(h["time [s]"], h[key], lw=0.8, label=key.replace(" acceleration [m/s^2]", ""))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("horizontal acceleration [m/s^2]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, os.path.join(plots, "surface_motion.png"))


def main(out):
    summary = json.load(open(os.path.join(out, "summary.json")))
    plots = os.path.join(out, "plots")
    os.makedirs(plots, exist_ok=True)
    {"tunnel": tunnel, "slope": slope, "site response": site_response, "shallow tunnel": shallow_tunnel,
     "embankment": embankment}[summary["study"]](out, summary, plots)


if __name__ == "__main__":
    main(sys.argv[1])
