"""Body of the generated Yade script (runs inside Yade's own Python, never imported here).

:func:`wetgranular.dem.script.generate_script` prepends ``SPEC = {...}`` (the JSON set-up of
the run) to :data:`TEMPLATE`.  The script is executed by the system interpreter of the
Debian ``yade`` package with Yade's library directory on ``sys.path`` ("Yade as a Python
library"), not by the ``yade`` launcher: the launcher always opens a TCP Python prompt
(port 9000+) and an XML-RPC info server (port 21000+) on all interfaces, library mode
opens no socket at all.

Everything is in SI units.  The walls are thin boxes twice the cell's width (a box bigger
than the period needs ``allowBiggerThanPeriod``; an infinite ``Wall`` hangs the periodic
collider of Yade 2023.02a), the drive a sum of ``HarmonicMotionEngine`` terms combined with
``+`` (each term sets velocity ``-A w sin(w t + fi)``), evaluated at mid-step so the walls'
integrated positions follow the analytic drive to second order in dt.
"""

TEMPLATE = r"""
import math
import os
import sys
import time

sys.path.insert(1, SPEC["yade_libdir"])
import numpy as np  # noqa: E402
import yade  # noqa: E402
from yade import pack, utils  # noqa: E402
from yade.minieigenHP import Matrix3  # noqa: E402
from yade.wrapper import (  # noqa: E402
    Bo1_Box_Aabb, Bo1_Sphere_Aabb, ForceResetter, HarmonicMotionEngine,
    Ig2_Box_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom, InsertionSortCollider,
    InteractionLoop, Ip2_ViscElCapMat_ViscElCapMat_ViscElCapPhys,
    Law2_ScGeom_ViscElCapPhys_Basic, NewtonIntegrator, PyRunner, ViscElCapMat,
)

S = SPEC
O = yade.Omega()
T_START = time.time()
C_START = time.process_time()  # CPU seconds of this process (all threads)


def say(msg):
    sys.stdout.write("wetgranular-dem: %s\n" % msg)
    sys.stdout.flush()


def fail(msg):
    sys.stderr.write("wetgranular-dem error: %s\n" % msg)
    sys.stderr.flush()
    os._exit(3)


r = 0.5 * S["d"]
rmax = r * (1.0 + S["poly"])
g = S["gravity"]
Lx = S["cell_side"]
H = S["H"]
half_t = r  # half thickness of the wall boxes
w = 2.0 * math.pi * S["f"] if S["mode"] == "shake" else 0.0
terms = S["terms"]  # [[amplitude m, multiple q, phase rad], ...] of z(phi) = sum A sin(q phi + p)
zamp = sum(abs(a) for a, q, p in terms)
phi_s = S["start_phase"]


def drive_z(phi):
    return sum(a * math.sin(q * phi + p) for a, q, p in terms)


z_rest = zamp + 3.0 * rmax + 2.0 * half_t  # bottom's top face at rest
Lz = z_rest + H + 2.0 * half_t + zamp + 3.0 * rmax
z_start = drive_z(phi_s)

O.periodic = True
mat = O.materials.append(
    ViscElCapMat(
        frictionAngle=math.atan(S["friction"]),
        density=S["rho"],
        Vb=S["Vb"],
        gamma=S["sigma"],
        theta=S["theta_deg"],
        Capillar=bool(S["sigma"] > 0.0),
        CapillarType=S["capillar_type"],
        tc=S["tc"],
        en=S["en"],
        et=S["et"],
    )
)

# loose random cloud between the walls, periodic laterally (makeCloud is periodic in z as
# well: keep its slab one radius off both walls, then give the cell its real height)
zlo = z_rest + z_start + 1.05 * rmax
v_mean = math.pi / 6.0 * S["d"] ** 3 * (1.0 + S["poly"] ** 2)
hc = min(H - 5.0 * rmax, S["beads"] * v_mean / (S["cloud_fraction"] * Lx * Lx))
if hc <= 2.0 * rmax:
    fail("the container height leaves no room for the initial cloud of beads")
sp = pack.SpherePack()
placed = sp.makeCloud(
    (0, 0, zlo), (Lx, Lx, zlo + hc), rMean=r, rRelFuzz=S["poly"], num=S["beads"],
    periodic=True, seed=S["seed"] + 1,
)
if placed < S["beads"]:
    fail("only %d of %d beads fit into the initial cloud" % (placed, S["beads"]))
bead_ids = sp.toSimulation(material=mat)
O.cell.hSize = Matrix3(Lx, 0, 0, 0, Lx, 0, 0, 0, Lz)
bottom = O.bodies.append(
    utils.box((0.5 * Lx, 0.5 * Lx, z_rest + z_start - half_t), (2 * Lx, 2 * Lx, half_t),
              fixed=True, material=mat)
)
lid = O.bodies.append(
    utils.box((0.5 * Lx, 0.5 * Lx, z_rest + z_start + H + half_t), (2 * Lx, 2 * Lx, half_t),
              fixed=True, material=mat)
)
beads = [O.bodies[i] for i in bead_ids]
mass = np.array([b.state.mass for b in beads])
radius = np.array([b.shape.radius for b in beads])
M = float(mass.sum())

newton = NewtonIntegrator(damping=S["settle_damping"], gravity=(0, 0, -g))
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()], verletDist=S["verlet"] * r,
                          allowBiggerThanPeriod=True),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
        [Ip2_ViscElCapMat_ViscElCapMat_ViscElCapPhys()],
        [Law2_ScGeom_ViscElCapPhys_Basic()],
    ),
    newton,
]
# settling needs stability, not accuracy: a coarser step until the drive (or pull) starts
O.dt = S.get("settle_dt", S["dt"])
O.timingEnabled = bool(S.get("timing", False))  # engine profile in the log (timing.stats)


states = [b.state for b in beads]


def zs():
    return np.array([s.pos[2] for s in states])


def pos_vz():
    # x, y, z and vertical velocity of every bead, in one pass (n x 4)
    return np.array([(p[0], p[1], p[2], v[2]) for p, v in ((s.pos, s.vel) for s in states)])


# ------------------------------------------------------------------ settle under gravity
# 1) the cloud falls into a layer, with numerical damping, for settle_min
while O.time < S["settle_min"]:
    O.run(S["settle_chunk"], True)
# 2) relax without numerical damping (Cundall damping would carry part of the weight of a
#    slowly creeping cohesive packing) until the bottom carries the weight within 10 % and
#    every bead is slower than settle_vtol, for at most settle_max more
newton.damping = 0.0
carried = vmax = 0.0
while O.time < S["settle_min"] + S["settle_max"]:
    O.run(S["settle_chunk"], True)
    carried = -O.forces.f(bottom)[2] / (M * g)
    vmax = max(b.state.vel.norm() for b in beads)
    if abs(carried - 1.0) < 0.1 and vmax < S["settle_vtol"]:
        break
else:
    say("settling stopped at the time cap: bottom carries %.2f of the weight, max speed "
        "%.3g m/s" % (carried, vmax))
t_settle = O.time
settle_steps = O.iter
O.dt = S["dt"]
newton.damping = 0.0
for b in beads:
    b.state.vel = (0, 0, 0)
    b.state.angVel = (0, 0, 0)
z0 = zs()
bottom_face = O.bodies[bottom].state.pos[2] + half_t
com_rest = float((mass * z0).sum() / M) - bottom_face
top = z0 + radius
h_dem = float(np.percentile(top, 95)) - bottom_face
say("settled %d beads in %.3f s (simulated), com %.4g m above the bottom" % (
    len(beads), t_settle, com_rest))
t0 = O.time

# ------------------------------------------------------------------ drive or pull-off
if S["mode"] == "shake":
    eng = None
    for a, fq, fi0 in S["engines"]:  # fi0: phase at drive start, mid-step (build_spec)
        fi = fi0 - 2.0 * math.pi * fq * t0
        e = HarmonicMotionEngine(A=(0, 0, a), f=(0, 0, fq), fi=(0, 0, fi), ids=[bottom, lid])
        eng = e if eng is None else eng + e
    eng.ids = [bottom, lid]
    O.engines = O.engines[:3] + [eng] + O.engines[3:]
    n_steps = int(round(S["cycles"] * S["steps_per_cycle"]))
else:
    n_steps = int(S["pull_max_steps"])

k = max(1, int(S["sample_every"]))
P = max(1, int(S["patches"]))
SAMPLE_CPU = [0.0]
rec = {key: [] for key in (
    "t", "bottom", "lid", "com", "com_v", "force_bottom", "force_lid", "bridges_bottom",
    "contacts_bottom", "bridges_lid", "contacts_lid", "z_std", "z_min", "z_max", "gravity")}
rec_patch = []


def wall_counts(wid):
    nb = nc = 0
    for i in O.interactions.withBody(wid):
        if not i.isReal:
            continue
        nb += 1
        if i.geom.penetrationDepth > 0:
            nc += 1
    return nb, nc


def sample(t_now):
    c0 = time.process_time()
    pv = pos_vz()
    z = pv[:, 2]
    v = pv[:, 3]
    zb = O.bodies[bottom].state.pos[2] + half_t - z_rest
    zl = O.bodies[lid].state.pos[2] - half_t - z_rest - H
    nbb, ncb = wall_counts(bottom)
    nbl, ncl = wall_counts(lid)
    rec["t"].append(t_now - t0 + (phi_s / w if w > 0 else 0.0))
    rec["bottom"].append(zb)
    rec["lid"].append(zl)
    rec["com"].append(float((mass * z).sum() / M) - z_rest)
    rec["com_v"].append(float((mass * v).sum() / M))
    rec["force_bottom"].append(-O.forces.f(bottom)[2])
    rec["force_lid"].append(O.forces.f(lid)[2])
    rec["bridges_bottom"].append(nbb)
    rec["contacts_bottom"].append(ncb)
    rec["bridges_lid"].append(nbl)
    rec["contacts_lid"].append(ncl)
    rec["z_std"].append(float(z.std()))
    rec["z_min"].append(float((z - radius).min()) - z_rest)
    rec["z_max"].append(float((z + radius).max()) - z_rest)
    rec["gravity"].append(newton.gravity[2])
    cell = np.floor((pv[:, :2] % Lx) / Lx * P).astype(int).clip(0, P - 1)
    idx = cell[:, 0] * P + cell[:, 1]
    msum = np.bincount(idx, weights=mass, minlength=P * P)
    zsum = np.bincount(idx, weights=mass * z, minlength=P * P)
    with np.errstate(invalid="ignore", divide="ignore"):
        rec_patch.append((zsum / msum - z_rest).reshape(P, P))
    SAMPLE_CPU[0] += time.process_time() - c0


sample(O.time)
STATE = {"done": 0, "detached_at": -1}


def pull_gravity(t_next, steps):
    # effective gravity of the next `steps` steps from t_next: its value at their midpoint
    return (0, 0, -g + S["pull_jerk"] * (t_next - t0 + 0.5 * steps * O.dt))


def tick():
    # every step, from a PyRunner at the end of the engines: one O.run for the whole drive
    # (O.run(k, True) per sample waited up to 40 ms each time in O.wait: most of the wall
    # time of a run); the clock moves on after the engines, so the sample time is time + dt
    STATE["done"] += 1
    d = STATE["done"]
    if d % k and d < n_steps:
        return
    t_now = O.time + O.dt
    sample(t_now)
    if S["mode"] == "pulloff":
        gap = rec["com"][-1] - rec["bottom"][-1] - com_rest
        # detached: the bottom's bridges are down to stray beads and the layer is away
        if rec["bridges_bottom"][-1] <= 0.1 * rec["bridges_bottom"][0] and gap > S["pull_gap"]:
            STATE["detached_at"] = len(rec["t"]) - 1
            O.pause()
            return
        if newton.gravity[2] > S["pull_gmax"]:
            O.pause()
            return
        newton.gravity = pull_gravity(t_now, min(k, n_steps - d))


settle_seconds = time.time() - T_START
settle_cpu = time.process_time() - C_START
if O.timingEnabled:
    from yade import timing

    say("engine profile of the settling:")
    timing.stats()
    timing.reset()
t_loop = time.time()
c_loop = time.process_time()
if S["mode"] == "pulloff":
    newton.gravity = pull_gravity(O.time, min(k, n_steps))
O.engines = O.engines + [PyRunner(command="tick()", iterPeriod=1, label="sampler")]
O.run(n_steps, True)
done = STATE["done"]
detached_at = STATE["detached_at"]

drive_seconds = time.time() - t_loop
drive_cpu = time.process_time() - c_loop
if O.timingEnabled:
    say("engine profile of the drive:")
    timing.stats()
out = {key: np.asarray(val, dtype=float) for key, val in rec.items()}
out["patch_com"] = np.asarray(rec_patch, dtype=float)
out["bead_radius"] = radius
out["bead_mass"] = mass
meta = dict(
    mass=M, com_rest=com_rest, h=h_dem, cell_side=Lx, H=H, beads=len(beads), dt=O.dt,
    f=S["f"], gamma=S["gamma"], s_c=S["pull_gap"], d=S["d"],
    gravity=g, n_rest=int(rec["contacts_bottom"][0]),
    t_settle=t_settle, steps=done, wall_seconds=time.time() - T_START,
    settle_seconds=settle_seconds, settle_steps=int(settle_steps),
    drive_seconds=drive_seconds, settle_cpu=settle_cpu, drive_cpu=drive_cpu,
    sample_cpu=SAMPLE_CPU[0], cpu_seconds=time.process_time() - C_START,
    threads=int(O.numThreads), detached_at=detached_at, yade_version=yade.config.version,
)
out["meta_json"] = np.array(__import__("json").dumps(meta))
tmp = S["out"] + ".part.npz"
np.savez_compressed(tmp, **out)
os.replace(tmp, S["out"])
say("wrote %s after %d steps in %.1f s" % (S["out"], done, time.time() - T_START))
"""
