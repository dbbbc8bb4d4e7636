"""Benchmark: wall time of the satellite examples (seed example 5.3), kernels warm, with the
flying beam as the baseline measured in the same run. Run as ``python benchmarks/satellite.py``."""

import time
from importlib.resources import files

import flexsat

EXAMPLES = ("flying-beam-3d", "satellite-libration", "satellite-libration-dt100",
            "orbit-transfer")


def run(name):
    model = flexsat.load_model(files("flexsat") / "examples" / f"{name}.toml")
    sim = flexsat.Simulation(model)  # builds the equations, takes the initial conditions
    start = time.perf_counter()  # the time steps alone
    iterations = []
    while not sim.done:
        iterations.append(sim.step().iterations)
    return time.perf_counter() - start, len(iterations), sum(iterations) / len(iterations)


def main():
    run("flying-beam-3d")  # compile / load the kernels
    rows = [(name, *run(name)) for name in EXAMPLES]
    base = rows[0][1]
    print("| example | wall time [s] | steps | Newton iterations per step | ratio to flying beam |")
    print("|---|---:|---:|---:|---:|")
    for name, wall, steps, its in rows:
        print(f"| {name} | {wall:.2f} | {steps} | {its:.2f} | {wall / base:.2f} |")


if __name__ == "__main__":
    main()
