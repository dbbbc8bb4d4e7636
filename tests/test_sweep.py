"""Parameter sweeps on Dask (flexsat/sweeps, docs/sweeps.md), on real clusters: a local one,
and a scheduler and two workers started as processes of their own. A case's results file is
the serial `flexsat run` of its model, bitwise; a rerun skips complete cases; a failing case is
a row that says why while the others complete; a worker killed in the middle of a case costs
a retry, not the case; an invalid case is named before anything runs."""

import json
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pandas
import psutil
import pytest
from distributed import Client, LocalCluster

import flexsat
from flexsat.cli import main
from flexsat.errors import ModelError
from flexsat.results import open_results

from helpers import EXAMPLES, flying_beam, stored_datasets

GRID = {"sections.beam.GJ": [400.0, 500.0], "analysis.dt": [0.1, 0.05]}
TIP = {"tip_e1": lambda r: float(r.beam("beam").position[-1, -1, 0])}


@pytest.fixture(scope="module")
def client():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster, Client(cluster) as c:
        yield c


def write_base(tmp_path, t_end=1.0, **changes):
    text = flying_beam(t_end=t_end)
    for old, new in changes.items():
        text = text.replace(old, new)
    (tmp_path / "base.toml").write_text(text)
    return tmp_path / "base.toml"


def same_as_serial(tmp_path, out, stem):
    """The case's results against `flexsat run` of its model file: every dataset bitwise."""
    serial = tmp_path / f"serial-{stem}.h5"
    assert main(["run", str(out / f"{stem}.toml"), "-o", str(serial), "--quiet"]) == 0
    case, status = stored_datasets(out / f"{stem}.h5")
    ref, _ = stored_datasets(serial)
    assert status == "complete" and case.keys() == ref.keys()
    for key in ref:
        assert np.array_equal(case[key], ref[key]), key


def test_cases_are_the_serial_runs_and_a_rerun_skips_them(tmp_path, client):
    """2 × 2 cases on 2 workers: the summary holds the grid in order, the metric of each case
    and its file, which equals the serial run of the case's model bitwise; the sweep run again
    skips every case (their files untouched) and gives the same table."""
    out = tmp_path / "out"
    frame = flexsat.sweep(write_base(tmp_path), GRID, client=client, output=out, metrics=TIP)
    assert list(frame.columns[:6]) == ["sections.beam.GJ", "analysis.dt", "status", "wall_s",
                                       "steps", "file"]
    assert frame["sections.beam.GJ"].tolist() == [400.0, 400.0, 500.0, 500.0]
    assert frame["analysis.dt"].tolist() == [0.1, 0.05, 0.1, 0.05]
    assert (frame["status"] == "complete").all() and frame["steps"].tolist() == [11, 21, 11, 21]
    for stem in ("case-0000", "case-0003"):
        same_as_serial(tmp_path, out, stem)
    for row in frame.itertuples():
        with flexsat.Results(out / row.file) as r:
            assert row.tip_e1 == r.beam("beam").position[-1, -1, 0]
    stamps = {p.name: p.stat().st_mtime_ns for p in out.glob("case-*.h5")}
    again = flexsat.sweep(write_base(tmp_path), GRID, client=client, output=out, metrics=TIP)
    assert {p.name: p.stat().st_mtime_ns for p in out.glob("case-*.h5")} == stamps
    pandas.testing.assert_frame_equal(again, frame)
    written = pandas.read_csv(out / "summary.csv", keep_default_na=False)  # '' stays ''
    pandas.testing.assert_frame_equal(written, frame, check_dtype=False)


def test_a_failing_case_is_recorded_and_the_others_complete(tmp_path, client):
    """A case whose Newton iteration cannot converge (one iteration allowed) is 'failed' with
    the solver's reason; its file keeps the steps made; the other case completes."""
    base = write_base(tmp_path, **{"tolerance = 1.0e-10": "tolerance = 1.0e-10\n"
                                   "max_iterations = 25"})
    frame = flexsat.sweep(base, {"analysis.max_iterations": [25, 1]}, client=client,
                          output=tmp_path / "out")
    assert frame["status"].tolist() == ["complete", "failed"]
    assert "Newton did not converge" in frame["message"][1]
    with open_results(tmp_path / "out" / "case-0001.h5") as f:
        assert f.attrs["status"] == b"failed"


def test_an_invalid_case_is_named_before_anything_runs(tmp_path, capsys):
    """A value the reader refuses names the case, its values and the key, exit 2, and no
    case is run; so do a key path into a missing array entry and a sweep file without
    [parameters]."""
    base = write_base(tmp_path)
    with pytest.raises(ModelError, match=r"case 1 \(analysis.dt = -0.1\).*analysis.dt"):
        flexsat.sweep(base, {"analysis.dt": [0.1, -0.1]}, output=tmp_path / "out")
    assert not (tmp_path / "out").exists() or not list((tmp_path / "out").glob("*.h5"))
    sweep = tmp_path / "s.toml"
    for body, words in [('[parameters]\n"beams[3].elements" = [4]\n', "no [3]"),
                        ('[parameters]\n"sections.beam.EA" = []\n', "non-empty list"),
                        ("", "missing: [parameters]"),
                        ('[parameters]\n"analysis.dt" = [0.1]\n[metrics]\nx = {reduce = "max"}\n',
                         "metrics.x.dataset")]:
        sweep.write_text('model = "base.toml"\n' + body)
        assert main(["sweep", str(sweep), "--workers", "1", "--quiet"]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"error: {sweep}") and words in err, err


def test_a_worker_killed_mid_case_costs_a_retry_not_the_case(tmp_path):
    """Two workers; one is SIGKILLed while its case is being written (a case's file holds
    steps and says "running"): the case runs again on a worker (resumed from its file's
    checkpoint), every case completes, and every file equals its serial run bitwise."""
    base = write_base(tmp_path, t_end=60.0, **{"dt = 0.1": "dt = 0.01"})  # 6000 steps a case
    out = tmp_path / "out"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster, Client(cluster) as c:
        c.wait_for_workers(2)
        done = {}
        thread = threading.Thread(target=lambda: done.setdefault("frame", flexsat.sweep(
            base, {"sections.beam.GJ": [400.0, 500.0, 600.0]}, client=c, output=out)))
        thread.start()
        victim, deadline = None, time.monotonic() + 120
        while victim is None and time.monotonic() < deadline:
            busy = [w for w, tasks in c.processing().items() if tasks]
            if busy and any(_written(path) for path in out.glob("case-*.h5")):
                victim = busy[0]
            time.sleep(0.05)
        assert victim is not None, "no case was seen being written"
        pid = c.run(os.getpid, workers=[victim])[victim]
        assert c.processing()[victim], "the victim must be in the middle of a case"
        os.kill(pid, signal.SIGKILL)
        thread.join(timeout=300)
        try:  # that worker is gone (or a zombie its nanny has not reaped yet)
            assert psutil.Process(pid).status() == psutil.STATUS_ZOMBIE
        except psutil.NoSuchProcess:
            pass
    frame = done["frame"]
    assert (frame["status"] == "complete").all(), frame
    for stem in frame["file"].str.removesuffix(".h5"):
        same_as_serial(tmp_path, out, stem)


def _written(path):
    """Whether the results file `path` is being written and holds steps already."""
    try:
        with open_results(path) as f:
            return f.attrs["status"] == b"running" and len(f["time"]) > 0
    except (OSError, KeyError):
        return False


def test_a_scheduler_and_two_workers_as_processes(tmp_path):
    """`dask scheduler` and two `dask worker` processes of their own, reached by
    `flexsat sweep --scheduler ADDRESS`: the sweep completes on them."""
    write_base(tmp_path)
    info = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler",
                               "--scheduler-file", str(info), "--port", "0",
                               "--dashboard-address", ":0"], stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60
        while not info.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        time.sleep(0.5)  # the file written in full
        address = json.loads(info.read_text())["address"]
        procs += [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker",
                                    address, "--nthreads", "1", "--nworkers", "1"],
                                   stderr=subprocess.DEVNULL) for _ in range(2)]
        with Client(address) as c:
            c.wait_for_workers(2, timeout=60)
            assert len(c.scheduler_info()["workers"]) == 2
        sweep = tmp_path / "s.toml"
        sweep.write_text('model = "base.toml"\n[parameters]\n"analysis.dt" = [0.1, 0.05]\n'
                         '[metrics]\ntip = {dataset = "beams/beam/position", index = [-1, 0]}\n')
        assert main(["sweep", str(sweep), "--scheduler", address, "--quiet"]) == 0
        frame = pandas.read_csv(tmp_path / "s" / "summary.csv")
        assert frame["status"].tolist() == ["complete", "complete"]
        assert frame["tip"].notna().all()
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(timeout=30)


def test_the_boom_thickness_example(tmp_path, client):
    """The example's grid and metrics (examples/sweep-boom-thickness.py) on its slew shortened
    to 22 s at dt = 0.05: four valid cases (walls 1, 2, 4, 7 mm), and a thicker, heavier boom
    slews the craft less far (measured 52.5°, 47.0°, 39.2°, 31.4°... see the docstring numbers
    of the full example on its gallery page); the CLI's sweep file checks."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("sweep_example", EXAMPLES /
                                                  "sweep-boom-thickness.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    text = (EXAMPLES / "slew-manoeuvre.toml").read_text()
    base = tmp_path / "slew.toml"
    base.write_text(text.replace("t_end = 40.0", "t_end = 22.0").replace("dt = 0.02",
                                                                         "dt = 0.05"))
    frame = flexsat.sweep(base, example.PARAMETERS, client=client, output=tmp_path / "out",
                          metrics=example.METRICS)
    print(frame[["slew_deg", "residual_tip_mm"]])
    assert (frame["status"] == "complete").all()
    assert np.all(np.diff(frame["slew_deg"]) < 0)
    assert np.all(frame["residual_tip_mm"] > 0)
    sweep_file = EXAMPLES / "sweeps" / "sweep-boom-thickness.toml"
    from flexsat.sweeps.spec import read_sweep
    spec = read_sweep(sweep_file)
    assert len(flexsat.sweeps.check_cases(spec.model, spec.parameters)) == 4
    assert set(spec.metrics) == {"residual_hub_rate", "tip_e2"}
