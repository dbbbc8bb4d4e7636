"""Benchmark: wall time per time step of the flying beam (seed example 5.2) for 10, 40, 160 and
640 elements, kernels warm, reported also as ratios against the 10-element run of the same
invocation. Run as ``python benchmarks/time_step.py``."""

import time
from importlib.resources import files

import numpy as np

import flexsat

SIZES = (10, 40, 160, 640)
T_END = 5.0  # the loaded phase: the hardest Newton work


def run(elements):
    model = flexsat.load_model(files("flexsat") / "examples" / "flying-beam-3d.toml")
    model.beams[0].elements = elements
    model.analysis.t_end = T_END
    sim = flexsat.Simulation(model)  # builds the equations, takes the initial conditions
    start = time.perf_counter()  # the time steps alone
    iterations = []
    while not sim.done:
        iterations.append(sim.step().iterations)
    return (time.perf_counter() - start) / len(iterations), np.mean(iterations)


def main():
    run(10)  # compile / load the kernels
    rows = [(n, *run(n)) for n in SIZES]
    base = rows[0][1]
    print(f"flying beam, dt = 0.1, t in [0, {T_END}] (loaded phase)\n")
    print("| elements | ms per step | Newton iterations per step | ratio to 10 elements |")
    print("|---:|---:|---:|---:|")
    for n, t, it in rows:
        print(f"| {n} | {1e3 * t:.2f} | {it:.2f} | {t / base:.2f} |")


if __name__ == "__main__":
    main()
