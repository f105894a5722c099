"""What the figure scripts share: reading demfem's CSV files, saving a figure atomically."""
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_rows(path):
    """The rows of a CSV file (comment lines start with '#') as dicts of strings."""
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    return [dict(zip(rows[0], r)) for r in rows[1:]]


def read_csv(path):
    """A numeric CSV file as {column: list of floats}."""
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    header, data = rows[0], rows[1:]
    return {name: [float(r[k]) for r in data] for k, name in enumerate(header)}


def save(fig, path, dpi=150):
    """Write the figure to path through a temporary file, then close it."""
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
    os.replace(tmp, path)
    plt.close(fig)
