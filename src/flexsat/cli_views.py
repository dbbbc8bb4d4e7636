"""``flexsat plot``, ``export`` and ``animate``: the verbs that draw a results file (docs/cli.md,
docs/plot.md), their options, among them the magnified views ``--magnify F`` and
``--relative-to BODY`` (post/magnify.py), and the opening of a results file for reading."""

import sys
from pathlib import Path

from .errors import printable
from .model import ModelError

MAGNIFY = ("the deflection from the rigid motion that best fits the whole structure (its "
           "centre of mass and the mass-weighted polar fit of its rotation) drawn F times "
           "larger, F > 0 (1: the true shape; e.g. 200 shows millimetres of boom bending)")
RELATIVE_TO = ("draw in the frame of the rigid body BODY (/bodies/BODY): the body at rest at "
               "its reference place, the rest as seen from it; with --magnify the deflection "
               "from the body's motion F times larger")


def open_results(path):
    """A results file for reading; a missing, unreadable, damaged or foreign file is bad
    input."""
    from .results import DamagedResults, Results

    if not Path(path).exists():
        raise ModelError(None, "no such results file", file=path)
    if not Path(path).is_file():
        raise ModelError(None, "is not a file (expected a results file, .h5)", file=path)
    try:
        results = Results(path)
    except DamagedResults as exc:
        raise ModelError(None, str(exc), file=path) from None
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

    results = open_results(args.results)
    with results:
        options = {"times": args.times, "plane": args.plane, "observer": args.observer,
                   "points": args.points, "trace": args.trace, "reference": args.reference,
                   "modes": args.modes, "magnify": args.magnify,
                   "relative_to": args.relative_to}
        fig = plot.plot(results, args.kind, **options)
        if args.output:
            out = Path(args.output)
        else:
            src = Path(args.results)
            out = src.with_name(f"{src.stem}_{args.kind}.png")
        plot.save(fig, out)
    print(out)
    return 0


def cmd_export(args):
    from .post.vtk import export_modes, export_vtk

    with open_results(args.results) as results:
        pvd, steps = export_vtk(results, args.vtk, ascii=args.ascii, every=args.every,
                                times=args.times, magnify=args.magnify,
                                relative_to=args.relative_to)
        print(f"{pvd} ({steps} steps)")
        if results.modes is not None:
            pvd, modes = export_modes(results, args.vtk, ascii=args.ascii)
            print(f"{pvd} ({modes} modes)")
    return 0


def cmd_animate(args):
    from .post.animate import EncoderError, animate

    src = Path(args.results)
    out = Path(args.output) if args.output else src.with_suffix(".gif")
    with open_results(args.results) as results:
        try:
            frames = animate(results, out, plane=args.plane, observer=args.observer,
                             fps=args.fps, every=args.every, dpi=args.dpi, mode=args.mode,
                             magnify=args.magnify, relative_to=args.relative_to)
        except EncoderError as exc:
            print(f"error: {printable(f'{out}: {exc}')}", file=sys.stderr)
            return 1
    print(f"{out} ({frames} frames)")
    return 0


def _magnify_options(p, what=""):
    p.add_argument("--magnify", metavar="F", help=what + MAGNIFY)
    p.add_argument("--relative-to", metavar="BODY", help=what + RELATIVE_TO)


def add_parsers(sub):
    """The plot, export and animate subcommands."""
    p = sub.add_parser("plot", help="plot a results file",
                       description="Plot a results file. KIND: energy, momentum, trajectory, "
                       "snapshots, iterations; for a run with an [orbit] also libration, "
                       "orbit; for a modal analysis modes.")
    p.add_argument("results", help="results file (HDF5)")
    p.add_argument("kind", metavar="KIND",
                   help="energy, momentum, trajectory, snapshots, iterations, libration, orbit "
                   "or modes")
    p.add_argument("-o", "--output",
                   help="figure file, .png, .svg or .pdf (default: RESULTS_KIND.png beside "
                   "the results file)")
    p.add_argument("--times", help="snapshots: comma-separated times (load factors in a static "
                   "analysis); the nearest written steps are drawn (default: 9 evenly spaced); "
                   "orbit: the times at which the (magnified) beam is drawn (default: 12)")
    p.add_argument("--plane", help="trajectory, snapshots, modes: projection plane 12, 23 or "
                   "13, or 3d for a perspective view (default 12)")
    p.add_argument("--observer", help="trajectory, snapshots: inertial (default) or floating "
                   "(relative to the floating frame that follows the centre of mass)")
    p.add_argument("--points", help="trajectory: comma-separated point names (default: all)")
    p.add_argument("--trace", help="snapshots: comma-separated point names whose path is drawn")
    p.add_argument("--modes", help="modes: comma-separated mode numbers (as in its table, "
                   "at most 4) whose shapes are drawn (default: the first 4 elastic modes)")
    p.add_argument("--reference", action="store_true", default=None,
                   help="libration: also the rigid-body pitch equation of the structure "
                   "(theory (18.4)) from the file's initial state, and the difference from it")
    _magnify_options(p, "snapshots: ")
    p.set_defaults(func=cmd_plot)
    p = sub.add_parser("export", help="export a results file for ParaView (.vtu per written "
                       "step and a .pvd series; of a modal analysis also per mode)")
    p.add_argument("results", help="results file (HDF5)")
    p.add_argument("--vtk", metavar="DIR", required=True,
                   help="directory for the .vtu files and the .pvd series (created if missing)")
    p.add_argument("--ascii", action="store_true",
                   help="ASCII data arrays (default: inline base64 binary)")
    p.add_argument("--every", type=int, metavar="N", help="export every N-th written step "
                   "(the last one always; default: all)")
    p.add_argument("--times", metavar="T1,T2,...", help="export the written steps nearest to "
                   "these times (load factors in a static analysis); a time outside the run is "
                   "an error")
    _magnify_options(p, "the points of the step files: ")
    p.set_defaults(func=cmd_export)
    p = sub.add_parser("animate", help="a movie of the deformed beams over the written steps")
    p.add_argument("results", help="results file (HDF5)")
    p.add_argument("-o", "--output", metavar="MOVIE",
                   help="movie file, .gif or .mp4 (mp4 needs ffmpeg; default: RESULTS.gif "
                   "beside the results file)")
    p.add_argument("--plane", default="12", help="projection plane 12, 23 or 13, or 3d for a "
                   "perspective view (default 12)")
    p.add_argument("--observer", default="inertial", help="inertial (default) or floating "
                   "(relative to the floating frame)")
    p.add_argument("--fps", type=float, default=20.0, help="frames per second (default 20)")
    p.add_argument("--every", type=int, help="draw every n-th written step (default: all of "
                   "them, evenly thinned to at most 300 frames)")
    p.add_argument("--dpi", type=float, default=100.0, help="resolution (default 100)")
    p.add_argument("--mode", metavar="K", help="a modal analysis: mode K (from 1, as the modes "
                   "plot numbers them) over one period, instead of the written steps")
    _magnify_options(p)
    p.set_defaults(func=cmd_animate)
