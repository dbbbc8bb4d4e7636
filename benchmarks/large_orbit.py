"""Benchmark: the 10⁴-element boom of examples/boom-libration.toml through one orbit, results
written, against the target of 2 minutes on 2 cores; and its libration frequency against √3 n.

Kernels are loaded first by a 20-element copy of the model (two steps, results written), so
that the timed run is the time steps and their output, not Numba's compilation. Timed: building
the run (``flexsat.Simulation``: mesh, equations, initial accelerations, results file), every
time step with its output, and closing the file. Printed: wall time (and its part in the steps),
steps, seconds per step, Newton iterations per step, the results file's size, the ratio of the
wall time to the target, and the pitch frequency estimated from the written libration angle λ
(zero crossings of its cubic spline) against √3 n and against the pendulum of docs/theory.md
(18.1) at the run's amplitude, √3 n π / (2 K(sin² λ0)). Exit code 1 if the frequency is off.

    python benchmarks/large_orbit.py [--elements N] [--output RESULTS.h5]
"""

import argparse
import tempfile
import time
from importlib.resources import files
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.special import ellipk

import flexsat
from flexsat.post import orbit

EXAMPLE = files("flexsat") / "examples" / "boom-libration.toml"
TARGET = 120.0  # seconds: one orbit on 2 cores, results written (issue 10)
FREQUENCY_TOLERANCE = 2e-3  # relative, against (18.1) at the run's amplitude


def warm_up(tmp):
    """Load (or compile) the kernels: the model on 20 elements, two steps, results written."""
    model = flexsat.load_model(EXAMPLE)
    model.beams[0].elements = 20
    model.analysis.t_end = 2 * model.analysis.dt
    flexsat.simulate(model, output=Path(tmp) / "warm-up.h5")


def timed_run(model, output):
    """(wall time, time in the steps, Newton iterations of each step) of one run to t_end."""
    start = time.perf_counter()
    sim = flexsat.Simulation(model, output=output)
    stepping = time.perf_counter()
    iterations = []
    while not sim.done:
        iterations.append(sim.step().iterations)
    steps = time.perf_counter() - stepping
    sim.close()
    return time.perf_counter() - start, steps, np.array(iterations)


def pitch_frequency(path):
    """(ω, λ0, n): the pitch frequency from the zero crossings of λ(t) written in the results,
    the initial libration angle and the initial orbital rate."""
    with flexsat.Results(path) as results:
        t, lam = orbit.libration_series(results)
        period = orbit.initial_period(results)
    crossings = CubicSpline(t, lam).roots(extrapolate=False)
    if len(crossings) < 2:
        raise SystemExit(f"{path}: λ(t) crosses zero {len(crossings)} times: no frequency")
    return np.pi / np.diff(crossings).mean(), float(lam[0]), 2.0 * np.pi / period


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--elements", type=int, help="mesh of the boom (default: the example's)")
    parser.add_argument("--output", type=Path, help="keep the results here (default: deleted)")
    args = parser.parse_args()
    model = flexsat.load_model(EXAMPLE)
    if args.elements:
        model.beams[0].elements = args.elements
    with tempfile.TemporaryDirectory() as tmp:
        warm_up(tmp)
        output = args.output or Path(tmp) / "boom-libration.h5"
        wall, stepping, iterations = timed_run(model, output)
        size = output.stat().st_size
        omega, lam0, n = pitch_frequency(output)
    pendulum = np.sqrt(3.0) * n * np.pi / (2.0 * ellipk(np.sin(lam0) ** 2))
    off = omega / pendulum - 1.0
    steps = len(iterations)
    print(f"boom-libration: {model.beams[0].elements} elements, one orbit "
          f"(t_end = {model.analysis.t_end:.2f} s, dt = {model.analysis.dt:g} s)")
    print("| wall time [s] | in the steps [s] | steps | s per step | Newton iterations per step "
          "| results [MB] | wall time / 2 min |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    print(f"| {wall:.1f} | {stepping:.1f} | {steps} | {stepping / steps:.3f} | "
          f"{iterations.mean():.2f} | {size / 1e6:.1f} | {wall / TARGET:.2f} |")
    print(f"pitch frequency {omega:.6e} rad/s = {omega / (np.sqrt(3.0) * n):.5f} √3 n "
          f"(n = {n:.6e} rad/s); (18.1) at the amplitude {np.degrees(abs(lam0)):.2f}°: "
          f"{pendulum / (np.sqrt(3.0) * n):.5f} √3 n, difference {off:+.1e}")
    if abs(off) > FREQUENCY_TOLERANCE:
        print(f"FAILED: the pitch frequency is off by more than {FREQUENCY_TOLERANCE:g}")
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
