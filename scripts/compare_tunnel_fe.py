#!/usr/bin/env python3
"""The tunnel by DEM beside the same tunnel by FE: at each release both models share, the
maximum surface settlement (the DEM's largest gauge and its fitted Gaussian's), the trough
width i (the DEM's least-squares Gaussian and, for
both, the Gaussian of the trough's volume and maximum, i = V / (sqrt(2 pi) S_max), what the FE
study reports), K = i / z0 and the ground loss (the trough's volume over the tunnel's area).
Writes FIGURES/comparison.csv and FIGURES/comparison.png (the troughs of both models at each
shared release) and prints the table.

Usage: compare_tunnel_fe.py DEM_RESULTS FE_RESULTS FIGURES
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_common import read_csv, save  # noqa: E402


def shared_stages(dem, fe_history):
    """(release, the DEM's stage number, the FE history's row) for each release both have."""
    shared = []
    for k, s in enumerate(dem["stages"]):
        for j, r in enumerate(fe_history["release [-]"]):
            if k > 0 and abs(r - s["release"]) < 1e-9:
                shared.append((s["release"], k, j))
    return shared


def main(dem_dir, fe_dir, figures):
    with open(os.path.join(dem_dir, "summary.json")) as f:
        dem = json.load(f)
    fe = read_csv(os.path.join(fe_dir, "history.csv"))
    area = math.pi * (0.5 * dem["diameter [m]"]) ** 2
    z0 = dem["axis depth [m]"]
    rows = []
    for release, k, j in shared_stages(dem, fe):
        s = dem["stages"][k]
        s_max = s["fitted maximum settlement [m]"]
        i_volume = s["trough area [m^2/m]"] / (math.sqrt(2 * math.pi) * s_max) if s_max > 0 else float("nan")
        rows.append({
            "release [-]": release,
            "DEM largest gauge settlement [m]": s["maximum settlement [m]"],
            "DEM fitted maximum settlement [m]": s_max,
            "FE maximum settlement [m]": fe["surface settlement [m]"][j],
            "DEM trough width i by the fit [m]": s["trough width i [m]"],
            "DEM trough width i by the volume [m]": i_volume,
            "FE trough width i by the volume [m]": fe["trough width i [m]"][j],
            "DEM K by the fit": s["trough width i [m]"] / z0,
            "FE K": fe["trough width i [m]"][j] / z0,
            "DEM ground loss [%]": s["ground loss [%]"],
            "FE ground loss [%]": fe["volume loss [%]"][j],
            "DEM tunnel loss [%]": s["tunnel loss [%]"],
        })
    if not rows:
        sys.exit("compare_tunnel_fe.py: no release shared by %s and %s" % (dem_dir, fe_dir))
    os.makedirs(figures, exist_ok=True)
    keys = list(rows[0])
    with open(os.path.join(figures, "comparison.csv"), "w") as f:
        f.write("# the tunnel by DEM (%s) and by FE (%s) at the releases both have; tunnel area %.6g m^2\n"
                % (dem_dir, fe_dir, area))
        f.write(",".join(keys) + "\n")
        for r in rows:
            f.write(",".join("%.6g" % r[key] for key in keys) + "\n")
    print("| release | S_max DEM (largest gauge, fit) / FE [mm] | i DEM (fit, volume) / FE [m] | K DEM (fit) / FE "
          "| ground loss DEM / FE [%] |")
    print("|---:|---:|---:|---:|---:|")
    for r in rows:
        print("| %.0f %% | %.1f, %.1f / %.1f | %.2f, %.2f / %.2f | %.2f / %.2f | %.2f / %.2f |" % (
            100 * r["release [-]"], 1e3 * r["DEM largest gauge settlement [m]"],
            1e3 * r["DEM fitted maximum settlement [m]"], 1e3 * r["FE maximum settlement [m]"],
            r["DEM trough width i by the fit [m]"], r["DEM trough width i by the volume [m]"],
            r["FE trough width i by the volume [m]"], r["DEM K by the fit"], r["FE K"], r["DEM ground loss [%]"],
            r["FE ground loss [%]"]))

    # The troughs: the DEM's gauges (both sides of the axis) and the FE's surface (half the
    # section, mirrored).
    dem_trough = read_csv(os.path.join(dem_dir, "trough.csv"))
    fe_trough = read_csv(os.path.join(fe_dir, "trough.csv"))
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for release, k, j in shared_stages(dem, fe):
        keep = [n for n, s in enumerate(dem_trough["stage"]) if int(s) == k]
        line, = ax.plot([dem_trough["x [m]"][n] for n in keep],
                        [1e3 * dem_trough["settlement [m]"][n] for n in keep], "o", ms=3,
                        label="DEM, release %.0f %%" % (100 * release))
        x = [v for n, v in enumerate(fe_trough["x [m]"]) if abs(fe_trough["release [-]"][n] - release) < 1e-9]
        w = [v for n, v in enumerate(fe_trough["settlement [m]"])
             if abs(fe_trough["release [-]"][n] - release) < 1e-9]
        order = sorted(range(len(x)), key=lambda n: x[n])
        xs = [-x[n] for n in reversed(order)] + [x[n] for n in order]
        ws = [1e3 * w[n] for n in reversed(order)] + [1e3 * w[n] for n in order]
        ax.plot(xs, ws, "-", color=line.get_color(), lw=1.2, label="FE, release %.0f %%" % (100 * release))
    ax.invert_yaxis()
    ax.set_xlim(-dem["ground width [m]"] / 2, dem["ground width [m]"] / 2)
    ax.set_xlabel("x from the axis [m]")
    ax.set_ylabel("surface settlement [mm]")
    ax.set_title("The same tunnel by DEM (points) and by FE (lines, the DEM's calibrated strength)")
    ax.legend(fontsize=7, ncol=2)
    save(fig, os.path.join(figures, "comparison.png"))


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
