"""The model: a validated, typed description of a flexsat problem (MODEL_FORMAT.md §1).

This is the one place that knows the file format. ``SCHEMA`` declares every key the reader
accepts, with its type and meaning; the reader, the checks and the generated reference all use
it. Every error is a :class:`ModelError` naming the file, the key and what is wrong.
"""

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import ModelError
from .rotations import reference_triad
from .section import SHAPES, Geometry, Section, poisson

MAX_ELEMENTS = 1_000_000  # a hostile file must not exhaust memory
MAX_LIST = 100_000
MAX_STEPS = 10_000_000  # load or time steps of one analysis
MAX_ITERATIONS = 1000
MAX_MAGNITUDE = 1.0e50  # nor overflow the arithmetic (norms of cross products) of the checks


# --------------------------------------------------------------------------- schema
@dataclass(frozen=True)
class Key:
    """One accepted key: its type, whether it is required, its default and what it means."""

    type: str  # str, float, int, vec3, mat3, floats, choice, factor (a number or 2), table
    doc: str
    required: bool = False  # within its form, if it has one
    default: object = None
    choices: tuple = ()
    positive: bool = False  # > 0
    nonnegative: bool = False  # >= 0
    form: str = ""  # the alternative the key belongs to: a section's "stiffness" or "material"
    # form, a shape's type; keys of two forms do not mix. "": a key of every form


_STIFF = "must be positive"
_S, _M = "stiffness", "material"  # the two forms of a section
SCHEMA = {
    "model": {
        "name": Key("str", "Name of the model (free text).", required=True),
        "description": Key("str", "One-line description.", default=""),
    },
    # a section by its stiffnesses (form "stiffness") or by material and shape ("material")
    "sections.*": {
        "EA": Key("float", "Axial stiffness.", required=True, positive=True, form=_S),
        "GA1": Key("float", "Shear stiffness along t1 (shear correction included).",
                   required=True, positive=True, form=_S),
        "GA2": Key("float", "Shear stiffness along t2.", required=True, positive=True, form=_S),
        "EI1": Key("float", "Bending stiffness about t1.", required=True, positive=True,
                   form=_S),
        "EI2": Key("float", "Bending stiffness about t2.", required=True, positive=True,
                   form=_S),
        "GJ": Key("float", "Torsional stiffness.", required=True, positive=True, form=_S),
        "rhoA": Key("float", "Mass per unit length.", required=True, positive=True, form=_S),
        "rhoJ1": Key("float", "Mass moment of inertia per unit length about t1.",
                     default=0.0, nonnegative=True, form=_S),
        "rhoJ2": Key("float", "Mass moment of inertia per unit length about t2.",
                     default=0.0, nonnegative=True, form=_S),
        "rhoJ3": Key("float", "Mass moment of inertia per unit length about t3 "
                     "(default rhoJ1 + rhoJ2).", nonnegative=True, form=_S),
        "E": Key("float", "Young's modulus: EA = E A, EI1 = E I1, EI2 = E I2.", required=True,
                 positive=True, form=_M),
        "G": Key("float", "Shear modulus: GA_i = k_i G A, GJ = G J (give G or nu).",
                 positive=True, form=_M),
        "nu": Key("float", "Poisson's ratio, -1 < nu <= 0.5: G = E/(2(1 + nu)) (give G or nu).",
                  form=_M),
        "rho": Key("float", "Density: rhoA = rho A, rhoJ1 = rho I1, rhoJ2 = rho I2, rhoJ3 = "
                   "rho (I1 + I2).", required=True, positive=True, form=_M),
        "shape": Key("table", "The shape, an inline table: {type = \"rectangle\", width = b, "
                     "height = h}, {type = \"circle\", diameter = d} or {type = \"tube\", "
                     "outer_diameter = D, inner_diameter = d} (give shape, or A, I1, I2 and J).",
                     form=_M),
        "A": Key("float", "Area (a section without a shape).", positive=True, form=_M),
        "I1": Key("float", "Second moment of area about t1 (a section without a shape).",
                  positive=True, form=_M),
        "I2": Key("float", "Second moment of area about t2 (a section without a shape).",
                  positive=True, form=_M),
        "J": Key("float", "Torsion constant, GJ = G J (a section without a shape; with a shape "
                 "it replaces the shape's value).", positive=True, form=_M),
        "shear_factor": Key("factor", "Shear factor k, GA_i = k_i G A: one number for both "
                            "directions or [k1, k2], each in (0, 1] (default with a shape: "
                            "Cowper's (1966) factor at the material's Poisson's ratio).",
                            form=_M),
    },
    "sections.*.shape": {
        "type": Key("choice", "Shape type.", required=True,
                    choices=("rectangle", "circle", "tube")),
        "width": Key("float", "Rectangle: side along t1 (I2 = height width^3/12).",
                     required=True, positive=True, form="rectangle"),
        "height": Key("float", "Rectangle: side along t2 (I1 = width height^3/12).",
                      required=True, positive=True, form="rectangle"),
        "diameter": Key("float", "Circle: diameter.", required=True, positive=True,
                        form="circle"),
        "outer_diameter": Key("float", "Tube: outer diameter.", required=True, positive=True,
                              form="tube"),
        "inner_diameter": Key("float", "Tube: inner diameter, smaller than the outer one "
                              "(0: a solid circle).", required=True, nonnegative=True,
                              form="tube"),
    },
    "points": {"*": Key("vec3", "Named point of the reference configuration.")},
    "beams[]": {
        "name": Key("str", "Unique beam name.", required=True),
        "from": Key("str", "Start point.", required=True),
        "to": Key("str", "End point.", required=True),
        "section": Key("str", "Section name.", required=True),
        "elements": Key("int", "Number of 2-node elements.", required=True, positive=True),
        "t1": Key("vec3", "Direction of section axis t1 in the reference state (projected "
                  "normal to the axis; default: global e3, or e1 for a beam along e3)."),
        "arc_center": Key("vec3", "Centre of the circular arc from `from` to `to` (shorter "
                          "arc); the beam is then initially curved."),
    },
    "joints[]": {
        "type": Key("choice", "Joint type: rigid (all 6 DOFs shared), hinge (shared "
                    "translation, each beam end its own rotation), clamp (fixed in space, no "
                    "rotation), pin (fixed position; a hinge to the ground: each beam end "
                    "rotates freely), revolute (two beam ends, shared translation, relative "
                    "rotation about `axis` only).", default="rigid",
                    choices=("rigid", "hinge", "clamp", "pin", "revolute")),
        "at": Key("str", "Point of the joint.", required=True),
        "axis": Key("vec3", "Revolute joint: the axis of the relative rotation, in the "
                    "reference configuration."),
    },
    "masses[]": {
        "at": Key("str", "Point carrying the mass.", required=True),
        "mass": Key("float", "Concentrated mass.", default=0.0, nonnegative=True),
        "inertia": Key("mat3", "Rotary inertia about the point, reference frame."),
    },
    "loads[]": {
        "at": Key("str", "Point of a point load."),
        "beam": Key("str", "Beam of a distributed load, or the beam end that takes a point "
                    "load (a moment at a hinge; the triad of a follower load)."),
        "force": Key("vec3", "Point force."),
        "moment": Key("vec3", "Point moment."),
        "distributed_force": Key("vec3", "Force per unit reference length along the beam."),
        "distributed_moment": Key("vec3", "Moment per unit reference length along the beam."),
        "frame": Key("choice", "Components: inertial (fixed) or along the current section "
                     "axes t1, t2, t3 (follower).", default="fixed",
                     choices=("fixed", "follower")),
        "history": Key("str", "Name of the load's history (default: 1 for all t; in a static "
                       "analysis the ramp equal to the load factor)."),
    },
    "histories.*": {
        "t": Key("floats", "Increasing times (load factors in a static analysis).",
                 required=True),
        "value": Key("floats", "Values at those times.", required=True),
    },
    "initial": {
        "velocity": Key("vec3", "Uniform initial velocity.", default=(0.0, 0.0, 0.0)),
        "angular_velocity": Key("vec3", "Initial angular velocity about the centre of mass.",
                                default=(0.0, 0.0, 0.0)),
    },
    "orbit": {
        "mu": Key("float", "Gravitational parameter of the central body.", required=True,
                  positive=True),
        "position": Key("vec3", "Z(0), centre-of-mass position.", required=True),
        "velocity": Key("vec3", "dZ/dt(0).", required=True),
        "gravity": Key("choice", "Gravity model.", default="taylor2",
                       choices=("taylor2", "exact")),
        "far_field": Key("choice", "Far-field integrator.", default="rk4",
                         choices=("rk4", "kepler")),
        "reposition": Key("choice", "Repositioning of the floating frame.", default="auto",
                          choices=("auto", "never")),
    },
    "analysis": {
        "type": Key("choice", "Analysis type.", required=True, choices=("static", "dynamic")),
        "frame": Key("choice", "Reference frame (default inertial; floating with [orbit]).",
                     choices=("inertial", "floating")),
        "t_end": Key("float", "Final time (dynamic).", positive=True),
        "dt": Key("float", "Time step (dynamic).", positive=True),
        "integrator": Key("choice", "Time integrator: the seed's Newmark on SO(3) (Box 2), or "
                          "its Lie-group generalized-alpha extension (second order, damps the "
                          "unresolved high frequencies).", default="newmark",
                          choices=("newmark", "generalized-alpha")),
        "beta": Key("float", "Newmark beta.", default=0.25, positive=True),
        "gamma": Key("float", "Newmark gamma.", default=0.5, positive=True),
        "rho_inf": Key("float", "Generalized-alpha: spectral radius at infinite frequency, "
                       "0 (most dissipative) to 1 (no dissipation: Newmark's trapezoidal "
                       "rule).", default=0.9, nonnegative=True),
        "initial_accelerations": Key("choice", "Initial accelerations.",
                                     default="consistent", choices=("consistent", "zero")),
        "tolerance": Key("float", "Newton tolerance relative to the first residual of a step.",
                         default=1.0e-8, positive=True),
        "max_iterations": Key("int", "Newton iterations per step at most.", default=25,
                              positive=True),
        "steps": Key("int", "Load steps (static).", default=10, positive=True),
        "output_every": Key("int", "Write every n-th step (the last is always written).",
                            default=1, positive=True),
    },
    "output": {
        "block_steps": Key("int", "Output steps held in memory at most, then written to the "
                           "results file together (compressed), with the solver checkpoint of "
                           "the last of them.", default=256, positive=True),
        "flush_seconds": Key("float", "Wall time after the last write at which the steps held "
                             "are written anyway (0: every step); a killed run loses at most "
                             "the steps of this long.", default=1.0, nonnegative=True),
    },
}
TOP_LEVEL = {"model", "sections", "points", "beams", "joints", "masses", "loads", "histories",
             "initial", "orbit", "analysis", "output"}


# --------------------------------------------------------------------------- model classes
@dataclass
class Beam:
    name: str
    start: str
    end: str
    section: str
    elements: int
    t1: np.ndarray | None = None
    arc_center: np.ndarray | None = None


@dataclass
class Joint:
    at: str
    type: str = "rigid"
    axis: np.ndarray | None = None


@dataclass
class Mass:
    at: str
    mass: float = 0.0
    inertia: np.ndarray | None = None


@dataclass
class Load:
    at: str | None = None
    beam: str | None = None
    force: np.ndarray | None = None
    moment: np.ndarray | None = None
    distributed_force: np.ndarray | None = None
    distributed_moment: np.ndarray | None = None
    frame: str = "fixed"
    history: str | None = None

    @property
    def distributed(self):
        return self.distributed_force is not None or self.distributed_moment is not None


@dataclass
class History:
    """Piecewise-linear history: value[0] before t[0], value[-1] after t[-1]."""

    t: np.ndarray
    value: np.ndarray

    def __call__(self, t):
        return float(np.interp(t, self.t, self.value))


@dataclass
class Analysis:
    type: str
    frame: str | None = None
    t_end: float | None = None
    dt: float | None = None
    integrator: str = "newmark"
    beta: float = 0.25
    gamma: float = 0.5
    rho_inf: float = 0.9
    initial_accelerations: str = "consistent"
    tolerance: float = 1.0e-8
    max_iterations: int = 25
    steps: int = 10
    output_every: int = 1
    given: frozenset = frozenset()  # keys the file set explicitly (to refuse unused ones)


@dataclass
class Output:
    """When the results writer writes the steps it holds in memory (the `[output]` table)."""

    block_steps: int = 256
    flush_seconds: float = 1.0


@dataclass
class Model:
    """A complete problem. Build it in Python or read it with :func:`load_model`; call
    :meth:`check` (done by the reader) before using it."""

    name: str
    sections: dict
    points: dict
    beams: list
    analysis: Analysis
    description: str = ""
    joints: list = field(default_factory=list)
    masses: list = field(default_factory=list)
    loads: list = field(default_factory=list)
    histories: dict = field(default_factory=dict)
    initial: dict | None = None
    orbit: dict | None = None
    output: Output = field(default_factory=Output)
    source: str | None = None  # the model file's text, stored in results
    file: str | None = None

    def check(self):
        """Cross-references and physical plausibility; raises ModelError."""
        _check_model(self)
        return self


# --------------------------------------------------------------------------- reader
def load_model(path):
    """Read, validate and return the model in a TOML file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")  # a BOM is not an error
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelError(None, f"cannot read the model file ({exc})", file=str(path)) from None
    return loads_model(text, file=str(path))


def loads_model(text, file="<string>"):
    """Validate and return the model in a TOML text."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(None, f"TOML syntax error: {exc}", file=file) from None
    except RecursionError:
        raise ModelError(None, "TOML syntax error: arrays or inline tables nested too deeply",
                         file=file) from None
    except ValueError as exc:  # e.g. an integer of more than 4300 digits
        raise ModelError(None, f"TOML syntax error: {exc}", file=file) from None
    try:
        model = _build(data)
        model.source, model.file = text, file
        return model.check()
    except ModelError as exc:
        exc.file = file
        raise


def _build(data):
    for key in data:
        if key not in TOP_LEVEL:
            raise ModelError(key, f"unknown table or key (expected one of {_names(TOP_LEVEL)})")
    for key in ("model", "analysis"):
        if key not in data:
            raise ModelError(key, f"missing required table [{key}]")
    meta = _table(data, "model", "model")
    sections = {}
    for name, raw in _named_tables(data, "sections").items():
        sections[name] = _section(raw, f"sections.{name}")
    points = {}
    raw_points = data.get("points", {})
    if not isinstance(raw_points, dict):
        raise ModelError("points", "must be a table of name = [x, y, z]")
    for name, value in raw_points.items():
        points[name] = _convert(value, SCHEMA["points"]["*"], f"points.{name}")
    beams = [_as(Beam, v, "beams[]", f"beams[{i}]", {"from": "start", "to": "end"})
             for i, v in _array(data, "beams")]
    joints = [_as(Joint, v, "joints[]", f"joints[{i}]") for i, v in _array(data, "joints")]
    masses = [_as(Mass, v, "masses[]", f"masses[{i}]") for i, v in _array(data, "masses")]
    loads = [_as(Load, v, "loads[]", f"loads[{i}]") for i, v in _array(data, "loads")]
    histories = {name: History(**_table_value(raw, "histories.*", f"histories.{name}"))
                 for name, raw in _named_tables(data, "histories").items()}
    initial = _table(data, "initial", "initial") if "initial" in data else None
    orbit = _table(data, "orbit", "orbit") if "orbit" in data else None
    analysis = Analysis(**_table(data, "analysis", "analysis"),
                        given=frozenset(data["analysis"]))
    output = Output(**_table(data, "output", "output")) if "output" in data else Output()
    return Model(name=meta["name"], description=meta["description"], sections=sections,
                 points=points, beams=beams, joints=joints, masses=masses, loads=loads,
                 histories=histories, initial=initial, orbit=orbit, analysis=analysis,
                 output=output)


def _names(keys):
    return ", ".join(sorted(keys))


def _table(data, name, schema):
    raw = data[name]
    if not isinstance(raw, dict):
        raise ModelError(name, "must be a table")
    return _table_value(raw, schema, name)


def _named_tables(data, name):
    raw = data.get(name, {})
    if not isinstance(raw, dict):
        raise ModelError(name, f"must be a table of named tables ([{name}.NAME])")
    for key, value in raw.items():
        if not isinstance(value, dict):
            raise ModelError(f"{name}.{key}", f"must be a table ([{name}.{key}])")
    return raw


def _array(data, name):
    raw = data.get(name, [])
    if not isinstance(raw, list) or not all(isinstance(v, dict) for v in raw):
        raise ModelError(name, f"must be an array of tables ([[{name}]])")
    if len(raw) > MAX_LIST:
        raise ModelError(name, f"more than {MAX_LIST} entries")
    return [(i + 1, v) for i, v in enumerate(raw)]


def _as(cls, raw, schema, where, rename=None):
    values = _table_value(raw, schema, where)
    rename = rename or {}
    return cls(**{rename.get(k, k): v for k, v in values.items()})


def _unknown_keys(raw, spec, where):
    for key in raw:
        if key not in spec:
            raise ModelError(f"{where}.{key}",
                             f"unknown key (accepted here: {_names(spec)})")


def _table_value(raw, schema, where, form=None):
    """Type-check one table against SCHEMA[schema]; return {key: converted value}. With
    ``form``, the keys of the other forms are refused (and left out)."""
    spec = SCHEMA[schema]
    _unknown_keys(raw, spec, where)
    for key in raw:
        if spec[key].form not in ("", form):
            mine = [k for k, v in spec.items() if v.form in ("", form)]
            raise ModelError(f"{where}.{key}", f"is not a key of a {form} (accepted here: "
                                               f"{_names(mine)})")
    out = {}
    for key, k in spec.items():
        if k.form not in ("", form):
            continue
        if key in raw:
            out[key] = _convert(raw[key], k, f"{where}.{key}")
        elif k.required:
            raise ModelError(f"{where}.{key}", "missing required key")
        else:
            out[key] = np.array(k.default, dtype=float) if k.type == "vec3" and k.default \
                is not None else k.default
    return out


def _section(raw, where):
    """A section by its stiffnesses, or by material and shape (section.py); the two forms do
    not mix."""
    spec = SCHEMA["sections.*"]
    _unknown_keys(raw, spec, where)
    first = {}  # form -> its first key in the file
    for key in raw:
        first.setdefault(spec[key].form, key)
    if len(first) > 1:
        later, earlier = sorted(first.values(), key=list(raw).index)[::-1]
        raise ModelError(f"{where}.{later}", f"cannot be given with {earlier}: a section is "
                         "given either by its stiffnesses (EA, GA1, GA2, EI1, EI2, GJ, rhoA, "
                         "rhoJ1..3) or by material and shape (E, G or nu, rho, shape or A, I1, "
                         "I2, J, shear_factor)")
    if _M not in first:  # also an empty table: its stiffnesses are missing
        return Section(**_table_value(raw, "sections.*", where, form=_S))
    v = _table_value(raw, "sections.*", where, form=_M)
    E, G, nu = v["E"], v["G"], v["nu"]
    if G is None and nu is None:
        raise ModelError(f"{where}.G", "missing: give the shear modulus G or Poisson's ratio nu")
    if G is not None and nu is not None:
        raise ModelError(f"{where}.nu", "cannot be given with G: give G or nu, not both "
                                        "(G = E/(2(1 + nu)))")
    if nu is not None and not -1.0 < nu <= 0.5:
        raise ModelError(f"{where}.nu", f"must be a Poisson's ratio, -1 < nu <= 0.5, got {nu}")
    if v["shape"] is not None:
        for key in ("A", "I1", "I2"):
            if v[key] is not None:
                raise ModelError(f"{where}.{key}", "cannot be given with shape: the shape "
                                 "gives A, I1 and I2 (give shape, or A, I1, I2 and J; with a "
                                 "shape, J alone may replace its torsion constant)")
        geometry = _shape(v["shape"], f"{where}.shape")
        if v["J"] is not None:
            geometry = geometry.replace(J=v["J"])
    else:
        if all(v[key] is None for key in ("A", "I1", "I2", "J")):
            raise ModelError(f"{where}.shape", "missing: give the shape (rectangle, circle or "
                                               "tube), or A, I1, I2 and J")
        for key in ("A", "I1", "I2", "J"):
            if v[key] is None:
                raise ModelError(f"{where}.{key}", "missing: a section without a shape needs "
                                                   "A, I1, I2 and J")
        geometry = Geometry(A=v["A"], I1=v["I1"], I2=v["I2"], J=v["J"])
    k = v["shear_factor"]
    if k is None:
        if geometry.shape is None:
            raise ModelError(f"{where}.shear_factor", "missing: a section without a shape "
                             "needs its shear factor (one number, or [k1, k2])")
        nu_eff = poisson(E, G) if nu is None else nu
        if not -1.0 < nu_eff <= 0.5:
            raise ModelError(f"{where}.shear_factor", "missing: the default (Cowper's, for an "
                             "isotropic material) needs a Poisson's ratio E/(2G) - 1 in "
                             f"(-1, 0.5], here {nu_eff:.6g}; give shear_factor")
    section = Section.from_material(E, v["rho"], geometry, G=G, nu=nu, shear_factor=k)
    for name in ("EA", "GA1", "GA2", "EI1", "EI2", "GJ", "rhoA", "rhoJ1", "rhoJ2", "rhoJ3"):
        value = getattr(section, name)
        if not (math.isfinite(value) and 0.0 < value <= MAX_MAGNITUDE):
            raise ModelError(where, f"the derived {name} = {value:.6g} is not a positive number "
                             f"up to {MAX_MAGNITUDE:g} (check the units of the material and "
                             "the shape)")
    return section


def _shape(raw, where):
    spec = SCHEMA["sections.*.shape"]
    _unknown_keys(raw, spec, where)
    if "type" not in raw:
        raise ModelError(f"{where}.type", "missing required key (rectangle, circle or tube)")
    kind = _convert(raw["type"], spec["type"], f"{where}.type")
    v = _table_value(raw, "sections.*.shape", where, form=kind)
    if kind == "tube" and v["inner_diameter"] >= v["outer_diameter"]:
        raise ModelError(f"{where}.inner_diameter", "must be smaller than outer_diameter = "
                                                    f"{v['outer_diameter']:g}")
    return SHAPES[kind](**{key: value for key, value in v.items() if key != "type"})


def _is_number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _convert(value, k, key):
    t = k.type
    if t == "str":
        if not isinstance(value, str):
            raise ModelError(key, f"must be a string, got {_tname(value)}")
        return value
    if t == "choice":
        if not isinstance(value, str) or value not in k.choices:
            raise ModelError(key, f"must be one of {', '.join(repr(c) for c in k.choices)}, "
                                  f"got {value!r}")
        return value
    if t == "int":
        if not isinstance(value, int) or isinstance(value, bool):
            raise ModelError(key, f"must be an integer, got {_tname(value)}")
        if k.positive and value <= 0:
            raise ModelError(key, f"must be positive, got {value}")
        return value
    if t == "float":
        if not _is_number(value):
            raise ModelError(key, f"must be a number, got {_tname(value)}")
        if isinstance(value, float) and not math.isfinite(value):
            raise ModelError(key, f"must be finite, got {value}")
        if abs(value) > MAX_MAGNITUDE:  # exact also for integers too large for a float
            raise ModelError(key, f"must not exceed {MAX_MAGNITUDE:g} in magnitude")
        value = float(value)
        if k.positive and value <= 0:
            raise ModelError(key, f"must be positive, got {value}")
        if k.nonnegative and value < 0:
            raise ModelError(key, f"must be non-negative, got {value}")
        return value
    if t == "factor":  # a shear factor: one for both directions, or [k1, k2]
        what = "a number or a list of 2 numbers [k1, k2]"
        if isinstance(value, list):
            pair = _numbers(value, key, (2,), what)
        elif _is_number(value):
            pair = _numbers([value, value], key, (2,), what)
        else:
            raise ModelError(key, f"must be {what}, got {_tname(value)}")
        if not np.all((pair > 0) & (pair <= 1)):
            got = f"{pair[0]:g}" if not isinstance(value, list) else \
                ", ".join(f"{x:g}" for x in pair)
            raise ModelError(key, f"must be in (0, 1], got {got} (k = 5/6 for a rectangle; "
                             "its inverse 6/5 is the form factor of other conventions)")
        return pair
    if t == "table":
        if not isinstance(value, dict):
            raise ModelError(key, f"must be an inline table {{type = ...}}, got {_tname(value)}")
        return value
    if t == "vec3":
        return _numbers(value, key, (3,), "a list of 3 numbers")
    if t == "mat3":
        return _numbers(value, key, (3, 3), "a 3x3 array of numbers [[..], [..], [..]]")
    if t == "floats":
        if isinstance(value, list) and len(value) > MAX_LIST:
            raise ModelError(key, f"more than {MAX_LIST} entries")
        return _numbers(value, key, None, "a non-empty list of numbers")
    raise AssertionError(t)


def _numbers(value, key, shape, what):
    depth = 1 if shape is None else len(shape)  # lists nested at most this deep

    def flat(v, level):
        if isinstance(v, list):
            if level >= depth:
                raise ModelError(key, f"must be {what}, got lists nested too deeply")
            return [x for e in v for x in flat(e, level + 1)]
        if not _is_number(v):
            raise ModelError(key, f"must be {what}, got an element that is {_tname(v)}")
        if isinstance(v, float) and not math.isfinite(v):
            raise ModelError(key, f"must be {what} with finite entries")
        if abs(v) > MAX_MAGNITUDE:
            raise ModelError(key, f"must be {what} not exceeding {MAX_MAGNITUDE:g} in "
                                  "magnitude")
        return [v]

    if not isinstance(value, list) or not value:
        raise ModelError(key, f"must be {what}, got {_tname(value)}")
    arr_list = flat(value, 0)
    try:
        arr = np.array(value, dtype=float)
    except ValueError:
        raise ModelError(key, f"must be {what} (ragged array)") from None
    if (shape is None and arr.ndim != 1) or (shape is not None and arr.shape != shape):
        raise ModelError(key, f"must be {what}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or len(arr_list) != arr.size:
        raise ModelError(key, f"must be {what} with finite entries")
    return arr


def _tname(v):
    return {str: "a string", bool: "a boolean", int: "an integer", float: "a number",
            list: "a list", dict: "a table"}.get(type(v), type(v).__name__)


# --------------------------------------------------------------------------- checks
DYNAMIC_ONLY = {"t_end", "dt", "integrator", "beta", "gamma", "rho_inf",
                "initial_accelerations"}
GEOMETRY_TOL = 1.0e-9  # relative: coincident points, zero length, collinear centres


def _check_name(name, key):
    """Beam and point names are group names of the results file (/beams/NAME, /points/NAME)."""
    if name in ("", ".", "..") or "/" in name or "\0" in name:
        raise ModelError(key, f"{name!r} cannot name a group of the results file: a name must "
                              "be non-empty, not '.' or '..', without '/' or NUL")


def _check_model(m):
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
        if not 0 < b.elements <= MAX_ELEMENTS:
            raise ModelError(f"{where}.elements", f"must be between 1 and {MAX_ELEMENTS}")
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
    total = sum(b.elements for b in m.beams)
    if total > MAX_ELEMENTS:
        raise ModelError("beams", f"{total} elements in all, more than {MAX_ELEMENTS}")
    for name in m.points:
        if name not in used:
            raise ModelError(f"points.{name}", "no beam starts or ends at this point")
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
        if ms.at not in m.points:
            raise ModelError(f"masses[{i}].at", f"no point named {ms.at!r} in [points]")
        if ms.inertia is not None:
            sym = 0.5 * (ms.inertia + ms.inertia.T)
            if not np.allclose(ms.inertia, sym, rtol=1e-12, atol=1e-12 * np.abs(sym).max()) \
                    or np.linalg.eigvalsh(sym).min() < 0:
                raise ModelError(f"masses[{i}].inertia",
                                 "must be symmetric positive semi-definite")
        if ms.mass == 0 and (ms.inertia is None or not np.any(ms.inertia)):
            raise ModelError(f"masses[{i}].mass", "must be positive (or give an inertia)")
    for name, h in m.histories.items():
        if h.t.shape != h.value.shape:
            raise ModelError(f"histories.{name}.value",
                             f"has {h.value.size} entries but t has {h.t.size}")
        if np.any(np.diff(h.t) <= 0):
            raise ModelError(f"histories.{name}.t", "times must be strictly increasing")
    for i, ld in enumerate(m.loads, 1):
        _check_load(m, ld, f"loads[{i}]")
    _check_analysis(m)


def _check_load(m, ld, where):
    point = ld.force is not None or ld.moment is not None
    if point == ld.distributed:
        raise ModelError(where, "give either force/moment (a point load at `at`) or "
                                "distributed_force/distributed_moment (along `beam`)")
    if ld.history is not None and ld.history not in m.histories:
        raise ModelError(f"{where}.history", f"no history named {ld.history!r} in [histories]")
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
    if ld.at not in m.points:
        raise ModelError(f"{where}.at", f"no point named {ld.at!r} in [points]")
    if ld.beam is not None and ld.at not in (beams[ld.beam].start, beams[ld.beam].end):
        raise ModelError(f"{where}.beam", f"beam {ld.beam!r} does not end at point {ld.at!r}")
    if ld.beam is None and ld.moment is not None and np.any(ld.moment) and \
            any(j.at == ld.at and j.type in ("hinge", "pin", "revolute") for j in m.joints) and \
            sum((b.start == ld.at) + (b.end == ld.at) for b in m.beams) > 1:
        raise ModelError(f"{where}.beam", f"point {ld.at!r} is a hinge or pin: name the beam "
                                          "whose end takes the moment")


def _check_analysis(m):
    a = m.analysis
    if a.max_iterations > MAX_ITERATIONS:
        raise ModelError("analysis.max_iterations", f"must not exceed {MAX_ITERATIONS}")
    if m.orbit is not None:
        _check_orbit(m, a)
    if a.frame is None:
        a.frame = "floating" if m.orbit is not None else "inertial"
    supports = [j for j in m.joints if j.type in ("clamp", "pin")]
    if a.type == "static":
        _check_static(m, a, supports)
    else:
        _check_dynamic(m, a, supports)


def _check_orbit(m, a):
    o = m.orbit
    if a.type == "static":
        raise ModelError("orbit", "an orbit needs a dynamic analysis")
    if a.frame == "inertial":
        raise ModelError("analysis.frame", "with [orbit] the analysis is always in the floating "
                                           "frame")
    if np.linalg.norm(o["position"]) == 0:
        raise ModelError("orbit.position", "the centre of mass cannot be at the central body")
    if m.initial is not None and "velocity" in m.initial and np.any(m.initial["velocity"]):
        raise ModelError("initial.velocity", "with [orbit] the velocity of the centre of mass "
                                             "is orbit.velocity")
    if o["far_field"] == "kepler" and m.loads:
        raise ModelError("orbit.far_field", "'kepler' is the exact two-body orbit: it allows no "
                         "applied load (use 'rk4')")


def _check_static(m, a, supports):
    if m.initial is not None:
        raise ModelError("initial", "initial motion is not used by a static analysis")
    if a.frame == "floating":
        raise ModelError("analysis.frame", "a static analysis is solved in the inertial frame")
    if a.steps > MAX_STEPS:
        raise ModelError("analysis.steps", f"must not exceed {MAX_STEPS}")
    for key in sorted(a.given & DYNAMIC_ONLY):
        raise ModelError(f"analysis.{key}", "is a key of a dynamic analysis; a static analysis "
                                            "does not use it")
    if not supports:
        raise ModelError("joints", "a static analysis needs supports: add a joint of type "
                                   "'clamp' or 'pin' (a free structure has no static solution)")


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
    if a.dt > a.t_end:
        raise ModelError("analysis.dt", f"must not exceed t_end = {a.t_end:g}")
    if a.t_end / a.dt > MAX_STEPS:
        raise ModelError("analysis.dt", f"t_end / dt exceeds {MAX_STEPS} steps")
    if a.frame == "floating" and supports:
        raise ModelError(f"joints[{m.joints.index(supports[0]) + 1}].type",
                         f"a {supports[0].type} is fixed in inertial space: not allowed with "
                         "the floating frame")
    for b in m.beams:
        sec = m.sections[b.section]
        for key, value in zip(("rhoJ1", "rhoJ2", "rhoJ3"), sec.J):
            if value <= 0:
                raise ModelError(f"sections.{b.section}.{key}", "must be positive in a dynamic "
                                 "analysis (rotary inertia makes the rotational mass regular)")
