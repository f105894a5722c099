#!/usr/bin/env python3
"""Figures of a cyclic-loading study (demfem, study = cyclic).

Usage: plot_cyclic.py RESULTS_DIR
       plot_cyclic.py --compare OUT.png RESULTS_DIR[=LABEL] ...

Writes into RESULTS_DIR/plots/, for the modulus-reduction test:
  modulus_reduction.png  E/E_max and the damping ratio against the strain amplitude, with the
                         Hardin-Drnevich fits
  loops.png              the last loop of every amplitude, deviator over its amplitude
  accumulation.png       secant modulus, damping and accumulated volumetric strain per cycle
for the cyclic-resistance test:
  cyclic_resistance.png  the cyclic stress ratio against the cycles to liquefaction, and the mean
                         effective stress cycle by cycle
  stress_paths.png       the deviator against the mean effective stress of every stress ratio
--compare draws the cyclic-resistance curves of several results (dense and loose) in one figure.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_common import plt, read_csv, results_of_command_line, save  # noqa: E402


def case_tables(out, cases, name):
    """(case, table) of every case of the summary whose folder has the table `name`."""
    for case in cases:
        path = os.path.join(out, case["folder"], name)
        if os.path.exists(path):
            yield case, read_csv(path)


def modulus_reduction(out, plots, summary):
    d = read_csv(os.path.join(out, "modulus_reduction.csv"))
    eps = d["measured strain amplitude [-]"]
    ref = summary["Hardin-Drnevich reference strain"]
    dmin, dmax = summary["Hardin-Drnevich minimum damping ratio"], summary["Hardin-Drnevich maximum damping ratio"]
    lo, hi = math.log10(min(eps)) - 0.5, math.log10(max(eps)) + 0.5
    xs = [10 ** (lo + (hi - lo) * i / 200) for i in range(201)]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    axes[0].semilogx(eps, d["modulus ratio E/E_max [-]"], "o", label="DEM, last cycle")
    axes[0].semilogx(eps, [s / summary["small-strain modulus E_max [Pa]"] for s in d["secant modulus of the first cycle [Pa]"]],
                     "x", color="grey", label="DEM, first cycle")
    if ref is not None:
        axes[0].semilogx(xs, [1 / (1 + x / ref) for x in xs], "k--",
                         label="Hardin-Drnevich, eps_ref = %.2g" % ref)
    axes[0].set_xlabel("axial strain amplitude")
    axes[0].set_ylabel("E / E_max")
    axes[0].set_ylim(0, 1.1)
    axes[0].set_title("E_max = %.1f MPa (first loading)" % (summary["small-strain modulus E_max [Pa]"] / 1e6))
    axes[0].legend()
    axes[1].semilogx(eps, d["damping ratio [-]"], "o", label="DEM, last cycle")
    axes[1].semilogx(eps, d["damping ratio of the first cycle [-]"], "x", color="grey", label="DEM, first cycle")
    if ref is not None and dmin is not None:
        axes[1].semilogx(xs, [dmin + (dmax - dmin) * (1 - 1 / (1 + x / ref)) for x in xs], "k--",
                         label="D_min + (D_max - D_min)(1 - E/E_max)")
    axes[1].set_xlabel("axial strain amplitude")
    axes[1].set_ylabel("damping ratio D")
    axes[1].legend()
    fig.suptitle("Modulus reduction and damping, confining pressure %.0f kPa" % (summary["confining pressure [Pa]"] / 1e3))
    save(fig, os.path.join(plots, "modulus_reduction.png"))


def loops(out, plots, summary):
    fig, ax = plt.subplots(figsize=(6, 5))
    for a, h in case_tables(out, summary["amplitudes"], "history.csv"):
        last = max(h["cycle [-]"])
        rows = [k for k, c in enumerate(h["cycle [-]"]) if c == last]
        if len(rows) < 4:
            continue
        amp = a["strain amplitude"]
        e = [h["axial strain [-]"][k] / amp for k in rows]
        q = [h["deviator stress [Pa]"][k] for k in rows]
        q0 = sum(q) / len(q)
        emax = summary["small-strain modulus E_max [Pa]"]
        ax.plot(e, [(x - q0) / (emax * amp) for x in q], label="%.0e" % amp)
    ax.set_xlabel("axial strain / amplitude")
    ax.set_ylabel("(q - mean q) / (E_max x amplitude)")
    ax.set_title("Last loop of each amplitude")
    ax.legend(title="amplitude", fontsize=8)
    save(fig, os.path.join(plots, "loops.png"))


def accumulation(out, plots, summary):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for a, c in case_tables(out, summary["amplitudes"], "cycles.csv"):
        label = "%.0e" % a["strain amplitude"]
        axes[0].plot(c["cycle"], [s / 1e6 for s in c["secant modulus [Pa]"]], "o-", label=label)
        axes[1].plot(c["cycle"], c["damping ratio [-]"], "o-", label=label)
        axes[2].plot(c["cycle"], c["accumulated volumetric strain [-]"], "o-", label=label)
    axes[0].set_ylabel("secant modulus [MPa]")
    axes[1].set_ylabel("damping ratio")
    axes[2].set_ylabel("accumulated volumetric strain")
    axes[2].set_title("contraction positive", fontsize=9)
    for ax in axes:
        ax.set_xlabel("cycle")
    axes[2].legend(title="amplitude", fontsize=8)
    fig.tight_layout()
    save(fig, os.path.join(plots, "accumulation.png"))


def resistance(out, plots, summary):
    p0 = summary["confining pressure [Pa]"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    resistance_curve(axes[0], out, summary, "o-", "DEM")
    axes[0].legend()
    for s, h in case_tables(out, summary["stress ratios"], "history.csv"):
        t0, period = h["time [s]"][0], summary["cycle period [s]"]
        n = [(t - t0) / period for t in h["time [s]"]]
        axes[1].plot(n, [p / p0 for p in h["mean stress [Pa]"]], label="CSR %.3g" % s["cyclic stress ratio"])
    axes[1].axhline(summary["liquefaction mean stress ratio"], color="k", ls=":", lw=1)
    axes[1].set_xlabel("cycles")
    axes[1].set_ylabel("p' / p0")
    axes[1].legend(fontsize=8)
    fig.suptitle("Constant-volume cyclic loading from p0 = %.0f kPa" % (p0 / 1e3))
    save(fig, os.path.join(plots, "cyclic_resistance.png"))

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for s, h in case_tables(out, summary["stress ratios"], "history.csv"):
        label = "CSR %.3g" % s["cyclic stress ratio"]
        axes[0].plot([p / 1e3 for p in h["mean stress [Pa]"]], [q / 1e3 for q in h["deviator stress [Pa]"]], lw=0.8,
                     label=label)
        axes[1].plot([100 * e for e in h["axial strain [-]"]], [q / 1e3 for q in h["deviator stress [Pa]"]], lw=0.8,
                     label=label)
    axes[0].set_xlabel("mean effective stress p' [kPa]")
    axes[0].set_ylabel("deviator q [kPa]")
    axes[0].set_title("stress paths")
    axes[1].set_xlabel("axial strain [%]")
    axes[1].set_ylabel("deviator q [kPa]")
    axes[1].legend(fontsize=8)
    save(fig, os.path.join(plots, "stress_paths.png"))


def resistance_curve(ax, out, summary, style, label):
    """CSR against the cycles to liquefaction (log), the fit CSR = a N^-b beside."""
    pts = [(s["cycles to liquefaction"], s["cyclic stress ratio"]) for s in summary["stress ratios"]
           if s["liquefied"] and s["cycles to liquefaction"]]
    if pts:
        ax.semilogx([p[0] for p in pts], [p[1] for p in pts], style, label=label)
    a, b = summary["resistance curve factor a"], summary["resistance curve exponent b (CSR = a N^-b)"]
    if a is not None and b is not None and pts:
        lo, hi = math.log10(min(p[0] for p in pts)) - 0.3, math.log10(max(p[0] for p in pts)) + 0.3
        xs = [10 ** (lo + (hi - lo) * i / 100) for i in range(101)]
        ax.semilogx(xs, [a * x ** -b for x in xs], "k:", lw=1)
    ax.set_xlabel("cycles to liquefaction N")
    ax.set_ylabel("cyclic stress ratio q_cyc / (2 p0)")


def compare(png, folders):
    import json
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k, spec in enumerate(folders):
        out, _, label = spec.partition("=")
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        resistance_curve(ax, out, summary, "os^vd"[k % 5] + "-", label or os.path.basename(out))
    ax.legend()
    ax.set_title("Cyclic resistance at constant volume")
    save(fig, png)


def main():
    if len(sys.argv) > 2 and sys.argv[1] == "--compare":
        compare(sys.argv[2], sys.argv[3:])
        return
    out, plots, summary = results_of_command_line()
    if summary.get("test") == "cyclic resistance":
        resistance(out, plots, summary)
        return
    modulus_reduction(out, plots, summary)
    loops(out, plots, summary)
    accumulation(out, plots, summary)


if __name__ == "__main__":
    main()
