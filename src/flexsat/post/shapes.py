"""Plots of shapes in space: the paths of named points (``trajectory``) and the deformed beams
at chosen steps (``snapshots``), projected on a plane or in perspective, seen by the inertial or
the floating observer."""

import numpy as np
from matplotlib import colormaps

from .bodies import body_series, series_arrays, spokes, spring_series, triad
from .data import (beam_series, dataset, fail, is_static, nearest_steps, observer_field,
                   point_names, steps, time_label)
from .figure import (COLORS, bounds, finish_space, fmt, parse_plane, project, space_axes,
                     title, view_text)
from .labels import annotate_times
from .magnify import magnified, rigid_motion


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


def snapshots(results, times=None, plane="12", observer="inertial", trace=None, magnify=None,
              relative_to=None):
    """The deformed beams, the rigid bodies and the springs (all of the file's) at the written
    steps nearest to ``times``.

    ``plane``: "12", "23", "13" (projection) or "3d" (perspective). ``observer``: "inertial"
    (positions) or "floating" (relative to the floating frame that follows the centre of mass).
    ``trace``: point names whose whole path is drawn too (the seed's trace of the upper end).
    Shapes go from light to dark with time; each is annotated with its time. A body is a
    square at its centre and a spoke to each attached point, a spring a thin dashed line.
    ``magnify``: F, the deflection from the structure's rigid fit drawn F times (or from body
    ``relative_to``'s motion, in its frame; :mod:`.magnify`).
    """
    axes = parse_plane(results, plane)
    field = observer_field(results, observer)
    beams = beam_series(results, field, "snapshots")
    traces = {name: dataset(results, f"points/{name}/{field}", "snapshots")
              for name in (point_names(results, trace, "--trace") if trace else ())}
    bodies, springs = body_series(results, field, "snapshots"), spring_series(results, field,
                                                                              "snapshots")
    motion = rigid_motion(results, field, "snapshots", magnify, relative_to)
    beams, bodies, springs, traces = magnified(motion, results, beams, bodies, springs, traces)
    n = steps(results, *beams, *traces.values(), *series_arrays(bodies, springs))
    drawn = nearest_steps(results, times, n)
    t = results.time[:n]
    shapes = [[project(b[k], axes) for b in beams] for k in drawn]
    rigs = [rig_lines(bodies, springs, k, axes) for k in drawn]
    traces = {name: project(p[: drawn[-1] + 1], axes) for name, p in traces.items()}
    lo, hi = bounds([x for shape in shapes for x in shape] + list(traces.values())
                    + [x for rig in rigs for lines in rig for x in lines])
    legend = bool(traces or bodies or springs)

    fig, ax = space_axes(axes, lo, hi, legend=legend)
    cmap = colormaps["Blues"]
    shades = np.linspace(0.42, 1.0, len(drawn)) if len(drawn) > 1 else [1.0]
    for path in traces.values():
        ax.plot(*path.T, color="0.45", lw=0.9, ls=(0, (4, 2)), zorder=1)
    for shape, shade in zip(shapes, shades):
        for xy in shape:
            ax.plot(*xy.T, color=cmap(shade), lw=2.0, solid_capstyle="round", zorder=2)
    for (centres, arms, triads, ties), shade in zip(rigs, shades):
        draw_rig(ax, centres, arms, triads, ties, shade)
    what = view_text(axes, observer, motion and motion.body) \
        + (", λ = load factor" if is_static(results) else "") \
        + (f"\n{motion.text()}" if motion and motion.text() else "")
    if traces:
        ax.plot([], [], color="0.45", lw=0.9, ls=(0, (4, 2)),
                label="trace of " + ", ".join(traces))
    rig_legend(ax, bodies, springs)
    frame = finish_space(fig, ax, axes, lo, hi, title(results, f"deformed shapes\n{what}"),
                         legend=legend)
    labelled = [shape + rig[1] + rig[2] + rig[3] for shape, rig in zip(shapes, rigs)]
    annotate_times(ax, labelled, [t[k] for k in drawn], shades, cmap,
                   "λ" if is_static(results) else "t", obstacles=list(traces.values()),
                   frame=frame)
    return fig


BODY_COLOR, SPRING_COLOR = "Oranges", "Greens"  # colormaps, light to dark with time as the beams
AXIS_COLORS = ("crimson", "olivedrab", "mediumblue")  # a body's t1, t2, t3


def rig_lines(bodies, springs, k, axes):
    """The bodies and springs at step ``k``, projected: centres (b, 2 or 3), the spokes, the
    bodies' axes (t1, t2, t3 of each) and the spring lines as lists of (2, 2 or 3) segments."""
    centres = np.array([project(b.centre[k], axes) for b in bodies]).reshape(
        len(bodies), 3 if axes is None else 2)
    arms = [project(seg, axes) for b in bodies for seg in spokes(b, k)]
    triads = [project(seg, axes) for b in bodies for seg in triad(b, k)]
    return centres, arms, triads, [project(s.ends[k], axes) for s in springs]


def draw_rig(ax, centres, arms, triads, ties, shade):
    """Draw one step's bodies and springs (from :func:`rig_lines`) in their styles; returns the
    artists (centres, spokes, axes, springs) for an animation to move."""
    body, spring = colormaps[BODY_COLOR](shade), colormaps[SPRING_COLOR](shade)
    marks = ax.plot(*centres.T, "s", color=body, ms=6, zorder=3) if len(centres) else []
    lines = [ax.plot(*seg.T, color=body, lw=3.0, solid_capstyle="round", zorder=3)[0]
             for seg in arms]
    axes = [ax.plot(*seg.T, color=AXIS_COLORS[i % 3], lw=1.5, zorder=3.2)[0]
            for i, seg in enumerate(triads)]
    ties = [ax.plot(*seg.T, color=spring, lw=1.2, ls=(0, (3, 1.5)), zorder=1.8)[0]
            for seg in ties]
    return marks, lines, axes, ties


def rig_legend(ax, bodies, springs):
    """Legend entries of the bodies' and springs' styles, where the file has any."""
    if bodies:
        ax.plot([], [], "s-", color=colormaps[BODY_COLOR](0.9), lw=3.0, ms=6,
                label="bod" + ("ies: " if len(bodies) > 1 else "y: ")
                + ", ".join(b.name for b in bodies) + "\n(centre, spokes, axes)")
        for i, color in enumerate(AXIS_COLORS):
            ax.plot([], [], color=color, lw=1.5, label=f"t{i + 1}" + (" of the body" if i == 0
                                                                       else ""))
    if springs:
        ax.plot([], [], color=colormaps[SPRING_COLOR](0.9), lw=1.2, ls=(0, (3, 1.5)),
                label="spring" + ("s: " if len(springs) > 1 else ": ")
                + ", ".join(s.name for s in springs))
