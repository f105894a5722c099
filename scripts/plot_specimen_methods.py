#!/usr/bin/env python3
"""Compare specimens made two ways (textbook Fig. 2-4): plot_specimen_methods.py OUT DIR...

Each DIR is the results folder of a direct shear run (its gradation.csv and
summary.json); OUT is the PNG to write: the gradation curves on one figure, with the
method and porosity of each specimen in the legend.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(out, folders):
    fig, ax = plt.subplots(figsize=(6, 4))
    for folder in folders:
        summary = json.load(open(os.path.join(folder, "summary.json")))
        with open(os.path.join(folder, "gradation.csv")) as f:
            rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))][1:]
        d = [float(r[0]) * 1e3 for r in rows]
        p = [float(r[1]) * 100 for r in rows]
        ax.plot(d, p, label="%s: porosity %.3f" % (summary.get("specimen method", folder),
                                                    summary["specimen porosity"]))
    ax.set_xlabel("particle diameter [mm]")
    ax.set_ylabel("mass passing [%]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=150, bbox_inches="tight")
    os.replace(tmp, out)
    print(out)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
