"""Per-step cost and peak memory from 10 to 10⁴ elements (the flying beam, loaded phase).

Each size runs in its own process (so that its peak resident memory is its own): the flying beam
of examples/flying-beam-3d.toml with N elements, trapezoidal rule, h = 0.01, a few warm-up steps
and then timed steps of ``Simulation.step()`` with results written (``--no-output`` to leave
them out). Printed: time per step and its ratio to the smallest size, peak RSS and its part
above the smallest run's (the model's own memory), and the log-log slopes of time per step and
of that memory between successive sizes and from 100 to 10⁴ elements.

    python benchmarks/scaling.py [--elements 10,100,1000,10000] [--steps 20] [--no-output]
"""

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def one_size(elements, steps, output):
    """Run in a child process: seconds per step and peak RSS (MiB) as JSON on stdout."""
    import resource
    from importlib.resources import files

    import flexsat

    model = flexsat.load_model(files("flexsat") / "examples" / "flying-beam-3d.toml")
    model.beams[0].elements = elements
    model.analysis.dt = 0.01
    model.analysis.t_end = 0.01 * (steps + 3)
    with tempfile.TemporaryDirectory() as tmp:
        sim = flexsat.Simulation(model, output=Path(tmp) / "r.h5" if output else None)
        for _ in range(3):  # warm-up: kernels loaded, predictor history filled
            sim.step()
        start = time.perf_counter()
        for _ in range(steps):
            sim.step()
        per_step = (time.perf_counter() - start) / steps
        sim.close()
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(json.dumps({"per_step": per_step, "peak_mib": peak}))


def slope(x, y):
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--elements", default="10,100,1000,10000")
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--no-output", action="store_true")
    parser.add_argument("--child", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        return one_size(args.child, args.steps, not args.no_output)
    sizes = [int(n) for n in args.elements.split(",")]
    rows = []
    for n in sizes:
        cmd = [sys.executable, __file__, "--child", str(n), "--steps", str(args.steps)]
        if args.no_output:
            cmd.append("--no-output")
        out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
        rows.append(json.loads(out.strip().splitlines()[-1]))
        print(f"done: {n} elements", file=sys.stderr, flush=True)
    base = rows[0]["per_step"]
    floor = rows[0]["peak_mib"]  # the interpreter and libraries: what the smallest run needs
    print("| elements | ms per step | ratio to the first | peak RSS [MiB] | above the first |")
    print("|---:|---:|---:|---:|---:|")
    for n, row in zip(sizes, rows):
        print(f"| {n} | {1e3 * row['per_step']:.3f} | {row['per_step'] / base:.1f} | "
              f"{row['peak_mib']:.0f} | {row['peak_mib'] - floor:.0f} |")
    t = [r["per_step"] for r in rows]
    m = [max(r["peak_mib"] - floor, 1e-3) for r in rows]  # the model's own memory
    for (a, b), (ta, tb), (ma, mb) in zip(zip(sizes, sizes[1:]), zip(t, t[1:]), zip(m, m[1:])):
        print(f"slope {a} → {b}: time {slope([a, b], [ta, tb]):.2f}, "
              f"memory {slope([a, b], [ma, mb]):.2f}")
    big = [k for k, n in enumerate(sizes) if n >= 100]
    if len(big) >= 2:
        print(f"slope of time per step from {sizes[big[0]]} to {sizes[big[-1]]}: "
              f"{slope([sizes[k] for k in big], [t[k] for k in big]):.2f}")


if __name__ == "__main__":
    sys.exit(main())
