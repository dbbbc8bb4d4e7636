"""Results file, HDF5 format version 1 (docs/results.md): writer and reader.

The writer appends each output step to resizable datasets and flushes the file, so that every
complete step can be read while the run goes on. ``/`` carries ``status`` = running, complete or
failed and a ``message``. Additions to the v1 layout: ``/beams/NAME/strain`` (ne, 6) holds the
material strains (Γ − Γ0, K − K0) and ``/beams/NAME/stress`` (ne, 6) the material resultants
(N, M) of the beam's elements, ``/analysis`` attribute = "static" | "dynamic", and at the end
``/repositionings``, the number of re-centrings of the floating frame.
"""

import os
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import h5py
import numpy as np

FORMAT = "flexsat-results"
FORMAT_VERSION = 1


def software_version():
    try:
        return version("flexsat")
    except PackageNotFoundError:
        return "unknown"


class ResultsWriter:
    """Append-only, crash-consistent writer; one :meth:`append` per output step.

    The file is written in HDF5's single-writer/multiple-reader (SWMR) mode once the first step
    has created every dataset: each step is appended to every dataset, `/time` last, and flushed,
    so a reader (or a file left by a killed run) sees every step that `/time` claims. Each step
    also appends the full solver state under `/checkpoint`, from which `--resume` continues.
    Root attributes (status, message) are written when the file is not in SWMR mode: at the
    start and after the run, so a killed run leaves status "running"."""

    def __init__(self, path, model, mesh, resume=False):
        self.path = path
        self.datasets = {}  # open handles of the time series, by path
        if resume:
            self.file = _reopen(path, model)
            self.count = len(self.file["time"])
            self.file.attrs["status"] = "running"
            self.file.attrs["message"] = ""
            self.file.flush()
            self.file.swmr_mode = True
            return
        self.file = h5py.File(path, "w", libver="latest")
        attrs = self.file.attrs
        attrs["format"] = FORMAT
        attrs["format_version"] = FORMAT_VERSION
        attrs["model"] = model.source or ""
        attrs["software_version"] = software_version()
        attrs["status"] = "running"
        attrs["message"] = ""
        attrs["quaternion_order"] = "xyzw"
        attrs["analysis"] = model.analysis.type
        for name, nodes in mesh.beams.items():
            self.file[f"beams/{name}/reference"] = mesh.X[nodes.slot_t]
        self.count = 0
        self.file.flush()

    def checkpoint(self):
        """The solver state saved with the last complete step."""
        group = self.file["checkpoint"]
        state = {}
        group.visititems(lambda name, obj: state.__setitem__(name, obj[self.count - 1])
                         if isinstance(obj, h5py.Dataset) else None)
        return state, float(self.file["time"][self.count - 1])

    def append(self, record, state=None):
        """Add one step: {dataset path: value of that step}, and the solver state."""
        items = dict(record)
        items.update({f"checkpoint/{k}": v for k, v in (state or {}).items()})
        time = items.pop("time")
        for key, value in list(items.items()) + [("time", time)]:
            value = np.asarray(value)
            ds = self.datasets.get(key)
            if ds is None:
                if key in self.file:
                    ds = self.file[key]
                else:
                    chunk = (max(1, min(64, 2**16 // max(1, value.size))),) + value.shape
                    ds = self.file.create_dataset(key, shape=(0,) + value.shape,
                                                  dtype=value.dtype, chunks=chunk,
                                                  maxshape=(None,) + value.shape)
                self.datasets[key] = ds
            ds.resize(self.count + 1, axis=0)
            ds[self.count] = value
        self.count += 1
        self.file.flush()
        if not self.file.swmr_mode:
            self.file.swmr_mode = True

    def close(self, status, message, **attrs):
        """Final status and message, and any run statistics as further root attributes."""
        self.file.close()
        with h5py.File(self.path, "r+") as f:
            f.attrs["status"] = status
            f.attrs["message"] = message
            for key, value in attrs.items():
                f.attrs[key] = value


class ResumeError(ValueError):
    """The results file cannot be continued with this model."""


def open_results(path):
    """Open a results file for reading, also one left by a killed run (still flagged as open
    for SWMR writing, which only a SWMR reader accepts)."""
    try:
        return h5py.File(path, "r")
    except OSError:
        return h5py.File(path, "r", swmr=True)


def _reopen(path, model):
    """Rewrite the results file with its complete steps only (a killed run's file stays
    flagged as open for writing; its readable part is copied), and open it for appending."""
    path = Path(path)
    try:
        src = open_results(path)
    except OSError as exc:
        raise ResumeError(f"cannot open the results file to resume ({exc})") from None
    with src:
        if src.attrs.get("format") != FORMAT:
            raise ResumeError("not a flexsat results file")
        if src.attrs.get("model") != (model.source or ""):
            raise ResumeError("the results file was made by a different model text")
        if "checkpoint" not in src or "time" not in src or len(src["time"]) == 0:
            raise ResumeError("the results file holds no complete step to resume from")
        n = len(src["time"])
        tmp = path.with_name(path.name + ".resume")
        with h5py.File(tmp, "w", libver="latest") as dst:
            dst.attrs.update(dict(src.attrs))

            def copy(name, obj):
                if not isinstance(obj, h5py.Dataset):
                    return
                if obj.maxshape[0] is None:  # a time series: its complete steps
                    data = obj[:n]
                    dst.create_dataset(name, data=data, maxshape=(None,) + data.shape[1:],
                                       chunks=obj.chunks)
                else:
                    dst.create_dataset(name, data=obj[()])

            src.visititems(copy)
    os.replace(tmp, path)
    return h5py.File(path, "r+", libver="latest")


def _rotation_stack(q):
    """scipy Rotation of quaternions q (..., 4), x y z w: of shape q.shape[:-1] where scipy
    supports N-d stacks of rotations (1.17 and later), else flattened to one stack."""
    from scipy.spatial.transform import Rotation

    try:
        return Rotation.from_quat(q)
    except ValueError:  # scipy < 1.17: a single rotation or a 1-d stack only
        if q.ndim <= 2:
            raise
        return Rotation.from_quat(q.reshape(-1, 4))


class _Group:
    """The datasets of one beam (``/beams/NAME``) or point (``/points/NAME``) as attributes:
    NumPy arrays, the time series with the steps of ``Results.time`` (nt, ...) first. For a
    beam ``rotation`` is a ``scipy.spatial.transform.Rotation`` and ``quaternion`` the raw
    (nt, k, 4) quaternions, x y z w."""

    def __init__(self, group, steps=None):
        self._g = group
        self._steps = steps

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        if name == "rotation" and "rotation" in self._g:
            return _rotation_stack(self.quaternion)
        if name == "quaternion" and "rotation" in self._g:
            name = "rotation"
        try:
            ds = self._g[name]
        except KeyError:
            raise AttributeError(f"{self._g.name} has no dataset {name!r} (it has "
                                 f"{', '.join(self._names())})") from None
        if ds.maxshape and ds.maxshape[0] is None and self._steps is not None:
            return ds[:self._steps]  # a time series: the steps that /time claims
        return ds[()]

    def _names(self):
        names = list(self._g)
        return names + ["quaternion"] if "rotation" in names else names

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self._names()))

    def __repr__(self):
        return f"<flexsat results group {self._g.name}: {', '.join(self._names())}>"


class Results:
    """Read a results file: ``Results(path).beam("AB").position`` etc. (NumPy arrays, time
    first), ``.beam("AB").rotation`` a scipy Rotation (see :class:`_Group`); ``energy``,
    ``momentum``, ``solver``: {name: array}; ``beams``, ``points``: the names."""

    def __init__(self, path):
        self.file = open_results(path)
        if self.file.attrs.get("format") != FORMAT:
            raise ValueError(f"{path}: not a flexsat results file")
        self.attrs = dict(self.file.attrs)
        self.time = self.file["time"][()]

    def beam(self, name):
        return _Group(self.file["beams"][name], len(self.time))

    def point(self, name):
        return _Group(self.file["points"][name], len(self.time))

    @property
    def beams(self):
        return list(self.file["beams"]) if "beams" in self.file else []

    @property
    def points(self):
        return list(self.file["points"]) if "points" in self.file else []

    def _series(self, group):
        n = len(self.time)
        return {k: v[:n] for k, v in self.file[group].items()} if group in self.file else {}

    @property
    def energy(self):
        """{"kinetic", "strain", "potential": (nt,) arrays}."""
        return self._series("energy")

    @property
    def momentum(self):
        """{"linear", "angular": (nt, 3) arrays} (inertial; angular about the origin)."""
        return self._series("momentum")

    @property
    def solver(self):
        return self._series("solver")

    def close(self):
        self.file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
