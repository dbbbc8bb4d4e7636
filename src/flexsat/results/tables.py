"""A results file as an xarray Dataset and as pandas tables (docs/results.md, Reading results
in Python): every time series of the file with its dimensions, coordinates and SI units, so
that a study needs no hand-written reshaping. xarray and pandas are optional (the `xarray`
extra) and imported only here, on use."""

import tomllib

import h5py
import numpy as np

from .hdf5 import DamagedResults
from .settings import GROUP, read_settings

# the labels of a dataset's last axis, by its length (strains and stresses: by their key)
COMPONENT = ("component", ("x", "y", "z"))
QUATERNION = ("quaternion", ("x", "y", "z", "w"))
STRAIN = ("strain_component", ("Gamma1", "Gamma2", "Gamma3", "K1", "K2", "K3"))
STRESS = ("stress_component", ("N1", "N2", "N3", "M1", "M2", "M3"))
LABELS = {"component": COMPONENT[1], "quaternion": QUATERNION[1],
          "strain_component": STRAIN[1], "stress_component": STRESS[1]}
# SI units and meaning of each series, by its key (the last part of its path)
UNITS = {
    "position": ("m", "position, inertial"),
    "relative_position": ("m", "position relative to the floating frame's origin"),
    "velocity": ("m/s", "velocity, inertial"),
    "rotation": ("1", "rotation from the reference, quaternion x, y, z, w"),
    "angular_velocity": ("rad/s", "angular velocity, spatial components"),
    "strain": ("1, 1, 1, 1/m, 1/m, 1/m", "material strains (Gamma - Gamma0, K - K0)"),
    "stress": ("N, N, N, N m, N m, N m", "material stress resultants (N, M)"),
    "length": ("m", "current length of the spring"),
    "force": ("N", "force"),
    "moment": ("N m", "moment"),
    "angle": ("rad", "prescribed rotation angle about the driver's axis"),
    "speed": ("rad/s", "spin rate relative to the carrier"),
    "momentum": ("N m s", "absolute axial angular momentum of the rotor"),
    "kinetic": ("J", "kinetic energy"),
    "strain_energy": ("J", "elastic energy of the beams and springs"),
    "potential": ("J", "potential energy of the loads"),
    "linear": ("N s", "linear momentum, inertial"),
    "angular": ("N m s", "angular momentum about the origin, inertial"),
    "iterations": ("1", "Newton iterations of the step"),
    "residual": ("N, N m (mixed)", "norm of the converged Newton residual"),
}


def read_steps(ds, steps):
    """The values of dataset `ds`, a time series' first `steps` (those /time claims); a
    damaged chunk is DamagedResults."""
    try:
        if ds.maxshape and ds.maxshape[0] is None and steps is not None:
            return ds[:steps]
        return ds[()]
    except (OSError, RuntimeError) as exc:
        raise DamagedResults(f"{ds.name} cannot be read: the file is damaged ({exc}); "
                             "flexsat recover keeps its readable steps") from None


def _missing(exc):
    """ImportError naming the extra that provides xarray and pandas."""
    return ImportError(f"Results.to_xarray and to_dataframe need xarray and pandas ({exc}); "
                       "install them with: pip install 'flexsat[xarray]'")


def _units(path, sensors):
    """(units, description) of the series at `path`; a sensor's by its model quantity."""
    parts = path.split("/")
    if parts[0] == "sensors":
        return UNITS.get(sensors.get(parts[1], ""), ("", "sensor reading"))
    if parts[0] == "inputs":
        return ("", "program input over the step ending at each time (model's units)")
    if path == "energy/strain":
        return UNITS["strain_energy"]
    if parts[0] == "wheels" and parts[-1] == "momentum":
        return UNITS["momentum"]
    if parts[0] == "drivers" and parts[-1] == "force":
        return ("N", "force the driver exerts on the structure at its point")
    return UNITS.get(parts[-1], ("", ""))


def _series_paths(file):
    """The paths of the file's time series (datasets growing along time), /checkpoint and
    /modes left out, in the file's order."""
    paths = []

    def visit(name, obj):
        if name.split("/")[0] in ("checkpoint", "modes", "time"):
            return
        if isinstance(obj, h5py.Dataset) and obj.maxshape[:1] == (None,):
            paths.append(name)

    file.visititems(visit)
    return paths


def _dims(path, shape):
    """The dimension names of the series at `path` of shape (nt, ...) (docs/results.md)."""
    parts = path.split("/")
    dims = ["time"]
    if parts[0] == "beams":
        key = parts[-1]
        dims.append(f"element_{parts[1]}" if key in ("strain", "stress") else
                    f"node_{parts[1]}")
        last = {"strain": STRAIN, "stress": STRESS, "rotation": QUATERNION}.get(key, COMPONENT)
        return dims + [last[0]]
    for k, n in enumerate(shape[1:], 1):
        label = {3: COMPONENT, 4: QUATERNION}.get(n) if k == len(shape) - 1 else None
        dims.append(label[0] if label else f"{path}_dim{k}")
    return dims


def _model_text(attrs):
    """The model text of the `model` attribute parsed as TOML; {} for a Python model's file."""
    try:
        return tomllib.loads(attrs.get("model", "") or "")
    except tomllib.TOMLDecodeError:
        return {}


def _settings(file, attrs, text):
    """The Dataset's attributes: the file's root attributes, the model's name and description
    and its resolved [analysis] settings (defaults filled in) as `model.KEY` and
    `analysis.KEY`, from the file's /settings (an older file: its model text read again)."""
    out = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in attrs.items()}
    try:
        tree = read_settings(file)
    except (OSError, RuntimeError, ValueError, KeyError):
        tree = {}
    top, analysis = tree.get(GROUP, {}), tree.get(f"{GROUP}/analysis")
    model = {k: top[k] for k in ("name", "description") if k in top} or text.get("model", {})
    out |= {f"model.{k}": v for k, v in model.items() if isinstance(v, (str, int, float))}
    if analysis is None:
        try:
            from ..model import loads_model
            analysis = vars(loads_model(attrs.get("model", "")).analysis)
        except Exception:  # a model the reader of today refuses: the settings as written
            analysis = text.get("analysis", {})
    for key, value in analysis.items():
        if key == "given":
            continue
        if isinstance(value, (np.ndarray, np.generic)):
            value = value.tolist()
        if isinstance(value, (str, int, float, list)) and not isinstance(value, bool):
            out[f"analysis.{key}"] = value
    return out


def _beam_coords(file, name):
    """The coordinates of beam `name`'s nodes and elements: its reference positions, the
    reference arc length s along its node chain, and s at the element midpoints."""
    X = file[f"beams/{name}/reference"][()]
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(X, axis=0), axis=1))])
    node, element = f"node_{name}", f"element_{name}"
    return {node: (node, np.arange(len(X))), element: (element, np.arange(len(X) - 1)),
            f"beams/{name}/reference": ((node, "component"), X,
                                        {"units": "m", "description": "reference position"}),
            f"s_{name}": (node, s, {"units": "m", "description": "reference arc length (chord "
                                    "sum of the reference nodes) from the beam's start"}),
            f"s_element_{name}": (element, 0.5 * (s[1:] + s[:-1]),
                                  {"units": "m", "description": "reference arc length of the "
                                   "element midpoints"})}


def to_xarray(results):
    """An xarray.Dataset of every time series of `results` (a Results), named by its path in
    the file (docs/results.md), with dims time, node_BEAM, element_BEAM, component, quaternion,
    strain_component, stress_component, SI units and the model's settings as attributes."""
    try:
        import xarray as xr
    except ImportError as exc:
        raise _missing(exc) from None
    file, nt = results.file, len(results.time)
    text = _model_text(results.attrs)
    sensors = {s.get("name"): s.get("quantity", "") for s in text.get("sensors", [])}
    dynamic = results.attrs.get("analysis") == "dynamic"
    coords = {"time": ("time", results.time, {
        "units": "s" if dynamic else "1",
        "description": "time" if dynamic else "load factor (a static or modal analysis)"})}
    for name in results.beams:
        coords |= _beam_coords(file, name)
    labels = {}
    variables = {}
    for path in _series_paths(file):
        values = read_steps(file[path], nt)
        dims = _dims(path, values.shape)
        units, description = _units(path, sensors)
        variables[path] = (dims, values, {"units": units, "description": description})
        labels |= {d: LABELS[d] for d in dims if d in LABELS}
    coords |= {d: (d, list(v)) for d, v in labels.items()}
    return xr.Dataset(variables, coords=coords, attrs=_settings(file, results.attrs, text))


def to_dataframe(results, variables=None):
    """A pandas DataFrame of the named series of `results` (paths as in to_xarray: a str or a
    list): one row per time (and node or element for a beam's series), one column per series
    and component (NAME.x, ...). None: every series without a node or element dimension."""
    try:
        import pandas as pd
    except ImportError as exc:
        raise _missing(exc) from None
    ds = to_xarray(results)
    if variables is None:
        variables = [k for k, v in ds.data_vars.items()
                     if not any(d.startswith(("node_", "element_")) for d in v.dims)]
    elif isinstance(variables, str):
        variables = [variables]
    unknown = [v for v in variables if v not in ds.data_vars]
    if unknown:
        raise KeyError(f"no series {', '.join(map(repr, unknown))} in the results (it has "
                       f"{', '.join(ds.data_vars)})")
    rows = {tuple(d for d in ds[v].dims if d not in LABELS) for v in variables}
    if len(rows) > 1:
        raise ValueError("to_dataframe: the series do not share their rows (dims "
                         f"{' vs '.join(map(str, sorted(rows)))}); ask for the series of one "
                         "beam, or series of time only, at a time")
    (row_dims,) = rows
    columns = {}
    for name in variables:
        da = ds[name]
        comp = [d for d in da.dims if d in LABELS]
        if not comp:
            columns[name] = da.transpose(*row_dims).values.reshape(-1)
            continue
        for label in da[comp[0]].values:
            part = da.sel({comp[0]: label}).transpose(*row_dims)
            columns[f"{name}.{label}"] = part.values.reshape(-1)
    index = pd.MultiIndex.from_product([ds[d].values for d in row_dims], names=row_dims) \
        if len(row_dims) > 1 else pd.Index(ds["time"].values, name="time")
    return pd.DataFrame(columns, index=index)
