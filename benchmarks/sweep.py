"""Benchmark: a sweep of 8 cases on a local Dask cluster of 2 workers against the same 8 runs one
after the other in this process, in one invocation (the speed-up, and the ratio of their CPU
times).

Run as ``python benchmarks/sweep.py [--cases 8] [--workers 2] [--t-end 10]``. The cases are the
flying beam (examples/flying-beam-3d.toml) at dt = 0.01 over a grid of its torsional stiffness;
both sides start warm: the serial runs after a first run that loads the Numba kernels, the
workers after the same run on each of them (the cluster's start is not timed). Timed: the
serial loop of ``flexsat.simulate`` into results files, and ``flexsat.sweep`` on the cluster
(the cases' model files, the runs, the summary).
"""

import argparse
import tempfile
import time
from pathlib import Path

import flexsat

BASE = Path(flexsat.__file__).parent / "examples" / "flying-beam-3d.toml"


def base_model(directory, t_end):
    text = BASE.read_text().replace("t_end = 15.0", f"t_end = {t_end}")
    path = Path(directory) / "base.toml"
    path.write_text(text.replace("dt = 0.1", "dt = 0.01"))
    return path


def warm(path):
    """A tiny run: the Numba kernels loaded (on a worker, or here)."""
    model = flexsat.load_model(path)
    model.analysis.t_end = 2 * model.analysis.dt
    flexsat.simulate(model)


def main():
    from distributed import Client, LocalCluster

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=8)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--t-end", type=float, default=10.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        base = base_model(tmp, args.t_end)
        grid = {"sections.beam.GJ": [400.0 + 10.0 * k for k in range(args.cases)]}
        cases = flexsat.sweeps.check_cases(base, grid)
        warm(base)
        start, cpu = time.perf_counter(), time.process_time()
        for case in cases:
            path = Path(tmp) / f"serial-{case.stem}.toml"
            path.write_text(case.text)
            flexsat.simulate(flexsat.load_model(path), output=path.with_suffix(".h5"))
        serial, serial_cpu = time.perf_counter() - start, time.process_time() - cpu
        with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                          dashboard_address=":0") as cluster, Client(cluster) as client:
            client.run(warm, str(base))
            start = time.perf_counter()
            frame = flexsat.sweep(base, grid, client=client, output=Path(tmp) / "sweep")
            parallel = time.perf_counter() - start
        assert (frame["status"] == "complete").all(), frame
        busy = frame["wall_s"].sum()
    print(f"{args.cases} cases of {len(cases[0].text)} model bytes, "
          f"{int(frame['steps'][0])} written steps each")
    print(f"serial (one process): {serial:8.2f} s  (CPU {serial_cpu:.2f} s)")
    print(f"sweep ({args.workers} workers):  {parallel:8.2f} s  (the cases' own wall time "
          f"{busy:.2f} s in all)")
    print(f"speed-up serial / sweep: {serial / parallel:.2f}  (ideal {args.workers})")


if __name__ == "__main__":
    main()
