"""Compact results files and the run's resolved settings in them (docs/results.md): a complete
file holds no chunk that SWMR appending wrote twice; /settings holds the analysis after its
defaults, the reference mass properties and the orbit, and survives --resume and recover;
the post-processing reads them, falling back to the model text for files without them."""

import h5py
import numpy as np
import pytest

from flexsat import loads_model
from flexsat.cli import main
from flexsat.mesh import build_mesh
from flexsat.post import data
from flexsat.properties import mass_properties
from flexsat.results import Results, ResultsWriter, recover
from flexsat.results import writer as writer_module
from flexsat.results.hdf5 import set_attrs
from flexsat.results.settings import read_settings

from helpers import EXAMPLES, flying_beam, same_series, stored_series


def stored_bytes(path):
    """The bytes the datasets of a closed file hold, and the file's size."""
    sizes = []
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: sizes.append(obj.id.get_storage_size())
                     if isinstance(obj, h5py.Dataset) else None)
    return sum(sizes), path.stat().st_size


def write(path, rows, block_steps, flush_seconds, pace, monkeypatch):
    """`rows` appended by a ResultsWriter at the wall times pace(k); the file's size before
    its close (all written), the bytes its datasets hold and its size after."""
    model = loads_model(flying_beam(t_end=2.0, block_steps=block_steps,
                                    flush_seconds=flush_seconds))
    clock = [0.0]
    monkeypatch.setattr(writer_module, "monotonic", lambda: clock[0])
    writer = ResultsWriter(path, model, build_mesh(model))
    for k in range(len(rows)):
        clock[0] = pace(k)
        writer.append({"time": float(k), "x": rows[k]}, {"s": np.array(float(k))})
    writer.wait()
    running = path.stat().st_size
    writer.close("complete", "")
    with h5py.File(path, "r") as f:
        assert f["x"].chunks == (block_steps, 40, 3)  # by the block, whatever the pace
        assert np.array_equal(f["x"][()], rows)
    return running, *stored_bytes(path)


def test_a_complete_file_holds_no_rewritten_chunk(tmp_path, monkeypatch):
    """A step every 1/8 s with flush_seconds = 1, whose first block sets the chunk to 8 steps,
    then a pace of 5 steps a second: most later blocks are cut by the timer mid-chunk, and
    appending writes those chunks twice. During the run that file held RUN bytes; complete, it
    is as large as the same steps written in whole blocks of 256 with no timer, to 0.1 %
    (measured: RUN = 615400 bytes, 1.67 times the complete file; the two complete files
    367742 and 367745 bytes, their datasets 346053 bytes each)."""
    rows = np.random.default_rng(1).standard_normal((400, 40, 3))  # incompressible
    cut = write(tmp_path / "cut.h5", rows, 256, 1.0,
                lambda k: k / 8 if k < 9 else 1.0 + (k - 8) / 5, monkeypatch)
    whole = write(tmp_path / "whole.h5", rows, 256, 1000.0, lambda k: k / 8, monkeypatch)
    assert cut[0] > 1.5 * cut[2]  # the space the repack removes
    assert abs(cut[2] - whole[2]) <= 1e-3 * whole[2]
    assert cut[1] == whole[1]  # the same chunks


@pytest.fixture(scope="module")
def satellite(tmp_path_factory):
    """The librating rod satellite for 300 s: (model text, results file)."""
    text = (EXAMPLES / "satellite-libration.toml").read_text().replace(
        "t_end = 11660.0", "t_end = 300.0")
    out = tmp_path_factory.mktemp("settings") / "sat.h5"
    model = tmp_path_factory.getbasetemp() / "sat.toml"
    model.write_text(text)
    assert main(["run", str(model), "-o", str(out), "--quiet"]) == 0
    return text, out


def test_the_settings_are_the_resolved_ones(satellite):
    """/settings holds the analysis after its defaults (frame "floating" with an [orbit], the
    default max_iterations), the orbit, and the mass properties of properties.py."""
    text, out = satellite
    model = loads_model(text)
    with h5py.File(out, "r") as f:
        tree = read_settings(f)
    analysis = tree["settings/analysis"]
    assert analysis["frame"] == "floating" and analysis["integrator"] == "generalized-alpha"
    assert analysis["max_iterations"] == 25 and analysis["t_end"] == 300.0
    assert analysis["dt"] == 10.0 and analysis["interpolation"] == "incremental"
    assert "spin" not in analysis and "given" not in analysis
    orbit = tree["settings/orbit"]
    assert orbit["mu"] == 3.984e14 and np.array_equal(orbit["position"], [7.0e6, 0.0, 0.0])
    assert orbit["gravity"] == "taylor2"
    mass = mass_properties(build_mesh(model))
    top = tree["settings"]
    assert top["name"] == "satellite-libration" and top["mass"] == mass.mass
    assert np.array_equal(top["inertia"], mass.inertia)
    assert np.array_equal(top["centre_of_mass"], mass.centre)


def test_settings_survive_resume_and_recover(satellite, tmp_path):
    """--resume of a run extended to 400 s rewrites /settings with the new t_end; recover of
    that file keeps them; the series equal those of the run itself."""
    text, out = satellite
    path = tmp_path / "sat.h5"
    path.write_bytes(out.read_bytes())
    model = tmp_path / "sat.toml"
    model.write_text(text.replace("t_end = 300.0", "t_end = 400.0"))
    assert main(["run", str(model), "-o", str(path), "--quiet", "--resume"]) == 0
    with h5py.File(path, "r") as f:
        assert read_settings(f)["settings/analysis"]["t_end"] == 400.0
        before = read_settings(f)
    recover(path)
    with h5py.File(path, "r") as f:
        after = read_settings(f)
    assert before.keys() == after.keys()
    for key in before:
        for name, value in before[key].items():
            assert np.array_equal(after[key][name], value), (key, name)
    same_series(stored_series(out)[0], stored_series(path)[0], 7)  # 300 s: 7 written steps


def test_post_reads_the_settings_and_falls_back_to_the_text(satellite, tmp_path):
    """With the model text emptied, μ, the frame and the name come from /settings; with
    /settings deleted (a file of an earlier version), from the model text."""
    text, out = satellite
    path = tmp_path / "sat.h5"
    path.write_bytes(out.read_bytes())
    with h5py.File(path, "r+") as f:
        set_attrs(f, {"model": ""})
    with Results(path) as r:
        assert data.model_table(r) == {}
        assert data.orbit_mu(r, "libration") == 3.984e14
        assert data.run_frame(r) == "floating" and data.model_name(r) == "satellite-libration"
    path.write_bytes(out.read_bytes())
    with h5py.File(path, "r+") as f:
        del f["settings"]
    with Results(path) as r:
        assert data.orbit_mu(r, "libration") == 3.984e14
        assert data.run_frame(r) == "floating" and data.model_name(r) == "satellite-libration"
