"""Plots of shapes in space: the paths of named points (``trajectory``) and the deformed beams
at chosen steps (``snapshots``), projected on a plane or in perspective, seen by the inertial or
the floating observer."""

import numpy as np
from matplotlib import colormaps

from .data import (beam_series, dataset, fail, is_static, nearest_steps, observer_field,
                   point_names, steps, time_label)
from .figure import (COLORS, bounds, finish_space, fmt, parse_plane, project, space_axes,
                     title, view_text)
from .labels import annotate_times


def trajectory(results, plane="12", observer="inertial", points=None):
    """Paths of the named points (all of the file's, or ``points``), projected on ``plane``."""
    axes = parse_plane(results, plane)
    field = observer_field(results, observer)
    if not results.points:
        fail(results, "trajectory", "the file has no /points, which the trajectory plot needs")
    names = point_names(results, points, "--points")
    paths = {name: dataset(results, f"points/{name}/{field}", "trajectory") for name in names}
    n = steps(results, *paths.values())
    paths = {k: project(v[:n], axes) for k, v in paths.items()}
    lo, hi = bounds(paths.values())
    fig, ax = space_axes(axes, lo, hi, legend=True)
    for i, (name, xy) in enumerate(paths.items()):
        color = COLORS[i % len(COLORS)] if len(paths) <= len(COLORS) else None
        line, = ax.plot(*xy.T, lw=1.4, color=color, label=name)
        ax.plot(*xy[0], "o", color=line.get_color(), ms=5, mfc="white")
        ax.plot(*xy[-1], "o", color=line.get_color(), ms=5)
    t = results.time[:n]
    ax.plot([], [], "o", color="0.4", ms=5, mfc="white", label=f"{time_label(results)} "
            f"{fmt(t[0])}")
    ax.plot([], [], "o", color="0.4", ms=5, label=f"{time_label(results)} {fmt(t[-1])}")
    finish_space(fig, ax, axes, lo, hi, title(results, "trajectories\n"
                                              + view_text(axes, observer)), legend=True)
    return fig


def snapshots(results, times=None, plane="12", observer="inertial", trace=None):
    """The deformed beams (all of the file's) at the written steps nearest to ``times``.

    ``plane``: "12", "23", "13" (projection) or "3d" (perspective). ``observer``: "inertial"
    (positions) or "floating" (relative to the floating frame that follows the centre of mass).
    ``trace``: point names whose whole path is drawn too (the seed's trace of the upper end).
    Shapes go from light to dark with time; each is annotated with its time.
    """
    axes = parse_plane(results, plane)
    field = observer_field(results, observer)
    beams = beam_series(results, field, "snapshots")
    traces = {name: dataset(results, f"points/{name}/{field}", "snapshots")
              for name in (point_names(results, trace, "--trace") if trace else ())}
    n = steps(results, *beams, *traces.values())
    drawn = nearest_steps(results, times, n)
    t = results.time[:n]
    shapes = [[project(b[k], axes) for b in beams] for k in drawn]
    traces = {name: project(p[: drawn[-1] + 1], axes) for name, p in traces.items()}
    lo, hi = bounds([x for shape in shapes for x in shape] + list(traces.values()))

    fig, ax = space_axes(axes, lo, hi, legend=bool(traces))
    cmap = colormaps["Blues"]
    shades = np.linspace(0.42, 1.0, len(drawn)) if len(drawn) > 1 else [1.0]
    for path in traces.values():
        ax.plot(*path.T, color="0.45", lw=0.9, ls=(0, (4, 2)), zorder=1)
    for shape, shade in zip(shapes, shades):
        for xy in shape:
            ax.plot(*xy.T, color=cmap(shade), lw=2.0, solid_capstyle="round", zorder=2)
    what = view_text(axes, observer) + (", λ = load factor" if is_static(results) else "")
    if traces:
        ax.plot([], [], color="0.45", lw=0.9, ls=(0, (4, 2)),
                label="trace of " + ", ".join(traces))
    frame = finish_space(fig, ax, axes, lo, hi, title(results, f"deformed shapes\n{what}"),
                         legend=bool(traces))
    annotate_times(ax, shapes, [t[k] for k in drawn], shades, cmap,
                   "λ" if is_static(results) else "t", obstacles=list(traces.values()),
                   frame=frame)
    return fig
