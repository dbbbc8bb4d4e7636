"""Time labels beside the shapes of a snapshots plot, placed clear of each other and of the
lines drawn (2d projections and 3d perspective views alike)."""

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.lines import Line2D
from matplotlib.transforms import IdentityTransform

from .figure import display, fmt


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
        px = display(ax, xy)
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


def annotate_times(ax, shapes, times, shades, cmap, symbol, obstacles=(), frame=None):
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
            lines.append(_densify(display(ax, xy)))
            owner.append(np.full(len(lines[-1]), i))
    line_px, owner = np.concatenate(lines), np.concatenate(owner)
    extra = []  # the leader lines drawn so far
    background = np.concatenate([_densify(display(ax, xy)) for xy in obstacles]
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
        text = text2d(0, 0, f"{symbol} = {fmt(value)}", fontsize="small", color=color,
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
