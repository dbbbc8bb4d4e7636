"""The results file's reader (docs/results.md): ``Results(path)``, its beams, points and
series as NumPy arrays; a damaged file is an error (DamagedResults), never wrong numbers."""

import h5py

from .hdf5 import FORMAT, DamagedResults, get_attrs, open_results
from .integrity import time_prefix
from .modes import read_modes


def _members(file, path):
    """The names in group `path` of the file, [] if it has none; DamagedResults if it is not a
    group."""
    if path not in file:
        return []
    if not isinstance(file[path], h5py.Group):
        raise DamagedResults(f"/{path} is not a group")
    return list(file[path])


def _layout(file):
    """{dataset path: its shape in the layout (docs/results.md), None the steps} of the
    datasets that the readers use; a beam's nodes are the rows of its reference."""
    shapes = {"time": (None,)} if "time" in file else {}
    for group, step in (("energy", ()), ("solver", ()), ("momentum", (3,)), ("frame", (3,))):
        shapes |= {f"{group}/{key}": (None, *step) for key in _members(file, group)}
    for group in ("springs", "wheels"):
        for name in _members(file, group):
            shapes |= {f"{group}/{name}/{key}": (None,)
                       for key in _members(file, f"{group}/{name}")}
    for name in _members(file, "bodies"):
        shapes |= {f"bodies/{name}/{key}": (None, 4 if key == "rotation" else 3)
                   for key in _members(file, f"bodies/{name}")}
    for name in _members(file, "drivers"):
        shapes |= {f"drivers/{name}/{key}": (None,) if key == "angle" else (None, 3)
                   for key in _members(file, f"drivers/{name}")}
    for name in _members(file, "points"):
        shapes |= {f"points/{name}/{key}": (None, 3) for key in _members(file, f"points/{name}")}
    for name in _members(file, "beams"):
        group = f"beams/{name}"
        keys = _members(file, group)
        if "reference" not in keys:
            continue  # the readers that need it say so
        reference = file[f"{group}/reference"]
        n = reference.shape[0] if isinstance(reference, h5py.Dataset) and reference.ndim else -1
        shapes[f"{group}/reference"] = (n, 3)
        step = {"rotation": (n, 4), "strain": (n - 1, 6), "stress": (n - 1, 6)}
        shapes |= {f"{group}/{key}": (None, *step.get(key, (n, 3))) for key in keys
                   if key != "reference"}
    return shapes


def _check_layout(file):
    """DamagedResults unless every dataset that the readers use holds numbers of the layout's
    shape: a malformed file is refused on opening, not found out deep in a plot."""
    for path, shape in _layout(file).items():
        ds = file[path]
        if isinstance(ds, h5py.Dataset) and ds.dtype.kind in "fiu" and len(ds.shape) == \
                len(shape) and all(k in (None, m) for k, m in zip(shape, ds.shape)):
            continue
        found = f"{ds.dtype} of shape {ds.shape}" if isinstance(ds, h5py.Dataset) else "a group"
        want = ", ".join("steps" if k is None else str(k) for k in shape)
        raise DamagedResults(f"/{path} holds {found}, not numbers of shape ({want})")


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
        try:
            if ds.maxshape and ds.maxshape[0] is None and self._steps is not None:
                return ds[:self._steps]  # a time series: the steps that /time claims
            return ds[()]
        except (OSError, RuntimeError) as exc:
            raise DamagedResults(f"{ds.name} cannot be read: the file is damaged ({exc}); "
                                 "flexsat recover keeps its readable steps") from None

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
    ``momentum``, ``solver``: {name: array}; ``beams``, ``points``: the names; ``modes``: the
    modes of a modal analysis (:class:`flexsat.results.modes.Modes`), None without /modes."""

    def __init__(self, path):
        self.file = open_results(path)
        try:
            self._check(path)
        except BaseException:
            self.file.close()
            raise

    def _check(self, path):
        """The root attributes, the shapes of the datasets and `/time` (finite and
        increasing), checked."""
        try:
            self.attrs = get_attrs(self.file)
            if self.attrs.get("format") != FORMAT:
                raise ValueError(f"{path}: not a flexsat results file")
            _check_layout(self.file)
            self.modes = read_modes(self.file, self.attrs)
            self.time = self.file["time"][()] if "time" in self.file else None
        except (OSError, RuntimeError, KeyError) as exc:  # h5py's errors of damaged metadata
            raise DamagedResults(f"the file is damaged ({exc})") from None
        if self.time is None:
            raise KeyError(f"{path}: the file holds no written step (the run stopped before "
                           "its first output step)")
        steps, why = time_prefix(self.time)
        if why:
            raise DamagedResults(f"the file is damaged: {why}; flexsat recover keeps its "
                                 f"first {steps} steps")

    def beam(self, name):
        """A beam's datasets as attributes (docs/results.md, /beams/NAME)."""
        return _Group(self.file["beams"][name], len(self.time))

    def point(self, name):
        """A point's datasets as attributes (docs/results.md, /points/NAME)."""
        return _Group(self.file["points"][name], len(self.time))

    def spring(self, name):
        """A spring's datasets as attributes (docs/results.md, /springs/NAME)."""
        return _Group(self.file["springs"][name], len(self.time))

    def body(self, name):
        """A body's series: position, rotation (x y z w, from the reference), velocity,
        angular_velocity (spatial)."""
        return _Group(self.file["bodies"][name], len(self.time))

    @property
    def bodies(self):
        """The names of the file's bodies."""
        return list(self.file["bodies"]) if "bodies" in self.file else []

    @property
    def springs(self):
        """The names of the file's springs."""
        return list(self.file["springs"]) if "springs" in self.file else []

    def driver(self, name):
        """A driver's force, moment (nt, 3) and angle (nt,)."""
        return _Group(self.file["drivers"][name], len(self.time))

    @property
    def drivers(self):
        """The names of the file's drivers."""
        return list(self.file["drivers"]) if "drivers" in self.file else []

    def wheel(self, name):
        """A wheel's series: .speed (relative to its carrier), .momentum (η)."""
        return _Group(self.file["wheels"][name], len(self.time))

    @property
    def wheels(self):
        """The names of the file's wheels."""
        return list(self.file["wheels"]) if "wheels" in self.file else []

    @property
    def beams(self):
        """The names of the file's beams."""
        return list(self.file["beams"]) if "beams" in self.file else []

    @property
    def points(self):
        """The names of the file's points."""
        return list(self.file["points"]) if "points" in self.file else []

    def _series(self, group):
        return {k: getattr(_Group(self.file[group], len(self.time)), k)
                for k in self.file[group]} if group in self.file else {}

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
        """{"iterations", "residual": (nt,) arrays}: the Newton iterations and residual per step."""
        return self._series("solver")

    def close(self):
        """Close the file (``with Results(path) as r:`` does it at the end)."""
        self.file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
