"""TOML → Model: type-check every table against SCHEMA; every error a ModelError naming the
file, the key and what is wrong."""

import io
import math
import os
import stat
import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..errors import ModelError
from ..section import SHAPES, Geometry, Section, poisson
from .schema import _M, _S, MAX_FILE_BYTES, MAX_MAGNITUDE, SCHEMA, TOP_LEVEL
from .types import (Analysis, Beam, Body, Driver, History, Joint, Load, Mass, Model, Output,
                    Sensor, Spring, Wheel)
from .values import convert


def load_model(path):
    """Read, validate and return the model in a TOML file: a regular file of at most
    MAX_FILE_BYTES (not a FIFO that blocks, nor a device that never ends)."""
    path = Path(path)
    try:
        # non-blocking: opening a FIFO does not wait for a writer (it is then refused)
        with os.fdopen(os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0)), "rb") as f:
            if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
                raise ModelError(None, "cannot read the model file: not a regular file (a "
                                 "directory, a FIFO or a device)", file=str(path))
            data = f.read(MAX_FILE_BYTES + 1)
        if len(data) > MAX_FILE_BYTES:
            raise ModelError(None, f"cannot read the model file: larger than "
                             f"{MAX_FILE_BYTES // 2**20} MiB", file=str(path))
        # as Path.read_text: universal newlines; a BOM is not an error
        text = io.TextIOWrapper(io.BytesIO(data), encoding="utf-8-sig").read()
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
        points[name] = convert(value, SCHEMA["points"]["*"], f"points.{name}")
    beams = [_as(Beam, v, "beams[]", f"beams[{i}]", {"from": "start", "to": "end"})
             for i, v in _array(data, "beams")]
    joints = [_as(Joint, v, "joints[]", f"joints[{i}]") for i, v in _array(data, "joints")]
    masses = [_as(Mass, v, "masses[]", f"masses[{i}]") for i, v in _array(data, "masses")]
    bodies = [_as(Body, v, "bodies[]", f"bodies[{i}]") for i, v in _array(data, "bodies")]
    loads = [_as(Load, v, "loads[]", f"loads[{i}]") for i, v in _array(data, "loads")]
    sensors = [_as(Sensor, v, "sensors[]", f"sensors[{i}]") for i, v in _array(data, "sensors")]
    springs = [_as(Spring, v, "springs[]", f"springs[{i}]") for i, v in _array(data, "springs")]
    drivers = [_as(Driver, v, "drivers[]", f"drivers[{i}]") for i, v in _array(data, "drivers")]
    wheels = [_as(Wheel, v, "wheels[]", f"wheels[{i}]") for i, v in _array(data, "wheels")]
    histories = {name: _history(raw, f"histories.{name}")
                 for name, raw in _named_tables(data, "histories").items()}
    initial = _table(data, "initial", "initial") if "initial" in data else None
    orbit = _table(data, "orbit", "orbit") if "orbit" in data else None
    gravity = _table(data, "gravity", "gravity") if "gravity" in data else None
    analysis = Analysis(**_table(data, "analysis", "analysis"),
                        given=frozenset(data["analysis"]))
    output = Output(**_table(data, "output", "output")) if "output" in data else Output()
    return Model(name=meta["name"], description=meta["description"], sections=sections,
                 points=points, beams=beams, joints=joints, masses=masses, bodies=bodies,
                 loads=loads, histories=histories, sensors=sensors, springs=springs,
                 drivers=drivers, wheels=wheels, initial=initial, orbit=orbit, gravity=gravity,
                 analysis=analysis, output=output)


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
            out[key] = convert(raw[key], k, f"{where}.{key}")
        elif k.required:
            raise ModelError(f"{where}.{key}", "missing required key")
        else:
            out[key] = np.array(k.default, dtype=float) if k.type == "vec3" and k.default \
                is not None else k.default
    return out


def _history(raw, where):
    """A history by its table (t, value) or by a formula of t; the two forms do not mix."""
    _unknown_keys(raw, SCHEMA["histories.*"], where)
    if "expression" in raw:
        for key in ("t", "value", "interpolation"):
            if key in raw:
                raise ModelError(f"{where}.{key}", "cannot be given with expression: a "
                                 "history is a table (t, value) or a formula of t")
        return History(**_table_value(raw, "histories.*", where, form="expression"))
    return History(**_table_value(raw, "histories.*", where, form="table"))


def _section(raw, where):
    """A section by its stiffnesses, or by material and shape (section.py); the two forms do
    not mix."""
    spec = SCHEMA["sections.*"]
    _unknown_keys(raw, spec, where)
    first = {}  # form -> its first key in the file
    for key in raw:
        if spec[key].form:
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
    section = replace(Section.from_material(E, v["rho"], geometry, G=G, nu=nu, shear_factor=k),
                      damping=v["damping"])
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
    kind = convert(raw["type"], spec["type"], f"{where}.type")
    v = _table_value(raw, "sections.*.shape", where, form=kind)
    if kind == "tube" and v["inner_diameter"] >= v["outer_diameter"]:
        raise ModelError(f"{where}.inner_diameter", "must be smaller than outer_diameter = "
                                                    f"{v['outer_diameter']:g}")
    return SHAPES[kind](**{key: value for key, value in v.items() if key != "type"})
