"""What the plots and the animation read from a results file (a :class:`flexsat.Results`).

A missing dataset, a step outside the run or an option that does not fit the file raises
:class:`flexsat.errors.ModelError` naming the file, which the command line reports as one line
with exit code 2.
"""

import tomllib

import numpy as np

from ..errors import ModelError
from ..results.settings import setting

DEFAULT_SNAPSHOTS = 9  # written steps drawn when no times are given
OBSERVERS = ("inertial", "floating")


def fail(results, key, message):
    """Raise the input error ``key``: ``message`` about the results file."""
    raise ModelError(key, message, file=str(results.file.filename))


def _user(kind):
    """Who needs the data, in an error message."""
    return {"animate": "the animation", "--vtk": "the VTK export"}.get(kind, f"the {kind} plot")


def dataset(results, path, kind):
    """Dataset ``path`` (``energy/kinetic``, ``beams/NAME/position``, ``frame/position``, ...)
    of the steps that /time claims; a missing one is an input error of ``kind``."""
    head, _, rest = path.partition("/")
    try:
        if head in ("beams", "points"):
            name, field = rest.split("/")
            return getattr((results.beam if head == "beams" else results.point)(name), field)
        if head in ("energy", "momentum", "solver"):
            return getattr(results, head)[rest]
        return results.file[path][: len(results.time)]
    except (KeyError, AttributeError):
        fail(results, kind, f"the file has no {path}, which {_user(kind)} needs")


def beam_names(results, kind):
    """The file's beams; none is an input error of ``kind``."""
    if not results.beams:
        fail(results, kind, f"the file has no /beams, which {_user(kind)} needs")
    return results.beams


def beam_series(results, field, kind):
    """Dataset ``field`` (``position``, ``relative_position``, ...) of every beam of the file,
    in the file's order; no beams is an input error of ``kind``."""
    return [dataset(results, f"beams/{name}/{field}", kind) for name in beam_names(results, kind)]


def point_names(results, names, key):
    """The file's points, or the comma-separated ``names`` (a string or a sequence), each
    checked against the file's (option ``key``)."""
    available = results.points
    if names is None:
        return available
    names = [p.strip() for p in names.split(",")] if isinstance(names, str) else list(names)
    for name in names:
        if name not in available:
            fail(results, key, f"no point {name!r} in the file"
                 + (f" (it has {', '.join(available)})" if available else ""))
    return names


def steps(results, *arrays):
    """Number of steps that every array (and /time) holds: a running file may be mid-step."""
    n = min([len(results.time)] + [len(a) for a in arrays])
    if n == 0:
        fail(results, "/time", "the file holds no written step")
    return n


def is_static(results):
    """Whether the file's steps are load factors: those of a static analysis, or of a modal
    analysis about a static equilibrium."""
    analysis = str(results.attrs.get("analysis", "dynamic"))
    return analysis == "static" or (analysis == "modal"
                                    and str(results.attrs.get("about")) == "static")


def time_label(results):
    """What the time of the file is: the load factor of a static analysis, or time."""
    return "load factor" if is_static(results) else "time"


def model_table(results):
    """The model text kept in the file, parsed ({} when absent or unreadable)."""
    try:
        return tomllib.loads(str(results.attrs.get("model", "")))
    except (tomllib.TOMLDecodeError, TypeError):
        return {}


def model_name(results):
    """The model's name kept in the file (/settings, else the model text; "" when it keeps
    none)."""
    name = setting(results.file, "", "name")
    if name is None:
        name = model_table(results).get("model", {}).get("name")
    return str(name) if name else ""


def run_frame(results):
    """The reference frame the run was solved in: "inertial", "floating" or None (unknown);
    from /settings, for files without them from the model text."""
    frame = setting(results.file, "analysis", "frame")
    if frame in ("inertial", "floating"):
        return "inertial" if setting(results.file, "analysis", "type") == "static" else frame
    data = model_table(results)
    if not data:
        return None
    analysis = data.get("analysis", {})
    if analysis.get("type") == "static":
        return "inertial"
    if "orbit" in data:
        return "floating"
    return analysis.get("frame", "inertial")


def _frame_moves(results):
    """Whether /frame/position (the floating-frame origin Z) is anywhere non-zero."""
    frame = results.file.get("frame/position")
    return frame is not None and bool(np.any(frame[()] != 0.0))


def observer_field(results, observer):
    """The beam and point dataset an observer sees: ``position`` (inertial) or
    ``relative_position`` (floating: relative to the floating frame), checked against the run."""
    observer = str(observer).strip().lower()
    if observer not in OBSERVERS:
        fail(results, "--observer", f"unknown observer {observer!r}; choose inertial or "
             "floating")
    if observer == "floating" and run_frame(results) != "floating" and not _frame_moves(results):
        fail(results, "--observer", "this run was solved in the inertial frame, so the file "
             "holds no floating-frame motion: run the model with frame = \"floating\" in "
             "[analysis]")
    return "relative_position" if observer == "floating" else "position"


def orbit_mu(results, kind):
    """μ of the run's [orbit] (/settings, for files without them the model text); no [orbit]
    is an input error."""
    mu = setting(results.file, "orbit", "mu")
    if isinstance(mu, float) and np.isfinite(mu) and mu > 0:
        return mu
    orbit = model_table(results).get("orbit")
    if not isinstance(orbit, dict):
        fail(results, kind, f"the file's model has no [orbit], which {_user(kind)} needs "
             "(it is drawn for a satellite run)")
    try:
        return float(orbit["mu"])
    except (KeyError, TypeError, ValueError):
        fail(results, kind, "the file's model has no usable [orbit] mu")


def parse_times(results, times):
    """Comma-separated times (or a sequence of numbers) -> floats, each checked finite."""
    if isinstance(times, str):
        parts = [p.strip() for p in times.split(",")]
        if not any(parts):
            fail(results, "--times", "no time given (expected e.g. --times 0,2.5,5)")
        values = []
        for p in parts:
            if not p:
                fail(results, "--times", f"empty entry in {times!r} (expected e.g. 0,2.5,5)")
            try:
                values.append(float(p))
            except ValueError:
                fail(results, "--times", f"{p!r} is not a number")
    else:
        values = [float(v) for v in times]
        if not values:
            fail(results, "--times", "no time given")
    for v in values:
        if not np.isfinite(v):
            fail(results, "--times", f"{v!r} is not a finite number")
    return values


def nearest_steps(results, times, n=None, count=DEFAULT_SNAPSHOTS):
    """Indices of the first ``n`` written steps nearest to ``times`` (None: ``count`` evenly
    spaced), sorted, each once. A time outside the written range (by more than half a written
    step) is an input error."""
    t = results.time[:n] if n is not None else results.time
    if times is None:
        targets = np.linspace(t[0], t[-1], min(count, len(t)))
    else:
        targets = np.asarray(parse_times(results, times))
        gap = 0.5 * float(np.max(np.diff(t))) if len(t) > 1 else 0.0
        label = time_label(results)
        for v in targets:
            if v < t[0] - gap - 1e-12 or v > t[-1] + gap + 1e-12:
                fail(results, "--times", f"{label} {v:g} is outside the written range "
                     f"[{t[0]:g}, {t[-1]:g}]")
    return sorted({int(np.argmin(np.abs(t - v))) for v in targets})
