"""Crash-safe results and --resume (docs/results.md: readable at any moment, also after the
process is killed)."""

import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from flexsat import load_model, simulate
from flexsat.cli import main
from flexsat.results import open_results
from flexsat.results.hdf5 import get_attrs
from flexsat.results.checkpoint import read_checkpoint

from helpers import EXAMPLES, flying_beam, started, stored_datasets


class Crash(Exception):
    pass


def crash_at(step):
    def progress(k, n, t, res):
        if k == step:
            raise Crash()
    return progress


@pytest.mark.parametrize("name, crash", [("bend45", 7), ("flying-beam-3d", 57),
                                         ("satellite-libration-dt100", 40),
                                         ("closed-loop-chain", 33)])
def test_resume_reproduces_the_uninterrupted_run(tmp_path, name, crash):
    model = load_model(EXAMPLES / f"{name}.toml")
    simulate(model, output=tmp_path / "ref.h5")
    with pytest.raises(Crash):
        simulate(model, output=tmp_path / "run.h5", progress=crash_at(crash))
    simulate(model, output=tmp_path / "run.h5", resume=True)
    ref, _ = stored_datasets(tmp_path / "ref.h5")
    run, status = stored_datasets(tmp_path / "run.h5")
    assert status == "complete"
    assert ref.keys() == run.keys()
    for key in ref:
        assert ref[key].shape == run[key].shape, key
        scale = max(1.0, float(np.abs(ref[key]).max())) if ref[key].size else 1.0
        assert np.abs(ref[key] - run[key]).max(initial=0.0) <= 1e-12 * scale, key


# small blocks and frequent writes: many moments at which a kill finds a write under way
MODEL = flying_beam(dt=0.05, block_steps=8, flush_seconds=0.1)


KEYS = ("time", "beams/beam/position", "beams/beam/rotation", "momentum/angular",
        "energy/strain")


def matches(run, ref, keys, steps=None):
    """The time series `keys` of `run` equal to those of the reference `ref` (its first `steps`
    steps), to round-off."""
    for key in keys:
        want = ref[key][:steps]
        scale = max(1.0, float(np.abs(want).max(initial=0.0)))
        assert run[key].shape == want.shape, key
        assert np.abs(want - run[key]).max(initial=0.0) <= 1e-12 * scale, key


def test_sigkill_at_random_moments_then_resume(tmp_path):
    """Kill `flexsat run` with SIGKILL at random moments of its first 1.2 s of writing until 10
    kills have hit a run that had written steps (at most 40 tries: a loaded machine makes the
    start-up long): the file opens, every step it claims is there, `flexsat recover` makes it
    a file plain h5py opens with those steps, and --resume finishes with the results of an
    uninterrupted run."""
    model = tmp_path / "m.toml"
    model.write_text(MODEL)
    reference = tmp_path / "ref.h5"
    assert main(["run", str(model), "-o", str(reference), "--quiet"]) == 0
    ref, _ = stored_datasets(reference)
    rng = np.random.default_rng(2026)
    out = tmp_path / "m.h5"
    cmd = [sys.executable, "-m", "flexsat", "run", str(model), "-o", str(out), "--quiet"]
    claimed = []
    for _ in range(40):
        if len(claimed) == 10:
            break
        inode = out.stat().st_ino if out.exists() else None
        proc = subprocess.Popen(cmd + ["--force"], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        started(out, inode, proc)
        time.sleep(rng.uniform(0.0, 1.2))
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        if not out.exists():
            continue
        with open_results(out) as f:
            n = len(f["time"]) if "time" in f else 0
            for name in ("beams/beam/position", "energy/kinetic"):
                if n:
                    assert len(f[name]) >= n and np.all(np.isfinite(f[name][:n]))
            if n:
                state, t, steps = read_checkpoint(f)
                assert steps <= n and t == f["time"][steps - 1]
                assert np.all(np.isfinite(state["d"]))
        assert main(["recover", str(out)]) == 0
        with h5py.File(out, "r") as f:
            assert (len(f["time"]) if "time" in f else 0) == n
            run = {key: f[key][()] for key in KEYS} if n else {}
            status = get_attrs(f)["status"]
        assert status == "interrupted" or (status == "complete" and n == len(ref["time"]))
        matches(run, ref, run.keys(), n)
        if n == 0:
            continue
        claimed.append(n)
        assert subprocess.run(cmd + ["--resume"], capture_output=True).returncode == 0
        run, status = stored_datasets(out)
        assert status == "complete"
        matches(run, ref, KEYS)
    assert len(claimed) == 10  # kills hit the run, not only its start-up
    assert len(set(claimed)) > 5  # at different moments


def test_refuses_to_overwrite_or_resume_another_model(tmp_path, capsys):
    model = tmp_path / "m.toml"
    model.write_text((EXAMPLES / "bend45.toml").read_text())
    out = tmp_path / "m.h5"
    assert main(["run", str(model), "--quiet"]) == 0
    assert main(["run", str(model), "--quiet"]) == 2
    assert "--force" in capsys.readouterr().err
    assert main(["run", str(model), "--quiet", "--force"]) == 0
    model.write_text(model.read_text().replace("steps = 12", "steps = 6"))
    assert main(["run", str(model), "--quiet", "--resume"]) == 2
    assert "differs from the run's in analysis.steps" in capsys.readouterr().err
    assert out.exists()


@pytest.mark.parametrize("every", [1, 5])
def test_a_complete_run_is_extended_by_a_longer_t_end(tmp_path, capsys, every):
    """The flying beam run to t = 10 (every step written, or every 5th), then its model given
    t_end = 20 and a comment: `--resume` continues the complete run from its last checkpoint
    and every dataset equals the run straight to 20 to 1e-12 (measured bitwise equal in both
    cases); a run that ends off the extended run's output grid (10.3 with every 5th step of
    0.1) is refused, naming its end."""
    model = tmp_path / "m.toml"

    def text(t_end):
        return flying_beam(t_end=t_end).replace("[analysis]",
                                                f"[analysis]\noutput_every = {every}")

    model.write_text(text(10.0))
    assert main(["run", str(model), "--quiet"]) == 0
    model.write_text("# the same craft, flown on to 20 s\n" + text(20.0))
    assert main(["run", str(model), "--quiet", "--resume"]) == 0
    (tmp_path / "ref.toml").write_text(text(20.0))
    assert main(["run", str(tmp_path / "ref.toml"), "--quiet"]) == 0
    run, status = stored_datasets(tmp_path / "m.h5")
    ref, _ = stored_datasets(tmp_path / "ref.h5")
    assert status == "complete" and ref.keys() == run.keys()
    assert run["time"][-1] == 20.0 and len(run["time"]) == 1 + 200 // every
    matches(run, ref, ref.keys())
    with open_results(tmp_path / "m.h5") as f:
        assert get_attrs(f)["model"] == model.read_text()  # the text that made the extension
    assert main(["run", str(model), "--quiet", "--resume"]) == 0
    assert "is complete" in capsys.readouterr().out
    if every > 1:
        model.write_text(text(10.3))
        assert main(["run", str(model), "--quiet", "--force"]) == 0
        model.write_text(text(20.0))
        assert main(["run", str(model), "--quiet", "--resume"]) == 2
        assert "the run ends at t = 10.3, which is not an output time" in \
            capsys.readouterr().err


@pytest.mark.parametrize("change, key", [
    (("dt = 0.1", "dt = 0.05"), "analysis.dt"),
    (("t_end = 1.0", "t_end = 0.5"), "analysis.t_end"),
    (("tolerance = 1.0e-10", "tolerance = 1.0e-9"), "analysis.tolerance"),
    (("GJ = 500.0", "GJ = 400.0"), "sections.beam.GJ"),
])
def test_resume_names_the_key_that_differs(tmp_path, capsys, change, key):
    """Any change but a longer t_end is refused, naming the key (a shorter t_end too: the
    file already goes further); a change of comments and layout alone is the same model."""
    model = tmp_path / "m.toml"
    base = flying_beam(t_end=1.0)
    model.write_text(base)
    assert main(["run", str(model), "--quiet"]) == 0
    assert change[0] in base
    model.write_text(base.replace(*change))
    assert main(["run", str(model), "--quiet", "--resume"]) == 2
    err = capsys.readouterr().err
    assert f"differs from the run's in {key}" in err, err
    model.write_text("# a comment\n" + base.replace("\n", "\n\n"))
    assert main(["run", str(model), "--quiet", "--resume"]) == 0
    assert "is complete" in capsys.readouterr().out
