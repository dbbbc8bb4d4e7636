"""The rigid bodies and the springs of a results file as lines in space, for every view: a body
is its centre, a spoke to each attached point and its axes t1, t2, t3 (as long as its radius
of gyration), carried by the body's recorded position and rotation (theory (13.10)); a spring
is the line between its two points.

What a body holds and weighs and what a spring joins come from the model text that the file
keeps; a file without it (a model built in Python without a text) draws the bodies' centres
and axes (1 m long) only, and no springs.
"""

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from .data import dataset, model_table


@dataclass
class Body:
    """A body's series: centre (n, 3), spoke ends (n, p, 3), rotation (n, 4) x y z w, and the
    ends of its axes x_C + ℓ R_C e_i (n, 3, 3), ℓ its radius of gyration."""

    name: str
    centre: np.ndarray
    ends: np.ndarray
    rotation: np.ndarray
    attach: list
    axes: np.ndarray


@dataclass
class Spring:
    """A spring's series: its two ends (n, 2, 3), tension and length (n,)."""

    name: str
    ends: np.ndarray
    force: np.ndarray
    length: np.ndarray
    between: list


def attachments(results):
    """{body name: (attached point names, their reference offsets r0 = X_P − X_C, (p, 3))}
    of the bodies that the file's model text describes (13.10)."""
    data = model_table(results)
    points, out = data.get("points", {}), {}
    for body in data.get("bodies", []):
        try:
            names = [str(p) for p in body["attach"]]
            X = np.array([points[p] for p in names], float).reshape(-1, 3)
            out[str(body["name"])] = (names, X - np.asarray(body["center"], float))
        except (KeyError, TypeError, ValueError):
            continue
    return out


def axis_lengths(results):
    """{body name: ℓ}, the length its axes are drawn with: its radius of gyration about its
    centre, √(tr J / 2m) (1 m where the model text does not give mass and inertia)."""
    out = {}
    for body in model_table(results).get("bodies", []):
        try:
            J, m = np.asarray(body["inertia"], float), float(body["mass"])
            out[str(body["name"])] = float(np.sqrt(np.trace(J) / (2.0 * m)))
        except (KeyError, TypeError, ValueError):
            continue
    return out


def spring_points(results):
    """{spring name: [A, B]} of the springs that the file's model text describes (default
    names spring1, spring2, ... in file order, as the model check gives them)."""
    out = {}
    for i, spring in enumerate(model_table(results).get("springs", []), 1):
        try:
            a, b = (str(p) for p in spring["between"])
        except (KeyError, TypeError, ValueError):
            continue
        out[str(spring.get("name") or f"spring{i}")] = [a, b]
    return out


def _origin(results, field, kind):
    """What a body's recorded (inertial) centre is seen from: 0, or the floating frame's origin
    for ``field`` relative_position."""
    return 0.0 if field == "position" else dataset(results, "frame/position", kind)


def body_series(results, field, kind):
    """The file's bodies (:class:`Body`, in the file's order): x_C and x_C + R_C r0 (13.10) at
    every step, seen as ``field`` ("position" or "relative_position") shows the beams."""
    offsets, lengths, out = attachments(results), axis_lengths(results), []
    for name in results.bodies:
        x = dataset(results, f"bodies/{name}/position", kind)
        q = dataset(results, f"bodies/{name}/rotation", kind)
        n = min(len(x), len(q))
        origin = _origin(results, field, kind)
        centre = x[:n] - (origin[:n] if np.ndim(origin) else origin)
        attach, r0 = offsets.get(name, ([], np.empty((0, 3))))
        R = Rotation.from_quat(q[:n]).as_matrix() if n else np.empty((0, 3, 3))
        ends = centre[:, None, :] + np.einsum("kij,pj->kpi", R, r0)  # x_C + R_C r0 (13.10)
        axes = centre[:, None, :] + lengths.get(name, 1.0) * np.swapaxes(R, 1, 2)  # R_C e_i
        out.append(Body(name, centre, ends, q[:n], attach, axes))
    return out


def spring_series(results, field, kind):
    """The file's springs (:class:`Spring`, in the file's order) that the model text
    describes: the ``field`` of their two points at every step."""
    joined, out = spring_points(results), []
    for name in results.springs:
        if name not in joined:
            continue
        a, b = (dataset(results, f"points/{p}/{field}", kind) for p in joined[name])
        force = dataset(results, f"springs/{name}/force", kind)
        length = dataset(results, f"springs/{name}/length", kind)
        n = min(len(a), len(b), len(force), len(length))
        out.append(Spring(name, np.stack([a[:n], b[:n]], axis=1), force[:n], length[:n],
                          joined[name]))
    return out


def series_arrays(bodies, springs):
    """Every array of ``bodies`` and ``springs`` with a time axis (to count the steps held)."""
    return [a for b in bodies for a in (b.centre, b.ends)] + [s.ends for s in springs]


def triad(body, k):
    """Body ``body``'s axes at step ``k``: (3, 2, 3), centre to the end of t1, t2, t3."""
    ends = body.axes[k]
    return np.stack([np.broadcast_to(body.centre[k], ends.shape), ends], axis=1)


def spokes(body, k):
    """Body ``body``'s spokes at step ``k``: (p, 2, 3), centre to each attached point."""
    ends = body.ends[k]
    return np.stack([np.broadcast_to(body.centre[k], ends.shape), ends], axis=1)
