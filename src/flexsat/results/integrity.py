"""Damage detection and recovery of a results file: the longest consistent prefix of its steps,
and the file rewritten with it (by ``--resume`` and ``flexsat recover``).

A step counts when `/time` holds it finite and increasing (and, given the run's output times,
equal to the one due), and every time series holds it in a chunk that passes its checksum. The
solver state to continue from is the latest checkpoint slot within that prefix whose checksum
holds (:func:`read_checkpoint`)."""

from dataclasses import dataclass

import h5py
import numpy as np

from .checkpoint import create_checkpoint, fill, read_checkpoint, read_history, state_type
from .hdf5 import (FORMAT, DamagedResults, create_constant, create_series, get_attrs,
                   open_results, publish, set_attrs)
from .settings import read_settings, write_settings


@dataclass
class Contents:
    """What of a results file can be trusted: `steps` consistent steps (`why` says what ends
    them, if anything but the end of `/time`), their time series, the datasets without a time
    axis, the root attributes and the checkpoint (state, time, steps) within them, or None."""

    steps: int
    why: str
    series: dict
    constants: dict
    attrs: dict
    checkpoint: tuple | None
    written: int  # the steps /time claims
    history: list  # the checkpoint history's entries within `steps`: (steps, time, record)
    settings: dict  # /settings (:func:`read_settings`); {} if absent or damaged


def time_prefix(time, due=None):
    """The number of leading entries of `/time` that are finite, increasing and (given `due`,
    the output times of the run) the times due; and why the rest is not, or ""."""
    bad = ~np.isfinite(time)
    bad[1:] |= ~(np.diff(time) > 0)
    if due is not None:
        k = min(len(time), len(due))
        scale = max(1.0, float(np.abs(due).max(initial=0.0)))
        bad[:k] |= np.abs(time[:k] - due[:k]) > 1e-12 * scale
        bad[k:] = True
    if not bad.any():
        return len(time), ""
    n = int(np.argmax(bad))
    why = (f"/time[{n}] = {float(time[n])!r} is not the time of output step {n} (non-finite, not "
           "increasing or off the run's output grid)")
    return n, why


def _readable(ds, steps):
    """The steps of a time series up to `steps` whose chunks can be read (checksums hold), and
    the array of them."""
    chunk = ds.chunks[0] if ds.chunks else max(1, steps)
    parts, n = [], min(steps, ds.shape[0])
    for start in range(0, n, chunk):
        try:
            parts.append(ds[start:min(n, start + chunk)])
        except (OSError, RuntimeError, ValueError):
            return start, np.concatenate(parts) if parts else ds[:0]
    return n, np.concatenate(parts) if parts else np.empty((0,) + ds.shape[1:], ds.dtype)


def scan(f, due=None):
    """The Contents of an open results file (:class:`Contents`). Raises DamagedResults if the
    file is not a flexsat results file or its root attributes, its datasets without a time
    axis or its structure cannot be read."""
    try:
        attrs = get_attrs(f)
        if attrs.get("format") != FORMAT:
            raise DamagedResults("not a flexsat results file (its '/' attribute format is "
                                 "not 'flexsat-results')")
        datasets = {}
        f.visititems(lambda name, obj: datasets.__setitem__(name, obj)
                     if isinstance(obj, h5py.Dataset) else None)
        written = f["time"].shape[0] if "time" in f else 0
        time = _readable(f["time"], written)[1] if written else np.empty(0)
        constants = {name: ds[()] for name, ds in datasets.items()
                     if ds.maxshape[:1] != (None,) and not name.startswith("checkpoint/")}
    except (OSError, RuntimeError, KeyError, ValueError) as exc:
        raise DamagedResults(f"the file is damaged beyond recovery ({exc})") from None
    steps, why = time_prefix(time, due)
    if not why and len(time) < written:
        why = f"/time: the chunk at step {len(time)} is missing or fails its checksum"
    series = {"time": time[:steps]}
    for name, ds in datasets.items():
        if ds.maxshape[:1] == (None,) and name != "time" and not name.startswith("checkpoint/"):
            n, series[name] = _readable(ds, steps)
            if n < steps:
                why = f"{name}: step {n} is missing or fails its checksum"
                steps = n
    series = {name: value[:steps] for name, value in series.items()}
    try:
        checkpoint, history = read_checkpoint(f, limit=steps), read_history(f, steps)
    except (OSError, RuntimeError, KeyError, ValueError):
        checkpoint, history = None, []
    try:
        found = read_settings(f)
    except (OSError, RuntimeError, KeyError, ValueError, DamagedResults):
        found = {}
    return Contents(steps, why, series, constants, attrs, checkpoint, written, history, found)


def rewrite(path, contents, steps, attrs, chunk, settings=None):
    """Publish `path` anew holding the first `steps` steps of `contents`, the root `attrs`,
    `settings` (default: those of `contents`) and its checkpoint (at or before step `steps`)
    with the history up to it."""

    def build(f):
        set_attrs(f, attrs)
        write_settings(f, contents.settings if settings is None else settings)
        for name, value in contents.constants.items():
            create_constant(f, name, value)
        if steps:
            for name, value in contents.series.items():
                create_series(f, name, value[:steps], chunk)
        if contents.checkpoint is not None:
            state, time, at = contents.checkpoint
            create_checkpoint(f, at, time, fill(np.zeros((), state_type(state)), state),
                              [entry for entry in contents.history if entry[0] <= at])

    publish(path, build)


def recover(path):
    """Rewrite a killed, interrupted or damaged results file as a complete HDF5 file (plain
    readers open it) holding its consistent steps; status "interrupted" if it was "running".
    Returns (steps kept, why the rest was dropped or "")."""
    with open_results(path) as f:
        contents = scan(f)
        chunk = f["time"].chunks[0] if "time" in f and f["time"].chunks else 1
    attrs = dict(contents.attrs)
    if contents.steps < contents.written:
        attrs["status"] = "interrupted"
        attrs["message"] = f"recovered {contents.steps} of {contents.written} written steps " \
            f"({contents.why})"
    elif attrs.get("status") == "running":
        attrs["status"] = "interrupted"
        attrs["message"] = "the run was killed (recovered by flexsat recover)"
    rewrite(path, contents, contents.steps, attrs, chunk)
    return contents.steps, contents.why
