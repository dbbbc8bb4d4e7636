"""Command line (MODEL_FORMAT.md §2): a thin shell over the Python API.

Commands: run, check, plot.

Exit codes: 0 success, 1 the solve failed (results so far kept), 2 bad input.
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from .mesh import build_mesh
from .model import ModelError, load_model


def _summary(model, mesh):
    mass_beams = float(np.sum(mesh.rhoA * mesh.length))
    mid = 0.5 * (mesh.X[mesh.conn_t[:, 0]] + mesh.X[mesh.conn_t[:, 1]])
    moment = (mesh.rhoA * mesh.length) @ mid
    mass = mass_beams
    for ms in model.masses:
        mass += ms.mass
        moment = moment + ms.mass * model.points[ms.at]
    com = moment / mass
    free = int(np.count_nonzero(~mesh.fixed))
    lines = [
        f"model      {model.name}" + (f" — {model.description}" if model.description else ""),
        f"analysis   {model.analysis.type}",
        f"beams      {len(model.beams)}  ({', '.join(b.name for b in model.beams)})",
        f"nodes      {mesh.n_trans} (translation slots), {mesh.n_rot} rotation slots",
        f"elements   {mesh.n_elements}",
        f"DOFs       {mesh.n_dofs} ({free} free, {mesh.n_dofs - free} held)",
        f"loads      {len(model.loads)}",
        f"mass       {mass:.6g}",
        f"centre of mass  [{com[0]:.6g}, {com[1]:.6g}, {com[2]:.6g}]",
    ]
    return "\n".join(lines)


class _Progress:
    """A rich progress bar on a terminal, plain lines otherwise, nothing with --quiet."""

    def __init__(self, quiet, verbose):
        self.quiet, self.verbose = quiet, verbose
        self.bar = None
        self.start = time.perf_counter()
        if not quiet and sys.stderr.isatty():
            from rich.progress import (BarColumn, Progress, TextColumn, TimeElapsedColumn,
                                       TimeRemainingColumn)
            self.bar = Progress(TextColumn("{task.description}"), BarColumn(),
                                TextColumn("{task.completed}/{task.total}"),
                                TextColumn("{task.fields[info]}"), TimeElapsedColumn(),
                                TimeRemainingColumn(), transient=False)
            self.bar.start()
            self.task = None

    def __call__(self, k, n, t, res):
        if self.quiet:
            return
        info = f"t={t:.6g} it={res.iterations} |P|={res.residual:.2e}"
        if self.verbose and res.history:
            info += "  history " + " ".join(f"{h:.2e}" for h in res.history)
        if self.bar is not None:
            if self.task is None:
                self.task = self.bar.add_task("solving", total=n, info="")
            self.bar.update(self.task, completed=k, info=info)
            if self.verbose:
                self.bar.console.print(f"step {k}/{n} {info}")
        elif self.verbose or k == n or k % max(1, n // 100) == 0:
            print(f"step {k}/{n} {info}", file=sys.stderr, flush=True)

    def close(self):
        if self.bar is not None:
            self.bar.stop()


def cmd_check(args):
    model = load_model(args.model)
    mesh = build_mesh(model)
    print(_summary(model, mesh))
    return 0


def cmd_run(args):
    from .simulate import SolverError, simulate

    model = load_model(args.model)
    build_mesh(model)  # geometry errors are input errors: report them before any output
    out = Path(args.output) if args.output else Path(args.model).with_suffix(".h5")
    progress = _Progress(args.quiet, args.verbose)
    try:
        simulate(model, output=out, progress=progress)
    except SolverError as exc:
        progress.close()
        print(f"error: {args.model}: {exc.describe()}\n(results up to the last converged step "
              f"are in {out}, status 'failed')", file=sys.stderr)
        return 1
    except OSError as exc:
        progress.close()
        raise ModelError("-o", f"cannot write the results file {out}: {exc}") from None
    progress.close()
    if not args.quiet:
        print(f"results: {out} ({time.perf_counter() - progress.start:.2f} s)")
    return 0


def _open_results(path):
    """A results file for reading; a missing, unreadable or foreign file is bad input."""
    from .results import Results

    if not Path(path).exists():
        raise ModelError(None, "no such results file", file=path)
    if not Path(path).is_file():
        raise ModelError(None, "is not a file (expected a results file, .h5)", file=path)
    try:
        results = Results(path)
    except OSError as exc:
        raise ModelError(None, f"cannot read it as an HDF5 results file ({exc})",
                         file=path) from None
    except ValueError:
        raise ModelError(None, "not a flexsat results file (its '/' attribute format is not "
                         "'flexsat-results')", file=path) from None
    except KeyError:
        raise ModelError("/time", "missing: the file holds no written step", file=path) from None
    return results


def cmd_plot(args):
    from .post import plot

    results = _open_results(args.results)
    with results:
        options = {"times": args.times, "plane": args.plane, "observer": args.observer,
                   "points": args.points, "trace": args.trace, "reference": args.reference}
        fig = plot.plot(results, args.kind, **options)
        if args.output:
            out = Path(args.output)
        else:
            src = Path(args.results)
            out = src.with_name(f"{src.stem}_{args.kind}.png")
        plot.save(fig, out)
    print(out)
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="flexsat", description="Dynamics of flexible "
                                     "spacecraft and multibody systems of geometrically exact "
                                     "rods.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run the analysis of a model file")
    p.add_argument("model", help="model file (TOML)")
    p.add_argument("-o", "--output", help="results file (default: MODEL.h5 beside the model)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="print the Newton residual history of every step")
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("check", help="validate a model file and print a summary")
    p.add_argument("model", help="model file (TOML)")
    p.set_defaults(func=cmd_check)
    p = sub.add_parser("plot", help="plot a results file",
                       description="Plot a results file. KIND: energy, momentum, trajectory, "
                       "snapshots, iterations; for a run with an [orbit] also libration, "
                       "orbit.")
    p.add_argument("results", help="results file (HDF5)")
    p.add_argument("kind", metavar="KIND",
                   help="energy, momentum, trajectory, snapshots, iterations, libration or "
                   "orbit")
    p.add_argument("-o", "--output",
                   help="figure file, .png, .svg or .pdf (default: RESULTS_KIND.png beside "
                   "the results file)")
    p.add_argument("--times", help="snapshots: comma-separated times (load factors in a static "
                   "analysis); the nearest written steps are drawn (default: 9 evenly spaced); "
                   "orbit: the times at which the (magnified) beam is drawn (default: 12)")
    p.add_argument("--plane", help="trajectory, snapshots: projection plane 12, 23 or 13, or 3d "
                   "for a perspective view (default 12)")
    p.add_argument("--observer", help="trajectory, snapshots: inertial (default) or floating "
                   "(relative to the floating frame that follows the centre of mass)")
    p.add_argument("--points", help="trajectory: comma-separated point names (default: all)")
    p.add_argument("--trace", help="snapshots: comma-separated point names whose path is drawn")
    p.add_argument("--reference", action="store_true", default=None,
                   help="libration: also the rigid-rod libration equation (seed eq. 5.4) from "
                   "the file's initial state, and the difference from it")
    p.set_defaults(func=cmd_plot)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ModelError as exc:
        if exc.file is None:  # an error found past the reader (mesh, output file)
            exc.file = getattr(args, "model", None) or getattr(args, "results", None)
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
