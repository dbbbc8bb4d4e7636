"""Parameter sweeps on Dask (docs/sweeps.md): every case of a grid of model keys run as a
`flexsat run` on a worker of a ``distributed`` cluster, one results file per case and a
summary table; rerunning a sweep skips its complete cases and resumes interrupted ones."""

from pathlib import Path

from ..errors import ModelError
from ..model import Model
from .cases import Case, cases, grid, set_key
from .worker import run_case

SUMMARY = "summary.csv"
RETRIES = 2  # a case whose worker died is run again (resumed) this many times
# a local cluster's housekeeping at a slower pace: its event-loop ticks, memory and system
# monitors and the sampling profiler woke up every 10-500 ms in each of its servers and took
# cores from the cases (a case is seconds to hours of compiled work, not milliseconds)
QUIET_CLUSTER = {"distributed.worker.profile.enabled": False,
                 "distributed.admin.tick.interval": "1s",
                 "distributed.admin.system-monitor.interval": "5s",
                 "distributed.worker.memory.monitor-interval": "1s"}


def sweep(base, parameters, client=None, output="sweep", metrics=None, workers=None,
          progress=None):
    """Run every case of the grid `parameters` ({dotted model key: [values]}) of the model
    `base` (a model file's path, or a Model read from one) on the Dask `client` (default: a
    local cluster of `workers` processes, one thread each), into `output`/case-NNNN.h5, and
    return the summary as a pandas DataFrame (also written to `output`/summary.csv).

    `metrics` ({name: f(Results) -> float}) are evaluated on the workers for every complete
    case, one column each. `progress(done, total, row)` is called as cases finish."""
    return run_cases(check_cases(base, parameters), output, metrics, client, workers, progress)


def check_cases(base, parameters):
    """The cases of the grid, each checked by the model reader (ModelError naming the first
    invalid one), without running any."""
    return cases(_base_text(base), parameters)


def convergence(base, parameters, metrics, output="sweep", select=None, client=None,
                workers=None, progress=None):
    """The time-step check of a sweep: the cases numbered in `select` (default: all) run
    again at dt/2 into `output`/dt-half, and per case and metric its value at dt (from the
    sweep, run or skipped as complete) and at dt/2, and their difference relative to the
    value: a trend smaller than that change is an artefact of the step."""
    import pandas

    todo = check_cases(base, parameters)
    chosen = [c for c in todo if select is None or c.index in set(select)]
    coarse = run_cases(chosen, output, metrics, client, workers, progress)
    fine = run_cases([halved(c) for c in chosen], Path(output) / "dt-half", metrics, client,
                     workers, progress)
    rows = []
    for (_, a), (_, b) in zip(coarse.iterrows(), fine.iterrows()):
        for name in metrics:
            change = b[name] - a[name] if name in a and name in b else float("nan")
            rows.append({**{k: a[k] for k in parameters}, "metric": name,
                         "value": a.get(name), "value_dt2": b.get(name), "change": change,
                         "relative_change": abs(change) / max(abs(a.get(name, 0.0)), 1e-300)})
    return pandas.DataFrame.from_records(rows)


def halved(case):
    """The case with its [analysis] dt halved (a dynamic analysis)."""
    import tomllib

    import tomli_w

    document = tomllib.loads(case.text)
    analysis = document.get("analysis", {})
    if analysis.get("type") != "dynamic":
        raise ModelError("--converge", "the time-step check is of a dynamic analysis")
    set_key(document, "analysis.dt", analysis["dt"] / 2, "analysis.dt")
    return Case(case.index, case.values, tomli_w.dumps(document))


def run_cases(todo, output="sweep", metrics=None, client=None, workers=None, progress=None):
    """Run the checked cases `todo` (:func:`check_cases`) as :func:`sweep` does: their model
    files written (where changed), run on the cluster, and their summary returned."""
    out = Path(output)
    out.mkdir(parents=True, exist_ok=True)
    for case in todo:
        _write_if_changed(out / f"{case.stem}.toml", case.text)
    rows = _run_all(todo, out, metrics or {}, client, workers, progress)
    return _summary(todo, rows, out)


def local_cluster(workers):
    """A Dask cluster on this machine for sweeps: `workers` processes of one thread each (a
    case is one compiled, single-threaded solve), the dashboard on a free port, and its
    housekeeping slowed down (QUIET_CLUSTER; the profiler of the workers' Python stacks off:
    a case spends its time in compiled kernels it cannot see)."""
    import logging

    import dask
    from distributed import LocalCluster

    with dask.config.set(QUIET_CLUSTER):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                            dashboard_address=":0", silence_logs=logging.ERROR)


def _base_text(base):
    if isinstance(base, Model):
        if not base.source:
            raise ModelError("base", "a sweep's base model must come from a model file (its "
                             "text): this Model has none")
        return base.source
    path = Path(base)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ModelError("model", f"cannot read the base model {path}: {exc}") from None
    from ..model import loads_model
    loads_model(text, file=str(path))  # the base itself first: its errors name its file
    return text


def _write_if_changed(path, text):
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def _run_all(todo, out, metrics, client, workers, progress):
    """{case index: row}, as the cases finish on the cluster."""
    from distributed import Client, as_completed

    own = client is None
    if own:
        cluster = local_cluster(workers or 1)
        client = Client(cluster)
    try:
        futures = {client.submit(run_case, str(out / f"{c.stem}.toml"),
                                 str(out / f"{c.stem}.h5"), metrics, pure=False,
                                 retries=RETRIES):
                   c.index for c in todo}
        rows = {}
        for future in as_completed(futures):
            index = futures[future]
            try:
                rows[index] = future.result()
            except Exception as exc:  # noqa: BLE001 - the workers died RETRIES + 1 times
                rows[index] = {"status": "failed", "wall_s": float("nan"), "steps": 0,
                               "message": f"{type(exc).__name__}: {exc}"}
            if progress is not None:
                progress(len(rows), len(todo), rows[index])
        return rows
    finally:
        if own:
            client.close()
            cluster.close()


def _summary(todo, rows, out):
    """The summary table: the parameters by their dotted keys, status, wall_s, steps, file,
    then the metrics and the message of a failed case."""
    import pandas

    records = []
    for case in todo:
        row = rows[case.index]
        extra = {k: v for k, v in row.items()
                 if k not in ("status", "wall_s", "steps", "message")}
        records.append({**case.values, "status": row["status"], "wall_s": row["wall_s"],
                        "steps": row["steps"], "file": f"{case.stem}.h5", **extra,
                        "message": row["message"]})
    frame = pandas.DataFrame.from_records(records)
    previous = _previous_walls(out / SUMMARY)
    skipped = frame["wall_s"].isna() & (frame["status"] == "complete")
    if skipped.any():
        frame.loc[skipped, "wall_s"] = frame.loc[skipped, "file"].map(previous).astype(float)
    frame.to_csv(out / SUMMARY, index=False)
    return frame


def _previous_walls(path):
    """{file: wall_s} of an earlier summary (a skipped case keeps the time its run took)."""
    import pandas

    try:
        old = pandas.read_csv(path)
        return dict(zip(old["file"], old["wall_s"]))
    except (OSError, KeyError, ValueError, pandas.errors.EmptyDataError):
        return {}


__all__ = ["Case", "cases", "check_cases", "convergence", "grid", "halved", "local_cluster",
           "run_case", "run_cases", "set_key", "sweep"]
