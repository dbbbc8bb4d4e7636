"""The user-surface verbs (docs/cli.md): info, examples, export, animate.

Each verb works on a static and a dynamic results file, and bad input is one line on stderr
with exit code 2."""

import sys
import tomllib
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest
from PIL import Image
from scipy.spatial.transform import Rotation, Slerp

from flexsat import Results, load_model, simulate
from flexsat.cli import main
from flexsat.post import animate as animate_module
from flexsat.post.animate import animate, frame_steps

from helpers import EXAMPLES, bad_results_files, one_line_error

meshio = pytest.importorskip("meshio")


@pytest.fixture(scope="module")
def flying_h5(tmp_path_factory):
    """The flying beam of seed example 5.2, as shipped: t_end = 15, 151 written steps."""
    out = tmp_path_factory.mktemp("flying") / "flying-beam-3d.h5"
    simulate(load_model(EXAMPLES / "flying-beam-3d.toml"), output=out)
    return out


@pytest.fixture(scope="module")
def static_h5(tmp_path_factory):
    out = tmp_path_factory.mktemp("static") / "bend45.h5"
    simulate(load_model(EXAMPLES / "bend45.toml"), output=out)
    return out


@pytest.fixture(scope="module")
def scissors_h5(tmp_path_factory):
    """Two beams hinged at M (a node in each beam, with its own rotation), t_end = 0.5."""
    model = load_model(EXAMPLES / "flying-scissors.toml")
    model.analysis.t_end = 0.5
    out = tmp_path_factory.mktemp("scissors") / "scissors.h5"
    simulate(model, output=out)
    return out


@pytest.fixture()
def bad_files(tmp_path):
    return bad_results_files(tmp_path)


# --------------------------------------------------------------------------- info
def test_info_dynamic(flying_h5, capsys):
    assert main(["info", str(flying_h5)]) == 0
    out = capsys.readouterr().out
    with h5py.File(flying_h5) as f:
        its, res = f["solver/iterations"][()], f["solver/residual"][()]
        t = f["time"][()]
    assert "flying-beam-3d — Free-flying flexible beam in 3D" in out
    assert "analysis   dynamic" in out
    assert "status     complete" in out
    assert f"steps      151 written, time 0 to {t[-1]:.6g}" in out
    assert "beams      1: beam (11 nodes, 10 elements)" in out
    assert "points     2: A, B" in out
    assert "/time" in out and "/energy: kinetic, potential, strain" in out
    assert "/beams/NAME: angular_velocity, position, reference" in out
    assert "strain, stress, velocity" in out
    assert (f"Newton iterations {its.sum()} in all, mean {its.mean():.3g} per written step, "
            f"max {its.max()}") in out
    assert f"max final residual {res.max():.3e} (at time {t[np.argmax(res)]:.6g})" in out
    assert "repositionings  0" in out


def test_info_static_and_failed(static_h5, tmp_path, capsys):
    assert main(["info", str(static_h5)]) == 0
    out = capsys.readouterr().out
    assert "analysis   static" in out and "load factor 0 to 1" in out
    assert "bend (9 nodes, 8 elements)" in out
    # a failed run without the repositionings attribute: status and message shown, no line
    failed = tmp_path / "failed.h5"
    failed.write_bytes(static_h5.read_bytes())
    with h5py.File(failed, "r+") as f:
        f.attrs["status"] = "failed"
        f.attrs["message"] = "step at load factor 0.5 did not converge"
        del f.attrs["repositionings"]
    assert main(["info", str(failed)]) == 0
    out = capsys.readouterr().out
    assert "status     failed: step at load factor 0.5 did not converge" in out
    assert not any(line.startswith("repositionings") for line in out.splitlines())


def test_info_before_the_first_step(tmp_path, capsys):
    """A run that has not written a step yet is a valid file: 0 steps."""
    path = tmp_path / "running.h5"
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "flexsat-results"
        f.attrs["status"] = "running"
        f.attrs["model"] = '[model]\nname = "m"\n'
        f["beams/b/reference"] = np.zeros((3, 3))
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "model      m" in out and "status     running" in out
    assert "steps      0 written" in out and "b (3 nodes, 2 elements)" in out


@pytest.mark.parametrize("kind", ["missing", "directory", "text", "foreign"])
@pytest.mark.parametrize("verb", ["info", "export", "animate"])
def test_bad_results_file(verb, kind, bad_files, tmp_path, capsys):
    extra = {"info": [], "export": ["--vtk", str(tmp_path / "vtk")],
             "animate": ["-o", str(tmp_path / "m.gif")]}[verb]
    assert main([verb, str(bad_files[kind]), *extra]) == 2
    one_line_error(capsys, str(bad_files[kind]))


# --------------------------------------------------------------------------- examples
def test_examples_list(capsys):
    assert main(["examples"]) == 0
    lines = capsys.readouterr().out.splitlines()
    shipped = sorted(p for p in EXAMPLES.iterdir() if p.name.endswith(".toml"))
    assert len(lines) == len(shipped)
    for line, path in zip(lines, sorted(shipped, key=lambda p: p.name)):
        model = tomllib.loads(path.read_text())["model"]
        name, description = line.split(maxsplit=1)
        assert name == path.name.removesuffix(".toml") == model["name"]
        assert description == model["description"]


def test_examples_copy(tmp_path, capsys):
    target_dir = tmp_path / "new" / "dir"
    assert main(["examples", "bend45", "--to", str(target_dir)]) == 0
    target = target_dir / "bend45.toml"
    assert capsys.readouterr().out.strip() == str(target)
    assert target.read_text() == (EXAMPLES / "bend45.toml").read_text()
    assert load_model(target).name == "bend45"
    target.write_text("# mine\n")
    assert main(["examples", "bend45.toml", "--to", str(target_dir)]) == 2
    one_line_error(capsys, str(target), "--force")
    assert target.read_text() == "# mine\n"
    assert main(["examples", "bend45", "--to", str(target_dir), "--force"]) == 0
    assert target.read_text() == (EXAMPLES / "bend45.toml").read_text()
    # NAME alone prints the model text
    capsys.readouterr()
    assert main(["examples", "flying-beam-3d"]) == 0
    assert capsys.readouterr().out == (EXAMPLES / "flying-beam-3d.toml").read_text()


def test_examples_bad(tmp_path, capsys):
    assert main(["examples", "nope", "--to", str(tmp_path)]) == 2
    one_line_error(capsys, "'nope'", "bend45", "flying-beam-3d", "satellite-libration")
    assert main(["examples", "--to", str(tmp_path)]) == 2
    one_line_error(capsys, "NAME")
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["examples", "bend45", "--to", str(blocker)]) == 2
    one_line_error(capsys, "not a directory")
    assert not list(tmp_path.glob("*.toml"))


# --------------------------------------------------------------------------- export
def _pvd(path):
    return [(float(d.get("timestep")), d.get("file"))
            for d in ET.parse(path).getroot().iter("DataSet")]


def test_export_flying_beam(flying_h5, tmp_path, capsys):
    out = tmp_path / "vtk" / "deep"
    assert main(["export", str(flying_h5), "--vtk", str(out)]) == 0
    assert "151 steps" in capsys.readouterr().out
    series = _pvd(out / "flying-beam-3d.pvd")
    with h5py.File(flying_h5) as f:
        t = f["time"][()]
        beam = {k: v[()] for k, v in f["beams/beam"].items()}
    assert len(series) == 151 and len(list(out.glob("*.vtu"))) == 151
    np.testing.assert_array_equal([s[0] for s in series], t)
    for k, (time, name) in enumerate(series):
        mesh = meshio.read(out / name)
        assert len(mesh.points) == 11
        assert len(mesh.cells) == 1 and mesh.cells[0].type == "line"
        assert len(mesh.cells[0].data) == 10
        np.testing.assert_array_equal(mesh.cells[0].data, np.column_stack([np.arange(10),
                                                                           np.arange(1, 11)]))
        assert mesh.field_data["TimeValue"][0] == time
        if k == 100:
            step = mesh
    # one displacement value, and the other fields, against the results file (step 100)
    k = 100
    np.testing.assert_array_equal(step.points, beam["position"][k])
    assert step.point_data["displacement"][7, 1] == beam["position"][k, 7, 1] \
        - beam["reference"][7, 1]
    np.testing.assert_array_equal(step.point_data["velocity"], beam["velocity"][k])
    R = Rotation.from_quat(beam["rotation"][k]).as_matrix()
    for i in range(3):
        np.testing.assert_allclose(step.point_data[f"t{i + 1}"], R[:, :, i], atol=1e-15)
    cell = {key: v[0] for key, v in step.cell_data.items()}
    np.testing.assert_array_equal(cell["strain"], beam["strain"][k][:, :3])
    np.testing.assert_array_equal(cell["curvature"], beam["strain"][k][:, 3:])
    np.testing.assert_array_equal(cell["N"], beam["stress"][k][:, :3])
    np.testing.assert_array_equal(cell["M"], beam["stress"][k][:, 3:])
    e = 4  # spatial resultants with Λ_mid = scipy's Slerp of the element's nodes at 1/2
    mid = Slerp([0.0, 1.0], Rotation.from_quat(beam["rotation"][k, e:e + 2]))(0.5)
    np.testing.assert_allclose(cell["n"][e], mid.apply(beam["stress"][k, e, :3]), rtol=1e-12,
                               atol=1e-12 * np.abs(beam["stress"][k, e, :3]).max())
    np.testing.assert_allclose(cell["m"][e], mid.apply(beam["stress"][k, e, 3:]), rtol=1e-12,
                               atol=1e-12 * np.abs(beam["stress"][k, e, 3:]).max())
    np.testing.assert_allclose(np.linalg.norm(cell["n"], axis=1),
                               np.linalg.norm(cell["N"], axis=1), rtol=1e-12)


def test_export_two_beams_ascii(scissors_h5, tmp_path):
    binary, text = tmp_path / "binary", tmp_path / "ascii"
    assert main(["export", str(scissors_h5), "--vtk", str(binary)]) == 0
    assert main(["export", str(scissors_h5), "--vtk", str(text), "--ascii"]) == 0
    assert "format=\"ascii\"" in (text / "scissors_0003.vtu").read_text()
    assert "format=\"binary\"" in (binary / "scissors_0003.vtu").read_text()
    with h5py.File(scissors_h5) as f:
        n = len(f["time"])
        lower, upper = f["beams/lower/position"][()], f["beams/upper/position"][()]
    assert len(_pvd(binary / "scissors.pvd")) == n == 11
    a, b = meshio.read(binary / "scissors_0010.vtu"), meshio.read(text / "scissors_0010.vtu")
    assert len(a.points) == 10 and len(a.cells[0].data) == 8  # 5 + 5 nodes, 4 + 4 elements
    np.testing.assert_array_equal(a.points, np.concatenate([lower[-1], upper[-1]]))
    np.testing.assert_array_equal(a.cells[0].data[4], [5, 6])  # the upper beam's first element
    np.testing.assert_array_equal(a.cell_data["beam"][0], [0] * 4 + [1] * 4)
    np.testing.assert_array_equal(a.points, b.points)
    for key in a.point_data:
        np.testing.assert_array_equal(a.point_data[key], b.point_data[key])
    for key in a.cell_data:
        np.testing.assert_array_equal(a.cell_data[key][0], b.cell_data[key][0])


def test_export_bad_directory(flying_h5, tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["export", str(flying_h5), "--vtk", str(blocker)]) == 2
    one_line_error(capsys, "--vtk")


# --------------------------------------------------------------------------- animate
def test_animate_flying_beam_gif(flying_h5, tmp_path, capsys):
    movie = tmp_path / "flying.gif"
    assert main(["animate", str(flying_h5), "-o", str(movie), "--every", "2", "--dpi", "50",
                 "--fps", "25"]) == 0
    assert "76 frames" in capsys.readouterr().out
    with Image.open(movie) as im:
        assert im.n_frames >= 50
        assert im.n_frames == 76  # steps 0, 2, ..., 150: every frame differs (its time label)
        assert im.info["duration"] == 40


def test_animate_3d_and_static(flying_h5, static_h5, tmp_path):
    with Results(flying_h5) as r:
        assert animate(r, tmp_path / "a.gif", plane="3d", every=30, dpi=40) == 6  # 0, 30, ..., 150
    with Results(static_h5) as r:
        assert animate(r, tmp_path / "b.gif", plane="13", dpi=40) == len(r.time)
    for name, frames in (("a.gif", 6), ("b.gif", 13)):
        with Image.open(tmp_path / name) as im:
            assert im.n_frames == frames


def test_frame_steps():
    assert frame_steps(1) == [0]
    assert frame_steps(151) == list(range(151))
    assert frame_steps(151, every=2) == list(range(0, 151, 2))
    assert frame_steps(10, every=4) == [0, 4, 8, 9]
    steps = frame_steps(10001)
    assert steps[0] == 0 and steps[-1] == 10000 and len(steps) <= 301


def test_animate_bad(flying_h5, tmp_path, monkeypatch, capsys):
    h5 = str(flying_h5)
    assert main(["animate", h5, "-o", str(tmp_path / "m.avi")]) == 2
    one_line_error(capsys, "-o", ".gif or .mp4")
    assert main(["animate", h5, "-o", str(tmp_path / "m.gif"), "--plane", "xy"]) == 2
    one_line_error(capsys, "--plane")
    assert main(["animate", h5, "-o", str(tmp_path / "m.gif"), "--observer", "floating"]) == 2
    one_line_error(capsys, "--observer", "inertial frame")
    assert main(["animate", h5, "-o", str(tmp_path / "m.gif"), "--fps", "0"]) == 2
    one_line_error(capsys, "--fps")
    assert main(["animate", h5, "-o", str(tmp_path / "m.gif"), "--every", "0"]) == 2
    one_line_error(capsys, "--every")
    # neither an ffmpeg on PATH nor imageio-ffmpeg (None in sys.modules: its import fails)
    monkeypatch.setattr(animate_module.shutil, "which", lambda name: None)
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    assert main(["animate", h5, "-o", str(tmp_path / "m.mp4")]) == 2
    one_line_error(capsys, "ffmpeg", 'pip install "flexsat[movies]"')
    assert not list(tmp_path.iterdir())


def test_animate_mp4(flying_h5, tmp_path, monkeypatch):
    """MP4 without an ffmpeg on PATH, through imageio-ffmpeg's binary (the movies and test
    extras): every 10th of the 151 written steps, 0, 10, ..., 150, is one of the 16 frames of
    the H.264 movie, 0.8 s at 20 frames per second, as ffmpeg itself counts them."""
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    monkeypatch.setattr(animate_module.shutil, "which", lambda name: None)
    assert animate_module.ffmpeg() == imageio_ffmpeg.get_ffmpeg_exe()
    movie = tmp_path / "flying.mp4"
    assert main(["animate", str(flying_h5), "-o", str(movie), "--every", "10", "--dpi",
                 "50"]) == 0
    assert imageio_ffmpeg.count_frames_and_secs(str(movie)) == (16, pytest.approx(0.8))
    reader = imageio_ffmpeg.read_frames(str(movie))
    meta = next(reader)
    assert meta["codec"].startswith("h264") and meta["fps"] == 20.0
    width, height = meta["size"]
    assert width % 2 == 0 and height % 2 == 0  # yuv420p
    frames = [np.frombuffer(f, np.uint8).reshape(height, width, 3) for f in reader]
    assert len(frames) == 16
    assert not np.array_equal(frames[0], frames[-1])  # the beam moves


def test_export_every_and_times(flying_h5, tmp_path, capsys):
    """--every 40 of the 151 steps writes steps 0, 40, 80, 120, 150 (the last always); --times
    the nearest written steps (t = 0.1 apart: 2.96 -> step 30, 15 -> 150); the .pvd lists
    exactly those files, at their times, and a new export removes the earlier one's other
    files; both options, a time outside the run or --every 0 are one line and exit 2."""
    out = tmp_path / "vtk"
    with h5py.File(flying_h5) as f:
        t = f["time"][()]
    for args, chosen in ((["--every", "40"], [0, 40, 80, 120, 150]),
                         (["--times", "2.96,15,0.04"], [0, 30, 150])):
        assert main(["export", str(flying_h5), "--vtk", str(out), *args]) == 0
        assert f"({len(chosen)} steps)" in capsys.readouterr().out
        series = _pvd(out / "flying-beam-3d.pvd")
        assert [s[1] for s in series] == [f"flying-beam-3d_{k:04d}.vtu" for k in chosen]
        np.testing.assert_array_equal([s[0] for s in series], t[chosen])
        assert sorted(p.name for p in out.glob("*.vtu")) == [s[1] for s in series]
    for args, words in ((["--every", "2", "--times", "1"], ("--every", "--times")),
                        (["--times", "15.2"], ("--times", "outside")),
                        (["--times", "-1"], ("--times", "outside")),
                        (["--every", "0"], ("--every", "positive"))):
        assert main(["export", str(flying_h5), "--vtk", str(tmp_path / "bad"), *args]) == 2
        one_line_error(capsys, *words)
    assert not (tmp_path / "bad").exists()
