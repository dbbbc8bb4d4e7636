"""The results file's reader (docs/results.md): ``Results(path)``, its beams, points and
series as NumPy arrays; a damaged file is an error (DamagedResults), never wrong numbers."""

import h5py

from .hdf5 import FORMAT, DamagedResults, get_attrs, open_results
from .integrity import time_prefix
from .modes import read_modes
from .tables import read_steps as _read, to_dataframe, to_xarray


class UnknownName(KeyError):
    """A name the results file does not hold; the message lists the names it does."""

    def __str__(self):
        return str(self.args[0]) if self.args else ""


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
        return _read(ds, self._steps)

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

    def _member(self, group, name, kind):
        """The member `name` of group `group`; UnknownName listing the file's names if none."""
        names = _members(self.file, group)
        if name not in names:
            held = f"{group}: {', '.join(names)}" if names else f"it has no {group}"
            raise UnknownName(f"no {kind} {name!r} in {self.file.filename} ({held})")
        return self.file[group][name]

    def _group(self, group, name, kind):
        return _Group(self._member(group, name, kind), len(self.time))

    def beam(self, name):
        """A beam's series (nt, k, ...) and reference (k, 3)."""
        return self._group("beams", name, "beam")

    def point(self, name):
        """A point's position and relative_position (nt, 3)."""
        return self._group("points", name, "point")

    def spring(self, name):
        """A spring's length and force (tension) (nt,)."""
        return self._group("springs", name, "spring")

    def body(self, name):
        """A body's series: position, rotation (x y z w, from the reference), velocity,
        angular_velocity (spatial)."""
        return self._group("bodies", name, "body")

    def driver(self, name):
        """A driver's force, moment (nt, 3) and angle (nt,)."""
        return self._group("drivers", name, "driver")

    def wheel(self, name):
        """A wheel's series: .speed (relative to its carrier), .momentum (η)."""
        return self._group("wheels", name, "wheel")

    def sensor(self, name):
        """A sensor's readings, (nt, 3), or (nt, 4) quaternions x y z w of a rotation."""
        return _read(self._member("sensors", name, "sensor"), len(self.time))

    def input(self, name):
        """A program input's value over the step ending at each time (nt,)."""
        return _read(self._member("inputs", name, "input"), len(self.time))

    beams = property(lambda self: _members(self.file, "beams"), doc="The beams' names.")
    points = property(lambda self: _members(self.file, "points"), doc="The points' names.")
    springs = property(lambda self: _members(self.file, "springs"), doc="The springs' names.")
    bodies = property(lambda self: _members(self.file, "bodies"), doc="The bodies' names.")
    drivers = property(lambda self: _members(self.file, "drivers"), doc="The drivers' names.")
    wheels = property(lambda self: _members(self.file, "wheels"), doc="The wheels' names.")
    sensors = property(lambda self: _members(self.file, "sensors"), doc="The sensors' names.")
    inputs = property(lambda self: _members(self.file, "inputs"), doc="The inputs' names.")

    def to_xarray(self):
        """Every time series as an xarray.Dataset (:func:`flexsat.results.tables.to_xarray`):
        variables named by their path, dims time, node_BEAM, element_BEAM, component, ..."""
        return to_xarray(self)

    def to_dataframe(self, variables=None):
        """A pandas DataFrame of the series `variables` (a path or a list of paths; None:
        those of time only), a column per component (:func:`.tables.to_dataframe`)."""
        return to_dataframe(self, variables)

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
        """{"iterations", "residual": (nt,)}."""
        return self._series("solver")

    @property
    def frame(self):
        """{"position", "velocity": (nt, 3)} of the floating frame's origin."""
        return self._series("frame")

    def close(self):
        """Close the file (also at the end of a ``with`` block)."""
        self.file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
