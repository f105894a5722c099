#!/usr/bin/python3
"""The results table of bench/run.sh: reads the raw key=value lines (one per run) and
prints Markdown, one row per case and engine (bench/README.md, "Reading RESULTS.md").

  report.py RAW FIRST_THREADS LAST_THREADS
"""

import math
import statistics
import sys

MEAN_RADIUS, DENSITY, GRAVITY, THICKNESS = 1e-3, 2630.0, 9.81, 1.0
CN_TOLERANCE = 0.02    # a peer's contacts per particle within 2 % of demfem's
KE_AT_REST = 1e-3      # kinetic energy below 1e-3 x N m g r: the bed is at rest


def parse(path):
    runs = []
    with open(path) as f:
        for line in f:
            d = {}
            for kv in line.split():
                if "=" in kv:
                    k, v = kv.split("=", 1)
                    d[k] = v
            if "engine" in d:
                runs.append(d)
    return runs


def num(d, key):
    try:
        return float(d[key])
    except (KeyError, ValueError):
        return math.nan


def median(values):
    values = [v for v in values if not math.isnan(v)]
    return statistics.median(values) if values else math.nan


def fmt(x, f="%.3g"):
    return "-" if x is None or math.isnan(x) else f % x


def rng(values):
    values = [v for v in values if not math.isnan(v)]
    return "%.2f-%.2f" % (min(values) / 1e6, max(values) / 1e6) if values else "-"


def main(raw, first_t, last_t):
    runs = parse(raw)
    cases, engines = [], []
    for r in runs:
        if r["case"] not in cases:
            cases.append(r["case"])
        if r["engine"] not in engines:
            engines.append(r["engine"])
    print("| case | engine | N | law | dt [s] | particle-steps/s, %s thread(s) | particle-steps/s, %s threads "
          "| speed-up %s/%s | speed-up %s/%s, interleaved | range [M/s], %s / %s | demfem / this, %s thread(s) | demfem / this, %s threads "
          "| peak RSS bytes/particle, %s thread(s) | bytes/particle (model), %s thread(s) | contacts/particle | kinetic energy [J] "
          "| rebuilds | sanity | same result for all thread counts |"
          % (first_t, last_t, last_t, first_t, last_t, first_t, first_t, last_t, first_t, last_t, first_t, first_t))
    print("|---|---|---:|---|---:|---:|---:|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---|---|")
    for c in cases:
        by_engine = {e: [r for r in runs if r["case"] == c and r["engine"] == e] for e in engines}
        speed = {}
        for e, rs in by_engine.items():
            ok = [r for r in rs if "failed" not in r]
            speed[e] = (median([num(r, "particle_steps_per_second") for r in ok if r["threads_requested"] == first_t]),
                        median([num(r, "particle_steps_per_second") for r in ok if r["threads_requested"] == last_t]))
        ref = by_engine.get("demfem", [])
        ref_cn = median([num(r, "contacts_per_particle") for r in ref])
        for e, rs in by_engine.items():
            if not rs:
                continue
            ok = [r for r in rs if "failed" not in r]
            failed = len(rs) - len(ok)
            first = [r for r in ok if r["threads_requested"] == first_t]
            dim = int(rs[0].get("dim", 3))
            n = int(rs[0].get("n", 0))
            law = rs[0].get("law", "?")
            p1, p2 = speed[e]
            r1 = rng([num(r, "particle_steps_per_second") for r in ok if r["threads_requested"] == first_t])
            r2 = rng([num(r, "particle_steps_per_second") for r in ok if r["threads_requested"] == last_t])
            up = p2 / p1 if p1 > 0 else math.nan
            # Runs whose timed steps alternate the two thread counts: median (range).
            inter = [num(r, "interleaved_speed_up") for r in ok if r["threads_requested"] == "interleaved"]
            inter = [v for v in inter if not math.isnan(v)]
            inter = "%.2f (%.2f-%.2f)" % (median(inter), min(inter), max(inter)) if inter else "-"
            label = e
            d1, d2 = speed.get("demfem", (math.nan, math.nan))
            ratio1 = d1 / p1 if e != "demfem" and p1 > 0 else math.nan
            ratio2 = d2 / p2 if e != "demfem" and p2 > 0 else math.nan
            if e not in ("demfem", "demfem_portable"):
                grids = {r.get("grid") for r in ok if r["threads_requested"] == last_t and r.get("grid")}
                if grids:
                    label = "%s (grid %s)" % (e, ", ".join(sorted(grids)))
            cn = median([num(r, "contacts_per_particle") for r in ok])
            ke = median([num(r, "kinetic_energy") for r in ok])
            mass = DENSITY * (math.pi * MEAN_RADIUS ** 2 * THICKNESS if dim == 2
                              else 4.0 / 3.0 * math.pi * MEAN_RADIUS ** 3)
            at_rest = ke < KE_AT_REST * n * mass * GRAVITY * MEAN_RADIUS
            same_cn = e == "demfem" or (not math.isnan(ref_cn) and abs(cn / ref_cn - 1) <= CN_TOLERANCE)
            sanity = []
            if not at_rest:
                sanity.append("NOT AT REST")
            if not same_cn:
                sanity.append("CONTACTS DIFFER" if not math.isnan(ref_cn) else "no demfem run")
            if failed:
                sanity.append("%d runs FAILED" % failed)
            sanity = ", ".join(sanity) if sanity else "ok"
            if e in ("demfem", "demfem_portable"):
                label = e
            if e == "yade" and dim == 2:
                label = "yade (no true 2D: spheres in the plane with disc mass and inertia)"
            same = "-"
            if e == "demfem":
                sums = {r.get("checksum") for r in ok}
                same = "yes" if len(sums) == 1 else "NO (%d different)" % len(sums)
            elif e == "demfem_portable":
                # The same bits as the native build: one checksum over both builds' runs.
                sums = {r.get("checksum") for r in ok}
                native = {r.get("checksum") for r in by_engine.get("demfem", []) if "failed" not in r}
                same = "yes" if len(sums) == 1 else "NO (%d different)" % len(sums)
                if native:
                    same += ", as native" if sums == native else ", NOT AS NATIVE"
            print("| %s | %s | %d | %s | %s | %s | %s | %s | %s | %s / %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |"
                  % (c, label, n, law, fmt(median([num(r, "time_step") for r in ok])),
                     fmt(p1), fmt(p2), fmt(up, "%.2f"), inter, r1, r2, fmt(ratio1, "%.2f"), fmt(ratio2, "%.2f"),
                     fmt(median([num(r, "peak_rss_bytes_per_particle") for r in first]), "%.0f"),
                     fmt(median([num(r, "bytes_per_particle") for r in first]), "%.0f"),
                     fmt(cn, "%.3f"), fmt(ke, "%.2g"),
                     fmt(median([num(r, "rebuilds") for r in ok]), "%.0f"), sanity, same))
    targets(runs, cases, engines, first_t, last_t)


def ratio(a, b):
    return a / b if b > 0 else math.nan


def targets(runs, cases, engines, first_t, last_t):
    """demfem against each peer's fastest style (issue 30's targets), per case and thread
    count: native and portable demfem over the faster LAMMPS style and over LIGGGHTS."""
    if not any(e.startswith("lammps") or e == "liggghts" for e in engines):
        return
    print()
    print("| case | threads (ranks) | demfem native [M/s] | demfem portable [M/s] | portable / native "
          "| faster LAMMPS style [M/s] | native / LAMMPS | portable / LAMMPS | LIGGGHTS [M/s] "
          "| native / LIGGGHTS | portable / LIGGGHTS |")
    print("|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|")

    def med(c, e, t):
        return median([num(r, "particle_steps_per_second") for r in runs
                       if r["case"] == c and r["engine"] == e and r["threads_requested"] == t
                       and "failed" not in r])

    for c in cases:
        for t in sorted({first_t, last_t}, key=int):
            nat, por = med(c, "demfem", t), med(c, "demfem_portable", t)
            lam = {e: med(c, e, t) for e in ("lammps", "lammps_classic")}
            lam = {e: v for e, v in lam.items() if not math.isnan(v)}
            best = max(lam, key=lam.get) if lam else None
            lv = lam[best] if best else math.nan
            lig = med(c, "liggghts", t)
            print("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |"
                  % (c, t, fmt(nat / 1e6, "%.2f"), fmt(por / 1e6, "%.2f"), fmt(ratio(por, nat), "%.2f"),
                     "%s (%s)" % (fmt(lv / 1e6, "%.2f"), best) if best else "-",
                     fmt(ratio(nat, lv), "%.2f"), fmt(ratio(por, lv), "%.2f"), fmt(lig / 1e6, "%.2f"),
                     fmt(ratio(nat, lig), "%.2f"), fmt(ratio(por, lig), "%.2f")))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3])
