"""Plots of a results file (``flexsat plot``, MODEL_FORMAT.md §2): one function per kind.

Each function takes a :class:`flexsat.Results` and the options of its kind and returns a
:class:`matplotlib.figure.Figure`. Figures are made without pyplot, so nothing here opens a window
or touches the global matplotlib backend; :func:`save` writes one (the format follows the suffix).

Kinds: ``energy``, ``momentum``, ``trajectory``, ``snapshots``, ``iterations``, and for a run
with an ``[orbit]``: ``libration`` and ``orbit``. In a static analysis the "time" of a results
file is the load factor, and the axes say so.

Bad requests (a kind the file has no data for, a time outside the run, an unknown plane) raise
:class:`flexsat.model.ModelError`, which the command line reports as one line with exit code 2.
"""

import tomllib
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle
from matplotlib.ticker import FuncFormatter, MaxNLocator
from matplotlib.transforms import Bbox, IdentityTransform

from ..errors import ModelError

PLANES = {"12": (0, 1), "23": (1, 2), "13": (0, 2)}
OBSERVERS = ("inertial", "floating")
AXIS_NAMES = ("e1", "e2", "e3")
FORMATS = (".png", ".svg", ".pdf")
DEFAULT_SNAPSHOTS = 9
DEFAULT_ORBIT_BEAMS = 12  # instants at which the orbit plot draws the (magnified) beam
EARTH_RADIUS = 6.371e6  # the central body's disc in the orbit plot

_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red")


# --------------------------------------------------------------------------- data access
def _where(results):
    return str(results.file.filename)


def _fail(results, key, message):
    raise ModelError(key, message, file=_where(results))


def _get(results, path, kind):
    """Dataset ``path`` as an array; a missing one is an input error of the plot ``kind``."""
    try:
        return results.file[path][()]
    except KeyError:
        _fail(results, kind, f"the file has no {path}, which the {kind} plot needs")


def _steps(results, *arrays):
    """Number of steps that every array (and /time) holds: a running file may be mid-step."""
    n = min([len(results.time)] + [len(a) for a in arrays])
    if n == 0:
        _fail(results, "time", "the file holds no written step")
    return n


def is_static(results):
    return str(results.attrs.get("analysis", "dynamic")) == "static"


def time_label(results):
    return "load factor" if is_static(results) else "time"


def _model_table(results):
    try:
        return tomllib.loads(str(results.attrs.get("model", "")))
    except (tomllib.TOMLDecodeError, TypeError):
        return {}


def _model_name(results):
    name = _model_table(results).get("model", {}).get("name")
    return str(name) if name else ""


def run_frame(results):
    """The reference frame the run was solved in: "inertial", "floating" or None (unknown)."""
    data = _model_table(results)
    if not data:
        return None
    analysis = data.get("analysis", {})
    if analysis.get("type") == "static":
        return "inertial"
    if "orbit" in data:
        return "floating"
    return analysis.get("frame", "inertial")


def _frame_moves(results):
    """Whether /frame/position (the floating-frame origin Z) is anywhere non-zero."""
    try:
        return bool(np.any(results.file["frame/position"][()] != 0.0))
    except KeyError:
        return False


def _title(results, what):
    name = _model_name(results)
    return f"{name}: {what}" if name else what


def _fmt(value):
    return f"{value:.4g}"


# --------------------------------------------------------------------------- options
def parse_plane(results, plane, allow_3d=True):
    """'12', '23', '13' (or '3d' where allowed) -> axis indices, or None for 3d."""
    plane = str(plane).strip().lower()
    if plane in PLANES:
        return PLANES[plane]
    if allow_3d and plane == "3d":
        return None
    choices = ", ".join(list(PLANES) + (["3d"] if allow_3d else []))
    _fail(results, "--plane", f"unknown plane {plane!r}; choose one of {choices}")


def parse_times(results, times):
    """Comma-separated times (or a sequence of numbers) -> floats, each checked finite."""
    if isinstance(times, str):
        parts = [p.strip() for p in times.split(",")]
        if not any(parts):
            _fail(results, "--times", "no time given (expected e.g. --times 0,2.5,5)")
        values = []
        for p in parts:
            if not p:
                _fail(results, "--times", f"empty entry in {times!r} (expected e.g. 0,2.5,5)")
            try:
                values.append(float(p))
            except ValueError:
                _fail(results, "--times", f"{p!r} is not a number")
    else:
        values = [float(v) for v in times]
        if not values:
            _fail(results, "--times", "no time given")
    for v in values:
        if not np.isfinite(v):
            _fail(results, "--times", f"{v!r} is not a finite number")
    return values


def nearest_steps(results, times, n=None):
    """Indices of the written steps nearest to ``times`` (None: evenly spaced, 9 of them).

    A time outside the written range (by more than half a written step) is an input error.
    """
    t = results.time[:n] if n is not None else results.time
    if times is None:
        count = min(DEFAULT_SNAPSHOTS, len(t))
        targets = np.linspace(t[0], t[-1], count)
    else:
        targets = np.asarray(parse_times(results, times))
        gap = 0.5 * float(np.max(np.diff(t))) if len(t) > 1 else 0.0
        label = time_label(results)
        for v in targets:
            if v < t[0] - gap - 1e-12 or v > t[-1] + gap + 1e-12:
                _fail(results, "--times", f"{label} {v:g} is outside the written range "
                      f"[{t[0]:g}, {t[-1]:g}]")
    steps = []
    for v in targets:
        k = int(np.argmin(np.abs(t - v)))
        if k not in steps:
            steps.append(k)
    return sorted(steps)


def _observer(results, observer):
    observer = str(observer).strip().lower()
    if observer not in OBSERVERS:
        _fail(results, "--observer", f"unknown observer {observer!r}; choose inertial or "
              "floating")
    if observer == "floating" and run_frame(results) != "floating" and not _frame_moves(results):
        _fail(results, "--observer", "this run was solved in the inertial frame, so the file "
              "holds no floating-frame motion: run the model with frame = \"floating\" in "
              "[analysis]")
    return "relative_position" if observer == "floating" else "position"


# --------------------------------------------------------------------------- shared drawing
def _finish_time_axis(ax, results):
    ax.set_xlabel(time_label(results))
    ax.grid(True, alpha=0.3)


def _shape_figure(spans, base=8.0):
    """A figure for a projection on a plane, sized to the data's aspect ratio."""
    w, h = spans
    ratio = h / w if w > 0 else 1.0
    if ratio > 1.0:
        height = base
        width = float(np.clip(base / ratio + 1.2, 4.0, base))
    else:
        width = base + 1.0
        height = float(np.clip(base * ratio + 1.6, 3.0, base))
    return Figure(figsize=(width, height), layout="constrained")


def _bounds(points):
    lo, hi = points.min(axis=0), points.max(axis=0)
    return lo, hi


def _equal_3d(ax, lo, hi, pad=0.04):
    """Equal scale on the three axes, in a box shaped like the data (not a cube of empty
    space), seen in perspective from a little above and in front; few ticks on short axes."""
    centre = 0.5 * (lo + hi)
    size = float(np.max(hi - lo)) or 1.0
    box = np.maximum((hi - lo) + 2.0 * pad * size, 0.2 * size)
    for axis, c, b in zip("xyz", centre, box):
        getattr(ax, f"set_{axis}lim")(c - 0.5 * b, c + 0.5 * b)
        getattr(ax, f"{axis}axis").set_major_locator(
            MaxNLocator(nbins=max(2, int(round(8 * b / box.max()))), steps=[1, 2, 2.5, 5, 10]))
    ax.view_init(elev=30, azim=-50)
    ax.set_box_aspect(box)
    ax.set_proj_type("persp", focal_length=0.3)
    ax.tick_params(labelsize="small", pad=0)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_pane_color((0.97, 0.97, 0.97, 1.0))


def _content_3d(ax, renderer):
    """Pixel box of what a 3d axes shows: its projected data box, ticks and axis labels."""
    corners = np.array([[x, y, z] for x in ax.get_xlim() for y in ax.get_ylim()
                        for z in ax.get_zlim()])
    px = _display(ax, corners)
    boxes = [Bbox([px.min(axis=0), px.max(axis=0)])]
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        b = axis.get_tightbbox(renderer)
        if b is not None and np.all(np.isfinite(b.extents)):
            boxes.append(b)
    return Bbox.union(boxes)


def _fit_3d(fig, ax, area=42.0, pad=0.12, top=0.55):
    """Size the figure to the 3d axes' content (about ``area`` square inches), crop the empty
    space around it and keep a strip of ``top`` inches for the title. The 3d axes keep their
    size in pixels, so their projection does not change; the layout is fixed from here."""
    dpi = fig.dpi
    renderer = FigureCanvasAgg(fig).get_renderer()
    for _ in range(3):  # the projection scales with the axes; the texts do not
        fig.draw(renderer)
        content = _content_3d(ax, renderer)
        width = float(np.clip(np.sqrt(area * content.width / content.height), 5.0, 8.5))
        scale = width * dpi / content.width
        if abs(scale - 1.0) < 0.02:
            break
        fig.set_size_inches(fig.get_size_inches() * scale)
        ax.set_position([0, 0, 1, 1])
    fig.draw(renderer)
    content = _content_3d(ax, renderer)
    axes_px = ax.bbox.frozen()
    w = content.width + 2 * pad * dpi
    h = content.height + 2 * pad * dpi + top * dpi
    fig.set_size_inches(w / dpi, h / dpi)
    x0 = axes_px.x0 - content.x0 + pad * dpi
    y0 = axes_px.y0 - content.y0 + pad * dpi
    ax.set_position([x0 / w, y0 / h, axes_px.width / w, axes_px.height / h])
    return Bbox([[0, 0], [w, h - top * dpi]])  # where labels may go (pixels)


def _space_axes(plane, lo, hi, legend=False):
    """Figure and axes for shapes in space: a projection on a plane, or 3d (plane None)."""
    if plane is None:
        fig = Figure(figsize=(10, 8))
        return fig, fig.add_subplot(projection="3d")
    fig = _shape_figure(hi - lo)
    if legend:  # room for the legend beside the axes
        fig.set_size_inches(fig.get_size_inches() + [1.4, 0.0])
    return fig, fig.add_subplot()


def _finish_space(fig, ax, plane, lo, hi, title, legend=False):
    """Axis names, equal scale, title and legend; returns the pixel box labels may use."""
    if plane is None:
        _equal_3d(ax, lo, hi)
        ax.set_xlabel(AXIS_NAMES[0])
        ax.set_ylabel(AXIS_NAMES[1])
        ax.set_zlabel(AXIS_NAMES[2])
        frame = _fit_3d(fig, ax)
        fig.suptitle(title, x=0.02, y=0.99, ha="left", va="top", fontsize="medium")
        if legend:
            fig.legend(*ax.get_legend_handles_labels(), loc="upper right", frameon=False,
                       fontsize="small")
        return frame
    ax.margins(0.08)
    ax.set_xlabel(AXIS_NAMES[plane[0]])
    ax.set_ylabel(AXIS_NAMES[plane[1]])
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.25)
    fig.suptitle(title, fontsize="medium")
    if legend:  # beside the axes: inside, it would cover shapes or paths
        fig.legend(*ax.get_legend_handles_labels(), loc="outside right upper", frameon=False,
                   fontsize="small")
    return None


def _project(xyz, plane):
    return xyz if plane is None else xyz[..., list(plane)]


# --------------------------------------------------------------------------- kinds
def energy(results):
    """Kinetic, strain, potential and total energy against time (load factor)."""
    parts = {k: _get(results, f"energy/{k}", "energy") for k in ("kinetic", "strain",
                                                                  "potential")}
    n = _steps(results, *parts.values())
    t = results.time[:n]
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot()
    for (name, values), color in zip(parts.items(), _COLORS):
        ax.plot(t, values[:n], label=name, color=color, lw=1.4)
    total = sum(v[:n] for v in parts.values())
    ax.plot(t, total, label="total", color="black", lw=1.8, ls="--")
    ax.set_ylabel("energy")
    ax.set_title(_title(results, "energy"))
    fig.legend(loc="outside right upper", frameon=False)
    _finish_time_axis(ax, results)
    return fig


def momentum(results):
    """Components of the linear and of the angular momentum (about the origin), two panels."""
    linear = _get(results, "momentum/linear", "momentum")
    angular = _get(results, "momentum/angular", "momentum")
    n = _steps(results, linear, angular)
    t = results.time[:n]
    fig = Figure(figsize=(8, 6), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    for ax, values, name in ((top, linear, "linear momentum"),
                             (bottom, angular, "angular momentum\n(about the origin)")):
        for i, color, ls in zip(range(3), _COLORS, ("-", "--", "-.")):
            ax.plot(t, values[:n, i], color=color, lw=1.4, ls=ls, label=AXIS_NAMES[i])
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    bottom.set_xlabel(time_label(results))
    fig.legend(*top.get_legend_handles_labels(), loc="outside right upper", frameon=False,
               title="component")
    fig.suptitle(_title(results, "momentum" + (" (static analysis)" if is_static(results)
                                                else "")))
    return fig


def trajectory(results, plane="12", observer="inertial", points=None):
    """Paths of the named points (all of the file's, or ``points``), projected on ``plane``."""
    axes = parse_plane(results, plane)
    field = _observer(results, observer)
    if "points" not in results.file or not len(results.file["points"]):
        _fail(results, "trajectory", "the file has no /points, which the trajectory plot needs")
    available = list(results.file["points"])
    if points is None:
        names = available
    else:
        names = [p.strip() for p in points.split(",")] if isinstance(points, str) else list(points)
        for name in names:
            if name not in available:
                _fail(results, "--points", f"no point {name!r} in the file (it has "
                      f"{', '.join(available)})")
    paths = {name: _get(results, f"points/{name}/{field}", "trajectory") for name in names}
    n = _steps(results, *paths.values())
    paths = {k: _project(v[:n], axes) for k, v in paths.items()}
    allxy = np.concatenate(list(paths.values()))
    lo, hi = _bounds(allxy)
    fig, ax = _space_axes(axes, lo, hi, legend=True)
    for i, (name, xy) in enumerate(paths.items()):
        color = _COLORS[i % len(_COLORS)] if len(paths) <= len(_COLORS) else None
        line, = ax.plot(*xy.T, lw=1.4, color=color, label=name)
        ax.plot(*xy[0], "o", color=line.get_color(), ms=5, mfc="white")
        ax.plot(*xy[-1], "o", color=line.get_color(), ms=5)
    t = results.time[:n]
    ax.plot([], [], "o", color="0.4", ms=5, mfc="white", label=f"{time_label(results)} "
            f"{_fmt(t[0])}")
    ax.plot([], [], "o", color="0.4", ms=5, label=f"{time_label(results)} {_fmt(t[-1])}")
    _finish_space(fig, ax, axes, lo, hi, _title(results, f"trajectories\n{_where_text(axes)}, "
                                                f"{observer} observer"), legend=True)
    return fig


def _where_text(axes):
    return "perspective view" if axes is None else \
        f"projection on ({AXIS_NAMES[axes[0]]}, {AXIS_NAMES[axes[1]]})"


def snapshots(results, times=None, plane="12", observer="inertial", trace=None):
    """The deformed beams (all of the file's) at the written steps nearest to ``times``.

    ``plane``: "12", "23", "13" (projection) or "3d" (perspective). ``observer``: "inertial"
    (positions) or "floating" (relative to the floating frame that follows the centre of mass).
    ``trace``: point names whose whole path is drawn too (the seed's trace of the upper end).
    Shapes go from light to dark with time; each is annotated with its time.
    """
    axes = parse_plane(results, plane)
    field = _observer(results, observer)
    if "beams" not in results.file or not len(results.file["beams"]):
        _fail(results, "snapshots", "the file has no /beams, which the snapshots plot needs")
    beams = {name: _get(results, f"beams/{name}/{field}", "snapshots")
             for name in results.file["beams"]}
    traces = {}
    if trace:
        names = [p.strip() for p in trace.split(",")] if isinstance(trace, str) else list(trace)
        available = list(results.file["points"]) if "points" in results.file else []
        for name in names:
            if name not in available:
                _fail(results, "--trace", f"no point {name!r} in the file"
                      + (f" (it has {', '.join(available)})" if available else ""))
            traces[name] = _get(results, f"points/{name}/{field}", "snapshots")
    n = _steps(results, *beams.values(), *traces.values())
    steps = nearest_steps(results, times, n)
    t = results.time[:n]
    shapes = [[_project(b[k], axes) for b in beams.values()] for k in steps]
    traces = {name: _project(p[: steps[-1] + 1], axes) for name, p in traces.items()}
    allxy = np.concatenate([x for shape in shapes for x in shape] + list(traces.values()))
    lo, hi = _bounds(allxy)

    fig, ax = _space_axes(axes, lo, hi, legend=bool(traces))
    cmap = colormaps["Blues"]
    shades = np.linspace(0.42, 1.0, len(steps)) if len(steps) > 1 else [1.0]
    for path in traces.values():
        ax.plot(*path.T, color="0.45", lw=0.9, ls=(0, (4, 2)), zorder=1)
    for shape, shade in zip(shapes, shades):
        for xy in shape:
            ax.plot(*xy.T, color=cmap(shade), lw=2.0, solid_capstyle="round", zorder=2)
    what = f"{_where_text(axes)}, {observer} observer" + (", λ = load factor"
                                                         if is_static(results) else "")
    name = _model_name(results)
    if traces:
        ax.plot([], [], color="0.45", lw=0.9, ls=(0, (4, 2)),
                label="trace of " + ", ".join(traces))
    frame = _finish_space(fig, ax, axes, lo, hi, f"{name + ': ' if name else ''}deformed "
                          f"shapes\n{what}", legend=bool(traces))
    _annotate_times(ax, shapes, [t[k] for k in steps], shades, cmap,
                    "λ" if is_static(results) else "t", obstacles=list(traces.values()),
                    frame=frame)
    return fig


def _display(ax, xyz):
    """Display (pixel) coordinates of data points, for 2d axes and 3d (projected) axes."""
    xyz = np.atleast_2d(xyz)
    if xyz.shape[1] == 3:
        from mpl_toolkits.mplot3d import proj3d

        x, y, _ = proj3d.proj_transform(*xyz.T, ax.get_proj())
        xyz = np.column_stack([x, y])
    return ax.transData.transform(xyz)


def _densify(px, step=3.0):
    """Points every ``step`` pixels along a polyline (pixel coordinates)."""
    out = [px[:1]]
    for a, b in zip(px[:-1], px[1:]):
        k = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        out.append(a + np.outer(np.arange(1, k + 1) / k, b - a))
    return np.concatenate(out)


def _tick_label_boxes_3d(ax, renderer):
    """Pixel boxes of a 3d axes' tick labels and axis labels, as drawn (none in 2d).

    3d axes place these labels only while they draw; the boxes come from the same (private)
    mplot3d helpers that their get_tightbbox uses, and are skipped where those are missing."""
    boxes = []
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis) if hasattr(ax, "zaxis") else ():
        try:
            for artists in axis._update_all_positions():
                if artists.ticks is not None:
                    for pair in axis._get_ticklabel_bboxes(artists.ticks, renderer):
                        boxes.extend(pair)
                if artists.label is not None:
                    boxes.append(artists.label.get_window_extent(renderer))
        except (AttributeError, TypeError, ValueError):
            continue
    return [b for b in boxes if b.width > 0 and np.all(np.isfinite(b.extents))]


def _label_nodes(ax, shape, interior=16):
    """Candidate nodes for a shape's label, in pixels: every beam end (preferred), and up to
    ``interior`` interior nodes spread over the shape."""
    ends, inner = [], []
    for xy in shape:
        px = _display(ax, xy)
        ends += [px[0], px[-1]]
        inner += list(px[1:-1])
    if len(inner) > interior:
        inner = [inner[k] for k in np.linspace(0, len(inner) - 1, interior).astype(int)]
    return [(p, True) for p in ends] + [(p, False) for p in inner]


def _within(points, p, reach):
    """The points within ``reach`` (max-norm) of ``p``."""
    return points[np.abs(points - p).max(axis=1) < reach] if len(points) else points


def _nearest(points, p, default):
    return float(np.min(np.linalg.norm(points - p, axis=1))) if len(points) else default


def _annotate_times(ax, shapes, times, shades, cmap, symbol, obstacles=(), frame=None):
    """Put each time next to its shape, clear of the other labels and of every line.

    The layout is frozen first (pixel positions stay valid; labels are then placed in axes
    fractions, which do not depend on the output's resolution). Each label takes, greedily in
    time order, the candidate box beside one of its shape's nodes that overlaps least with the
    labels placed so far, with the lines drawn and with the axes' edges, and that lies nearer its
    own shape than any other; beam ends are preferred. Where no box touches its shape cleanly
    the label stands off an end, tied to it by a thin leader line.
    """
    fig = ax.figure
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)  # the layout and the axes' limits (equal aspect) are final from here
    fig.set_layout_engine("none")
    frame = ax.bbox if frame is None else frame
    lines, owner = [], []
    for i, shape in enumerate(shapes):
        for xy in shape:
            lines.append(_densify(_display(ax, xy)))
            owner.append(np.full(len(lines[-1]), i))
    line_px, owner = np.concatenate(lines), np.concatenate(owner)
    extra = []  # the leader lines drawn so far
    background = np.concatenate([_densify(_display(ax, xy)) for xy in obstacles]
                                + [np.empty((0, 2))])  # traces: to keep off, but lightly
    placed = []  # label boxes (x0, y0, x1, y1) in pixels; in 3d also the tick labels' boxes
    placed.extend(b.padded(4.0).extents for b in _tick_label_boxes_3d(ax, renderer))
    directions = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, 1), (1, -1), (-1, -1)]
    text2d = getattr(ax, "text2D", ax.text)
    to_axes = ax.transAxes.inverted()

    def count_inside(p, x0, y0, x1, y1):
        return np.count_nonzero((p[:, 0] > x0) & (p[:, 0] < x1) & (p[:, 1] > y0)
                                & (p[:, 1] < y1))

    for i, (shape, value, shade) in enumerate(zip(shapes, times, shades)):
        color = cmap(max(shade, 0.55))
        text = text2d(0, 0, f"{symbol} = {_fmt(value)}", fontsize="small", color=color,
                      ha="center", va="center", transform=IdentityTransform())
        text.set_in_layout(False)
        box = text.get_window_extent(renderer)
        w, h = box.width + 2.0, box.height + 2.0
        own = line_px[owner == i]
        other = np.concatenate([line_px[owner != i]] + extra + [np.empty((0, 2))])
        best, best_cost = None, np.inf
        reach = w + h + 48.0  # boxes and leaders of a node's candidates lie within this
        for node, end in _label_nodes(ax, shape):
            own_near, other_near, background_near = (_within(p, node, reach)
                                                     for p in (own, other, background))
            for gap in (4.0, 18.0, 36.0) if end else (4.0,):
                for dx, dy in directions:
                    c = node + np.array([dx * (0.5 * w + gap), dy * (0.5 * h + gap)])
                    x0, y0, x1, y1 = c[0] - w / 2, c[1] - h / 2, c[0] + w / 2, c[1] + h / 2
                    cost = (0.0 if end else 1.0) + 0.5 * (abs(dx) + abs(dy) == 2)
                    cost += 0.1 * (gap - 4.0)
                    cost += 10.0 * (max(0, frame.x0 - x0) + max(0, x1 - frame.x1)
                                    + max(0, frame.y0 - y0) + max(0, y1 - frame.y1))
                    for b in placed:
                        ox = max(0.0, min(x1, b[2]) - max(x0, b[0]))
                        oy = max(0.0, min(y1, b[3]) - max(y0, b[1]))
                        cost += 200.0 * ox * oy / (w * h) + 15.0 * (ox * oy > 0)
                    n_other = count_inside(other_near, x0, y0, x1, y1)
                    cost += 2.0 * count_inside(own_near, x0, y0, x1, y1) + n_other \
                        + 6.0 * (n_other > 0) + 0.3 * count_inside(background_near, x0, y0,
                                                                   x1, y1)
                    foot = node + np.array([dx, dy]) * (gap - 2.0) / np.hypot(dx, dy) \
                        if gap > 4.0 else None
                    if foot is not None:  # the leader must not cross labels or lines
                        leader = _densify(np.array([node, foot]))[2:]
                        for b in placed:
                            cost += 20.0 * (count_inside(leader, *b) > 0)
                        cost += 3.0 * (count_inside(
                            other_near, *(np.r_[np.minimum(node, foot),
                                                np.maximum(node, foot)] + [-1, -1, 1, 1]))
                            > 0)
                        if _nearest(other_near, node, reach) < 3.0:
                            cost += 8.0  # a node that other shapes share (a root)
                    elif len(other_near):
                        if _nearest(other_near, c, reach) < _nearest(own_near, c, reach) + 3:
                            cost += 8.0  # as near another shape as its own
                    if cost < best_cost:
                        best, best_cost = (c, (x0, y0, x1, y1), node, foot), cost
        c, b, node, foot = best
        placed.append(b)
        text.set_transform(ax.transAxes)
        text.set_position(to_axes.transform(c))
        if foot is not None:
            ends = to_axes.transform(np.array([node, foot]))
            ax.add_artist(Line2D(*ends.T, transform=ax.transAxes, color=color, lw=0.6))
            extra.append(_densify(np.array([node, foot])))


def iterations(results):
    """Newton iterations and final residual of every written step (residual on a log scale)."""
    its = _get(results, "solver/iterations", "iterations")
    res = _get(results, "solver/residual", "iterations")
    n = _steps(results, its, res)
    t, its, res = results.time[:n], its[:n], res[:n].astype(float)
    fig = Figure(figsize=(8, 5.5), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    marker = "o" if n <= 200 else None
    top.plot(t, its, color="tab:blue", lw=1.0, marker=marker, ms=3)
    top.set_ylabel("Newton iterations")
    top.set_ylim(bottom=0)
    top.yaxis.get_major_locator().set_params(integer=True)
    top.grid(True, alpha=0.3)
    positive = res > 0
    bottom.semilogy(t[positive], res[positive], color="tab:red", lw=1.0, marker=marker, ms=3)
    if not positive.any():
        bottom.text(0.5, 0.5, "all residuals are zero", transform=bottom.transAxes,
                    ha="center", va="center")
    bottom.set_ylabel("final residual")
    _finish_time_axis(bottom, results)
    fig.suptitle(_title(results, "Newton solver per written step"))
    return fig


# --------------------------------------------------------------------------- orbit kinds
def _orbit_mu(results, kind):
    """μ of the run's [orbit] (from the model text in the file); no [orbit] is an input error."""
    orbit = _model_table(results).get("orbit")
    if not isinstance(orbit, dict):
        _fail(results, kind, f"the file's model has no [orbit], which the {kind} plot needs "
              "(it is drawn for a satellite run)")
    try:
        mu = float(orbit["mu"])
    except (KeyError, TypeError, ValueError):
        _fail(results, kind, "the file's model has no usable [orbit] mu")
    return mu


def _first_beam(results, kind):
    if "beams" not in results.file or not len(results.file["beams"]):
        _fail(results, kind, f"the file has no /beams, which the {kind} plot needs")
    return next(iter(results.file["beams"]))


def fold_degrees(angle):
    """An angle in degrees folded into (−90°, 90°]: the beam is symmetric, so λ and λ ± 180°
    are the same attitude."""
    return 90.0 - np.mod(90.0 - np.asarray(angle, dtype=float), 180.0)


def break_wraps(t, folded, jump=90.0):
    """(t, values) with a NaN inserted where a folded angle jumps by more than ``jump`` degrees
    between samples, so that a line is not drawn across the axes at a wrap."""
    t, folded = np.asarray(t, dtype=float), np.asarray(folded, dtype=float)
    cut = np.flatnonzero(np.abs(np.diff(folded)) > jump) + 1
    return np.insert(t, cut, np.nan), np.insert(folded, cut, np.nan)


def libration_series(results, beam=None):
    """(t, λ) of every written step: λ in radians, the signed angle about e3 from the local
    vertical Z/|Z| to the beam's chord (first to last node), as
    :func:`flexsat.post.orbit.libration_angle`; needs a run with an [orbit]."""
    _orbit_mu(results, "libration")
    beam = beam or _first_beam(results, "libration")
    x = _get(results, f"beams/{beam}/position", "libration")
    Z = _get(results, "frame/position", "libration")
    n = _steps(results, x, Z)
    axis, Z = x[:n, -1] - x[:n, 0], Z[:n]
    p = Z / np.linalg.norm(Z, axis=1)[:, None]
    return results.time[:n], np.arctan2(np.cross(p, axis)[:, 2], np.einsum("ti,ti->t", p, axis))


def libration_reference(results, t=None, beam=None):
    """λ(t) in radians of the rigid-rod libration equation (seed eq. 5.4)

        λ̈ = −(3μ / (2|Z|³)) sin 2λ,

    with |Z(t)| interpolated (cubic spline) from the file's far field, integrated by
    ``solve_ivp`` (rtol 1e-10) from the file's λ(0) and λ̇(0) = ω(0) − |Ż(0)|/|Z(0)|, where ω(0)
    is the beam chord's own initial turn rate about e3 (zero for a beam at rest in the inertial
    frame). ``t``: where to evaluate it (default: the written times)."""
    from scipy.integrate import solve_ivp
    from scipy.interpolate import CubicSpline

    mu = _orbit_mu(results, "libration")
    beam = beam or _first_beam(results, "libration")
    times, lam = libration_series(results, beam)
    Z = _get(results, "frame/position", "libration")[: len(times)]
    V = _get(results, "frame/velocity", "libration")[0]
    x = _get(results, f"beams/{beam}/position", "libration")[0]
    v = _get(results, f"beams/{beam}/velocity", "libration")[0]
    if len(times) < 2:
        _fail(results, "libration", "the reference needs at least two written steps")
    chord, chord_rate = x[-1] - x[0], v[-1] - v[0]
    turn = float(np.cross(chord, chord_rate)[2] / (chord @ chord))
    y0 = [float(lam[0]), turn - float(np.linalg.norm(V) / np.linalg.norm(Z[0]))]
    radius = CubicSpline(times, np.linalg.norm(Z, axis=1))

    def rhs(s, y):
        return [y[1], -1.5 * mu / float(radius(s)) ** 3 * np.sin(2.0 * y[0])]

    t = times if t is None else np.asarray(t, dtype=float)
    sol = solve_ivp(rhs, (times[0], times[-1]), y0, rtol=1e-10, atol=1e-12, dense_output=True)
    if not sol.success:
        _fail(results, "--reference", f"the libration equation did not integrate: {sol.message}")
    return t, sol.sol(t)[0]


def initial_period(results, kind="libration"):
    """The period of the osculating orbit of the file's first step (None if not elliptic)."""
    mu = _orbit_mu(results, kind)
    Z0 = _get(results, "frame/position", kind)[0]
    V0 = _get(results, "frame/velocity", kind)[0]
    energy = 0.5 * float(V0 @ V0) - mu / float(np.linalg.norm(Z0))
    return 2.0 * np.pi * np.sqrt((-mu / (2.0 * energy)) ** 3 / mu) if energy < 0 else None


def period_axis(ax, results, label="orbital periods of the initial orbit"):
    """A second time axis on top of ``ax``, in periods of the file's initial orbit."""
    period = initial_period(results)
    if period:
        top = ax.secondary_xaxis("top", functions=(lambda s: s / period, lambda o: o * period))
        top.set_xlabel(label, fontsize="small")
        top.tick_params(labelsize="small")


LIBRATION_LABEL = "λ (deg), folded into (−90°, 90°]\n(λ and λ ± 180° are the same attitude)"


def _angle_axis(ax, values):
    """Degrees on a fixed (−90, 90) scale with ticks every 30° when the angle ranges wide."""
    finite = values[np.isfinite(values)]
    if len(finite) and np.ptp(finite) > 60.0:
        ax.set_ylim(-92.0, 92.0)
        ax.set_yticks(np.arange(-90, 91, 30))


def libration(results, reference=False):
    """λ(t) in degrees, folded into (−90°, 90°], of the file's first beam (a run with an
    [orbit]). ``reference``: also the rigid-rod libration equation (seed eq. 5.4) from the
    file's initial state, and in a second panel flexsat's difference from it."""
    beam = _first_beam(results, "libration")
    t, lam = libration_series(results, beam)
    deg = fold_degrees(np.degrees(lam))
    many = len(results.beams) > 1
    if reference:
        fig = Figure(figsize=(8.5, 6.2), layout="constrained")
        top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(2.3, 1.0))
    else:
        fig = Figure(figsize=(8.5, 4.6), layout="constrained")
        top, bottom = fig.add_subplot(), None
    top.plot(*break_wraps(t, deg), color="tab:blue", lw=1.6,
             label="flexsat" + (f" (beam {beam})" if many else ""))
    if reference:
        dense = np.linspace(t[0], t[-1], max(2000, 4 * len(t)))
        _, ref = libration_reference(results, dense, beam)
        top.plot(*break_wraps(dense, fold_degrees(np.degrees(ref))), color="black", lw=1.0,
                 ls=(0, (5, 3)), label="rigid rod, eq. 5.4")
        _, ref_t = libration_reference(results, t, beam)
        diff = fold_degrees(np.degrees(lam - ref_t))
        bottom.plot(t, diff, color="tab:red", lw=1.2)
        bottom.axhline(0.0, color="0.5", lw=0.6)
        bottom.set_ylabel("flexsat − eq. 5.4\n(deg)")
        bottom.grid(True, alpha=0.3)
        top.legend(loc="upper right", fontsize="small", framealpha=0.9)
    _angle_axis(top, deg)
    top.set_ylabel(LIBRATION_LABEL)
    top.grid(True, alpha=0.3)
    _finish_time_axis(bottom if reference else top, results)
    period_axis(top, results)
    fig.suptitle(_title(results, "libration angle λ, from the local vertical to the beam's "
                        "chord"), fontsize="medium")
    return fig


def _nice(value):
    """The largest of 1, 2, 5 × 10^k not above ``value`` (at least 1)."""
    if value <= 1.0:
        return 1.0
    k = np.floor(np.log10(value))
    for m in (5.0, 2.0, 1.0):
        if m * 10 ** k <= value:
            return m * 10 ** k
    return 10 ** k


def _scaled_axis(axis, name, size):
    """Tick labels in units of 10^p (p from ``size``) and the scale in the axis label: an
    offset or multiplier text would collide with the title."""
    power = int(np.floor(np.log10(size))) if size >= 1e3 else 0
    if power:
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v / 10 ** power:g}"))
    axis.set_label_text(name + (f" (×1e{power})" if power else ""))


def orbit(results, times=None):
    """The far-field path Z(t) in the (e1, e2) plane, equal scale, the central body at the
    origin and the beams (magnified) at the written steps nearest to ``times`` (default: 12
    evenly spaced); and the osculating radius, semi-major axis and eccentricity against time."""
    from .orbit import osculating_elements

    mu = _orbit_mu(results, "orbit")
    Z = _get(results, "frame/position", "orbit")
    V = _get(results, "frame/velocity", "orbit")
    has_beams = "beams" in results.file and len(results.file["beams"]) > 0
    beams = {name: _get(results, f"beams/{name}/position", "orbit")
             for name in (results.file["beams"] if has_beams else ())}
    n = _steps(results, Z, V, *beams.values())
    t, Z, V = results.time[:n], Z[:n], V[:n]
    if times is None:
        count = min(DEFAULT_ORBIT_BEAMS, n)
        steps = nearest_steps(results, list(np.linspace(t[0], t[-1], count)), n)
    else:
        steps = nearest_steps(results, times, n)
    elements = osculating_elements(Z, V, mu)

    fig = Figure(figsize=(12.0, 6.4), layout="constrained")
    grid = fig.add_gridspec(1, 2, width_ratios=(1.0, 1.1))
    ax, hist = fig.add_subplot(grid[0]), fig.add_subplot(grid[1])

    # the path, the central body and the beams
    r = elements["radius"]
    span = float(max(np.ptp(Z[:, 0]), np.ptp(Z[:, 1]), 2.0 * r.max())) or 1.0
    if EARTH_RADIUS < r.min():
        ax.add_patch(Circle((0.0, 0.0), EARTH_RADIUS, facecolor="#cfe0f0", edgecolor="#6a8caf",
                            lw=0.8, zorder=0, label="central body (r = 6371 km)"))
    else:  # the path passes within the disc: the disc would hide it
        ax.plot(0.0, 0.0, "+", color="0.3", ms=10, mew=1.5, label="central body")
    ax.plot(Z[:, 0], Z[:, 1], color="tab:blue", lw=1.3, label="far field Z(t)", zorder=2)
    ax.plot(*Z[0, :2], "o", color="tab:blue", ms=5, mfc="white", zorder=4,
            label=f"{time_label(results)} {t[0]:.6g}")
    ax.plot(*Z[-1, :2], "o", color="tab:blue", ms=5, zorder=4,
            label=f"{time_label(results)} {t[-1]:.6g}")
    if beams:
        length = max(float(np.max(np.linalg.norm(b[:n, -1] - b[:n, 0], axis=1)))
                     for b in beams.values()) or 1.0
        scale = _nice(0.07 * span / length)
        cmap = colormaps["Reds"]
        shades = np.linspace(0.45, 1.0, len(steps)) if len(steps) > 1 else [1.0]
        for k, shade in zip(steps, shades):
            for b in beams.values():
                xy = Z[k, :2] + scale * (b[k, :, :2] - Z[k, :2])
                ax.plot(*xy.T, color=cmap(shade), lw=2.4, solid_capstyle="round", zorder=3)
        ax.plot([], [], color=cmap(0.8), lw=2.4, label=f"beam magnified ×{scale:g}, at "
                f"{len(steps)} times\n(light → dark with time)")
    _scaled_axis(ax.xaxis, AXIS_NAMES[0], span)
    _scaled_axis(ax.yaxis, AXIS_NAMES[1], span)
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.06)
    ax.grid(True, alpha=0.25)
    ax.set_title("path of the centre of mass Z, projection on (e1, e2)", fontsize="medium")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.11), ncols=2, fontsize="small",
              frameon=False)

    # osculating elements
    a = np.where(elements["semi_major_axis"] > 0, elements["semi_major_axis"], np.nan)
    hist.plot(t, r, color="tab:blue", lw=1.4, label="radius |Z|")
    hist.plot(t, a, color="tab:blue", lw=1.2, ls="--", label="semi-major axis a")
    hist.grid(True, alpha=0.3)
    _scaled_axis(hist.yaxis, "radius, semi-major axis", float(np.nanmax(np.r_[r, a])))
    low, high = float(np.nanmin(np.r_[r, a])), float(np.nanmax(np.r_[r, a]))
    if high - low < 0.02 * high:  # a (nearly) circular orbit: not its round-off on full scale
        hist.set_ylim(0.5 * (low + high) - 0.01 * high, 0.5 * (low + high) + 0.01 * high)
    ecc = hist.twinx()
    ecc.plot(t, elements["eccentricity"], color="tab:red", lw=1.2, label="eccentricity e")
    ecc.set_ylabel("eccentricity", color="tab:red")
    ecc.tick_params(axis="y", colors="tab:red")
    top = max(0.05, 1.15 * float(np.nanmax(elements["eccentricity"])))
    ecc.set_ylim(-0.03 * top, top)
    handles = hist.get_legend_handles_labels()[0] + ecc.get_legend_handles_labels()[0]
    hist.legend(handles, [h.get_label() for h in handles], loc="upper center",
                bbox_to_anchor=(0.5, -0.11), ncols=3, fontsize="small", frameon=False)
    hist.set_title("osculating orbit of (Z, Ż)", fontsize="medium")
    _finish_time_axis(hist, results)
    fig.suptitle(_title(results, "orbit"), fontsize="medium")
    return fig


KINDS = {
    "energy": energy,
    "momentum": momentum,
    "trajectory": trajectory,
    "snapshots": snapshots,
    "iterations": iterations,
    "libration": libration,
    "orbit": orbit,
}

# the options each kind accepts (the command line passes only those given)
OPTIONS = {
    "energy": (),
    "momentum": (),
    "trajectory": ("plane", "observer", "points"),
    "snapshots": ("times", "plane", "observer", "trace"),
    "iterations": (),
    "libration": ("reference",),
    "orbit": ("times",),
}


def plot(results, kind, **options):
    """The figure of ``kind`` for ``results``; options the kind does not take are an error."""
    if kind not in KINDS:
        _fail(results, "KIND", f"unknown plot kind {kind!r}; choose one of "
              f"{', '.join(KINDS)}")
    for key, value in options.items():
        if value is not None and key not in OPTIONS[kind]:
            _fail(results, f"--{key}", f"is not an option of the {kind} plot"
                  + (f" (it takes {', '.join('--' + o for o in OPTIONS[kind])})"
                     if OPTIONS[kind] else ""))
    return KINDS[kind](results, **{k: v for k, v in options.items() if v is not None})


def save(fig, path, dpi=100):
    """Write ``fig`` to ``path``; the format follows the suffix (.png, .svg, .pdf)."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise ModelError("-o", f"{path}: unknown figure format {suffix or '(no suffix)'!r}; "
                         f"use {', '.join(FORMATS)}")
    try:
        kwargs = {"pil_kwargs": {"optimize": True}} if suffix == ".png" else {}
        fig.savefig(path, dpi=dpi, **kwargs)
    except OSError as exc:
        raise ModelError("-o", f"cannot write the figure {path}: {exc}") from None
