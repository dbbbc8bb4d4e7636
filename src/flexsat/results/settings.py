"""The resolved settings of a run in its results file, ``/settings`` (docs/results.md): the
analysis after the defaults, the mass properties of the reference structure and the orbit, as
attributes, so that post-processing reads them instead of parsing the model text again."""

from dataclasses import fields

import h5py
import numpy as np

from ..properties import mass_properties
from .hdf5 import get_attrs, set_attrs

GROUP = "settings"
ORBIT_KEYS = ("mu", "position", "velocity", "gravity", "far_field", "reposition", "J2",
              "body_radius")


def settings(model, mesh):
    """{group path: {attribute: value}} of the run: ``settings`` (model name and description,
    mass, centre of mass and inertia about it in the reference, global axes),
    ``settings/analysis`` (every [analysis] value after the defaults; unset ones left out) and,
    with an [orbit], ``settings/orbit``."""
    mass = mass_properties(mesh)
    a = model.analysis
    analysis = {f.name: getattr(a, f.name) for f in fields(a) if f.name != "given"}
    tree = {GROUP: {"name": model.name, "description": model.description or "",
                    "mass": mass.mass, "centre_of_mass": mass.centre, "inertia": mass.inertia},
            f"{GROUP}/analysis": {k: v for k, v in analysis.items() if v is not None}}
    if model.orbit is not None:
        tree[f"{GROUP}/orbit"] = {k: model.orbit[k] for k in ORBIT_KEYS
                                  if model.orbit.get(k) is not None}
    return tree


def write_settings(f, tree):
    """The groups of `tree` (:func:`settings`) with their attributes (text as fixed-length
    UTF-8, as the root's)."""
    for path, attrs in tree.items():
        set_attrs(f.require_group(path), attrs)


def read_settings(f):
    """The `tree` of an open file's ``/settings`` ({} for a file of an earlier version, without
    them). Raises OSError, RuntimeError or ValueError where they are damaged."""
    if GROUP not in f or not isinstance(f[GROUP], h5py.Group):
        return {}
    tree = {GROUP: get_attrs(f[GROUP])}
    for name, obj in f[GROUP].items():
        if isinstance(obj, h5py.Group):
            tree[f"{GROUP}/{name}"] = get_attrs(obj)
    return tree


def setting(f, group, key):
    """One value of ``/settings`` (group "" for the top one), or None where the file holds
    none or cannot read it (then the caller falls back to the model text)."""
    try:
        attrs = read_settings(f).get(f"{GROUP}/{group}".rstrip("/"), {})
    except (OSError, RuntimeError, ValueError, KeyError):
        return None
    value = attrs.get(key)
    return value.item() if isinstance(value, np.generic) else value
