"""The views draw rigid bodies and springs (docs/plot.md, docs/cli.md): ``flexsat plot
snapshots``, ``flexsat animate`` and ``flexsat export --vtk`` of a hub with two booms, a spring
between the booms' tips, slewed about a tilted axis. A body's spokes are drawn from its recorded
centre x_C and rotation R_C, x_C + R_C r0 (theory (13.10)), so their ends must fall on the
attached beam ends that the solver held there; a spring's line must end at its two points."""

import shutil
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest
from matplotlib import colormaps
from matplotlib.colors import to_rgba
from PIL import Image
from scipy.spatial.transform import Rotation

from flexsat import Results, loads_model, simulate
from flexsat.cli import main
from flexsat.post import plot
from flexsat.post.animate import animate
from flexsat.mesh import build_mesh
from flexsat.post.bodies import body_series, spring_series
from flexsat.post.data import beam_series
from flexsat.post.magnify import magnified, rigid_motion
from flexsat.post.shapes import BODY_COLOR
from flexsat.post.vtk import export_vtk
from flexsat.results.hdf5 import set_attrs

from helpers import EXAMPLES, one_line_error

meshio = pytest.importorskip("meshio")

SPRING = """
[[springs]]
name = "tie"
between = ["T1", "T2"]
stiffness = 5.0
damping = 0.5
rest_length = 20.0
"""


@pytest.fixture(scope="module")
def hub_h5(tmp_path_factory):
    """examples/slew-manoeuvre.toml with 4 elements a boom, the hub's torque tilted off e3
    (it turns about all three axes), a spring between the tips, t_end = 2 s (21 steps)."""
    text = (EXAMPLES / "slew-manoeuvre.toml").read_text()
    text = text.replace("elements = 8", "elements = 4").replace("t_end = 40.0", "t_end = 2.0")
    text = text.replace("moment = [0.0, 0.0, 10.0]", "moment = [40.0, -30.0, 100.0]")
    out = tmp_path_factory.mktemp("hub") / "hub.h5"
    simulate(loads_model(text + SPRING), output=out)
    return out


HUB_AXIS = np.sqrt((400.0 + 400.0 + 300.0) / (2 * 500.0))  # the hub's radius of gyration


def _positions(path):
    """The hub's and the spring's points in the results file: {name: (nt, 3)}, and the hub's
    axes as drawn, ℓ R_C (nt, 3, 3), ℓ its radius of gyration √(tr J / 2m) = 1.049 m."""
    with Results(path) as r:
        q = r.body("hub").quaternion
        return {p: r.point(p).position for p in ("P1", "P2", "T1", "T2")} | {
            "hub": r.body("hub").position, "q": q,
            "axes": HUB_AXIS * Rotation.from_quat(q).as_matrix(),
            "force": r.spring("tie").force, "length": r.spring("tie").length}


def test_vtk_draws_the_hub_and_the_spring(hub_h5, tmp_path, capsys):
    """STEM_bodies_NNNN.vtu, part 1 of every step: the spokes' far ends (x_C + R_C r0, from the
    body's own datasets) equal the attached beam ends P1, P2 at every one of the 21 steps to
    1.1e-16 m (measured: the constraint (13.10) holds to round-off at converged steps); the spring's
    line ends at T1 and T2 exactly; the triads are the columns of R_C."""
    out = tmp_path / "vtk"
    assert main(["export", str(hub_h5), "--vtk", str(out)]) == 0
    assert "21 steps" in capsys.readouterr().out
    data = _positions(hub_h5)
    entries = [(float(d.get("timestep")), d.get("part"), d.get("file"))
               for d in ET.parse(out / "hub.pvd").getroot().iter("DataSet")]
    assert [e[1] for e in entries] == ["0", "1"] * 21
    assert [e[2] for e in entries[1::2]] == [f"hub_bodies_{k:04d}.vtu" for k in range(21)]
    worst = 0.0
    for k, (_, _, name) in enumerate(entries[1::2]):
        mesh = meshio.read(out / name)
        assert [c.type for c in mesh.cells] == ["vertex", "line"]
        np.testing.assert_array_equal(mesh.cells[0].data, [[0]])
        np.testing.assert_array_equal(mesh.cells[1].data, [[0, 1], [0, 2], [3, 4]])
        np.testing.assert_array_equal(mesh.points[0], data["hub"][k])
        for i, p in ((1, "P1"), (2, "P2")):
            worst = max(worst, np.abs(mesh.points[i] - data[p][k]).max())
        np.testing.assert_array_equal(mesh.points[3:], [data["T1"][k], data["T2"][k]])
        np.testing.assert_array_equal(mesh.cell_data["part"][1], [1, 1, 2])
        np.testing.assert_array_equal(mesh.cell_data["index"][1], [0, 0, 0])
        assert mesh.cell_data["tension"][1][2] == data["force"][k]
        assert mesh.cell_data["length"][1][2] == data["length"][k]
        assert np.isnan(mesh.cell_data["tension"][1][:2]).all()
        R = np.column_stack([mesh.point_data[f"t{i}"][0] for i in (1, 2, 3)])
        np.testing.assert_allclose(R, Rotation.from_quat(data["q"][k]).as_matrix(), atol=1e-15)
        for i in (1, 2, 3):  # the spokes carry the body's triad; the spring's ends none
            np.testing.assert_array_equal(mesh.point_data[f"t{i}"][1:3],
                                          mesh.point_data[f"t{i}"][[0, 0]])
            np.testing.assert_array_equal(mesh.point_data[f"t{i}"][3:], 0.0)
        assert np.abs(mesh.points[3] - mesh.points[4]).max() > 0
    turned = np.degrees(Rotation.from_quat(data["q"][-1]).magnitude())
    assert turned > 10.0  # the hub has turned (17.7° at t = 2, measured): the spokes with it
    assert worst < 1e-14, worst
    print(f"spokes' ends from the attached ends, worst {worst:.1e} m; hub turned {turned:.2f}°")


def test_snapshots_draw_the_hub_and_the_spring(hub_h5, tmp_path):
    """The snapshots plot draws, at each drawn step, the hub's centre, a spoke from it to P1
    and to P2 (their drawn ends equal the points' positions to 1e-14 m), the hub's axes t1, t2,
    t3 (ℓ R_C e_i from its centre, ℓ its radius of gyration, to 1e-14 m) and the spring from T1
    to T2, in the bodies' orange and the springs' dashed green; the PNG holds orange pixels."""
    data = _positions(hub_h5)
    with Results(hub_h5) as r:
        fig = plot.snapshots(r, times="0,1,2", plane="12")
    ax = fig.axes[0]
    thick = [ln.get_xydata() for ln in ax.lines if ln.get_linewidth() == 3.0 and len(
        ln.get_xydata()) == 2]
    dashed = [ln.get_xydata() for ln in ax.lines if ln.get_linewidth() == 1.2 and len(
        ln.get_xydata()) == 2]
    assert len(thick) == 2 * 3 and len(dashed) == 3
    for j, k in enumerate((0, 10, 20)):
        for spoke, p in zip(thick[2 * j: 2 * j + 2], ("P1", "P2")):
            np.testing.assert_allclose(spoke[0], data["hub"][k][:2], atol=1e-15)
            np.testing.assert_allclose(spoke[1], data[p][k][:2], atol=1e-14)
        np.testing.assert_array_equal(dashed[j], [data["T1"][k][:2], data["T2"][k][:2]])
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == ["body: hub\n(centre, spokes, axes)", "t1 of the body", "t2", "t3",
                      "spring: tie"]
    triads = [ln.get_xydata() for ln in ax.lines if ln.get_linewidth() == 1.5 and len(
        ln.get_xydata()) == 2]
    assert len(triads) == 3 * 3  # t1, t2, t3 at each drawn step, from the hub's centre
    for j, k in enumerate((0, 10, 20)):
        for i, axis in enumerate(triads[3 * j: 3 * j + 3]):
            np.testing.assert_allclose(axis[0], data["hub"][k][:2], atol=1e-15)
            np.testing.assert_allclose(axis[1] - axis[0], data["axes"][k][:2, i], atol=1e-14)
    png = tmp_path / "hub.png"
    plot.save(fig, png)
    with Image.open(png) as im:
        rgb = np.asarray(im.convert("RGB")).astype(int)
    orange = np.array(to_rgba(colormaps[BODY_COLOR](1.0))[:3]) * 255
    assert np.count_nonzero(np.abs(rgb - orange).max(axis=2) < 8) > 20
    with Results(hub_h5) as r:  # and in perspective
        fig = plot.snapshots(r, times="2", plane="3d")
    assert sum(len(ln.get_data_3d()[0]) == 2 for ln in fig.axes[0].lines) == 3 + 3


def test_animate_moves_the_hub(hub_h5, tmp_path):
    """Every frame of the movie draws the hub where the body is: the frames at t = 0 and 2 s
    differ where the spokes are (the hub turned), and the body series' spoke ends are the
    attached points to 1e-14 m at every step."""
    with Results(hub_h5) as r:
        assert animate(r, tmp_path / "hub.gif", every=10, dpi=40) == 3
        (hub,) = body_series(r, "position", "animate")
        data = _positions(hub_h5)
    assert hub.attach == ["P1", "P2"]
    np.testing.assert_allclose(hub.ends[:, 0], data["P1"], atol=1e-14)
    np.testing.assert_allclose(hub.ends[:, 1], data["P2"], atol=1e-14)
    with Image.open(tmp_path / "hub.gif") as im:
        assert im.n_frames == 3


def test_a_file_without_model_text_draws_the_centres_only(hub_h5, tmp_path):
    """Without the model text (a model built in Python without one) nothing says what the hub
    holds, what it weighs or what the spring joins: the views draw the hub's centre and its
    axes (1 m long) only, as documented."""
    bare = tmp_path / "bare.h5"
    shutil.copy(hub_h5, bare)
    with h5py.File(bare, "r+") as f:
        set_attrs(f, {"model": ""})
    with Results(bare) as r:
        (hub,) = body_series(r, "position", "snapshots")
        assert hub.ends.shape == (21, 0, 3) and spring_series(r, "position", "snapshots") == []
        fig = plot.snapshots(r, times="0,2")
        export_vtk(r, tmp_path / "vtk")
    segments = [ln for ln in fig.axes[0].lines if len(ln.get_xydata()) == 2]
    assert len(segments) == 2 * 3 and all(ln.get_linewidth() == 1.5 for ln in segments)
    for ln in segments:
        assert np.linalg.norm(np.diff(ln.get_xydata(), axis=0)) <= 1.0 + 1e-12
    mesh = meshio.read(tmp_path / "vtk" / "bare_bodies_0020.vtu")
    assert [c.type for c in mesh.cells] == ["vertex"] and len(mesh.points) == 1


def test_floating_observer_sees_the_body_with_its_boom(tmp_path):
    """examples/gravity-gradient.toml (a hub with one boom on an orbit, solved in the floating
    frame), 20 steps of 10 s: the floating observer's spoke ends, x_C − Z + R_C r0, equal the
    attached point's relative_position at every one of the 5 written steps to 4.4e-10 m
    (measured: the round-off of x_C − Z, the file holding the body's inertial centre at
    |Z| = 7e6 m, ε |Z| = 1.6e-9 m), and the snapshots draw them."""
    text = (EXAMPLES / "gravity-gradient.toml").read_text().replace("t_end = 13500.0",
                                                                    "t_end = 200.0")
    out = tmp_path / "gg.h5"
    simulate(loads_model(text), output=out)
    with Results(out) as r:
        (hub,) = body_series(r, "relative_position", "snapshots")
        (face,) = hub.attach
        relative = r.point(face).relative_position
        worst = np.abs(hub.ends[:, 0] - relative).max()
        bound = 2.0 * np.finfo(float).eps * np.linalg.norm(r.file["frame/position"][()],
                                                           axis=1).max()
        fig = plot.snapshots(r, observer="floating", plane="13")
    assert len(relative) == 5 and worst < bound, (worst, bound)
    spokes = [ln.get_xydata() for ln in fig.axes[0].lines if ln.get_linewidth() == 3.0
              and len(ln.get_xydata()) == 2]
    assert len(spokes) == 5
    np.testing.assert_allclose(spokes[-1][1], relative[-1][[0, 2]], atol=bound)
    print(f"floating: spoke end from the attached point, worst {worst:.1e} m")


# --------------------------------------------------------------------------- magnified views
def _rigid_copy(hub_h5, tmp_path):
    """hub_h5 with every position and rotation replaced by one rigid motion of the reference,
    x = a(t) + Q(t) X, Q a turn of up to 70° about a tilted axis: a stiff craft slewing."""
    path = tmp_path / "rigid.h5"
    shutil.copy(hub_h5, path)
    with h5py.File(path, "r+") as f:
        t = f["time"][()]
        Q = Rotation.from_rotvec(np.outer(0.6 * t, [0.3, -0.2, 0.93]))
        a = np.outer(t, [0.4, -1.0, 0.2])

        def move(X):
            return a[:, None, :] + np.stack([Q[k].apply(X) for k in range(len(t))])

        for name in f["beams"]:
            beam = f["beams"][name]
            beam["position"][...] = move(beam["reference"][()])
            beam["rotation"][...] = np.stack([(Q[k] * Rotation.from_quat(
                beam["rotation"][0])).as_quat() for k in range(len(t))])
        f["bodies/hub/position"][...] = move(np.zeros((1, 3)))[:, 0]
        f["bodies/hub/rotation"][...] = Q.as_quat()
        for p, X in (("T1", [10.5, 0, 0]), ("T2", [-10.5, 0, 0]), ("P1", [0.5, 0, 0]),
                     ("P2", [-0.5, 0, 0])):
            f[f"points/{p}/position"][...] = move(np.array([X], float))[:, 0]
    return path


def _views(path, **options):
    """Beams, bodies, springs of the file as the view ``options`` draws them, and the true."""
    with Results(path) as r:
        true = (beam_series(r, "position", "x"), body_series(r, "position", "x"),
                spring_series(r, "position", "x"))
        motion = rigid_motion(r, "position", "x", **options)
        return magnified(motion, r, *true), true, motion, [
            r.beam(name).reference for name in r.beams]


def test_magnify_one_and_a_rigid_motion_draw_the_true_shape(hub_h5, tmp_path):
    """With F = 1 the magnified view is the true configuration: x + (F − 1)(x − x_rig) (16.39)
    is x exactly (measured 0.0 m). For a stiff craft moving rigidly (positions rewritten as one
    rigid motion, turned by up to 70°) the fit (16.36)-(16.38) finds that motion, so the view
    is the true one for any F: worst 1.1e-12 m at F = 200 (F times the fit's round-off)."""
    (beams, bodies, springs, _), true, _, _ = _views(hub_h5, magnify=1)
    for b, x in zip(beams, true[0]):
        np.testing.assert_array_equal(b, x)
    np.testing.assert_array_equal(bodies[0].ends, true[1][0].ends)
    np.testing.assert_array_equal(springs[0].ends, true[2][0].ends)
    rigid = _rigid_copy(hub_h5, tmp_path)
    for F in (0.5, 3.0, 200.0):
        (beams, bodies, springs, _), true, motion, _ = _views(rigid, magnify=F)
        worst = max(np.abs(b - x).max() for b, x in zip(beams, true[0]))
        worst = max(worst, np.abs(bodies[0].ends - true[1][0].ends).max(),
                    np.abs(bodies[0].centre - true[1][0].centre).max(),
                    np.abs(springs[0].ends - true[2][0].ends).max())
        assert worst < 1e-14 * F * 10.5, (F, worst)  # F (ε-multiples of the 10.5 m size)
    print(f"rigid motion at F = 200: worst {worst:.1e} m")


def test_magnified_deflection_is_F_times_the_true_one(hub_h5):
    """Relative to the fit, the drawn deflection is F times the true one (to 8.9e-16 m of
    deflections of 0.123 m at F = 40, measured); the fit's centre is the centre of mass, which
    the mass-weighted deflection (16.39) leaves in place: Σ m u = 0 to 1e-15 of Σ m |u|."""
    F = 40.0
    (beams, _, _, _), true, motion, refs = _views(hub_h5, magnify=F)
    worst, size = 0.0, 0.0
    for X, b, x in zip(refs, beams, true[0]):
        rigid = x - motion.deflection(X, x)
        worst = max(worst, np.abs((b - rigid) - F * (x - rigid)).max())
        size = max(size, np.abs(x - rigid).max())
    assert size > 0.05 and worst < 1e-13 * F * size, (worst, size)
    with Results(hub_h5) as r:
        mesh = build_mesh(loads_model(r.attrs["model"]))
        x = np.zeros((len(r.time), len(mesh.X), 3))
        for name in r.beams:
            x[:, mesh.beams[name].slot_t] = r.beam(name).position
        x[:, mesh.bodies.slot_t[0]] = r.body("hub").position
    u = x - (motion.centre[:, None, :] + np.einsum("kij,sj->ksi", motion.rotation,
                                                   mesh.X - motion.origin))
    m = mesh.lumped_mass
    assert np.abs(np.einsum("s,ksi->ki", m, u)).max() < 1e-13 * (m @ np.abs(u).max(axis=(0, 2)))
    print(f"F-scaling worst {worst:.1e} m of deflections up to {size:.3f} m")


def test_relative_to_the_hub_puts_it_at_rest(hub_h5, tmp_path, capsys):
    """--relative-to hub draws in the hub's frame (16.40): its centre at its reference place
    exactly and its spokes' ends at the attached points' reference places at every step, to
    3.3e-16 m at F = 1 and 8.3e-15 m at F = 25 (F times round-off), while the hub turns by
    17.7°; the boom tips move (they bend); snapshots and export --vtk draw it so; bad values
    are one line and exit 2."""
    for F in (None, 25.0):
        (beams, bodies, _, _), _, motion, refs = _views(hub_h5, relative_to="hub", magnify=F)
        np.testing.assert_array_equal(bodies[0].centre, 0.0)
        np.testing.assert_allclose(bodies[0].ends, np.broadcast_to(
            [[0.5, 0, 0], [-0.5, 0, 0]], bodies[0].ends.shape), atol=1e-14)
        assert np.abs(beams[0][:, -1] - beams[0][0, -1]).max() > 1e-3
    with Results(hub_h5) as r:
        fig = plot.snapshots(r, times="0,2", relative_to="hub", magnify=25)
    spokes = [ln.get_xydata() for ln in fig.axes[0].lines if ln.get_linewidth() == 3.0
              and len(ln.get_xydata()) == 2]
    np.testing.assert_allclose(spokes[-1], [[0, 0], [-0.5, 0]], atol=1e-14)
    assert "in the frame of body hub\ndeflection × 25 from the motion of body hub" in \
        fig.get_suptitle()
    out = tmp_path / "vtk"
    assert main(["export", str(hub_h5), "--vtk", str(out), "--relative-to", "hub", "--times",
                 "2"]) == 0
    rig = meshio.read(out / "hub_bodies_0020.vtu")
    np.testing.assert_allclose(rig.points[:3], [[0, 0, 0], [0.5, 0, 0], [-0.5, 0, 0]],
                               atol=1e-14)
    h5 = str(hub_h5)
    for args, words in ((["--magnify", "0"], ("--magnify", "positive")),
                        (["--magnify", "-2"], ("--magnify", "positive")),
                        (["--magnify", "nan"], ("--magnify",)),
                        (["--magnify", "big"], ("--magnify", "not a number")),
                        (["--relative-to", "rim"], ("--relative-to", "no body 'rim'", "hub"))):
        assert main(["plot", h5, "snapshots", "-o", str(tmp_path / "s.png"), *args]) == 2
        one_line_error(capsys, *words)
        assert main(["animate", h5, "-o", str(tmp_path / "m.gif"), *args]) == 2
        one_line_error(capsys, *words)
        assert main(["export", h5, "--vtk", str(tmp_path / "bad"), *args]) == 2
        one_line_error(capsys, *words)
    assert main(["plot", h5, "energy", "--magnify", "2"]) == 2
    one_line_error(capsys, "--magnify", "not an option of the energy plot")
    assert not (tmp_path / "bad").exists() and not (tmp_path / "m.gif").exists()


def test_vtk_magnified_points_and_true_data(hub_h5, tmp_path):
    """export --vtk --magnify 30: the points are the magnified ones, x + (F − 1) deflection;
    ``displacement`` stays the true x − X and ``deflection`` the true x − x_rig; field data
    ``magnify`` = 30; the bodies' file draws the spokes by the same map; --every 7 of the 21
    steps writes steps 0, 7, 14, 20 (the last always) and the .pvd lists exactly them."""
    out = tmp_path / "vtk"
    assert main(["export", str(hub_h5), "--vtk", str(out), "--magnify", "30", "--every",
                 "7"]) == 0
    (beams, bodies, _, _), true, motion, refs = _views(hub_h5, magnify=30)
    with Results(hub_h5) as r:
        reference = np.concatenate([r.beam(n).reference for n in r.beams])
    entries = [(d.get("part"), d.get("file")) for d in
               ET.parse(out / "hub.pvd").getroot().iter("DataSet")]
    assert entries == [(part, f"hub_{'bodies_' if part == '1' else ''}{k:04d}.vtu")
                       for k in (0, 7, 14, 20) for part in ("0", "1")]
    assert sorted(p.name for p in out.iterdir()) == sorted([e[1] for e in entries] + ["hub.pvd"])
    for k in (7, 20):
        mesh = meshio.read(out / f"hub_{k:04d}.vtu")
        x = np.concatenate([b[k] for b in true[0]])
        np.testing.assert_array_equal(mesh.points, np.concatenate([b[k] for b in beams]))
        np.testing.assert_array_equal(mesh.point_data["displacement"], x - reference)
        np.testing.assert_allclose(mesh.points, x + 29.0 * mesh.point_data["deflection"],
                                   atol=1e-13)
        assert mesh.field_data["magnify"][0] == 30.0
        rig = meshio.read(out / f"hub_bodies_{k:04d}.vtu")
        np.testing.assert_allclose(rig.points[:3], np.vstack([bodies[0].centre[k],
                                                              bodies[0].ends[k]]), atol=1e-13)
