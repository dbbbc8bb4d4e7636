"""The buffered results writer: blocks, the [output] policy, checkpoint slots that survive a
torn write, checksummed time series, and files of the earlier layout (one checkpoint per
step)."""

import signal
import subprocess
import sys

import h5py
import numpy as np
import pytest

from flexsat import Results, load_model, loads_model, simulate
from flexsat.cli import main
from flexsat.mesh import build_mesh
from flexsat.results import ResultsWriter
from flexsat.results import writer as writer_module
from flexsat.results.checkpoint import read_checkpoint
from flexsat.results.hdf5 import get_attrs

from helpers import KILLED_RUN, flying_beam, same_series, stored_series

# the flying beam for 2 s: 21 written steps of a dynamic run (integrator state to checkpoint)
FLYING = flying_beam(t_end=2.0)
STEPS = 21


def with_output(block_steps, flush_seconds):
    return flying_beam(t_end=2.0, block_steps=block_steps, flush_seconds=flush_seconds)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "ref.h5"
    simulate(loads_model(FLYING), output=out)
    return stored_series(out)[0]


@pytest.mark.parametrize("block_steps, flush_seconds, kill_at, when, written", [
    (4, 1000.0, 7, "written", {8}),  # killed right after a block was written
    (4, 1000.0, 7, "handed", {4, 8}),  # ... while the writer thread may still write it
    (4, 1000.0, 9, "written", {8}),  # killed inside a block: its steps are lost
    (1, 1000.0, 5, "written", {6}),  # block_steps = 1: every step written
    (1000, 0.0, 5, "written", {6}),  # flush_seconds = 0: every step written
])
def test_killed_run_holds_exactly_the_written_blocks(tmp_path, reference, block_steps,
                                                     flush_seconds, kill_at, when, written):
    """SIGKILL after step `kill_at`, once the writer thread has written what it was given
    or at once: the file holds the written blocks, every dataset with the same steps as
    /time, the checkpoint of their last step; --resume completes the run."""
    model = tmp_path / "m.toml"
    model.write_text(with_output(block_steps, flush_seconds))
    out = tmp_path / "m.h5"
    run = subprocess.run([sys.executable, "-c", KILLED_RUN, str(model), str(out), str(kill_at),
                          when])
    assert run.returncode == -signal.SIGKILL
    data, (state, time, steps) = stored_series(out)
    assert steps in written
    same_series(data, reference, steps)
    assert time == reference["time"][steps - 1]
    assert np.all(np.isfinite(state["d"]))
    simulate(load_model(model), output=out, resume=True)
    data, _ = stored_series(out)
    same_series(data, reference)


def test_torn_checkpoint_write_falls_back_to_the_other_slot(tmp_path, reference):
    """Garbage in the newer slot, its validity marker cleared (a kill while it was written):
    the older slot is the checkpoint, --resume keeps the steps up to it and reproduces the
    run."""
    model = loads_model(with_output(4, 1000.0))
    out = tmp_path / "m.h5"
    simulate(model, output=out)
    with h5py.File(out, "r+") as f:
        valid = f["checkpoint/valid"][()]
        assert sorted(valid) == [STEPS - 1, STEPS]  # the close, and the block before it
        newer = f[f"checkpoint/slot{int(np.argmax(valid))}"]
        garbage = np.random.default_rng(1).bytes(newer.dtype.itemsize)
        newer[()] = np.frombuffer(garbage, newer.dtype)[0]
        f["checkpoint/valid"][int(np.argmax(valid))] = 0
        f["checkpoint/history_steps"].resize((0,))  # the slots alone
    state, time, steps = stored_series(out)[1]
    assert steps == STEPS - 1 and time == reference["time"][STEPS - 2]
    assert np.all(np.isfinite(state["d"]))
    with h5py.File(out, "r+") as f:  # a marker that claims more steps than /time holds
        f["checkpoint/valid"][int(np.argmin(f["checkpoint/valid"][()]))] = STEPS + 3
    assert stored_series(out)[1][2] == STEPS - 1
    writer = ResultsWriter(out, model, build_mesh(model), resume=True)
    assert len(writer.file["time"]) == STEPS - 1
    writer.close("failed", "interrupted")
    simulate(model, output=out, resume=True)
    same_series(stored_series(out)[0], reference)


def test_every_time_series_is_compressed_and_checksummed(tmp_path):
    """fletcher32 and gzip on every time series, chunked by the block, also after a resume;
    the checkpoint holds fixed-shape slots and its history."""
    model = loads_model(with_output(8, 1000.0))
    out = tmp_path / "m.h5"
    simulate(model, output=out)
    for resumed in (False, True):
        if resumed:
            simulate(model, output=out, resume=True)
        found = []

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and obj.maxshape[:1] == (None,):
                found.append(name)
                assert obj.fletcher32 and obj.compression == "gzip" and obj.shuffle, name
                # the checkpoint's history: an entry a chunk
                assert obj.chunks[0] == (1 if name.startswith("checkpoint/") else 8), name

        with h5py.File(out, "r") as f:
            f.visititems(visit)
            slots = f["checkpoint/slot0"], f["checkpoint/slot1"]
            assert slots[0].shape == slots[1].shape == () and slots[0].dtype == slots[1].dtype
            assert slots[0].dtype["d"].shape == (11, 3)
        assert "time" in found and "beams/beam/rotation" in found and len(found) > 15


def test_the_old_layout_is_read_and_resumed(tmp_path, reference):
    """A file of the earlier layout (/checkpoint a time series, one state per step) reads as
    before, and --resume continues it from its last step into the new layout."""
    model = loads_model(with_output(4, 1000.0))
    out = tmp_path / "m.h5"
    simulate(model, output=out)
    old = tmp_path / "old.h5"
    with h5py.File(out, "r") as src, h5py.File(old, "w", libver="latest") as dst:
        n = 12
        dst.attrs.update(get_attrs(src) | {"status": "failed"})
        for name, value in stored_series(out)[0].items():
            dst.create_dataset(name, data=value[:n], maxshape=(None,) + value.shape[1:])
        for name in src["beams"]:
            dst[f"beams/{name}/reference"] = src[f"beams/{name}/reference"][()]
        # the state after step n from a run killed there; before it, garbage
        model_n = tmp_path / "n.toml"
        model_n.write_text(with_output(1, 1000.0))
        subprocess.run([sys.executable, "-c", KILLED_RUN, str(model_n), str(tmp_path / "n.h5"),
                        str(n - 1)])
        states = stored_series(tmp_path / "n.h5")[1][0]
        for name, value in states.items():
            steps = np.repeat(np.asarray(value)[None], n, axis=0)
            steps[:-1] = -1
            dst.create_dataset(f"checkpoint/{name}", data=steps,
                               maxshape=(None,) + steps.shape[1:])
    with Results(old) as r:
        assert np.array_equal(r.time, reference["time"][:n])
        assert np.array_equal(r.beam("beam").position, reference["beams/beam/position"][:n])
    state, time, steps = stored_series(old)[1]
    assert steps == n and time == reference["time"][n - 1]
    old.with_suffix(".toml").write_text(with_output(4, 1000.0))
    assert main(["run", str(old.with_suffix(".toml")), "--resume", "--quiet"]) == 0
    same_series(stored_series(old)[0], reference)
    with h5py.File(old, "r") as f:
        assert get_attrs(f)["status"] == "complete" and "valid" in f["checkpoint"]


def test_the_time_trigger_and_the_chunk_length(tmp_path, monkeypatch):
    """A step every 1/8 s, flush_seconds = 1: the first write comes 1 s after the first step
    and sets the chunk to the 8 steps a second; later blocks end at multiples of 8. The
    complete file is repacked in chunks of the block (256 steps)."""
    model = loads_model(with_output(256, 1.0))
    clock = [0.0]
    monkeypatch.setattr(writer_module, "monotonic", lambda: clock[0])
    writer = ResultsWriter(tmp_path / "m.h5", model, build_mesh(model))
    written = []
    for k in range(30):
        clock[0] = k / 8
        writer.append({"time": k / 8, "x": np.full(3, k)}, {"s": np.array(float(k))})
        written.append(writer.count)
    assert written == [0] * 8 + [9] * 7 + [16] * 8 + [24] * 7
    assert writer.file["x"].chunks == (8, 3) and writer.file["time"].chunks == (8,)
    writer.close("complete", "")
    with h5py.File(tmp_path / "m.h5", "r") as f:
        assert f["x"].chunks == (256, 3) and f["time"].chunks == (256,)
        assert np.array_equal(f["x"][:, 0], np.arange(30))
        assert read_checkpoint(f)[1:] == (29 / 8, 30)


def test_a_run_without_a_written_step(tmp_path, capsys):
    """A run killed before its first write leaves a closed file (no SWMR flag to trip a plain
    reader); a run that fails there has status failed; readers say it holds no step; --resume
    runs it from the start."""
    model = tmp_path / "m.toml"
    model.write_text(with_output(1000, 1000.0))
    out = tmp_path / "m.h5"
    run = subprocess.run([sys.executable, "-c", KILLED_RUN, str(model), str(out), "5",
                          "written"])
    assert run.returncode == -signal.SIGKILL
    with h5py.File(out, "r") as f:
        assert get_attrs(f)["status"] == "running" and "time" not in f
    m = load_model(model)
    ResultsWriter(out, m, build_mesh(m)).close("failed", "step at time 0 failed")
    with pytest.raises(KeyError, match="no written step"):
        Results(out)
    assert main(["info", str(out)]) == 0
    text = capsys.readouterr().out
    assert "status     failed: step at time 0 failed" in text and "steps      0 written" in text
    assert main(["plot", str(out), "energy"]) == 2
    assert "no written step" in capsys.readouterr().err
    assert main(["run", str(model), "--resume", "--quiet"]) == 0
    with Results(out) as r:
        assert r.attrs["status"] == "complete" and len(r.time) == STEPS
