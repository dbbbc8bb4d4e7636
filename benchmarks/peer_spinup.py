"""Benchmark: the spin-up beam of Kane, Ryan & Banerjee (1987) in flexsat and in Exudyn.

Run as ``python benchmarks/peer_spinup.py`` [``--elements 5,10,20,40``] [``--dt 0.01,0.005,0.0025``]
[``--t-end 20``] [``--quick``]; benchmarks/README.md says what is measured and how. Needs the
optional extra ``bench`` (exudyn); without it the flexsat half runs alone.

examples/spin-up.toml as shipped (its section, hub driver, history and integrator), with only
the element count, the step and t_end overridden: flexsat through its public API against
Exudyn's geometrically exact beam on Tait-Bryan (Rxyz) nodes, the hub node's six coordinates
held by coordinate constraints, its third angle to the example's hub angle φ(t).
Compared: the tip's transverse deflection in the hub frame, (x_tip − x_hub) · R(φ) e2, over the
run; each code's convergence with the mesh (at the example's step) and with the step (at the
example's mesh); timed: ``flexsat.simulate`` and ``mbs.SolveDynamic``, every step written.
"""

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

import flexsat
from peer_exudyn import exudyn_section, exudyn_settings, positive_list, seconds

try:
    import exudyn
    from exudyn import itemInterface as items
    from exudyn.utilities import LoadSolutionFile
except ImportError:
    exudyn = None

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "spin-up.toml"
ELEMENTS = (5, 10, 20, 40)
DTS = (0.01, 0.005, 0.0025)  # from 0.02 to 0.01 neither code is asymptotic yet (README)
QUICK = dict(elements=(5, 10), dts=(0.02, 0.01), t_end=8.0)  # through the peak (t ≈ 6.8 s)


def spin_up(elements=None, dt=None, t_end=None, output_every=1):
    """The example through ``flexsat.load_model``, with what is given overridden; its beam,
    driver and hub angle history (one beam, one rotational driver at its start)."""
    model = flexsat.load_model(EXAMPLE)
    beam, driver = model.beams[0], model.drivers[0]
    if len(model.beams) != 1 or len(model.drivers) != 1 or driver.at != beam.start or \
            driver.displacement is not None or driver.angle is None:
        raise SystemExit(f"{EXAMPLE}: this benchmark needs one beam driven in rotation at "
                         "its start")
    if elements is not None:
        beam.elements = elements
    for key, value in dict(dt=dt, t_end=t_end, output_every=output_every).items():
        if value is not None:
            setattr(model.analysis, key, value)
    return model, beam, driver


def hub_frame_deflection(angle, axis, hub, tip, e2=(0.0, 1.0, 0.0)):
    """(x_tip − x_hub) · R(φ) e2: the tip's transverse coordinate in the turning hub frame."""
    turned = Rotation.from_rotvec(np.outer(angle, axis / np.linalg.norm(axis))).apply(e2)
    return np.einsum("ni,ni->n", tip - hub, turned)


def run_flexsat(elements, dt, t_end, path):
    """Wall and CPU time of ``flexsat.simulate``; the times, the hub-frame deflection and the
    Newton iterations per step."""
    model, beam, driver = spin_up(elements, dt, t_end)
    wall, cpu = time.perf_counter(), time.process_time()
    flexsat.simulate(model, output=path)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    with flexsat.Results(path) as r:
        x = r.beam(beam.name).position
        w = hub_frame_deflection(r.driver(driver.name).angle, driver.axis, x[:, 0], x[:, -1])
        return (wall, cpu), r.time, w, r.solver["iterations"][1:].mean(), 0.0


def exudyn_model(elements, dt, t_end, path):
    """The example in Exudyn: (mbs, settings, hub node, tip node, hub angle φ(t), the nodes'
    reference triad, the driver's axis)."""
    model, beam, driver = spin_up(elements, dt, t_end)
    start, end = (np.asarray(model.points[p], float) for p in (beam.start, beam.end))
    angle, axis = model.histories[driver.angle], driver.axis / np.linalg.norm(driver.axis)
    sec = model.sections[beam.section]
    c = dict(EA=sec.EA, GA1=sec.GA1, GA2=sec.GA2, GJ=sec.GJ, EI1=sec.EI1, EI2=sec.EI2,
             rhoA=sec.rhoA, rhoJ1=sec.J[0], rhoJ2=sec.J[1], rhoJ3=sec.J[2])
    t3 = (end - start) / np.linalg.norm(end - start)
    if (c["GA1"], c["EI1"], c["rhoJ1"]) != (c["GA2"], c["EI2"], c["rhoJ2"]) or \
            abs(t3 @ axis) > 1e-12:
        raise SystemExit(f"{EXAMPLE}: this benchmark needs an isotropic section and the "
                         "driver's axis normal to the beam")
    # the nodes' triad (x, y, z) = (t3, a × t3, a): any section triad, the section being
    # isotropic; in Tait-Bryan angles R = Rx Ry Rz the hub's exp[φ a^] T = T exp[φ e3^] is
    # the third angle plus φ
    triad = np.column_stack([t3, np.cross(axis, t3), axis])
    angles = list(Rotation.from_matrix(triad).as_euler("XYZ"))
    system = exudyn.SystemContainer()
    mbs = system.AddSystem()
    nodes = [mbs.AddNode(items.NodeRigidBodyRxyz(referenceCoordinates=list(
        start + (end - start) * i / elements) + angles)) for i in range(elements + 1)]
    section = exudyn_section(c)
    for n0, n1 in zip(nodes[:-1], nodes[1:]):
        mbs.AddObject(items.ObjectBeamGeometricallyExact(
            nodeNumbers=[n0, n1], length=np.linalg.norm(end - start) / elements,
            sectionData=section))
    # the hub's six coordinates held: 0 but the third angle, φ(t)
    ground = mbs.AddMarker(items.MarkerNodeCoordinate(
        nodeNumber=mbs.AddNode(items.NodePointGround()), coordinate=0))
    for k in range(6):
        drive = dict(offsetUserFunction=lambda mbs, t, item, offset: angle(t)) if k == 5 else {}
        mbs.AddObject(items.ObjectConnectorCoordinate(markerNumbers=[ground, mbs.AddMarker(
            items.MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=k))], **drive))
    mbs.Assemble()

    settings = exudyn_settings(dt, t_end, path, dt, model.analysis.rho_inf)
    newton = settings.timeIntegration.newton
    newton.relativeTolerance = 1e-8  # 1e-6 moves w by 1.5e-4 m: the finest steps' differences
    # N: above the residual's round-off (1.5e-7 on 40 elements; the default 1e-10 stalls)
    newton.absoluteTolerance = 1e-5
    return mbs, settings, nodes[0], nodes[-1], angle, triad, axis


def run_exudyn(elements, dt, t_end, path):
    """Wall and CPU time of Exudyn's ``SolveDynamic``; the times, the hub-frame deflection, the
    (modified) Newton iterations per step and the largest angle between the hub node's triad
    and exp[φ(t) a^] Λ0 (the prescribed motion)."""
    mbs, settings, hub, tip, angle, triad, axis = exudyn_model(elements, dt, t_end, path)
    wall, cpu = time.perf_counter(), time.process_time()
    if not mbs.SolveDynamic(settings, solverType=exudyn.DynamicSolverType.GeneralizedAlpha):
        raise RuntimeError(f"Exudyn failed, {elements} elements, dt = {dt}")
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    data = LoadSolutionFile(path, verbose=False)["data"]
    t = data[:, 0]

    def node(n):  # position and Tait-Bryan angles (reference + coordinates)
        i = 1 + mbs.GetNodeODE2Index(n)  # column 0 is the time
        return np.asarray(mbs.GetNodeParameter(n, "referenceCoordinates")) + data[:, i:i + 6]

    hub, tip = node(hub), node(tip)
    phi = np.array([angle(s) for s in t])
    prescribed = Rotation.from_rotvec(np.outer(phi, axis)) * Rotation.from_matrix(triad)
    hub_error = (Rotation.from_euler("XYZ", hub[:, 3:]) * prescribed.inv()).magnitude()
    it = mbs.sys["dynamicSolver"].it
    steps = it.currentStepIndex - 1
    return ((wall, cpu), t, hub_frame_deflection(phi, axis, hub[:, :3], tip[:, :3]),
            it.newtonStepsCount / steps, hub_error.max())


def measure(elements, dt, t_end, work):
    """One row: {code: ((wall, CPU), time, deflection, Newton it./step, hub error)}."""
    row = {"elements": elements, "dt": dt}
    codes = {"flexsat": (run_flexsat, ".h5")}
    if exudyn is not None:
        codes["exudyn"] = (run_exudyn, ".sol")
    for name, (run, ext) in codes.items():
        row[name] = run(elements, dt, t_end, os.path.join(work, f"{name}-{elements}-{dt}{ext}"))
    print(f"done: {elements} elements, h = {dt}", file=sys.stderr, flush=True)
    return row


def peak(w):
    """The largest |deflection| (signed) and its index."""
    i = int(np.argmax(np.abs(w)))
    return w[i], i


def on_grid(t, w, grid):
    """`w` at the times `grid` (each a written step of `t`)."""
    i = np.searchsorted(t, grid - 1e-9)
    assert np.allclose(t[i], grid, atol=1e-9), "the runs' steps do not share the grid"
    return w[i]


def print_table(rows):
    print("| N | h | flexsat wall / CPU [s] | Exudyn wall / CPU [s] | speed ratio wall / CPU | "
          "Newton it./step flexsat / Exudyn | peak flexsat [m] (t [s]) | peak Exudyn [m] "
          "(t [s]) | max |Δ| [m] | max |Δ| / peak | hub triad error Exudyn [rad] |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        t_fx, time_fx, w_fx, it_fx, _ = r["flexsat"]
        p_fx, i_fx = peak(w_fx)
        cells = ["–"] * 7
        if "exudyn" in r:
            t_ex, time_ex, w_ex, it_ex, hub = r["exudyn"]
            p_ex, i_ex = peak(w_ex)
            gap = np.abs(w_fx - on_grid(time_ex, w_ex, time_fx)).max()
            cells = [seconds(t_ex), f"{t_ex[0] / t_fx[0]:.2f} / {t_ex[1] / t_fx[1]:.2f}",
                     f"{it_ex:.2f}", f"{p_ex:.5f} ({time_ex[i_ex]:.2f})", f"{gap:.2e}",
                     f"{gap / abs(p_ex):.2%}", f"{hub:.1e}"]
        print(f"| {r['elements']} | {r['dt']} | {seconds(t_fx)} | {cells[0]} | {cells[1]} "
              f"| {it_fx:.2f} / {cells[2]} | {p_fx:.5f} ({time_fx[i_fx]:.2f}) | {cells[3]} "
              f"| {cells[4]} | {cells[5]} | {cells[6]} |")


def print_study(rows, key, codes):
    """Each code's successive differences max_t |w − w'| (on the coarsest run's steps) and of
    the peaks as the mesh is refined or the step halved, and their observed orders
    log2(d_k / d_k+1)."""
    rows = sorted(rows, key=lambda r: r[key], reverse=key == "dt")
    if len(rows) < 2:
        return
    label = "N" if key == "elements" else "h"
    print(f"\n| code | {label} → {label}' | max |w − w'| [m] | |peak − peak'| [m] | order | "
          "order of the peak |")
    print("|---|---|---:|---:|---:|---:|")
    for code in codes:
        grid = rows[0][code][1]
        diffs = []
        for a, b in zip(rows[:-1], rows[1:]):
            wa, wb = (on_grid(r[code][1], r[code][2], grid) for r in (a, b))
            diffs.append((np.abs(wa - wb).max(), abs(peak(a[code][2])[0] - peak(b[code][2])[0])))
        for k, (a, b) in enumerate(zip(rows[:-1], rows[1:])):
            orders = [f"{np.log2(diffs[k - 1][j] / diffs[k][j]):.2f}" if k else "" for j in (0, 1)]
            print(f"| {code} | {a[key]} → {b[key]} | {diffs[k][0]:.3e} | {diffs[k][1]:.3e} "
                  f"| {orders[0]} | {orders[1]} |")


def main():
    model, beam, _ = spin_up()
    n0, h0, t0 = beam.elements, model.analysis.dt, model.analysis.t_end
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--elements", type=positive_list(int), default=list(ELEMENTS),
                        help=f"mesh study at the example's step h = {h0} (default 5,10,20,40)")
    parser.add_argument("--dt", type=positive_list(float), default=list(DTS),
                        help=f"step study on the example's {n0} elements (default "
                             "0.01,0.005,0.0025)")
    parser.add_argument("--t-end", type=float, default=t0, help=f"default {t0}")
    parser.add_argument("--quick", action="store_true",
                        help=f"{QUICK['elements']} elements, h = {QUICK['dts']}, t_end = "
                             f"{QUICK['t_end']} (overrides the others)")
    args = parser.parse_args()
    if args.quick:
        args.elements, args.dt, args.t_end = QUICK["elements"], QUICK["dts"], QUICK["t_end"]
    if exudyn is None:
        print("exudyn not installed, flexsat only")
    else:
        print(f"flexsat against Exudyn {exudyn.__version__}")
    cases = dict.fromkeys([(n, h0) for n in args.elements] + [(n0, h) for h in args.dt])
    with tempfile.TemporaryDirectory() as work:
        run_flexsat(2, 0.01, 0.05, os.path.join(work, "warm.h5"))  # compile / load kernels
        if exudyn is not None:
            run_exudyn(2, 0.01, 0.05, os.path.join(work, "warm.sol"))
        rows = [measure(n, h, args.t_end, work) for n, h in cases]
    codes = ["flexsat"] + (["exudyn"] if exudyn is not None else [])
    print(f"\n{EXAMPLE.name}, t_end = {args.t_end}: w = the tip's transverse deflection in the "
          "hub frame; wall and CPU (process) times of the solve with every step written; speed "
          "ratio = t_Exudyn / t_flexsat (> 1: flexsat faster); Δ = w_flexsat − w_Exudyn at "
          "every step; peak: Exudyn's\n")
    print_table(rows)
    print_study([r for r in rows if r["dt"] == h0], "elements", codes)
    print_study([r for r in rows if r["elements"] == n0], "dt", codes)


if __name__ == "__main__":
    main()
