"""``flexsat sweep SWEEP.toml [--workers N | --scheduler ADDRESS] [-o DIR] [--converge]``:
every case of a parameter grid on a Dask cluster, one results file per case and a summary
(docs/sweeps.md)."""

import sys
from contextlib import ExitStack, contextmanager
from pathlib import Path

from .model import ModelError


def add_parser(sub):
    p = sub.add_parser("sweep", help="run every case of a parameter grid on a Dask cluster",
                       description="Each case is a `flexsat run` on a Dask worker: one results "
                       "file per case (DIR/case-NNNN.h5) and DIR/summary.csv; rerunning skips "
                       "complete cases and resumes interrupted ones.")
    p.add_argument("sweep", help="sweep file (TOML): model, [parameters], [metrics]")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N",
                       help="a local cluster of N worker processes (default: the cores)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="the scheduler of a running cluster, e.g. tcp://host:8786")
    p.add_argument("-o", "--output", metavar="DIR",
                   help="directory of the cases (default: SWEEP beside the sweep file, "
                   "without .toml)")
    p.add_argument("--converge", action="store_true",
                   help="then run the cases again at dt/2 (into DIR/dt-half) and report the "
                   "change of each metric")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=cmd_sweep)


def cmd_sweep(args):
    import os

    from .sweeps import check_cases, convergence, run_cases
    from .sweeps.spec import read_sweep

    spec = read_sweep(args.sweep)
    if args.workers is not None and args.workers < 1:
        raise ModelError("--workers", f"must be a positive number of workers, got "
                         f"{args.workers}")
    if args.converge and not spec.metrics:
        raise ModelError("--converge", "needs [metrics] in the sweep file: the quantities "
                         "whose change at dt/2 is reported")
    out = Path(args.output) if args.output else Path(args.sweep).with_suffix("")
    try:  # every case checked before a cluster starts: the errors name the sweep file
        todo = check_cases(spec.model, spec.parameters)
    except ModelError as exc:
        exc.file = exc.file or args.sweep
        raise
    with _cluster(args.scheduler, args.workers or os.cpu_count() or 1, args.quiet) as client:
        bar = _Bar(args.quiet)
        frame = run_cases(todo, out, spec.metrics, client, progress=bar)
        bar.close()
        failed = int((frame["status"] != "complete").sum())
        if not args.quiet:
            print(f"summary: {out / 'summary.csv'} ({len(frame)} cases, {failed} failed)")
        if args.converge:
            change = convergence(spec.model, spec.parameters, spec.metrics, output=out,
                                 client=client)
            change.to_csv(out / "convergence.csv", index=False)
            if not args.quiet:
                print(change.to_string(index=False))
                print(f"convergence: {out / 'convergence.csv'}")
    return 1 if failed else 0


@contextmanager
def _cluster(scheduler, workers, quiet):
    """A client of the given scheduler, or of a local cluster of `workers` processes."""
    from distributed import Client

    from .sweeps import local_cluster

    with ExitStack() as stack:
        if scheduler is not None:
            try:
                client = stack.enter_context(Client(scheduler, timeout="20s"))
            except OSError as exc:
                raise ModelError("--scheduler", f"cannot reach {scheduler}: {exc}") from None
        else:
            cluster = stack.enter_context(local_cluster(workers))
            client = stack.enter_context(Client(cluster))
        if not quiet and client.dashboard_link:
            print(f"dashboard: {client.dashboard_link}", file=sys.stderr)
        yield client


class _Bar:
    """A rich progress bar over the cases on a terminal, a line per case otherwise."""

    def __init__(self, quiet):
        self.quiet, self.bar, self.task = quiet, None, None
        if not quiet and sys.stderr.isatty():
            from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
            self.bar = Progress(TextColumn("cases"), BarColumn(),
                                TextColumn("{task.completed}/{task.total}"),
                                TimeElapsedColumn(), transient=False)
            self.bar.start()

    def __call__(self, done, total, row):
        if self.quiet:
            return
        if self.bar is None:
            print(f"case {done}/{total}: {row['status']}", file=sys.stderr, flush=True)
            return
        if self.task is None:
            self.task = self.bar.add_task("cases", total=total)
        self.bar.update(self.task, completed=done)

    def close(self):
        if self.bar is not None:
            self.bar.stop()
