"""Benchmark: a sweep of 8 cases on a local Dask cluster of 2 workers against the same 8 runs one
after the other in this process, in one invocation (the speed-up, and the ratio of their CPU
times).

Run as ``python benchmarks/sweep.py [--cases 8] [--workers 2] [--t-end 150]
[--output-every 10]``. The cases are the
flying beam (examples/flying-beam-3d.toml) at dt = 0.01 over a grid of its torsional stiffness
(about 5 s each; every 10th step written);
both sides start warm: the serial runs after a first run that loads the Numba kernels, the
workers after the same run on each of them (the cluster's start is not timed). Timed: the
serial loop of ``flexsat.simulate`` into results files, and ``flexsat.sweep`` on the cluster
(the cases' model files, the runs, the summary).
"""

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import flexsat

BASE = Path(flexsat.__file__).parent / "examples" / "flying-beam-3d.toml"


def base_model(directory, t_end, every):
    text = BASE.read_text().replace("t_end = 15.0", f"t_end = {t_end}")
    text = text.replace("[analysis]", f"[analysis]\noutput_every = {every}")
    path = Path(directory) / "base.toml"
    path.write_text(text.replace("dt = 0.1", "dt = 0.01"))
    return path


def warm(path):
    """A tiny run: the Numba kernels loaded (on a worker, or here)."""
    model = flexsat.load_model(path)
    model.analysis.t_end = 2 * model.analysis.dt
    flexsat.simulate(model)


PLAIN = """
import sys, time, flexsat
sys.path.insert(0, sys.argv[1])
from sweep import warm
warm(sys.argv[2])
start = time.perf_counter()
for path in sys.argv[3:]:
    flexsat.simulate(flexsat.load_model(path), output=path + ".h5")
print(time.perf_counter() - start)
"""


def plain_processes(base, paths, workers):
    """The machine's own ceiling: the serial runs split over `workers` plain processes started
    together (no Dask), each timed after its warm-up; the slowest one's time."""
    procs = [subprocess.Popen([sys.executable, "-c", PLAIN, str(Path(__file__).parent),
                               str(base), *map(str, paths[k::workers])],
                              stdout=subprocess.PIPE, text=True) for k in range(workers)]
    return max(float(p.communicate()[0].split()[-1]) for p in procs)


def main():
    import pandas  # noqa: F401 - imported once before the timing (the summary's table)
    from distributed import Client

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=8)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--t-end", type=float, default=150.0)
    parser.add_argument("--output-every", type=int, default=10)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        base = base_model(tmp, args.t_end, args.output_every)
        grid = {"sections.beam.GJ": [400.0 + 10.0 * k for k in range(args.cases)]}
        cases = flexsat.sweeps.check_cases(base, grid)
        warm(base)
        start, cpu = time.perf_counter(), time.process_time()
        for case in cases:
            path = Path(tmp) / f"serial-{case.stem}.toml"
            path.write_text(case.text)
            flexsat.simulate(flexsat.load_model(path), output=path.with_suffix(".h5"))
        serial, serial_cpu = time.perf_counter() - start, time.process_time() - cpu
        plain = plain_processes(base, sorted(Path(tmp).glob("serial-*.toml")), args.workers)
        with flexsat.sweeps.local_cluster(args.workers) as cluster, Client(cluster) as client:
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
    print(f"{args.workers} plain processes, the cases split (no Dask): {plain:8.2f} s")
    print(f"speed-up serial / sweep: {serial / parallel:.2f}  (ideal {args.workers}; this "
          f"machine's own, serial / plain processes: {serial / plain:.2f})")


if __name__ == "__main__":
    main()
