"""The checks of ``[[bodies]]`` (theory §13.5): names, attachment points, the inertia, and the
joints that would contradict a rigid attachment."""

import numpy as np

from ..errors import ModelError


def check_bodies(m, check_name):
    """Unique body names that no point has; a symmetric positive semi-definite inertia;
    attachment points that exist, each on one body only, without a hinge, pin or revolute
    (which give the beam ends there rotations of their own)."""
    names, owner = set(), {}
    joints = {j.at: j.type for j in m.joints}
    for i, b in enumerate(m.bodies, 1):
        where = f"bodies[{i}]"
        check_name(b.name, f"{where}.name")
        if b.name in names:
            raise ModelError(f"{where}.name", f"a body named {b.name!r} already exists")
        if b.name in m.points:
            raise ModelError(f"{where}.name", f"{b.name!r} already names a point: a body's name "
                             "stands for its centre in [[loads]], [[sensors]], [[springs]] and "
                             "[[masses]]")
        names.add(b.name)
        sym = 0.5 * (b.inertia + b.inertia.T)
        if not np.allclose(b.inertia, sym, rtol=1e-12, atol=1e-12 * np.abs(sym).max()) or \
                np.linalg.eigvalsh(sym).min() < 0:
            raise ModelError(f"{where}.inertia", "must be symmetric positive semi-definite")
        for p in b.attach:
            if p not in m.points:
                raise ModelError(f"{where}.attach", f"no point named {p!r} in [points]")
            if p in owner:
                raise ModelError(f"{where}.attach", f"point {p!r} is attached to "
                                 f"{'this body' if owner[p] == i else f'bodies[{owner[p]}]'} "
                                 "already: a point moves with one body")
            owner[p] = i
            if joints.get(p) in ("hinge", "pin", "revolute"):
                raise ModelError(f"{where}.attach", f"point {p!r} has a {joints[p]} joint: its "
                                 "beam ends would rotate on their own, but an attached point "
                                 "turns with the body (attach rigidly, or join the beams to a "
                                 "point of the body by a beam)")
    return names


def at_body(at, beam, where, points, bodies):
    """Whether the `at` of a load or sensor names a body (which takes no `beam`: it has one
    rotation, and the load acts, the sensor reads, at its centre); a ModelError where it names
    neither a point nor a body."""
    if at in bodies:
        if beam is not None:
            raise ModelError(f"{where}.beam", f"{at!r} is a body: it has one rotation and is "
                                              "loaded and read at its centre, no beam to name")
        return True
    if at not in points:
        raise ModelError(f"{where}.at", f"no point or body named {at!r}")
    return False
