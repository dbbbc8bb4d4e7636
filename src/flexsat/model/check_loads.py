"""Cross-references of what acts on and is read from a model: [[loads]] (histories, inputs,
control laws, where they act), [[sensors]] and [[springs]]."""

import numpy as np

from ..errors import ModelError
from .check_bodies import at_body
from .names import unique_name


def check_sensors(m, bodies):
    """Unique names; the point or body read, and the beam named at a point."""
    names = set()
    beams = {b.name: b for b in m.beams}
    for i, s in enumerate(m.sensors, 1):
        where = f"sensors[{i}]"
        if s.name in names:
            raise ModelError(f"{where}.name", f"a sensor named {s.name!r} already exists")
        names.add(s.name)
        check_at(m, beams, s, where, bodies)


def check_at(m, beams, item, where, bodies):
    """`item.at` a point or a body; at a point, its `beam`, if given, a beam (of `beams`, by
    name) ending there."""
    if not at_body(item.at, item.beam, where, m.points, bodies) and item.beam is not None:
        if item.beam not in beams:
            raise ModelError(f"{where}.beam", f"no beam named {item.beam!r}")
        if item.at not in (beams[item.beam].start, beams[item.beam].end):
            raise ModelError(f"{where}.beam", f"beam {item.beam!r} does not end at point "
                                              f"{item.at!r}")


def check_springs(m, bodies, tol):
    """Points or bodies that exist, unique names (default spring1, spring2, ...), and two ends
    apart by more than `tol` in the reference (a point, or a body's centre): every spring has
    a line of action there."""
    names = set()
    centers = {b.name: b.center for b in m.bodies}
    for i, sp in enumerate(m.springs, 1):
        where = f"springs[{i}]"
        unique_name(sp, "spring", i, names, where)
        for p in sp.between:
            if p not in m.points and p not in bodies:
                raise ModelError(f"{where}.between", f"no point or body named {p!r}")
        a, b = sp.between
        if a == b:
            raise ModelError(f"{where}.between", f"joins {a!r} to itself: a spring needs two "
                                                 "different points or bodies")
        xa, xb = (centers[p] if p in bodies else m.points[p] for p in sp.between)
        if np.linalg.norm(np.asarray(xb) - xa) <= tol:
            raise ModelError(f"{where}.between", f"{a!r} and {b!r} coincide in the reference: "
                                                 "the spring would have no line of action")


def _check_control_law(m, ld, where):
    """A control law drives an input of its own."""
    name = m.input_of(ld)
    if any(other is not ld and m.input_of(other) == name for other in m.loads):
        raise ModelError(f"{where}.input", f"input {name!r} is also the input of another load: "
                                           "a control law drives an input of its own")


def check_load(m, ld, where, bodies):
    """Point or distributed, its history or input or control law, and where it acts."""
    point = ld.force is not None or ld.moment is not None
    if point == ld.distributed:
        raise ModelError(where, "give either force/moment (a point load at `at`) or "
                                "distributed_force/distributed_moment (along `beam`)")
    if callable(ld.history):
        _check_control_law(m, ld, where)
    elif ld.history is not None and ld.history not in m.histories:
        raise ModelError(f"{where}.history", f"no history named {ld.history!r} in [histories]")
    elif ld.history is not None and ld.input is not None:
        raise ModelError(f"{where}.input", "cannot be given with history: the amplitude comes "
                                           "from one or the other")
    beams = {b.name: b for b in m.beams}
    if ld.beam is not None and ld.beam not in beams:
        raise ModelError(f"{where}.beam", f"no beam named {ld.beam!r}")
    if ld.distributed:
        if ld.beam is None:
            raise ModelError(f"{where}.beam", "a distributed load needs the beam it acts on")
        if ld.at is not None:
            raise ModelError(f"{where}.at", "a distributed load acts along `beam`, not at a point")
        return
    if ld.at is None:
        raise ModelError(f"{where}.at", "a point load needs the point it acts at")
    if at_body(ld.at, ld.beam, where, m.points, bodies):
        return
    if ld.beam is not None and ld.at not in (beams[ld.beam].start, beams[ld.beam].end):
        raise ModelError(f"{where}.beam", f"beam {ld.beam!r} does not end at point {ld.at!r}")
    if ld.beam is None and ld.moment is not None and np.any(ld.moment) and \
            any(j.at == ld.at and j.type in ("hinge", "pin", "revolute") for j in m.joints) and \
            sum((b.start == ld.at) + (b.end == ld.at) for b in m.beams) > 1:
        raise ModelError(f"{where}.beam", f"point {ld.at!r} is a hinge or pin: name the beam "
                                          "whose end takes the moment")
