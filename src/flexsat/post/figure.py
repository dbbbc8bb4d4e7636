"""The figure helpers that the plots and the animation share: projection planes, axes for shapes
in space (a plane at equal scale, or a perspective view cropped to its content), titles and time
axes. Figures are made without pyplot, so nothing here opens a window or touches the global
matplotlib backend.
"""

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from matplotlib.transforms import Bbox

from .data import fail, model_name, time_label

PLANES = {"12": (0, 1), "23": (1, 2), "13": (0, 2)}
AXIS_NAMES = ("e1", "e2", "e3")
COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red")


def parse_plane(results, plane):
    """'12', '23', '13' -> the axis indices of the projection; '3d' -> None (perspective)."""
    plane = str(plane).strip().lower()
    if plane in PLANES:
        return PLANES[plane]
    if plane == "3d":
        return None
    fail(results, "--plane", f"unknown plane {plane!r}; choose one of {', '.join(PLANES)}, 3d")


def view_text(axes, observer, body=None):
    """How a shape is seen, for a title: the projection (or perspective) and the observer (or
    the body whose frame the view rides in)."""
    view = "perspective view" if axes is None else \
        f"projection on ({AXIS_NAMES[axes[0]]}, {AXIS_NAMES[axes[1]]})"
    return f"{view}, " + (f"in the frame of body {body}" if body else f"{observer} observer")


def title(results, what):
    """``what``, after the model's name where the file keeps one."""
    name = model_name(results)
    return f"{name}: {what}" if name else what


def fmt(value):
    """A time or load factor as labels show it: four significant digits."""
    return f"{value:.4g}"


def project(xyz, axes):
    """Points (..., 3) projected on the plane of ``axes`` (None: kept in 3d)."""
    return xyz if axes is None else xyz[..., list(axes)]


def bounds(arrays):
    """Lower and upper corner of the points (..., 2 or 3) of all ``arrays``."""
    points = np.concatenate([a.reshape(-1, a.shape[-1]) for a in arrays])
    return points.min(axis=0), points.max(axis=0)


def finish_time_axis(ax, results):
    """The time (or load factor) label and a light grid on a history's axes."""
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


def display(ax, xyz):
    """Display (pixel) coordinates of data points, for 2d axes and 3d (projected) axes."""
    xyz = np.atleast_2d(xyz)
    if xyz.shape[1] == 3:
        from mpl_toolkits.mplot3d import proj3d

        x, y, _ = proj3d.proj_transform(*xyz.T, ax.get_proj())
        xyz = np.column_stack([x, y])
    return ax.transData.transform(xyz)


def _content_3d(ax, renderer):
    """Pixel box of what a 3d axes shows: its projected data box, ticks and axis labels."""
    corners = np.array([[x, y, z] for x in ax.get_xlim() for y in ax.get_ylim()
                        for z in ax.get_zlim()])
    px = display(ax, corners)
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


def space_axes(axes, lo, hi, legend=False):
    """Figure and axes for shapes in space: a projection on a plane, or 3d (``axes`` None)."""
    if axes is None:
        fig = Figure(figsize=(10, 8))
        return fig, fig.add_subplot(projection="3d")
    fig = _shape_figure(hi - lo)
    if legend:  # room for the legend beside the axes
        fig.set_size_inches(fig.get_size_inches() + [1.4, 0.0])
    return fig, fig.add_subplot()


def frame_axes(ax, axes, lo, hi):
    """Axis names and equal scale of axes for shapes in space (``axes`` None: in 3d, the box
    from ``lo`` to ``hi``)."""
    if axes is None:
        _equal_3d(ax, lo, hi)
        ax.set_xlabel(AXIS_NAMES[0])
        ax.set_ylabel(AXIS_NAMES[1])
        ax.set_zlabel(AXIS_NAMES[2])
        return
    ax.margins(0.08)
    ax.set_xlabel(AXIS_NAMES[axes[0]])
    ax.set_ylabel(AXIS_NAMES[axes[1]])
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.25)


def finish_space(fig, ax, axes, lo, hi, text, legend=False):
    """Axis names, equal scale, title and legend; returns the pixel box labels may use (None:
    the axes' own box)."""
    frame_axes(ax, axes, lo, hi)
    if axes is None:
        frame = _fit_3d(fig, ax)
        fig.suptitle(text, x=0.02, y=0.99, ha="left", va="top", fontsize="medium")
        if legend:
            fig.legend(*ax.get_legend_handles_labels(), loc="upper right", frameon=False,
                       fontsize="small")
        return frame
    fig.suptitle(text, fontsize="medium")
    if legend:  # beside the axes: inside, it would cover shapes or paths
        fig.legend(*ax.get_legend_handles_labels(), loc="outside right upper", frameon=False,
                   fontsize="small")
    return None
