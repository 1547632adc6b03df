# bench/vs/yade_bench.py: problems (a) and (b) of the side-by-side benchmark
# in YADE, from the specimen file demlab wrote (bench/vs/README.md).
#
#   PYTHONPATH=bench/vs YADE_VS_INPUT=packing.txt YADE_VS_STEPS=20000 YADE_VS_OUT=r.json yade -j1 -n -x bench/vs/yade_bench.py
#
# Prints and writes one JSON object: seconds of the timed steps only (after
# two untimed warm-up steps), particle-steps per second, and the physics
# checks (lid force, contacts; peak platen force, bonds).
#
# Parameter mapping (demlab -> YADE), so that every stiffness is the same:
#  * Ip2_FrictMat_FrictMat_FrictPhys gives kn = 2 Ea Ra Eb Rb / (Ea Ra + Eb Rb)
#    and ks = the same with E·poisson. Each sphere gets its own material
#    with young = kn / r_i, so Ea Ra = Eb Rb = kn and kn(pair) = kn exactly for
#    every pair whatever the radii; poisson = kt / kn gives ks = kt exactly.
#  * Walls (Ig2_Wall_Sphere_ScGeom: both "radii" = the sphere's) get
#    young = kn / r_mean: kn(wall) = 2 kn (r/r_mean) / (1 + r/r_mean), within
#    ±5 % of kn for r = 1 mm ± 10 % (packing), within -18 %/+13 % for ±30 % (block).
#  * frictionAngle = atan(mu) everywhere.
#  * Law2_ScGeom_FrictPhys_CundallStrack has no contact dashpot: demlab's
#    normal dashpot (xi) has no counterpart; NewtonIntegrator damping is the
#    file's local_damping (0 for the packing, 0.2 for the block; demlab uses
#    the same Cundall local damping there).
#  * Block: the bonds are exactly the file's pairs, created with
#    utils.createInteraction and then given kn, ks, normalAdhesion = rn,
#    shearAdhesion = rt (forces, not stresses), unp = the current
#    penetration (stress-free bond, as demlab's eq. 42), fragile,
#    cohesionDisablesFriction (the bond's shear limit is rt alone, as in
#    demlab) and no moment law (momentRotationLaw False: the CIMNE law has
#    no rolling or twisting moment).
import json
import math
import os
import sys
import time

from yade import utils
from yade.wrapper import *  # noqa: F401,F403 (engines, materials)

# bench/vs/specimen.py, shared with run.py. YADE runs this script in its own
# globals (no __file__ of ours, and not its folder on sys.path), so the folder
# comes in PYTHONPATH (run.py sets it).
try:
    from specimen import read_specimen  # noqa: E402
except ImportError:
    sys.stderr.write("yade_bench.py: error: cannot import specimen.py: run with PYTHONPATH=bench/vs\n")
    sys.exit(2)


def fail(msg):
    sys.stderr.write("yade_bench.py: error: " + msg + "\n")
    sys.exit(2)


inp = os.environ.get("YADE_VS_INPUT")
out = os.environ.get("YADE_VS_OUT")
if not inp:
    fail("YADE_VS_INPUT (the specimen file) is not set")
spec = read_specimen(inp, fail)
P = spec["param"]
steps = int(os.environ.get("YADE_VS_STEPS", "0")) or int(P["steps"])
kn, kt, mu, rho = P["kn"], P["kt"], P["mu"], P["density"]
r_mean = sum(spec["r"]) / len(spec["r"])
block = spec["problem"] == "block"
t_setup = time.perf_counter()

O.reset()
O.dt = P["dt"]
phi = math.atan(mu)
wall_mat = O.materials.append(FrictMat(young=kn / r_mean, poisson=kt / kn, frictionAngle=phi, density=rho, label="wall"))
ids = []
for (x, y, z), r in zip(spec["x"], spec["r"]):
    if block:
        m = CohFrictMat(young=kn / r, poisson=kt / kn, frictionAngle=phi, density=rho, isCohesive=True,
                        momentRotationLaw=False, fragile=True, normalCohesion=0, shearCohesion=0)
    else:
        m = FrictMat(young=kn / r, poisson=kt / kn, frictionAngle=phi, density=rho)
    ids.append(O.bodies.append(utils.sphere((x, y, z), r, material=m)))

if block:
    bottom = O.bodies.append(utils.wall(P["bottom_z"], axis=2, sense=1, material=wall_mat))
    lid = O.bodies.append(utils.wall(P["top_z"], axis=2, sense=-1, material=wall_mat))
    O.bodies[lid].state.vel = (0, 0, -P["top_v"])
    geom = [Ig2_Sphere_Sphere_ScGeom6D(), Ig2_Wall_Sphere_ScGeom()]
    phys = [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=False, setCohesionOnNewContacts=False),
            Ip2_FrictMat_FrictMat_FrictPhys()]
    laws = [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=True, always_use_moment_law=False),
            Law2_ScGeom_FrictPhys_CundallStrack()]
    every = 20
else:
    O.bodies.append(utils.wall(0.0, axis=2, sense=1, material=wall_mat))
    O.bodies.append(utils.wall(0.0, axis=0, sense=1, material=wall_mat))
    O.bodies.append(utils.wall(P["box_x"], axis=0, sense=-1, material=wall_mat))
    O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=wall_mat))
    O.bodies.append(utils.wall(P["box_y"], axis=1, sense=-1, material=wall_mat))
    lid = O.bodies.append(utils.wall(P["lid_z"], axis=2, sense=-1, material=wall_mat))
    O.bodies[lid].state.vel = (0, 0, -P["lid_v"])
    geom = [Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()]
    phys = [Ip2_FrictMat_FrictMat_FrictPhys()]
    laws = [Law2_ScGeom_FrictPhys_CundallStrack()]
    every = 100

samples = []  # (timed step, platen force z) every `every` steps, as demlab samples
step0 = [0]


def sample():
    # called every step (a Python call costs microseconds, a step of
    # thousands of spheres milliseconds); inside the k-th timed step O.iter
    # is step0 + k - 1, and the force is sampled at k = every, 2 every, ...
    k = O.iter - step0[0] + 1
    if k % every == 0:
        samples.append((k, O.forces.f(lid)[2]))


O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()], verletDist=P["skin"]),
    InteractionLoop(geom, phys, laws),
    NewtonIntegrator(damping=P.get("local_damping", 0.0), gravity=(0, 0, -P.get("gravity", 0.0))),
    PyRunner(command="sample()", iterPeriod=1, dead=True, label="sampler"),
]

bonds_made = 0
if block:
    for i, j in spec["bonds"]:
        I = utils.createInteraction(ids[i], ids[j])
        ph = I.phys
        ph.kn, ph.ks = kn, kt
        ph.normalAdhesion, ph.shearAdhesion = P["rn"], P["rt"]
        ph.unp = I.geom.penetrationDepth
        ph.cohesionBroken = False
        ph.fragile = True
        ph.cohesionDisablesFriction = True
        ph.momentRotationLaw = False
        ph.tangensOfFrictionAngle = mu
        bonds_made += 1


def intact_bonds():
    n = 0
    for I in O.interactions:
        if I.isReal and isinstance(I.phys, CohFrictPhys) and not I.phys.cohesionBroken:
            n += 1
    return n


bonds_start = intact_bonds() if block else 0
O.run(2, True)  # warm-up: first collider pass, as in every code
setup_s = time.perf_counter() - t_setup
step0[0] = O.iter
sampler.dead = False
t0 = time.perf_counter()
O.run(steps, True)
secs = time.perf_counter() - t0

n = len(ids)
contacts = 0
for I in O.interactions:
    if I.isReal and I.id1 < n and I.id2 < n and I.geom.penetrationDepth > 0:
        contacts += 1
res = {"code": "yade", "problem": spec["problem"], "threads": int(os.environ.get("OMP_NUM_THREADS", "1")),
       "particles": n, "steps": steps, "dt": O.dt, "seconds": secs, "particle_steps_per_s": n * steps / secs,
       "setup_seconds": setup_s, "contacts": contacts, "yade_version": __import__("yade").config.version}
timed = [(k, f) for k, f in samples if 0 < k <= steps]
if block:
    peak_k, peak = max(timed, key=lambda s: s[1]) if timed else (0, float("nan"))
    res.update({"bonds_file": len(spec["bonds"]), "bonds_start": bonds_start, "bonds_end": intact_bonds(),
                "peak_force": peak, "peak_step": peak_k, "peak_stress": peak / P["area"],
                "end_force": O.forces.f(lid)[2],
                "strain_at_peak": P["top_v"] * O.dt * peak_k / (P["top_z"] - P["bottom_z"])})
else:
    tail = [f for k, f in timed if k > steps - steps // 10]
    res.update({"coordination": 2.0 * contacts / n, "lid_force": O.forces.f(lid)[2],
                "lid_force_last10": sum(tail) / len(tail) if tail else float("nan")})
line = json.dumps(res)
print("YADE_VS_RESULT " + line)
if out:
    with open(out, "w") as f:
        f.write(line + "\n")
