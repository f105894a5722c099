#!/usr/bin/python3
"""Run the settled-bed cases of bench_settled_bed in LAMMPS, LIGGGHTS and YADE.

bench/run.sh calls this script for its engines `lammps`, `liggghts` and `yade`
(bench/README.md, "Other codes"):

  peers.py available ENGINE                  exit 0 if the code is installed
  peers.py describe ENGINE                   one line: the code and its version
  peers.py prepare ENGINE DIR CACHE DT CASE-OPTIONS...
      turn demfem's settled packing CACHE (CSV x,y[,z],r) into ENGINE's input in DIR
      (once; not timed) for the time step DT
  peers.py run ENGINE DIR THREADS STEPS CASE-OPTIONS...
      one timed run: print ONE line of key=value pairs
  peers.py analyse DIM BOX FILE              coordination number of a packing file

The model is the one of bench_settled_bed (bench/README.md): the same packing, radii,
density, gravity, closed box, time step, contact stiffnesses and damping; how each code's
laws are mapped onto demfem's is explained in bench/README.md ("Parameter mapping").
Needs python3 with numpy and scipy (Debian: python3-numpy, python3-scipy).
"""

import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np

# The case's constants: the same as in bench/settled_bed.cc.
MEAN_RADIUS = 1e-3        # [m]
DENSITY = 2630.0          # [kg/m^3]
FRICTION = 0.5
GRAVITY = 9.81            # [m/s^2]
K_CONTACT = 1e5           # linear k_n = k_s of one contact [N/m]
YOUNG = 70e6              # Hertz E [Pa]
POISSON = 0.3
RESTITUTION = 0.5
DISC_THICKNESS = 1.0      # 2D discs [m]
RESETTLE_DAMPING = 0.7    # demfem's (and YADE's) local damping of the untimed steps
SKIN = 0.25 * MEAN_RADIUS  # demfem's default Verlet skin: a quarter of the mean radius

LN_E = math.log(RESTITUTION)
BETA = -LN_E / math.sqrt(math.pi ** 2 + LN_E ** 2)  # damping ratio 0.2155
SHEAR = YOUNG / (2 * (1 + POISSON))
E_STAR = YOUNG / (2 * (1 - POISSON ** 2))   # two bodies of one material
G_STAR = SHEAR / (2 * (2 - POISSON))


def physical_cores():
    """Cores (not hardware threads) this process may run on: Open MPI's --map-by core
    counts those."""
    allowed = os.sched_getaffinity(0)
    cores = set()
    try:
        cpu = None
        with open("/proc/cpuinfo") as f:
            info = {}
            for line in f.read().split("\n"):
                if ":" in line:
                    k, v = [t.strip() for t in line.split(":", 1)]
                    info[k] = v
                elif info:
                    cpu = int(info.get("processor", -1))
                    if cpu in allowed:
                        cores.add((info.get("physical id"), info.get("core id", cpu)))
                    info = {}
    except (OSError, ValueError):
        pass
    return len(cores) or len(allowed)


def mpirun(ranks):
    """The mpirun command line for `ranks` ranks: each rank bound to a core of its own where
    the machine has enough (PEER_BIND=none: not bound), idle ranks yielding the core."""
    cmd = ["mpirun"]
    if os.geteuid() == 0:
        cmd.append("--allow-run-as-root")
    if ranks <= physical_cores() and os.environ.get("PEER_BIND", "core") == "core":
        cmd += ["--map-by", "core", "--bind-to", "core"]
    else:
        cmd += ["--oversubscribe", "--bind-to", "none"]
    # Idle ranks yield the core (as demfem runs with GOMP_SPINCOUNT=2000): on a shared
    # machine a busy-polling rank waits for a partner that the scheduler has taken off its core.
    if os.environ.get("PEER_MPI_YIELD", "1") == "1":
        cmd += ["--mca", "mpi_yield_when_idle", "1"]
    return cmd + ["-np", str(ranks)]


def rank_grid(dim, ranks):
    """The `processors` grid that gives every rank its share of the particles: the bed lies
    on the floor and fills only the lower part of its box, so the box is cut across the floor
    (x and y in 3D, x in 2D) and never along the height, where LAMMPS's default grid cuts it
    (the longest side) and gives one rank nearly all the particles. PEER_GRID=default: the
    codes' own choice."""
    if os.environ.get("PEER_GRID", "floor") == "default":
        return None
    if dim == 2:
        return (ranks, 1, 1)
    px = ranks
    for p in range(int(math.isqrt(ranks)), 0, -1):
        if ranks % p == 0:
            px = ranks // p
            break
    return (px, ranks // px, 1)


def restitution_for_beta(beta):
    """e of a linear spring-dashpot of damping ratio beta."""
    return math.exp(-math.pi * beta / math.sqrt(1 - beta * beta))


def tsuji_alpha(e):
    """LAMMPS pair granular `damping tsuji`: eta_n = alpha(e) sqrt(m_eff k_nd)."""
    return (1.2728 - 4.2783 * e + 11.087 * e ** 2 - 22.348 * e ** 3 + 27.467 * e ** 4
            - 18.022 * e ** 5 + 4.8218 * e ** 6)


def tsuji_input_for(alpha):
    """The e to give LAMMPS's tsuji damping so that alpha(e) = alpha (bisection)."""
    lo, hi = 0.0, 1.0  # alpha decreases with e on [0, 1]
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if tsuji_alpha(mid) > alpha:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


# ---------------------------------------------------------------------------
# Case options and the packing
# ---------------------------------------------------------------------------

def case_options(args):
    """The options of bench_settled_bed that matter here."""
    o = {"dim": 3, "n": 10000, "law": "linear", "radius_ratio": 1.5, "resettle_steps": 500}
    i = 0
    while i < len(args):
        key = args[i]
        val = args[i + 1] if i + 1 < len(args) else None
        if key == "--dim":
            o["dim"] = int(val)
        elif key == "--n":
            o["n"] = int(val)
        elif key == "--law":
            o["law"] = val
        elif key == "--radius-ratio":
            o["radius_ratio"] = float(val)
        elif key == "--resettle-steps":
            o["resettle_steps"] = int(val)
        i += 2
    return o


def read_cache(path):
    box = None
    header = 0
    with open(path) as f:
        for line in f:
            if line.startswith("# box"):
                box = [float(v) for v in line.split()[2:]]
            if line.startswith("#") or line.startswith("x,"):
                header += 1
                continue
            break
    data = np.loadtxt(path, delimiter=",", skiprows=header, ndmin=2)
    dim = len(box)
    return dim, np.array(box), data[:, :dim], data[:, dim]


def masses(dim, r):
    if dim == 2:
        return DENSITY * math.pi * r ** 2 * DISC_THICKNESS
    return DENSITY * 4.0 / 3.0 * math.pi * r ** 3


def mean_overlap(dim, x, r):
    """Mean overlap [m] of the touching particle pairs of a packing."""
    from scipy.spatial import cKDTree
    x = np.asarray(x)[:, :dim]
    pairs = cKDTree(x).query_pairs(2.0 * r.max(), output_type="ndarray")
    u = r[pairs[:, 0]] + r[pairs[:, 1]] - np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
    u = u[u > 0]
    return float(u.mean()) if len(u) else 0.0


def coordination(dim, box, x, r):
    """(2 x touching particle pairs + touching wall contacts) / N, as demfem counts them."""
    from scipy.spatial import cKDTree
    x = np.asarray(x)[:, :dim]
    tree = cKDTree(x)
    pairs = tree.query_pairs(2.0 * r.max(), output_type="ndarray")
    d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
    touching = int(np.count_nonzero(d < r[pairs[:, 0]] + r[pairs[:, 1]]))
    walls = 0
    for k in range(dim):
        walls += int(np.count_nonzero(x[:, k] < r)) + int(np.count_nonzero(box[k] - x[:, k] < r))
    return (2.0 * touching + walls) / len(r), touching, walls


# ---------------------------------------------------------------------------
# Contact parameters of each code
# ---------------------------------------------------------------------------

def radius_classes(r, count):
    """Atom types by radius (LIGGGHTS's damping is per type pair): type of each particle,
    and the mean radius of each class (classes of equal width in log r)."""
    lo, hi = math.log(r.min()), math.log(r.max())
    width = (hi - lo) / count if hi > lo else 1.0
    t = np.minimum(((np.log(r) - lo) / width).astype(int), count - 1)
    centres = np.array([r[t == c].mean() if np.any(t == c) else math.exp(lo + (c + 0.5) * width)
                        for c in range(count)])
    return t + 1, centres


def data_file(path, dim, box, x, r, types, ntypes, area_density=False):
    """LAMMPS/LIGGGHTS data file, atom_style sphere/granular: id type diameter density x y z.
    In 2D the mass must be that of demfem's disc of unit thickness, pi r^2 t rho: LAMMPS
    (this version) makes a sphere's mass 4/3 pi r^3 rho' of the density rho' in the file, so
    that gets a per-atom rho' = 3 t rho / (4 r); LIGGGHTS takes rho' as a mass per area in
    2D (pi r^2 rho'), so that gets rho' = t rho."""
    pad = 2.0 * r.max()
    lo = [-pad] * 3
    hi = [box[k] + pad for k in range(dim)] + ([] if dim == 3 else [])
    if dim == 2:
        lo[2], hi = -0.5 * pad, hi + [0.5 * pad]
    rho = np.full(len(r), DENSITY)
    if dim == 2 and area_density:
        rho = np.full(len(r), DENSITY * DISC_THICKNESS)
    elif dim == 2:
        rho = DENSITY * math.pi * r ** 2 * DISC_THICKNESS / (4.0 / 3.0 * math.pi * r ** 3)
    z = x[:, 2] if dim == 3 else np.zeros(len(r))
    with open(path, "w") as f:
        f.write("settled bed from demfem\n\n%d atoms\n%d atom types\n\n" % (len(r), ntypes))
        for k, name in enumerate("xyz"):
            f.write("%.17g %.17g %slo %shi\n" % (lo[k], hi[k], name, name))
        f.write("\nAtoms\n\n")
        rows = np.column_stack([np.arange(1, len(r) + 1), types, 2 * r, rho, x[:, 0], x[:, 1], z])
        np.savetxt(f, rows, fmt=["%d", "%d", "%.17g", "%.17g", "%.17g", "%.17g", "%.17g"])


def viscous_gamma(dim, r, dt):
    """Coefficient [N s/m] of LAMMPS/LIGGGHTS fix viscous for the untimed steps: about half
    the critical damping of a mean particle on its contacts (demfem's time step is 0.8 of
    sqrt(m / k) for the stiffest particle, so sqrt(k/m) is about 0.8/dt)."""
    return 0.5 * masses(dim, np.array([r.mean()]))[0] * 0.8 / dt


def classic_gamma(cfg, wall):
    """gamma_n [1/s; for Hertz 1/(m s)] of LAMMPS's classic gran/hooke/history and gran/hertz/history: their
    normal dashpot is m_eff gamma_n v_n (times sqrt(delta R_eff) for Hertz) with one gamma_n
    for all contacts, so it matches demfem's c = 2 beta sqrt(m_c k) only for one effective
    mass and (Hertz) one overlap: those of two mean particles (a mean particle at a wall)
    at the mean overlap of the settled packing."""
    m = cfg["mean_mass"] * (1.0 if wall else 0.5)
    if cfg["law"] == "linear":
        return 2 * BETA * math.sqrt(K_CONTACT / m)
    reff = cfg["mean_radius"] * (1.0 if wall else 0.5)
    # (A packing without touching pairs: the overlap of a mean particle's weight.)
    overlap = cfg["mean_overlap"] or (m * GRAVITY / (4.0 / 3.0 * E_STAR * math.sqrt(reff))) ** (2.0 / 3.0)
    a = math.sqrt(reff * overlap)
    return 2 * BETA * math.sqrt(2 * E_STAR / (m * a))


def lammps_grid(cfg, ranks):
    grid = rank_grid(cfg["dim"], ranks)
    return ["processors %d %d %d" % grid] if grid else []


def lammps_deck(cfg, steps, resettle, ranks, classic=False):
    dim, law = cfg["dim"], cfg["law"]
    if classic:
        # F = k_n delta - m_eff gamma_n v_n (Hertz: times sqrt(delta R_eff)): k_n = 1e5 N/m,
        # k_t = 1e5 N/m for hooke; k_n = 4/3 E*, k_t = 8 G* for hertz (bench/README.md).
        kn, kt = (K_CONTACT, K_CONTACT) if law == "linear" else (4.0 / 3.0 * E_STAR, 8 * G_STAR)
        style = "hooke/history" if law == "linear" else "hertz/history"

        def model(wall):
            return "%.17g %.17g %.17g 0.0 %g 0" % (kn, kt, classic_gamma(cfg, wall), FRICTION)
        pair = ["pair_style gran/%s %s" % (style, model(False)), "pair_coeff * *"]
        wall_model = "%s %s" % (style, model(True))
    else:
        if law == "linear":
            e = tsuji_input_for(2 * BETA)
            model = ("hooke %.17g %.17g tangential linear_history %.17g 0.0 %g damping tsuji"
                     % (K_CONTACT, e, K_CONTACT, FRICTION))
        else:
            e = tsuji_input_for(2 * BETA * math.sqrt(1.5))
            model = ("hertz %.17g %.17g tangential mindlin/force %.17g 0.0 %g damping tsuji"
                     % (4.0 / 3.0 * E_STAR, e, 8 * G_STAR, FRICTION))
        pair = ["pair_style granular", "pair_coeff * * " + model]
        wall_model = "granular " + model
    box = cfg["box"]
    g = "0 0 -1" if dim == 3 else "0 -1 0"
    lines = [
        "units si", "dimension %d" % dim, "atom_style sphere",
        "boundary f f %s" % ("f" if dim == 3 else "p"),
        "comm_modify vel yes"] + lammps_grid(cfg, ranks) + ["read_data data.txt"] + pair + [
        "neighbor %.17g bin" % SKIN, "neigh_modify delay 0 every 1 check yes",
        "timestep %.17g" % cfg["dt"],
        "fix grav all gravity %g vector %s" % (GRAVITY, g),
    ]
    for k, name in enumerate("xyz"[:dim]):
        lines.append("fix w%s all wall/gran %s %splane 0.0 %.17g" % (name, wall_model, name, box[k]))
    lines.append("fix integ all nve/sphere" + (" disc" if dim == 2 else ""))
    if dim == 2:
        lines.append("fix flat all enforce2d")
    lines += [
        "compute erot all erotate/sphere",
        "thermo_style custom step atoms ke c_erot", "thermo_modify norm no",
        "thermo %d" % max(resettle, 1),
        "fix damp all viscous %.17g" % cfg["viscous"],
        "run %d" % resettle, "unfix damp",
        "thermo %d" % steps,
        "run %d" % steps,
        "write_dump all custom final.dump id x y z radius vx vy vz modify sort id format float %.17g",
    ]
    return "\n".join(lines) + "\n"


def liggghts_deck(cfg, steps, resettle, ranks):
    dim, law, nt = cfg["dim"], cfg["law"], cfg["ntypes"]
    wall_type = nt  # the last type: walls
    box = cfg["box"]

    def pairs(values):
        return " ".join("%.17g" % v for row in values for v in row)

    lines = ["atom_style granular", "atom_modify map array",
             "boundary f f %s" % ("f" if dim == 3 else "p"), "newton off",
             "communicate single vel yes", "units si", "dimension %d" % dim] + lammps_grid(cfg, ranks) + [
             "read_data data.txt",
             "neighbor %.17g bin" % SKIN, "neigh_modify delay 0"]
    if law == "linear":
        # Damping per type pair: gamma_n m_eff = 2 beta sqrt(k m_eff) at the class radii.
        m = masses(dim, np.array(cfg["class_radii"]))
        gam = [[0.0] * nt for _ in range(nt)]
        for i in range(nt):
            for j in range(nt):
                if i == wall_type - 1 and j == wall_type - 1:
                    meff = m.mean()
                elif i == wall_type - 1:
                    meff = m[j]
                elif j == wall_type - 1:
                    meff = m[i]
                else:
                    meff = m[i] * m[j] / (m[i] + m[j])
                gam[i][j] = 2 * BETA * math.sqrt(K_CONTACT / meff)
        full = [[K_CONTACT] * nt for _ in range(nt)]
        zero = [[0.0] * nt for _ in range(nt)]
        mu = [[FRICTION] * nt for _ in range(nt)]
        lines += ["fix m1 all property/global kn peratomtypepair %d %s" % (nt, pairs(full)),
                  "fix m2 all property/global kt peratomtypepair %d %s" % (nt, pairs(full)),
                  "fix m3 all property/global gamman peratomtypepair %d %s" % (nt, pairs(gam)),
                  "fix m4 all property/global gammat peratomtypepair %d %s" % (nt, pairs(zero)),
                  "fix m5 all property/global coefficientFriction peratomtypepair %d %s" % (nt, pairs(mu))]
        model = "model hooke/stiffness tangential history"
    else:
        # LIGGGHTS's Hertz dashpot has a factor sqrt(5/6) that demfem's has not: give it the
        # restitution whose beta is demfem's beta / sqrt(5/6).
        e = restitution_for_beta(BETA / math.sqrt(5.0 / 6.0))
        lines += ["fix m1 all property/global youngsModulus peratomtype %s" % " ".join(["%.17g" % YOUNG] * nt),
                  "fix m2 all property/global poissonsRatio peratomtype %s" % " ".join(["%.17g" % POISSON] * nt),
                  "fix m3 all property/global coefficientRestitution peratomtypepair %d %s"
                  % (nt, pairs([[e] * nt for _ in range(nt)])),
                  "fix m4 all property/global coefficientFriction peratomtypepair %d %s"
                  % (nt, pairs([[FRICTION] * nt for _ in range(nt)]))]
        model = "model hertz tangential history"
    options = "tangential_damping off"
    lines += ["pair_style gran %s %s" % (model, options), "pair_coeff * *", "timestep %.17g" % cfg["dt"]]
    g = "0.0 0.0 -1.0" if dim == 3 else "0.0 -1.0 0.0"
    lines.append("fix grav all gravity %g vector %s" % (GRAVITY, g))
    for k, name in enumerate("xyz"[:dim]):
        for side, pos in (("lo", 0.0), ("hi", box[k])):
            lines.append("fix w%s%s all wall/gran %s primitive type %d %splane %.17g %s"
                         % (name, side, model, wall_type, name, pos, options))
    lines.append("fix integ all nve/sphere")
    if dim == 2:
        lines.append("fix flat all enforce2d")
    lines += ["compute erot all erotate/sphere",
              "thermo_style custom step atoms ke c_erot", "thermo_modify lost ignore norm no",
              "thermo %d" % max(resettle, 1),
              "fix damp all viscous %.17g" % cfg["viscous"],
              "run %d" % resettle, "unfix damp",
              "thermo %d" % steps, "run %d" % steps,
              "dump fin all custom 1 final.dump id x y z radius vx vy vz",
              "dump_modify fin sort id format \"%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g\"", "run 0", "undump fin"]
    return "\n".join(lines) + "\n"


YADE_SCRIPT = r'''
import json, sys, time, math
import numpy as np
from yade import utils
cfg = json.load(open("config.json"))
steps, resettle = int(sys.argv[1]), int(sys.argv[2])
dim, law, box, dt = cfg["dim"], cfg["law"], cfg["box"], cfg["dt"]
data = np.loadtxt(cfg["cache"], delimiter=",", comments="#", skiprows=cfg["header"], ndmin=2)
x, r = data[:, :dim], data[:, dim]
mu = math.atan(cfg["friction"])
if law == "linear":
    mat = O.materials.append(ViscElMat(kn=2 * cfg["k"], ks=2 * cfg["k"], cn=2 * cfg["cn_mean"],
                                       cs=0.0, frictionAngle=mu, density=cfg["density"]))
    ip2, law2 = Ip2_ViscElMat_ViscElMat_ViscElPhys(), Law2_ScGeom_ViscElPhys_Basic()
else:
    mat = O.materials.append(FrictMat(young=cfg["young"], poisson=cfg["poisson"],
                                      frictionAngle=mu, density=cfg["density"]))
    ip2 = Ip2_FrictMat_FrictMat_MindlinPhys(betan=cfg["beta"], betas=0.0)
    law2 = Law2_ScGeom_MindlinPhys_Mindlin()
# 2D: the discs are spheres in the plane z = 0 that only move in x, y and spin about z,
# with a disc's mass and moment of inertia (YADE has no 2D).
spheres = []
for i in range(len(r)):
    c = (x[i, 0], x[i, 1], x[i, 2] if dim == 3 else 0.0)
    b = utils.sphere(c, r[i], material=mat)
    if dim == 2:
        m = cfg["density"] * math.pi * r[i] ** 2 * cfg["thickness"]
        b.state.mass = m
        b.state.inertia = Vector3(0.5 * m * r[i] ** 2, 0.5 * m * r[i] ** 2, 0.5 * m * r[i] ** 2)
        b.state.blockedDOFs = "zXY"
    spheres.append(b)
O.bodies.append(spheres)
walls = []
for k in range(dim):
    walls.append(O.bodies.append(utils.wall(0.0, axis=k, sense=1, material=mat)))
    walls.append(O.bodies.append(utils.wall(box[k], axis=k, sense=-1, material=mat)))
g = Vector3(0, 0, -cfg["gravity"]) if dim == 3 else Vector3(0, -cfg["gravity"], 0)
newton = NewtonIntegrator(gravity=g, damping=cfg["local_damping"])
collider = InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()], verletDist=cfg["skin"] / 2)
O.engines = [ForceResetter(), collider,
             InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()], [ip2], [law2]),
             newton]
O.dt = dt
wall_ids = set(walls)

def fix_contacts():
    """Make the contacts that exist now match demfem's: the linear dashpot of each contact
    for its own effective mass, and the Hertz stiffness of a sphere on a flat wall (YADE takes
    the wall's radius to be the sphere's)."""
    fixed = 0
    for i in O.interactions:
        if not i.isReal:
            continue
        b1, b2 = O.bodies[i.id1], O.bodies[i.id2]
        wall = i.id1 in wall_ids or i.id2 in wall_ids
        if law == "linear":
            if wall:
                meff = (b2 if i.id1 in wall_ids else b1).state.mass
            else:
                meff = b1.state.mass * b2.state.mass / (b1.state.mass + b2.state.mass)
            i.phys.cn = 2 * cfg["beta"] * math.sqrt(meff * i.phys.kn)
            fixed += 1
        elif wall:
            i.phys.kno *= math.sqrt(2.0)
            i.phys.kso *= math.sqrt(2.0)
            fixed += 1
    return fixed

O.run(1, True)
fixed = fix_contacts()
O.run(max(resettle - 1, 0), True)
newton.damping = 0.0
fixed += fix_contacts() if law == "linear" else 0
t0 = time.time()
O.run(steps, True)
seconds = time.time() - t0
ke = utils.kineticEnergy()
pos = np.array([[b.state.pos[0], b.state.pos[1], b.state.pos[2], b.shape.radius] for b in spheres])
np.savetxt("final.dump", pos)
with open("result.txt", "w") as f:
    f.write("seconds=%.9g kinetic_energy=%.6g fixed_contacts=%d threads_used=%d\n"
            % (seconds, ke, fixed, O.numThreads))
'''


def prepare(engine, workdir, cache, dt, opts):
    dim, box, x, r = read_cache(cache)
    os.makedirs(workdir, exist_ok=True)
    cfg = {"dim": dim, "law": opts["law"], "box": list(box), "dt": dt, "n": len(r),
           "viscous": viscous_gamma(dim, r, dt), "mean_radius": float(r.mean()),
           "mean_mass": float(masses(dim, np.array([r.mean()]))[0]),
           "mean_overlap": mean_overlap(dim, x, r)}
    if engine in ("lammps", "lammps_classic", "liggghts"):
        if engine == "liggghts" and opts["law"] == "linear":
            classes = 8
            types, centres = radius_classes(r, classes)
            cfg["ntypes"] = classes + 1
            cfg["class_radii"] = list(centres)
        else:
            types = np.ones(len(r), dtype=int)
            cfg["ntypes"] = 2 if engine == "liggghts" else 1
        data_file(os.path.join(workdir, "data.txt"), dim, box, x, r, types, cfg["ntypes"],
                  area_density=engine == "liggghts")
    else:
        header = 0
        with open(cache) as f:
            for line in f:
                if line.startswith("#") or line.startswith("x,"):
                    header += 1
                else:
                    break
        mean_m = masses(dim, np.array([r.mean()]))[0]
        cfg.update({"cache": os.path.abspath(cache), "header": header, "friction": FRICTION,
                    "k": K_CONTACT, "beta": BETA,
                    "cn_mean": 2 * BETA * math.sqrt(0.5 * mean_m * K_CONTACT),
                    "density": DENSITY, "young": YOUNG, "poisson": POISSON,
                    "gravity": GRAVITY, "thickness": DISC_THICKNESS,
                    "local_damping": RESETTLE_DAMPING, "skin": SKIN})
        with open(os.path.join(workdir, "run.py"), "w") as f:
            f.write(YADE_SCRIPT)
    with open(os.path.join(workdir, "config.json"), "w") as f:
        json.dump(cfg, f, indent=1)


def rss_wrapper(workdir):
    """A launcher that records each MPI rank's peak RSS (GNU time, KiB) in rss.RANK."""
    path = os.path.abspath(os.path.join(workdir, "rss.sh"))
    with open(path, "w") as f:
        f.write('#!/bin/sh\nexec /usr/bin/time -f %%M -o "%s/rss.${OMPI_COMM_WORLD_RANK:-0}" "$@"\n'
                % os.path.abspath(workdir))
    os.chmod(path, 0o755)
    for name in os.listdir(workdir):
        if name.startswith("rss.") and name != "rss.sh":
            os.remove(os.path.join(workdir, name))
    return path


def peak_rss(workdir):
    total = 0
    for name in os.listdir(workdir):
        if name.startswith("rss.") and name != "rss.sh":
            with open(os.path.join(workdir, name)) as f:
                for line in f:
                    if line.strip().isdigit():
                        total += int(line) * 1024
    return total


def read_dump(path):
    """LAMMPS/LIGGGHTS custom dump (id x y z radius vx vy vz) -> positions, radii."""
    with open(path) as f:
        lines = f.readlines()
    start = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS")) + 1
    a = np.loadtxt(lines[start:], ndmin=2)
    a = a[np.argsort(a[:, 0])]
    return a[:, 1:4], a[:, 4]


def parse_log(text, steps):
    out = {}
    m = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs.* for %d steps" % steps, text)
    if m:
        out["seconds"] = float(m[-1][0])
        out["ranks"] = int(m[-1][1])
    # The thermo line of the last step of the timed run: step atoms ke erot.
    rows = re.findall(r"^\s*(\d+)\s+(\d+)\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)\s*$", text, re.M)
    if rows:
        out["kinetic_energy"] = float(rows[-1][2]) + float(rows[-1][3])
    mem = re.findall(r"Per MPI rank memory.*?=\s*([0-9.]+)\s*\|\s*([0-9.]+)\s*\|\s*([0-9.]+)\s*Mbytes", text)
    if not mem:
        mem = re.findall(r"Memory usage per processor = ([0-9.]+) Mbytes", text)
        mem = [(v, v, v) for v in mem]
    if mem:
        out["model_mbytes_avg"] = float(mem[-1][1])
    # Neighbour-list builds of the timed run: the first count after its loop-time line.
    timed = re.search(r"Loop time of [^\n]* for %d steps[^\n]*\n(.*?)Neighbor list builds = (\d+)"
                      % steps, text, re.S)
    if timed:
        out["rebuilds"] = int(timed.group(2))
    return out


def run(engine, workdir, threads, steps, opts):
    with open(os.path.join(workdir, "config.json")) as f:
        cfg = json.load(f)
    resettle = opts["resettle_steps"]
    wrapper = rss_wrapper(workdir)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    if engine in ("lammps", "lammps_classic"):
        with open(os.path.join(workdir, "in.bench"), "w") as f:
            f.write(lammps_deck(cfg, steps, resettle, threads, classic=engine == "lammps_classic"))
        cmd = mpirun(threads) + [wrapper, "lmp", "-in", "in.bench", "-log", "log.txt",
                                 "-screen", "none"]
    elif engine == "liggghts":
        with open(os.path.join(workdir, "in.bench"), "w") as f:
            f.write(liggghts_deck(cfg, steps, resettle, threads))
        cmd = mpirun(threads) + [wrapper, "liggghts", "-in", "in.bench",
                                 "-log", "log.txt", "-screen", "none"]
    else:
        env["OMP_NUM_THREADS"] = str(threads)
        cmd = [wrapper, "yade", "-n", "-x", "-j", str(threads), "run.py", str(steps), str(resettle)]
    t0 = time.time()
    proc = subprocess.run(cmd, cwd=workdir, env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    wall = time.time() - t0
    with open(os.path.join(workdir, "stdout.txt"), "w") as f:
        f.write(proc.stdout)
    n = cfg["n"]
    res = {"dim": cfg["dim"], "n": n, "law": cfg["law"], "threads": threads, "steps": steps}
    grid = rank_grid(cfg["dim"], threads) if engine != "yade" else None
    if grid:
        res["grid"] = "x".join(str(g) for g in grid)
    if proc.returncode != 0:
        sys.stderr.write("%s failed (%d); see %s/stdout.txt\n" % (engine, proc.returncode, workdir))
        res["failed"] = proc.returncode
        print(" ".join("%s=%s" % kv for kv in res.items()))
        return 1
    if engine in ("lammps", "lammps_classic", "liggghts"):
        with open(os.path.join(workdir, "log.txt")) as f:
            res.update(parse_log(f.read(), steps))
        x, r = read_dump(os.path.join(workdir, "final.dump"))
        if "model_mbytes_avg" in res:
            res["bytes_per_particle"] = res.pop("model_mbytes_avg") * 1048576 * res.get("ranks", 1) / n
    else:
        with open(os.path.join(workdir, "result.txt")) as f:
            for kv in f.read().split():
                k, v = kv.split("=")
                res[k] = float(v) if k in ("seconds", "kinetic_energy") else int(v)
        a = np.loadtxt(os.path.join(workdir, "final.dump"), ndmin=2)
        x, r = a[:, :3], a[:, 3]
    cn, touching, walls = coordination(cfg["dim"], np.array(cfg["box"]), x, r)
    res.update({"particle_steps_per_second": n * steps / res["seconds"] if res.get("seconds") else 0,
                "peak_rss_bytes_per_particle": peak_rss(workdir) / n,
                "contacts_per_particle": cn, "touching": touching, "wall_contacts": walls,
                "time_step": cfg["dt"], "process_seconds": wall})
    print(" ".join("%s=%.6g" % (k, v) if isinstance(v, float) else "%s=%s" % (k, v)
                   for k, v in res.items()))
    return 0


def available(engine):
    exe = {"lammps": "lmp", "lammps_classic": "lmp", "liggghts": "liggghts", "yade": "yade"}[engine]
    ok = shutil.which(exe) is not None and os.path.exists("/usr/bin/time")
    if engine != "yade":
        ok = ok and shutil.which("mpirun") is not None
    return 0 if ok else 1


def describe(engine):
    def pkg(name):
        try:
            return subprocess.run(["dpkg-query", "-W", "-f", "${Version}", name],
                                  stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                  text=True).stdout.strip() or "?"
        except OSError:
            return "?"
    mpi = pkg("openmpi-bin")
    ranks = ("ranks bound to cores (PEER_BIND=%s), `processors` grid %s"
             % (os.environ.get("PEER_BIND", "core"),
                "across the floor (x by y in 3D, x in 2D)" if os.environ.get("PEER_GRID", "floor") != "default"
                else "the code's default"))
    if engine == "lammps":
        print("lammps: Debian package lammps %s (`lmp`, pair_style granular), Open MPI %s, "
              "1 OpenMP thread per rank, %s" % (pkg("lammps"), mpi, ranks))
    elif engine == "lammps_classic":
        print("lammps_classic: the same LAMMPS with its classic pair_style gran/hooke/history and "
              "gran/hertz/history (fix wall/gran the same), %s" % ranks)
    elif engine == "liggghts":
        print("liggghts: Debian package liggghts %s (`liggghts`, pair_style gran), Open MPI %s, %s"
              % (pkg("liggghts"), mpi, ranks))
    else:
        print("yade: Debian package yade %s (`yade -j T`, OpenMP threads)" % pkg("yade"))


def main(argv):
    if len(argv) < 2:
        sys.stderr.write(__doc__)
        return 2
    cmd = argv[1]
    if cmd == "available":
        return available(argv[2])
    if cmd == "describe":
        describe(argv[2])
        return 0
    if cmd == "prepare":
        engine, workdir, cache, dt = argv[2], argv[3], argv[4], float(argv[5])
        prepare(engine, workdir, cache, dt, case_options(argv[6:]))
        return 0
    if cmd == "run":
        engine, workdir, threads, steps = argv[2], argv[3], int(argv[4]), int(argv[5])
        return run(engine, workdir, threads, steps, case_options(argv[6:]))
    if cmd == "analyse":
        dim, box, x, r = read_cache(argv[2])
        print("contacts_per_particle=%.6g touching=%d wall_contacts=%d" % coordination(dim, box, x, r))
        return 0
    sys.stderr.write("peers.py: unknown command %s\n" % cmd)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
