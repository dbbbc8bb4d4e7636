"""Cross-references and physical plausibility of a model (pure: no solver involved)."""

import tomllib

import numpy as np

from ..errors import ModelError
from ..rotations import reference_triad
from .check_bodies import check_bodies
from .check_drivers import check_driven_analysis, check_drivers
from .check_loads import check_load, check_sensors, check_springs
from .check_wheels import check_wheels
from .names import check_name as _check_name
from .schema import _S, MAX_ELEMENTS, MAX_ITERATIONS, MAX_LIST, MAX_STEPS, SCHEMA
from .values import convert

DYNAMIC_ONLY = {"t_end", "dt", "integrator", "beta", "gamma", "rho_inf",
                "initial_accelerations"}
GEOMETRY_TOL = 1.0e-9  # relative: coincident points, zero length, collinear centres


def _check_table(values, schema, where, form="", rename=None):
    """The values of one table (a dataclass or a dict) against SCHEMA[schema]: the reader's
    rules (type, sign, limits) for a value set after reading or in Python; None: not given."""
    rename = rename or {}
    for key, k in SCHEMA[schema].items():
        if k.form not in ("", form):
            continue
        name = rename.get(key, key)
        value = values.get(name) if isinstance(values, dict) else getattr(values, name)
        if value is None:
            if k.required:
                raise ModelError(f"{where}.{key}", "missing required key")
            continue
        if isinstance(value, (np.ndarray, np.generic)):
            value = value.tolist()  # the file's form: lists of Python numbers
        if k.callable and callable(value):
            continue
        convert(value, k, f"{where}.{key}")


def check_values(m):
    """Every value of the model against its key, as the reader checks a file's, and the size
    limits: what :class:`flexsat.Simulation` checks of a Model it is given (changed after
    reading, or built in Python), so that no value crashes the run or exhausts memory."""
    _check_table(m, "model", "model")
    for name, sec in m.sections.items():
        _check_table(sec, "sections.*", f"sections.{name}", form=_S)
    for name, p in m.points.items():
        convert(np.asarray(p).tolist(), SCHEMA["points"]["*"], f"points.{name}")
    tables = (("beams", "beams[]", {"from": "start", "to": "end"}), ("joints", "joints[]", None),
              ("masses", "masses[]", None), ("bodies", "bodies[]", None),
              ("loads", "loads[]", None), ("sensors", "sensors[]", None),
              ("springs", "springs[]", None), ("drivers", "drivers[]", None),
              ("wheels", "wheels[]", None))
    for attr, schema, rename in tables:
        if len(getattr(m, attr)) > MAX_LIST:
            raise ModelError(attr, f"more than {MAX_LIST} entries")
        for i, item in enumerate(getattr(m, attr), 1):
            _check_table(item, schema, f"{attr}[{i}]", rename=rename)
    for name, h in m.histories.items():
        if h.expression is not None and (h.t is not None or h.value is not None):
            raise ModelError(f"histories.{name}.t", "cannot be given with expression: a "
                             "history is a table (t, value) or a formula of t")
        _check_table(h, "histories.*", f"histories.{name}", form=h.form)
    for attr in ("initial", "orbit", "gravity"):
        if getattr(m, attr) is not None:
            _check_table(getattr(m, attr), attr, attr)
    _check_table(m.analysis, "analysis", "analysis")
    _check_table(m.output, "output", "output")
    for i, b in enumerate(m.beams, 1):
        if b.elements > MAX_ELEMENTS:
            raise ModelError(f"beams[{i}].elements", f"must be between 1 and {MAX_ELEMENTS}")
    total = sum(b.elements for b in m.beams)
    if total > MAX_ELEMENTS:
        raise ModelError("beams", f"{total} elements in all, more than {MAX_ELEMENTS}")
    a = m.analysis
    if a.max_iterations > MAX_ITERATIONS:
        raise ModelError("analysis.max_iterations", f"must not exceed {MAX_ITERATIONS}")
    if a.type != "dynamic" and a.steps > MAX_STEPS:
        raise ModelError("analysis.steps", f"must not exceed {MAX_STEPS}")
    if a.type == "dynamic" and a.t_end is not None and a.dt is not None and \
            a.t_end / a.dt > MAX_STEPS:
        raise ModelError("analysis.dt", f"t_end / dt exceeds {MAX_STEPS} steps")


def check_model(m):
    """The whole check of a model: its values (:func:`check_values`), cross-references and
    physical plausibility."""
    check_values(m)
    if not m.beams:
        raise ModelError("beams", "the model has no beam ([[beams]] is empty)")
    for name in m.points:
        _check_name(name, f"points.{name}")
    scale = max([np.linalg.norm(p) for p in m.points.values()] + [1.0])
    names = set()
    used = set()
    for i, b in enumerate(m.beams, 1):
        where = f"beams[{i}]"
        _check_name(b.name, f"{where}.name")
        if b.name in names:
            raise ModelError(f"{where}.name", f"duplicate beam name {b.name!r}")
        names.add(b.name)
        for key, p in (("from", b.start), ("to", b.end)):
            if p not in m.points:
                raise ModelError(f"{where}.{key}", f"no point named {p!r} in [points]")
            used.add(p)
        if b.section not in m.sections:
            raise ModelError(f"{where}.section", f"no section named {b.section!r} in [sections]")
        a, c = m.points[b.start], m.points[b.end]
        length = np.linalg.norm(c - a)
        if length <= GEOMETRY_TOL * scale:
            raise ModelError(f"{where}", f"zero-length beam: points {b.start!r} and {b.end!r} "
                                         "coincide")
        if b.arc_center is not None:
            ra, rc = a - b.arc_center, c - b.arc_center
            if np.linalg.norm(np.cross(ra, rc)) <= GEOMETRY_TOL * np.linalg.norm(ra) * \
                    np.linalg.norm(rc):
                raise ModelError(f"{where}.arc_center", "the arc centre is collinear with the "
                                 "beam's ends (no unique arc)")
            if abs(np.linalg.norm(ra) - np.linalg.norm(rc)) > 1e-6 * np.linalg.norm(ra):
                raise ModelError(f"{where}.arc_center", "the arc centre is not equidistant from "
                                 f"the ends ({np.linalg.norm(ra):.9g} vs {np.linalg.norm(rc):.9g})")
        if b.t1 is not None:
            if not np.any(b.t1):
                raise ModelError(f"{where}.t1", "must be a non-zero vector")
            b.t1 = b.t1 / np.abs(b.t1).max()  # a direction: its norm must not underflow
        # the reference triad at the start (the mesh's own construction): t1 must not be
        # parallel to the axis there; a bad t1 is an input error of the file, found by `check`
        axis = c - a if b.arc_center is None else \
            np.cross(np.cross(a - b.arc_center, c - b.arc_center), a - b.arc_center)
        if reference_triad(axis / np.linalg.norm(axis), b.t1) is None:
            raise ModelError(f"{where}.t1", "is parallel to the beam axis")
    used |= {p for b in m.bodies for p in b.attach}  # a body's point: slots of its own
    for name in m.points:
        if name not in used:
            raise ModelError(f"points.{name}", "no beam starts or ends at this point, and no "
                                               "body attaches it")
    pts = list(m.points.items())
    coords = np.array([p for _, p in pts])
    for i in range(len(pts)):
        d = np.linalg.norm(coords[i + 1:] - coords[i], axis=1)
        j = np.flatnonzero(d <= GEOMETRY_TOL * scale)
        if j.size:
            raise ModelError(f"points.{pts[i + 1 + j[0]][0]}",
                             f"coincides with point {pts[i][0]!r}")
    seen = {}
    for i, j in enumerate(m.joints, 1):
        if j.at not in m.points:
            raise ModelError(f"joints[{i}].at", f"no point named {j.at!r} in [points]")
        if j.at in seen:
            raise ModelError(f"joints[{i}].at", f"point {j.at!r} already has a joint "
                             f"(joints[{seen[j.at]}]): conflicting joints")
        seen[j.at] = i
        ends = sum((b.start == j.at) + (b.end == j.at) for b in m.beams)
        if j.type == "revolute":
            if j.axis is None or not np.any(j.axis):
                raise ModelError(f"joints[{i}].axis", "a revolute joint needs a non-zero axis")
            if ends != 2:
                raise ModelError(f"joints[{i}].at", f"a revolute joint joins two beam ends; "
                                 f"{ends} end(s) meet at {j.at!r}")
        elif j.axis is not None:
            raise ModelError(f"joints[{i}].axis", "only a revolute joint takes an axis")
    for i, ms in enumerate(m.masses, 1):
        if ms.at not in m.points and ms.at not in {b.name for b in m.bodies}:
            raise ModelError(f"masses[{i}].at", f"no point or body named {ms.at!r}")
        if ms.inertia is not None:
            sym = 0.5 * (ms.inertia + ms.inertia.T)
            if not np.allclose(ms.inertia, sym, rtol=1e-12, atol=1e-12 * np.abs(sym).max()) \
                    or np.linalg.eigvalsh(sym).min() < 0:
                raise ModelError(f"masses[{i}].inertia",
                                 "must be symmetric positive semi-definite")
        if ms.mass == 0 and (ms.inertia is None or not np.any(ms.inertia)):
            raise ModelError(f"masses[{i}].mass", "must be positive (or give an inertia)")
    for name, h in m.histories.items():
        if h.expression is not None:
            _check_formula(m, h, f"histories.{name}.expression")
            continue
        if h.t.shape != h.value.shape:
            raise ModelError(f"histories.{name}.value",
                             f"has {h.value.size} entries but t has {h.t.size}")
        if np.any(np.diff(h.t) <= 0):
            raise ModelError(f"histories.{name}.t", "times must be strictly increasing")
    bodies = check_bodies(m, _check_name)
    for i, ld in enumerate(m.loads, 1):
        check_load(m, ld, f"loads[{i}]", bodies)
    check_sensors(m, bodies)
    check_springs(m, bodies, scale * GEOMETRY_TOL)
    check_drivers(m)
    check_wheels(m, bodies)
    _check_analysis(m)


def _check_formula(m, h, where):
    """A history's formula: parsed, and finite over the run (64 times of [0, t_end], or of
    the load factor's [0, 1] in a static analysis)."""
    h.compile(where)
    a = m.analysis
    end = a.t_end if a.type == "dynamic" and a.t_end is not None else 1.0
    for t in np.linspace(0.0, end, 64):
        if not np.isfinite(h(t)):
            raise ModelError(where, f"has no finite value at t = {t:.6g}")


def _check_analysis(m):
    a = m.analysis
    if m.drivers:
        check_driven_analysis(m, a)
    if m.gravity is not None:
        _check_gravity(m, a)
    if m.orbit is not None:
        _check_orbit(m, a)
    if a.frame is None:
        a.frame = "floating" if m.orbit is not None else "inertial"
    if a.interpolation is None:  # the energy-momentum schemes need the director element
        a.interpolation = "director" if a.type == "dynamic" and a.integrator in \
            ("energy-momentum", "energy-decaying") else "objective"
    supports = [j for j in m.joints if j.type in ("clamp", "pin")] + m.drivers
    for key in sorted(a.given & {"modes", "about"} if a.type != "modal" else ()):
        raise ModelError(f"analysis.{key}", "is a key of a modal analysis")
    if a.type == "dynamic" and "spin" in a.given:
        raise ModelError("analysis.spin", "a dynamic run is solved in a frame that does not "
                                          "rotate: give the spin as [initial] angular_velocity")
    if a.type == "static":
        _check_static(m, a, supports)
    elif a.type == "modal":
        _check_modal(m, a, supports)
    else:
        _check_dynamic(m, a, supports)


def _check_orbit(m, a):
    o = m.orbit
    if a.type == "static":
        raise ModelError("orbit", "an orbit needs a dynamic analysis")
    if a.type == "modal":  # the modes of the structure in free flight (flexsat.modal)
        return
    if a.frame == "inertial":
        raise ModelError("analysis.frame", "with [orbit] the analysis is always in the floating "
                                           "frame")
    if np.linalg.norm(o["position"]) == 0:
        raise ModelError("orbit.position", "the centre of mass cannot be at the central body")
    if m.initial is not None and "velocity" in m.initial and np.any(m.initial["velocity"]):
        raise ModelError("initial.velocity", "with [orbit] the velocity of the centre of mass "
                                             "is orbit.velocity")
    _check_j2(o)
    if o["far_field"] == "kepler" and m.loads:
        raise ModelError("orbit.far_field", "'kepler' is the exact two-body orbit: it allows no "
                         "applied load (use 'rk4')")


def _check_j2(o):
    """J2 needs the body's radius, and perturbs the two-body orbit."""
    if o.get("J2") is None:
        if o.get("body_radius") is not None:
            raise ModelError("orbit.body_radius", "is used only with J2: give J2 or remove it")
        return
    if not np.isfinite(o["J2"]):
        raise ModelError("orbit.J2", f"must be a finite number, got {o['J2']}")
    if o.get("body_radius") is None:
        raise ModelError("orbit.J2", "needs orbit.body_radius, the central body's equatorial "
                                     "radius")
    if o["far_field"] == "kepler":
        raise ModelError("orbit.far_field", "'kepler' is the exact two-body orbit, which J2 "
                         "perturbs (use 'rk4')")


def _check_gravity(m, a):
    """A uniform field is one model of gravity, the central body's another; a uniform field
    has no stiffness, so the modes about the reference would not see it."""
    if m.orbit is not None:
        raise ModelError("gravity.acceleration", "a uniform field cannot be given with [orbit] "
                         "(the central body's gravity): remove one of them")
    if a.type == "modal" and a.about == "reference":
        raise ModelError("gravity.acceleration", "a uniform field has no stiffness: the modes "
                         "about the reference do not depend on it (about = 'static' takes the "
                         "modes about the equilibrium under it)")


def _check_static(m, a, supports):
    if m.initial is not None:
        raise ModelError("initial", "initial motion is not used by a static analysis")
    if a.frame == "floating":
        raise ModelError("analysis.frame", "a static analysis is solved in the inertial frame")
    for key in sorted(a.given & DYNAMIC_ONLY):
        raise ModelError(f"analysis.{key}", "is a key of a dynamic analysis; a static analysis "
                                            "does not use it")
    if not supports:
        raise ModelError("joints", "a static analysis needs supports: add a joint of type "
                                   "'clamp' or 'pin' or a driver (a free structure has no "
                                   "static solution)")


def _check_modal(m, a, supports):
    for key in ("velocity", "rotation"):
        if m.initial is not None and np.any(m.initial.get(key, 0.0)):
            raise ModelError(f"initial.{key}", "a modal analysis is about the reference or a "
                             "static state: the initial motion does not enter")
    if m.initial is not None and np.any(m.initial.get("angular_velocity", 0.0)):
        raise ModelError("initial.angular_velocity", "a modal analysis is about a state at rest "
                         "in its frame: give the spin of the structure's rotating frame as "
                         "analysis.spin")
    if a.frame == "floating" and m.orbit is None:
        raise ModelError("analysis.frame", "a modal analysis is solved in the inertial frame")
    for key in sorted(a.given & DYNAMIC_ONLY):
        raise ModelError(f"analysis.{key}", "is a key of a dynamic analysis; a modal analysis "
                                            "does not use it")
    if a.about == "reference":
        for key in sorted(a.given & {"steps", "tolerance", "max_iterations"}):
            raise ModelError(f"analysis.{key}", "is a key of about = 'static'; the modes about "
                                                "the reference need no static solve")
    elif not supports:
        raise ModelError("analysis.about", "'static' needs supports: add a joint of type 'clamp' "
                         "or 'pin' (a free structure has no static solution)")


def _check_energy_momentum(m, a):
    """What the energy-momentum scheme (theory §8.8) takes; everything else is refused."""
    unused = {"beta", "gamma"} | ({"rho_inf"} if a.integrator == "energy-momentum" else set())
    for key in sorted(a.given & unused):
        raise ModelError(f"analysis.{key}", "is not a key of integrator = "
                                            f"'{a.integrator}'")
    if a.integrator == "energy-decaying" and not 0.0 <= a.rho_inf <= 1.0:
        raise ModelError("analysis.rho_inf", f"must be between 0 and 1, got {a.rho_inf}")
    if a.interpolation != "director":
        raise ModelError("analysis.interpolation", f"integrator = '{a.integrator}' needs "
                         "interpolation = 'director' (its strains admit the exact midpoint "
                         f"derivative), got '{a.interpolation}'")
    o = m.orbit
    if o is not None:
        if o["gravity"] != "exact":
            raise ModelError("orbit.gravity", f"integrator = '{a.integrator}' needs gravity = "
                             "'exact' (the truncated expansion about a moving origin is not a "
                             "potential of the structure)")
        # the reader records no orbit keys given: the file's text tells (a model built in
        # Python: a value other than the default)
        given = "far_field" in tomllib.loads(m.source).get("orbit", {}) \
            if m.source is not None else o["far_field"] != SCHEMA["orbit"]["far_field"].default
        if given:
            raise ModelError("orbit.far_field", f"integrator = '{a.integrator}' integrates the "
                             "orbit with the structure: remove far_field")


def _check_dynamic(m, a, supports):
    for key in ("t_end", "dt"):
        if getattr(a, key) is None:
            raise ModelError(f"analysis.{key}", "missing: a dynamic analysis needs t_end and dt")
    if "steps" in a.given:
        raise ModelError("analysis.steps", "is a key of a static analysis; a dynamic analysis "
                                           "takes t_end and dt")
    if a.integrator == "newmark" and "rho_inf" in a.given:
        raise ModelError("analysis.rho_inf", "is a key of integrator = 'generalized-alpha'")
    if a.integrator == "generalized-alpha":
        for key in sorted(a.given & {"beta", "gamma"}):
            raise ModelError(f"analysis.{key}", "generalized-alpha derives beta and gamma from "
                                                "rho_inf")
        if a.rho_inf > 1:
            raise ModelError("analysis.rho_inf", f"must be between 0 and 1, got {a.rho_inf}")
    if a.integrator in ("energy-momentum", "energy-decaying"):
        _check_energy_momentum(m, a)
    if a.dt > a.t_end:
        raise ModelError("analysis.dt", f"must not exceed t_end = {a.t_end:g}")
    if a.frame == "floating" and supports:  # (a driver: check_driven_analysis)
        raise ModelError(f"joints[{m.joints.index(supports[0]) + 1}].type",
                         f"a {supports[0].type} is fixed in inertial space: not allowed with "
                         "the floating frame")
    for b in m.beams:
        sec = m.sections[b.section]
        for key, value in zip(("rhoJ1", "rhoJ2", "rhoJ3"), sec.J):
            if value <= 0:
                raise ModelError(f"sections.{b.section}.{key}", "must be positive in a dynamic "
                                 "analysis (rotary inertia makes the rotational mass regular)")
