"""One case of a sweep, as a Dask worker runs it: a `flexsat run` of the case's model file into
its results file, resumable and never raising — a failed case is a row that says why."""

import math
import time
from pathlib import Path

from ..errors import SolverError
from ..model import load_model
from ..results import ResumeError, Results
from ..simulation import is_complete, simulate


def run_case(model_path, results_path, metrics=None):
    """Run the case in `model_path` into `results_path` (a complete file of this model is kept,
    an interrupted one resumed, one that cannot be resumed run again) and return its row:
    status, wall_s, steps, message and each metric f(Results) of a complete run."""
    start = time.perf_counter()
    model = load_model(model_path)
    out = Path(results_path)
    status, message, ran = "complete", "", False
    if not is_complete(out, model):
        ran = True
        try:
            _simulate(model, out)
        except SolverError as exc:
            status, message = "failed", exc.describe()
        except Exception as exc:  # noqa: BLE001 - a case that fails must not stop the sweep
            status, message = "failed", f"{type(exc).__name__}: {exc}"
    row = {"status": status, "wall_s": time.perf_counter() - start if ran else math.nan,
           "steps": 0, "message": message}
    try:
        with Results(out) as r:
            row["steps"] = len(r.time)
            if status == "complete":
                for name, metric in (metrics or {}).items():
                    row[name] = float(metric(r))
    except Exception as exc:  # noqa: BLE001 - an unreadable file or a failing metric
        row["status"], row["message"] = "failed", f"{type(exc).__name__}: {exc}"
    return row


def _simulate(model, out):
    """A run into `out`: resumed from its checkpoint if it holds steps of this model, else
    from the start (a file of an earlier model text, or one without a valid checkpoint)."""
    if out.exists():
        try:
            return simulate(model, output=out, resume=True)
        except ResumeError:
            out.unlink()
    return simulate(model, output=out)
