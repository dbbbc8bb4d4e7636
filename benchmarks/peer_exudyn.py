"""Benchmark: flexsat against the peer code Exudyn on one identical case, in one invocation.

Run as ``python benchmarks/peer_exudyn.py`` [``--elements 10,40``] [``--dt 0.01,0.1``]
[``--quick``] [``--no-reference``]; benchmarks/README.md says what is measured and how. Needs
the optional extra ``bench`` (exudyn); without it the flexsat half runs alone.

The flying beam A = 0 → B = (6, 0, 8), free, N elements, a spatially fixed force and moment at
A scaled by a hat history; flexsat (trapezoidal Newmark on SO(3), public API only) against
Exudyn's geometrically exact beam (Lie-group generalized-α with spectral radius 1, modified
Newton). Timed: ``flexsat.simulate`` and ``mbs.SolveDynamic`` with every step written, model
building excluded; speed ratio t_Exudyn / t_flexsat (> 1: flexsat faster). Compared: the tip B
at t = T between the codes and against each code's own run at h/4.
"""

import argparse
import os
import sys
import tempfile
import time

import numpy as np
from scipy.spatial.transform import Rotation

import flexsat

try:
    import exudyn
    from exudyn import itemInterface as items
    from exudyn.utilities import LoadSolutionFile
except ImportError:
    exudyn = None

A = np.array([0.0, 0.0, 0.0])
B = np.array([6.0, 0.0, 8.0])
FORCE = np.array([20.0, 0.0, 0.0])
MOMENT = np.array([0.0, 200.0, 100.0])
HAT_T, HAT_VALUE = (0.0, 2.5, 5.0), (0.0, 1.0, 0.0)
# the flying beam's section (flexsat's keys: t1, t2 the section axes, t3 the beam axis)
SECTION = {"EA": 1.0e4, "GA1": 1.0e4, "GA2": 1.0e4, "EI1": 500.0, "EI2": 500.0, "GJ": 500.0,
           "rhoA": 1.0, "rhoJ1": 10.0, "rhoJ2": 10.0, "rhoJ3": 20.0}

ELEMENTS = (10, 40, 160, 640)
DTS = (0.01, 0.1)
T_END, T_END_QUICK = 15.0, 2.5
T_END_BIG = {640: 2.0}  # the largest mesh: a shorter run (still in the loaded phase)

MODEL_TOML = """\
[model]
name = "peer-flying-beam"
description = "flying beam A = 0, B = (6, 0, 8), for the side-by-side benchmark with Exudyn"

[sections.beam]
{section}

[points]
A = {A}
B = {B}

[[beams]]
name = "AB"
from = "A"
to = "B"
section = "beam"
elements = {elements}

[[loads]]
at = "A"
force = {FORCE}
moment = {MOMENT}
frame = "fixed"
history = "hat"

[histories.hat]
t = {HAT_T}
value = {HAT_VALUE}

[analysis]
type = "dynamic"
frame = "inertial"
integrator = "newmark"
beta = 0.25
gamma = 0.5
t_end = {t_end!r}
dt = {dt!r}
output_every = {output_every}
"""


def toml_list(v):
    return "[" + ", ".join(repr(float(x)) for x in v) + "]"


def flexsat_model(elements, dt, t_end, output_every=1):
    """The case as flexsat model text, read by the public ``flexsat.loads_model``."""
    vectors = {key: toml_list(value) for key, value in dict(
        A=A, B=B, FORCE=FORCE, MOMENT=MOMENT, HAT_T=HAT_T, HAT_VALUE=HAT_VALUE).items()}
    text = MODEL_TOML.format(
        section="\n".join(f"{key} = {value!r}" for key, value in SECTION.items()), **vectors,
        elements=elements, t_end=t_end, dt=dt, output_every=output_every)
    return flexsat.loads_model(text)


def run_flexsat(elements, dt, t_end, path, every_step=True):
    """Wall and CPU time of ``flexsat.simulate``; the time and tip B history it wrote; the
    steps and the Newton iterations per step."""
    model = flexsat_model(elements, dt, t_end, 1 if every_step else 10**9)
    wall, cpu = time.perf_counter(), time.process_time()
    flexsat.simulate(model, output=path)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    with flexsat.Results(path) as r:
        iterations = r.solver["iterations"][1:]  # the first record is the initial state
        return ((wall, cpu), r.time, r.beam("AB").position[:, -1],
                (len(iterations), iterations.mean()))


def section_triad():
    """Node rotation of the Exudyn beam: its local (x, y, z) = flexsat's (t3, t1, t2), where t3
    runs along the axis and t1 is the projection of e3 (e1 for an axis along e3)."""
    t3 = (B - A) / np.linalg.norm(B - A)
    e = np.array([1.0, 0.0, 0.0]) if abs(t3[2]) > 1.0 - 1e-12 else np.array([0.0, 0.0, 1.0])
    t1 = e - (e @ t3) * t3
    t1 /= np.linalg.norm(t1)
    return np.column_stack([t3, t1, np.cross(t3, t1)])


def hat(t):
    return float(np.interp(t, HAT_T, HAT_VALUE))


def exudyn_section(c):
    """Exudyn's section of flexsat's keys `c`: its (x, y, z) is flexsat's (t3, t1, t2)."""
    section = exudyn.BeamSection()
    section.stiffnessMatrix = np.diag([c["EA"], c["GA1"], c["GA2"], c["GJ"], c["EI1"], c["EI2"]])
    section.inertia = np.diag([c["rhoJ3"], c["rhoJ1"], c["rhoJ2"]])
    section.massPerLength = c["rhoA"]
    return section


def exudyn_model(elements, dt, t_end, path, every_step=True):
    """The same beam in Exudyn; returns (mbs, simulation settings, node B)."""
    system = exudyn.SystemContainer()
    mbs = system.AddSystem()
    rotvec = list(Rotation.from_matrix(section_triad()).as_rotvec())
    nodes = [mbs.AddNode(items.NodeRigidBodyRotVecLG(
        referenceCoordinates=list(A + (B - A) * i / elements) + rotvec))
        for i in range(elements + 1)]
    section = exudyn_section(SECTION)
    length = np.linalg.norm(B - A) / elements
    for n0, n1 in zip(nodes[:-1], nodes[1:]):
        mbs.AddObject(items.ObjectBeamGeometricallyExact(nodeNumbers=[n0, n1], length=length,
                                                         sectionData=section))
    marker = mbs.AddMarker(items.MarkerNodeRigid(nodeNumber=nodes[0]))
    mbs.AddLoad(items.LoadForceVector(markerNumber=marker, loadVector=FORCE, bodyFixed=False,
                                      loadVectorUserFunction=lambda mbs, t, f: FORCE * hat(t)))
    mbs.AddLoad(items.LoadTorqueVector(markerNumber=marker, loadVector=MOMENT, bodyFixed=False,
                                       loadVectorUserFunction=lambda mbs, t, m: MOMENT * hat(t)))
    mbs.Assemble()
    return mbs, exudyn_settings(dt, t_end, path, dt if every_step else t_end), nodes[-1]


def exudyn_settings(dt, t_end, path, write_period, spectral_radius=1.0):
    """Generalized-α (on the Lie group for Lie-group nodes), modified Newton, sparse LU on one
    thread, the coordinates written every `write_period` in double precision to `path`."""
    settings = exudyn.SimulationSettings()
    ti = settings.timeIntegration
    ti.endTime = t_end
    ti.numberOfSteps = int(round(t_end / dt))
    ti.verboseMode = 0
    ti.generalizedAlpha.spectralRadius = spectral_radius
    ti.newton.useModifiedNewton = True
    ti.newton.relativeTolerance = 1e-6
    settings.linearSolver.solverType = exudyn.LinearSolverType.EigenSparse
    settings.parallel.numberOfThreads = 1
    out = settings.solution
    out.file.name = path
    out.file.binary = True
    out.precision = 16  # doubles, like flexsat's float64 results
    out.file.writePeriod = write_period
    out.sensors.active = False
    return settings


def run_exudyn(elements, dt, t_end, path, every_step=True):
    """Wall and CPU time of Exudyn's ``SolveDynamic``; the time and tip B history it wrote;
    the steps taken (its adaptive step size halves a step whose Newton iteration fails) and
    the (modified) Newton iterations per step."""
    mbs, settings, tip = exudyn_model(elements, dt, t_end, path, every_step)
    wall, cpu = time.perf_counter(), time.process_time()
    if not mbs.SolveDynamic(settings, solverType=exudyn.DynamicSolverType.GeneralizedAlpha):
        raise RuntimeError(f"Exudyn failed, {elements} elements, dt = {dt}")
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    data = LoadSolutionFile(path, verbose=False)["data"]
    column = 1 + mbs.GetNodeODE2Index(tip)  # column 0 is the time
    it = mbs.sys["dynamicSolver"].it
    steps = it.currentStepIndex - 1
    return ((wall, cpu), data[:, 0], B + data[:, column:column + 3],  # displacements from B
            (steps, it.newtonStepsCount / steps))


def fmt(x):
    return "(" + ", ".join(f"{c:.4f}" for c in x) + ")"


def gap(x, y):
    return "–" if x is None or y is None else f"{np.linalg.norm(x - y):.2e}"


def measure(elements, dt, t_end, reference, work):
    """One row: {code: ((wall, CPU), time, tip history, (steps, Newton iterations per
    step)), code + "-ref": tip at T at h/4}."""
    row = {"elements": elements, "dt": dt, "t_end": t_end}
    codes = {"flexsat": (run_flexsat, ".h5")}
    if exudyn is not None:
        codes["exudyn"] = (run_exudyn, ".sol")
    for name, (run, ext) in codes.items():
        path = os.path.join(work, f"{name}-{elements}-{dt}")
        row[name] = run(elements, dt, t_end, path + ext)
        if reference:
            row[name + "-ref"] = run(elements, dt / 4, t_end, path + "-ref" + ext, False)[2][-1]
    print(f"done: {elements} elements, h = {dt}, T = {t_end}", file=sys.stderr, flush=True)
    return row


def seconds(t):
    return f"{t[0]:.2f} / {t[1]:.2f}"


def print_table(rows):
    print("| N | h | T | steps flexsat / Exudyn | Newton it./step flexsat / Exudyn | flexsat "
          "wall / CPU [s] | Exudyn wall / CPU [s] | speed ratio wall / CPU | tip B flexsat "
          "| tip B Exudyn | Δ codes | Δ flexsat h/4 | Δ Exudyn h/4 |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---|---|---:|---:|---:|")
    for r in rows:
        t_fx, _, x_fx, (n_fx, it_fx) = r["flexsat"]
        x_fx, x_ex = x_fx[-1], None
        exu = ["–"] * 5
        if "exudyn" in r:
            t_ex, _, x_ex, (n_ex, it_ex) = r["exudyn"]
            x_ex = x_ex[-1]
            exu = [n_ex, f"{it_ex:.2f}", seconds(t_ex),
                   f"{t_ex[0] / t_fx[0]:.2f} / {t_ex[1] / t_fx[1]:.2f}", fmt(x_ex)]
        print(f"| {r['elements']} | {r['dt']} | {r['t_end']} | {n_fx} / {exu[0]} "
              f"| {it_fx:.2f} / {exu[1]} | {seconds(t_fx)} | {exu[2]} | {exu[3]} | {fmt(x_fx)} "
              f"| {exu[4]} | {gap(x_fx, x_ex)} | {gap(x_fx, r.get('flexsat-ref'))} "
              f"| {gap(x_ex, r.get('exudyn-ref'))} |")


def print_histories(rows):
    """Tip B of both codes at a quarter, half, three quarters and all of T, for the smallest
    mesh of each step size: the check that the two models are the same."""
    print("\n| N | h | t | tip B flexsat | tip B Exudyn | Δ codes |")
    print("|---:|---:|---:|---|---|---:|")
    for dt in dict.fromkeys(r["dt"] for r in rows):
        r = min((r for r in rows if r["dt"] == dt), key=lambda r: r["elements"])
        (_, t_fx, x_fx, _), (_, t_ex, x_ex, _) = r["flexsat"], r["exudyn"]
        steps = round(r["t_end"] / dt)
        for t in dt * np.round(steps * np.array([0.25, 0.5, 0.75, 1.0])):
            i, j = np.argmin(abs(t_fx - t)), np.argmin(abs(t_ex - t))
            print(f"| {r['elements']} | {dt} | {t_fx[i]:g} | {fmt(x_fx[i])} | {fmt(x_ex[j])} "
                  f"| {gap(x_fx[i], x_ex[j])} |")


def positive_list(kind):
    """An argparse type: a comma-separated list of positive numbers of `kind`."""
    def parse(text):
        try:
            values = [kind(v) for v in text.split(",")]
        except ValueError:
            values = []
        if not values or min(values) <= 0:
            raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list of "
                                             f"positive {kind.__name__}s")
        return values
    return parse


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--elements", type=positive_list(int), default=list(ELEMENTS),
                        help="comma-separated element counts (default 10,40,160,640)")
    parser.add_argument("--dt", type=positive_list(float), default=list(DTS),
                        help="comma-separated time steps (default 0.01,0.1)")
    parser.add_argument("--quick", action="store_true",
                        help=f"10 and 40 elements only (overrides --elements), "
                             f"t_end = {T_END_QUICK}")
    parser.add_argument("--no-reference", action="store_true",
                        help="skip the (long, untimed) h/4 reference runs")
    args = parser.parse_args()
    elements = (10, 40) if args.quick else args.elements
    if exudyn is None:
        print("exudyn not installed, flexsat only")
    else:
        print(f"flexsat against Exudyn {exudyn.__version__}")
    with tempfile.TemporaryDirectory() as work:
        run_flexsat(2, 0.01, 0.05, os.path.join(work, "warm.h5"))  # compile / load kernels
        if exudyn is not None:
            run_exudyn(2, 0.01, 0.05, os.path.join(work, "warm.sol"))
        rows = []
        for dt in args.dt:
            for n in elements:
                t_end = T_END_QUICK if args.quick else T_END_BIG.get(n, T_END)
                rows.append(measure(n, dt, t_end, not args.no_reference, work))
    print("\nwall and CPU (process) times of the solve with every step written (model "
          "building excluded); speed ratio = t_Exudyn / t_flexsat (> 1: flexsat faster); "
          "Δ = |tip B difference| at t = T; h/4: against the code's own run at a quarter of "
          "the step\n")
    print_table(rows)
    if exudyn is not None:
        print_histories(rows)


if __name__ == "__main__":
    main()
