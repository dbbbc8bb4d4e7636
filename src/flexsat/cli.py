"""Command line: a thin shell over the Python API.

Commands: run, linearize, check, plot, info, recover, examples, export, animate (docs/cli.md).

Exit codes: 0 success, 1 the solve or the writing of its results failed (results so far
kept), 2 bad input (also a damaged results file, or one another process writes), 130 / 143
interrupted by SIGINT / SIGTERM (status "interrupted").
"""

import argparse
import signal
import sys
import threading
from pathlib import Path

import numpy as np

from .errors import printable
from .cli_linearize import add_parser as add_linearize_parser
from .cli_schema import add_parser as add_schema_parser
from .cli_sweep import add_parser as add_sweep_parser
from .cli_run import cmd_recover, cmd_run
from .cli_views import add_parsers as add_view_parsers, open_results
from .mesh import build_mesh
from .modal import reference_modes
from .model import ModelError, load_model
from .properties import highest_frequency, mass_properties, time_step_advice


PROGRESS_FIELDS = ("progress lines: step k/n of the time grid (the load steps of a static "
                   "analysis); t, the time of the step (statics: the load factor); it, its "
                   "Newton iterations; |P|, the Euclidean norm of its final residual, the "
                   "out-of-balance forces and moments on the free DOFs in the model's units "
                   "(converged at [analysis] tolerance times the step's first); with -v the "
                   "residual of every iteration")


def _beam_of(mesh, element):
    """The name of the beam that ``element`` belongs to, printable."""
    return printable(next(name for name, nodes in mesh.beams.items()
                          if element in nodes.elements))


_NOTES = {
    "unstable": "  note: Newmark with 2 beta < gamma is stable only for dt·ω <= {limit:.3g}: this "
                "dt is unstable (use beta = 0.25, gamma = 0.5)",
    "damped": "  note: modes with dt·ω >> 1 are not resolved; the integrator's numerical damping "
              "removes them",
    "undamped": "  note: this integrator is stable but does not resolve modes with dt·ω >> 1 "
                "(they ring undamped); consider integrator = \"energy-decaying\" with "
                "rho_inf < 1",
}


def _time_step_hint(model, mesh):
    """Lines on dt·ω_max, the resolution (and for a conditionally stable Newmark scheme the
    stability) of the stiffest element mode."""
    dt = model.analysis.dt
    mode = highest_frequency(mesh)
    if mode.omega == 0.0:
        return []
    advice = time_step_advice(model.analysis, mode.omega)
    lines = [(f"dt·ω_max   {advice.product:.3g}  (dt {dt:.6g}; ω_max ≈ {mode.omega:.4g} rad/s, "
              f"{mode.mode}, beam {_beam_of(mesh, mode.element)!r}, element length "
              f"{mesh.length[mode.element]:.6g})")]
    if advice.verdict in _NOTES:
        lines.append(_NOTES[advice.verdict].format(limit=advice.limit))
    return lines + _lowest_modes_hint(model, mesh)


def _lowest_modes_hint(model, mesh, count=6):
    """Lines on the steps per period of the `count` lowest elastic modes (about the
    reference), and the first mode the step leaves unresolved (fewer than RESOLVED steps per
    period); above ADVICE_DOFS free DOFs only where to find them (a check stays quick)."""
    free = int(np.count_nonzero(~mesh.fixed))
    if free > ADVICE_DOFS:
        return [f"lowest modes  not computed for {free} free DOFs (more than {ADVICE_DOFS}): a "
                "modal analysis gives them (type = \"modal\")"]
    modes = reference_modes(model, mesh, count + 12)  # room for the zero modes
    dt = model.analysis.dt
    limit = 1.0 / (RESOLVED * dt)
    elastic = range(modes.rigid_body_modes, len(modes.s))
    lines = [f"lowest modes  (about the reference; {modes.rigid_body_modes} zero modes)"]
    for k in elastic[:count]:
        f = modes.frequency[k]
        lines.append(f"  mode {k + 1:<3} {f:12.6g} Hz  {1.0 / (f * dt):10.4g} steps per period")
    first = next((k for k in elastic if modes.frequency[k] > limit), None)
    if first is None:
        lines.append(f"  dt resolves the {len(elastic)} lowest elastic modes ({RESOLVED} or more "
                     f"steps per period); it leaves every mode above {limit:.4g} Hz unresolved")
    else:
        lines.append(f"  note: dt leaves mode {first + 1} ({modes.frequency[first]:.4g} Hz) and "
                     f"every mode above {limit:.4g} Hz unresolved (fewer than {RESOLVED} steps "
                     "per period)")
    return lines


ADVICE_DOFS = 20_000
# steps per period of a resolved mode: the period error of a second-order scheme, (ω dt)²/12,
# is 0.8 % there
RESOLVED = 20


def _summary(model, mesh):
    mass, centre, inertia = mass_properties(mesh)
    inertia = np.where(np.abs(inertia) <= 1e-12 * np.abs(inertia).max(), 0.0, inertia)  # round-off
    free = int(np.count_nonzero(~mesh.fixed))
    e = int(np.argmin(mesh.length))
    rows = [f"[{', '.join(f'{v:12.6g}' for v in row)}]" for row in inertia]
    lines = [
        f"model      {printable(model.name)}"
        + (f" — {printable(model.description)}" if model.description else ""),
        f"analysis   {model.analysis.type}",
        f"beams      {len(model.beams)}  ({printable(', '.join(b.name for b in model.beams))})",
        *([f"bodies     {len(model.bodies)}  ("
           + printable(", ".join(f"{b.name}: {len(b.attach)} attached" for b in model.bodies))
           + ")"] if model.bodies else []),
        f"nodes      {mesh.n_trans} (translation slots), {mesh.n_rot} rotation slots",
        f"elements   {mesh.n_elements}, shortest {mesh.length[e]:.6g} (beam {_beam_of(mesh, e)!r})",
        f"DOFs       {mesh.n_dofs} ({free} free, {mesh.n_dofs - free} held)",
        f"loads      {len(model.loads)}",
        f"mass       {mass:.6g}",
        f"centre of mass  [{centre[0]:.6g}, {centre[1]:.6g}, {centre[2]:.6g}]",
        "inertia about the centre of mass (global axes, reference configuration)",
        *(f"           {row}" for row in rows),
    ]
    if model.analysis.type == "dynamic":
        lines += _time_step_hint(model, mesh)
    return "\n".join(lines)


def cmd_check(args):
    model = load_model(args.model)
    mesh = build_mesh(model)
    print(_summary(model, mesh))
    return 0


# --------------------------------------------------------------------------- info
def cmd_info(args):
    from .post.info import describe
    from .results import writer_of
    from .results.hdf5 import get_attrs

    try:
        results = open_results(args.results)
    except ModelError as exc:
        if exc.key != "/time":
            raise
        import h5py  # a run that has not written its first step yet: still worth a summary

        results = None
        file = h5py.File(args.results, "r")
    else:
        file = results.file
    try:
        lines = describe(file, args.results)
        if get_attrs(file).get("status") == "running":
            writer = writer_of(args.results)
            lines.append("writer     " + (f"process {writer}" if writer else
                                          "none: the run was killed (flexsat recover keeps its "
                                          "steps; flexsat run --resume continues it)"))
        print("\n".join(lines))
    finally:
        file.close()
    return 0


# --------------------------------------------------------------------------- examples
def _examples():
    """{name: (path, one-line description)} of the built-in example models."""
    import tomllib
    from importlib.resources import files

    found = {}
    for path in sorted(files("flexsat").joinpath("examples").iterdir(), key=lambda p: p.name):
        if not path.name.endswith(".toml"):
            continue
        try:
            model = tomllib.loads(path.read_text(encoding="utf-8")).get("model", {})
        except tomllib.TOMLDecodeError:
            model = {}
        description = " ".join(str(model.get("description", "")).split())
        found[path.name[: -len(".toml")]] = (path, description)
    return found


def cmd_examples(args):
    examples = _examples()
    if args.name is None:
        if args.to is not None:
            raise ModelError("--to", "name the example to copy (flexsat examples NAME --to "
                             "DIR)")
        width = max(len(n) for n in examples)
        for name, (_, description) in examples.items():
            print(f"{name:<{width}}  {description}".rstrip())
        return 0
    name = args.name.removesuffix(".toml")
    if name not in examples:
        raise ModelError("NAME", f"no example {args.name!r}; the examples are "
                         f"{', '.join(examples)}")
    source = examples[name][0]
    if args.to is None:  # no directory: the model text on stdout
        sys.stdout.write(source.read_text(encoding="utf-8"))
        return 0
    directory = Path(args.to)
    target = directory / f"{name}.toml"
    if directory.exists() and not directory.is_dir():
        raise ModelError("--to", f"{directory} exists and is not a directory")
    if target.exists() and not args.force:
        raise ModelError("--to", f"{target} exists; use --force to overwrite it")
    try:
        directory.mkdir(parents=True, exist_ok=True)
        target.write_bytes(source.read_bytes())
    except OSError as exc:
        raise ModelError("--to", f"cannot write {target}: {exc}") from None
    print(target)
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="flexsat", description="Dynamics of flexible "
                                     "spacecraft and multibody systems of geometrically exact "
                                     "rods.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run the analysis of a model file", epilog=PROGRESS_FIELDS)
    p.add_argument("model", help="model file (TOML)")
    p.add_argument("-o", "--output", help="results file (default: MODEL.h5 beside the model)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted or failed run from its last checkpoint, or "
                   "extend a complete one whose model now has a longer t_end")
    p.add_argument("--force", action="store_true", help="overwrite an existing results file")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="print the Newton residual history of every step")
    p.set_defaults(func=cmd_run)
    add_linearize_parser(sub)
    add_schema_parser(sub)
    add_sweep_parser(sub)
    p = sub.add_parser("check", help="validate a model file and print a summary")
    p.add_argument("model", help="model file (TOML)")
    p.set_defaults(func=cmd_check)
    add_view_parsers(sub)
    p = sub.add_parser("info", help="what a results file holds, its status and solver "
                       "statistics")
    p.add_argument("results", help="results file (HDF5)")
    p.set_defaults(func=cmd_info)
    p = sub.add_parser("recover", help="make a killed, interrupted or damaged results file "
                       "readable by any HDF5 reader, keeping every consistent step")
    p.add_argument("results", help="results file (HDF5)")
    p.set_defaults(func=cmd_recover)
    p = sub.add_parser("examples", help="list the built-in examples, or copy one out",
                       description="Without NAME: list the built-in example models. With NAME "
                       "and --to DIR: copy NAME.toml into DIR; with NAME alone: print it.")
    p.add_argument("name", nargs="?", metavar="NAME", help="an example's name")
    p.add_argument("--to", metavar="DIR", help="directory to copy the example into (created "
                   "if missing)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.set_defaults(func=cmd_examples)
    args = parser.parse_args(argv)
    previous = None
    if args.command == "run" and threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        return args.func(args)
    except ModelError as exc:
        if exc.file is None:  # an error found past the reader (mesh, output file)
            exc.file = getattr(args, "model", None) or getattr(args, "results", None)
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except (OSError, RuntimeError, KeyError) as exc:
        if args.command not in _READERS:
            raise
        print(f"error: {args.results}: the results file is damaged or not of this format "
              f"({type(exc).__name__}: {exc})", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        print("interrupted", file=sys.stderr)
        return 128 + (signal.SIGTERM if isinstance(exc, _Terminated) else signal.SIGINT)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


_READERS = {"plot", "info", "export", "animate"}  # the verbs that read a results file


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that a run ends with status "interrupted"."""


def _terminate(signum, frame):
    raise _Terminated()


if __name__ == "__main__":
    sys.exit(main())
