"""The sweep file (docs/sweeps.md): the base model, the [parameters] grid and the optional
[metrics], each metric a reduction of one results dataset over the written steps."""

import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ModelError

REDUCTIONS = {"final": lambda x: x[-1], "max": np.max, "min": np.min,
              "max_abs": lambda x: np.max(np.abs(x)), "mean": np.mean, "ptp": np.ptp}
_TOP = {"model", "parameters", "metrics"}
_METRIC_KEYS = {"dataset", "index", "reduce", "after"}


@dataclass(frozen=True)
class Metric:
    """reduce(dataset[k, *index]) over the written steps k of a complete case at t ≥ after."""

    dataset: str
    index: tuple = ()
    reduce: str = "final"
    after: float = -np.inf

    def __call__(self, results):
        series = np.asarray(results.file[self.dataset][()], dtype=float)
        steps = results.time >= self.after
        if not steps.any():
            raise ValueError(f"no written step at t >= {self.after:g}")
        return float(REDUCTIONS[self.reduce](series[(steps,) + self.index]))


@dataclass(frozen=True)
class Sweep:
    model: Path
    parameters: dict
    metrics: dict


def read_sweep(path):
    """The sweep file at `path`; ModelError naming the file and key for what is wrong."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelError(None, f"cannot read the sweep file: {exc}", file=str(path)) from None
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(None, f"TOML syntax error: {exc}", file=str(path)) from None
    try:
        for key in data:
            if key not in _TOP:
                raise ModelError(key, f"unknown key (accepted: {', '.join(sorted(_TOP))})")
        if not isinstance(data.get("model"), str):
            raise ModelError("model", "missing: the base model file, relative to this file")
        if "parameters" not in data:
            raise ModelError("parameters", "missing: [parameters] dotted model key = [values]")
        metrics = {name: _metric(spec, f"metrics.{name}")
                   for name, spec in _table(data.get("metrics", {}), "metrics").items()}
    except ModelError as exc:
        exc.file = str(path)
        raise
    return Sweep(path.parent / data["model"], data["parameters"], metrics)


def _table(value, where):
    if not isinstance(value, dict):
        raise ModelError(where, "must be a table")
    return value


def _metric(spec, where):
    spec = {"dataset": spec} if isinstance(spec, str) else _table(spec, where)
    for key in spec:
        if key not in _METRIC_KEYS:
            raise ModelError(f"{where}.{key}",
                             f"unknown key (accepted: {', '.join(sorted(_METRIC_KEYS))})")
    if not isinstance(spec.get("dataset"), str):
        raise ModelError(f"{where}.dataset", "missing: the results dataset, e.g. "
                         "'bodies/hub/angular_velocity'")
    index = spec.get("index", [])
    if not isinstance(index, list) or not all(isinstance(i, int) and not isinstance(i, bool)
                                              for i in index):
        raise ModelError(f"{where}.index", "must be a list of integers (the components "
                         "after the time axis, e.g. [-1, 1]: the last node's e2)")
    reduce = spec.get("reduce", "final")
    if reduce not in REDUCTIONS:
        raise ModelError(f"{where}.reduce", f"must be one of {', '.join(REDUCTIONS)}, got "
                         f"{reduce!r}")
    after = spec.get("after", -np.inf)
    if isinstance(after, bool) or not isinstance(after, (int, float)):
        raise ModelError(f"{where}.after", "must be a number: the time from which the steps "
                         "count")
    return Metric(spec["dataset"], tuple(index), reduce, float(after))
