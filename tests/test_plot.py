"""flexsat plot (docs/plot.md): every kind renders for a static and a dynamic results file,
the options work, and bad input is one line on stderr with exit code 2."""

import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest
from matplotlib.figure import Figure

from flexsat import Results, load_model, loads_model, simulate
from flexsat.cli import main
from flexsat.post import orbit, orbit_plots, plot
from flexsat.post.data import nearest_steps

from helpers import EXAMPLES

KINDS = ["energy", "momentum", "trajectory", "snapshots", "iterations"]


@pytest.fixture(scope="module")
def static_h5(tmp_path_factory):
    out = tmp_path_factory.mktemp("static") / "bend45.h5"
    assert main(["run", str(EXAMPLES / "bend45.toml"), "-o", str(out), "--quiet"]) == 0
    return out


@pytest.fixture(scope="module")
def dynamic_h5(tmp_path_factory):
    """The flying beam, shortened to t_end = 2 (inertial frame)."""
    out = tmp_path_factory.mktemp("dynamic") / "flying.h5"
    model = load_model(EXAMPLES / "flying-beam-3d.toml")
    model.analysis.t_end = 2.0
    simulate(model, output=out)
    return out


@pytest.fixture(scope="module")
def floating_h5(tmp_path_factory):
    """The flying beam in the floating frame, t_end = 1."""
    text = (EXAMPLES / "flying-beam-3d.toml").read_text()
    text = text.replace('frame = "inertial"', 'frame = "floating"').replace("t_end = 15.0",
                                                                            "t_end = 1.0")
    model = loads_model(text)
    assert model.analysis.frame == "floating"
    out = tmp_path_factory.mktemp("floating") / "flying-floating.h5"
    simulate(model, output=out)
    return out


@pytest.fixture(scope="module")
def satellite_h5(tmp_path_factory):
    """The librating beam satellite, shortened to t_end = 600 s (dt = 10 s, every 5th written)."""
    model = load_model(EXAMPLES / "satellite-libration.toml")
    model.analysis.t_end = 600.0
    out = tmp_path_factory.mktemp("satellite") / "satellite.h5"
    simulate(model, output=out)
    return out


def _plot(capsys, *argv):
    capsys.readouterr()
    rc = main(["plot", *map(str, argv)])
    return rc, capsys.readouterr()


@pytest.mark.parametrize("suffix", [".png", ".svg"])
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("which", ["static", "dynamic"])
def test_every_kind_renders(which, kind, suffix, request, tmp_path, capsys):
    results = request.getfixturevalue(f"{which}_h5")
    out = tmp_path / f"{which}-{kind}{suffix}"
    rc, cap = _plot(capsys, results, kind, "-o", out)
    assert rc == 0, cap.err
    assert out.is_file() and out.stat().st_size > 0
    assert cap.out.strip() == str(out) and cap.err == ""
    head = out.read_bytes()[:200]
    assert head.startswith(b"\x89PNG") if suffix == ".png" else b"<svg" in out.read_bytes()[:2000]


@pytest.mark.parametrize("suffix", [".png", ".svg"])
@pytest.mark.parametrize("kind,options", [
    ("libration", []),
    ("libration", ["--reference"]),
    ("orbit", []),
    ("orbit", ["--times", "0,300,600"]),
])
def test_orbit_kinds_render(satellite_h5, kind, options, suffix, tmp_path, capsys):
    out = tmp_path / f"{kind}{suffix}"
    rc, cap = _plot(capsys, satellite_h5, kind, "-o", out, *options)
    assert rc == 0, cap.err
    assert cap.out.strip() == str(out) and cap.err == ""
    head = out.read_bytes()[:2000]
    assert head.startswith(b"\x89PNG") if suffix == ".png" else b"<svg" in head


def test_fold_degrees():
    assert orbit.fold_degrees([0.0, 45.0, 90.0, -90.0, 100.0, -100.0, 270.0, 180.0, 360.5]) \
        == pytest.approx([0.0, 45.0, 90.0, 90.0, -80.0, 80.0, 90.0, 0.0, 0.5])
    t, y = orbit_plots.break_wraps([0, 1, 2, 3], [80.0, 89.0, -88.0, -80.0])
    assert np.isnan(t[2]) and np.isnan(y[2]) and len(t) == 5  # no line across the axes


def test_libration_angle_and_reference(satellite_h5):
    with Results(satellite_h5) as r:
        _, lam = orbit.libration_series(r)
        x, Z = r.beam("beam").position, r.file["frame/position"][()]
        chord = x[:, -1] - x[:, 0]  # from the local vertical Z/|Z| to the chord, about e3
        assert lam == pytest.approx([np.arctan2(np.cross(z, c)[2], z @ c)
                                     for z, c in zip(Z, chord)], abs=1e-14)
        assert orbit.libration_angle(Z[0], chord[0]) == pytest.approx(lam[0], abs=1e-15)
        assert np.degrees(lam[0]) == pytest.approx(45.0, abs=1e-9)  # beam at 45° to Z(0) = e1
        _, ode = orbit.libration_reference(r)
        assert ode[0] == pytest.approx(lam[0], abs=1e-12)
        assert np.degrees(np.abs(lam - ode)).max() < 0.01  # rigid-rod equation 5.4, 600 s
        assert np.degrees(lam[-1]) < 40.0  # and it did librate
        fig = plot.plot(r, "libration")
        assert len(fig.axes) == 1
        assert fig.axes[0].get_xlabel() == "time"
        assert "(−90°, 90°]" in fig.axes[0].get_ylabel()
        assert "180°" in fig.axes[0].get_ylabel()  # says why
        line = fig.axes[0].lines[0]
        assert np.allclose(line.get_ydata(), np.degrees(lam))  # |λ| < 90°: nothing folded
        fig = plot.libration(r, reference=True)
        assert len(fig.axes) == 2  # λ and eq. 18.4; their difference
        assert [h.get_label() for h in fig.axes[0].get_legend().legend_handles] == \
            ["flexsat", "rigid body, eq. 18.4"]
        assert np.abs(fig.axes[1].lines[0].get_ydata()).max() < 0.01


def test_orbit_plot(satellite_h5):
    from matplotlib.patches import Circle

    with Results(satellite_h5) as r:
        fig = plot.orbit(r, times="0,600")
        path, hist = fig.axes[:2]
        assert path.get_aspect() == 1.0  # equal scale
        discs = [p for p in path.patches if isinstance(p, Circle)]
        assert len(discs) == 1 and discs[0].radius == orbit_plots.EARTH_RADIUS  # r = 7e6 > 6.371e6
        Z = r.file["frame/position"][()]
        far = path.lines[0]
        assert np.array_equal(far.get_xdata(), Z[:, 0]) and far.get_label() == "far field Z(t)"
        beams = [ln for ln in path.lines if len(ln.get_xdata()) == 5]  # 4 elements, 5 nodes
        assert len(beams) == 2  # at t = 0 and 600
        labels = [ln.get_label() for ln in hist.lines]
        assert labels == ["radius |Z|", "semi-major axis a"]
        radius = hist.lines[0].get_ydata()
        assert radius == pytest.approx(7.0e6, rel=1e-7)  # circular orbit
        ecc = fig.axes[2].lines[0].get_ydata()  # the eccentricity's own axis
        assert np.max(ecc) < 1e-6
        assert plot.orbit(r).axes[0].lines  # default: 12 instants, fewer written steps here


def test_central_body_marker_where_the_disc_would_hide_the_path(satellite_h5, tmp_path):
    """An orbit inside 6371 km (a test model): the central body is a marker, not a disc."""
    out = tmp_path / "low.h5"
    shutil.copy(satellite_h5, out)
    with h5py.File(out, "r+") as f:
        f["frame/position"][...] *= 0.5  # r = 3.5e6
    with Results(out) as r:
        path = plot.orbit(r).axes[0]
        assert not path.patches
        assert any(ln.get_label() == "central body" for ln in path.lines)


def test_default_output_beside_the_results(dynamic_h5, tmp_path, capsys):
    results = tmp_path / "run.h5"
    shutil.copy(dynamic_h5, results)
    rc, cap = _plot(capsys, results, "energy")
    assert rc == 0, cap.err
    assert (tmp_path / "run_energy.png").stat().st_size > 0
    assert cap.out.strip() == str(tmp_path / "run_energy.png")


@pytest.mark.parametrize("options", [
    ["--times", "0,0.5,1.04,2"],
    ["--times", "0.3", "--plane", "23"],
    ["--plane", "13"],
    ["--plane", "3d", "--trace", "B"],
    ["--times", "0, 1, 2", "--plane", "3d", "--observer", "inertial"],
])
def test_snapshot_options(dynamic_h5, tmp_path, capsys, options):
    out = tmp_path / "s.pdf"
    rc, cap = _plot(capsys, dynamic_h5, "snapshots", "-o", out, *options)
    assert rc == 0, cap.err
    assert out.read_bytes().startswith(b"%PDF")


@pytest.mark.parametrize("kind,options", [
    ("snapshots", ["--observer", "floating"]),
    ("snapshots", ["--observer", "floating", "--plane", "3d", "--trace", "A,B"]),
    ("trajectory", ["--observer", "floating", "--plane", "23"]),
    ("trajectory", ["--points", "B", "--plane", "3d"]),
])
def test_floating_observer(floating_h5, tmp_path, capsys, kind, options):
    out = tmp_path / "f.png"
    rc, cap = _plot(capsys, floating_h5, kind, "-o", out, *options)
    assert rc == 0, cap.err
    assert out.stat().st_size > 0


def test_static_time_axis_is_the_load_factor(static_h5, dynamic_h5):
    with Results(static_h5) as r:
        for kind in ("energy", "momentum", "iterations"):
            assert plot.plot(r, kind).axes[-1].get_xlabel() == "load factor"
        fig = plot.snapshots(r)
        assert any("λ = 1" == t.get_text() for t in fig.axes[0].texts)
    with Results(dynamic_h5) as r:
        assert plot.energy(r).axes[0].get_xlabel() == "time"


def test_python_api(dynamic_h5, tmp_path):
    with Results(dynamic_h5) as r:
        for kind in KINDS:
            assert isinstance(plot.plot(r, kind), Figure)
        assert nearest_steps(r, "0,1.04,2") == [0, 10, 20]  # dt = 0.1, every step written
        assert nearest_steps(r, [2.0, 2.0, 0.01]) == [0, 20]  # sorted, each step once
        assert len(nearest_steps(r, None)) == 9  # default: 9 evenly spaced
        fig = plot.snapshots(r, times="0,1,2", plane="12")
        labels = sorted(t.get_text() for t in fig.axes[0].texts)
        assert labels == ["t = 0", "t = 1", "t = 2"]
        ax = fig.axes[0]
        assert ax.get_xlabel() == "e1" and ax.get_ylabel() == "e2"
        assert ax.get_aspect() == 1.0  # equal scale
        plot.save(fig, tmp_path / "api.svg")
        assert (tmp_path / "api.svg").stat().st_size > 0


def test_no_pyplot_no_window(dynamic_h5, tmp_path):
    """The command line renders without pyplot (no GUI backend, no window), end to end."""
    code = ("import sys; from flexsat.cli import main; "
            f"rc = main(['plot', {str(dynamic_h5)!r}, 'snapshots', '--plane', '3d', '-o', "
            f"{str(tmp_path / 'x.png')!r}]); "
            "assert 'matplotlib.pyplot' not in sys.modules; sys.exit(rc)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={"MPLBACKEND": "tkagg", "PATH": "", "DISPLAY": ""}, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "x.png").stat().st_size > 0


# --------------------------------------------------------------------------- bad input
def _without(*paths):
    """A copy of the dynamic results file that lacks ``paths``."""
    def make(tmp, dynamic):
        out = tmp / "partial.h5"
        shutil.copy(dynamic, out)
        with h5py.File(out, "r+") as f:
            for p in paths:
                del f[p]
        return out
    return make


def _toml(tmp, dynamic):
    out = tmp / "model.toml"
    out.write_text('[model]\nname = "x"\n')
    return out


def _foreign(tmp, dynamic):
    out = tmp / "foreign.h5"
    with h5py.File(out, "w") as f:
        f["data"] = [1.0, 2.0]
    return out


def _no_step(tmp, dynamic):
    out = tmp / "empty.h5"
    with h5py.File(out, "w") as f:
        f.attrs["format"] = "flexsat-results"
    return out


D, S = "dynamic", "static"
BAD = {  # case: (results file, KIND and options); a callable makes the file in tmp_path
    "missing file": (lambda tmp, d: tmp / "nope.h5", ["energy"]),
    "a directory": (lambda tmp, d: tmp, ["energy"]),
    "not hdf5": (_toml, ["energy"]),
    "not a flexsat file": (_foreign, ["energy"]),
    "no written step": (_no_step, ["energy"]),
    "unknown kind": (D, ["spaghetti"]),
    "libration without an orbit": (D, ["libration"]),
    "libration reference without an orbit": (D, ["libration", "--reference"]),
    "orbit without an orbit": (D, ["orbit"]),
    "static file, libration": (S, ["libration"]),
    "libration takes no times": ("satellite", ["libration", "--times", "0"]),
    "orbit takes no reference": ("satellite", ["orbit", "--reference"]),
    "orbit times outside the run": ("satellite", ["orbit", "--times", "0,9000"]),
    "no momentum": (_without("momentum"), ["momentum"]),
    "no residuals": (_without("solver/residual"), ["iterations"]),
    "no energy": (_without("energy/strain"), ["energy"]),
    "no points": (_without("points"), ["trajectory"]),
    "no beams": (_without("beams"), ["snapshots"]),
    "times not a number": (D, ["snapshots", "--times", "1,abc"]),
    "times empty": (D, ["snapshots", "--times", ""]),
    "times empty entry": (D, ["snapshots", "--times", "1,,2"]),
    "times nan": (D, ["snapshots", "--times", "nan"]),
    "times outside the run": (D, ["snapshots", "--times", "0,99"]),
    "load factor outside": (S, ["snapshots", "--times", "1.5"]),
    "unknown plane": (D, ["snapshots", "--plane", "xy"]),
    "option of another kind": (D, ["energy", "--plane", "12"]),
    "unknown observer": (D, ["snapshots", "--observer", "martian"]),
    "floating view of an inertial run": (D, ["snapshots", "--observer", "floating"]),
    "unknown point": (D, ["trajectory", "--points", "Z"]),
    "unknown trace": (D, ["snapshots", "--trace", "Z"]),
    "unknown format": (D, ["energy", "-o", "{tmp}/fig.jpg"]),
    "no suffix": (D, ["energy", "-o", "{tmp}/fig"]),
    "unwritable": (D, ["energy", "-o", "{tmp}/no/such/dir/fig.png"]),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input_exits_2_with_one_line(case, tmp_path, dynamic_h5, static_h5, satellite_h5,
                                        capsys):
    source, rest = BAD[case]
    results = {D: dynamic_h5, S: static_h5, "satellite": satellite_h5}[source] \
        if isinstance(source, str) \
        else source(tmp_path, dynamic_h5)
    argv = [results] + [a.format(tmp=tmp_path) for a in rest]
    before = set(tmp_path.rglob("*")), set(results.parent.iterdir())
    rc, cap = _plot(capsys, *argv)
    assert rc == 2
    lines = cap.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), cap.err
    assert "Traceback" not in cap.err and cap.out == ""
    assert str(results) in lines[0]  # names the results file
    assert (set(tmp_path.rglob("*")), set(results.parent.iterdir())) == before  # no figure


def test_subprocess_bad_input(tmp_path):
    """The installed entry point: one line, exit 2, no traceback."""
    proc = subprocess.run([sys.executable, "-m", "flexsat", "plot", str(tmp_path / "x.h5"),
                           "energy"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("error: ")


def rod_libration(r, sigma=1.0):
    """The seed's rigid-rod equation (18.1), λ̈ = −(3μ/(2|Z|³)) sin 2λ (times `sigma`),
    integrated as libration_reference integrates (18.4), here independently of it."""
    from scipy.integrate import solve_ivp
    from scipy.interpolate import CubicSpline

    mu = 3.984e14
    t, lam = orbit.libration_series(r)
    Z, V = r.file["frame/position"][: len(t)], r.file["frame/velocity"][0]
    x, v = r.beam(r.beams[0]).position[0], r.beam(r.beams[0]).velocity[0]
    chord, rate = x[-1] - x[0], v[-1] - v[0]
    y0 = [lam[0], np.cross(chord, rate)[2] / (chord @ chord) - np.linalg.norm(V)
          / np.linalg.norm(Z[0])]
    radius = CubicSpline(t, np.linalg.norm(Z, axis=1))
    sol = solve_ivp(lambda s, y: [y[1], -1.5 * sigma * mu / radius(s) ** 3 * np.sin(2 * y[0])],
                    (t[0], t[-1]), y0, rtol=1e-10, atol=1e-12, dense_output=True)
    return t, lam, sol.sol(t)[0]


def test_the_rod_reference_is_the_seeds(satellite_h5):
    """For the seed's rod at 45° (100√2 m, rhoA = 1, rhoJ = 1e-2, 2e-2): σ = 1 − A/C of
    (18.5), A = rhoJ3 L, C = L³/12 + rhoJ1 L, to 1e-14, φ0 = 0; the reference is (18.1)
    with that σ (an independent integration of it: measured equal, 0.0°), 1.6e-4° from (18.1)
    itself over these 600 s (measured 1.56e-4°), and the run follows it to 0.01° (measured
    0.0021°)."""
    with Results(satellite_h5) as r:
        sigma, offset = orbit.pitch_inertia(r, "beam")
        t, lam, rod = rod_libration(r)
        _, scaled = rod_libration(r, sigma)[1:]
        _, ref = orbit.libration_reference(r, t)
    L = 100.0 * np.sqrt(2.0)
    assert sigma == pytest.approx(1.0 - 2e-2 * L / (L**3 / 12 + 1e-2 * L), abs=1e-14)
    assert abs(offset) < 1e-15
    assert np.degrees(np.abs(ref - scaled)).max() < 1e-9
    assert 1e-4 < np.degrees(np.abs(ref - rod)).max() < 2e-4
    assert np.degrees(np.abs(lam - ref)).max() < 0.01


@pytest.fixture(scope="module")
def hub_h5(tmp_path_factory):
    """examples/gravity-gradient: a 500 kg bus (200, 300, 400 kg m²) with a stiff 2 m boom on
    a circular orbit, pitched by 0.1 rad, over two libration periods (13500 s)."""
    out = tmp_path_factory.mktemp("hub") / "gravity-gradient.h5"
    simulate(load_model(EXAMPLES / "gravity-gradient.toml"), output=out)
    return out


def test_the_reference_of_a_hub_with_a_boom(hub_h5):
    """The reference is the pitch of the whole structure (18.4): σ = (B − A)/C of its inertia
    about the centre of mass (bus, boom's rhoA and rhoJ), the boom's chord on the axis of A
    (φ0 = 0); it follows the run to 0.1° (measured 0.00095° over two librations of 5.7°),
    where the bare rod's (18.1) is 11.5° off."""
    from flexsat.mesh import build_mesh
    from flexsat.properties import mass_properties

    inertia = mass_properties(build_mesh(load_model(EXAMPLES / "gravity-gradient.toml"))).inertia
    with Results(hub_h5) as r:
        sigma, offset = orbit.pitch_inertia(r, "antenna")
        t, lam, rod = rod_libration(r)
        _, ref = orbit.libration_reference(r, t)
    assert sigma == pytest.approx((inertia[1, 1] - inertia[0, 0]) / inertia[2, 2], rel=1e-14)
    assert sigma == pytest.approx(0.2548, abs=1e-4) and offset == 0.0
    assert np.degrees(np.abs(lam).max()) == pytest.approx(5.73, abs=0.01)
    assert np.degrees(np.abs(lam - ref)).max() < 0.1
    assert np.degrees(np.abs(lam - rod)).max() > 10.0


@pytest.fixture(scope="module")
def tilted_hub_h5(tmp_path_factory):
    """gravity-gradient with a boom of 100 kg (rhoA = 50) at 45° in the orbit plane: the
    in-plane principal axes turn off e1, e2 and off the boom's chord."""
    r, s = float(0.5 / np.sqrt(2.0)), float(2.5 / np.sqrt(2.0))
    text = (EXAMPLES / "gravity-gradient.toml").read_text() \
        .replace("face = [0.5, 0.0, 0.0]", f"face = [{r!r}, {r!r}, 0.0]") \
        .replace("tip = [2.5, 0.0, 0.0]", f"tip = [{s!r}, {s!r}, 0.0]") \
        .replace("rhoA = 0.5", "rhoA = 50.0")
    out = tmp_path_factory.mktemp("tilted") / "tilted.h5"
    simulate(loads_model(text), output=out)
    return text, out


def test_the_reference_of_a_hub_with_a_tilted_boom(tilted_hub_h5):
    """Principal axes off the chord (18.4): A about the in-plane principal axis at
    α = ½ atan2(2 I12, I11 − I22) + 90° (32.8°) nearest the chord at 45°, φ0 = 45° − α
    (12.2°), σ = (B − A)/C = 0.390; the reference follows the run to 0.1° over two librations
    (measured 0.014°), where the bare rod's (18.1) is 100.9° off."""
    from flexsat.mesh import build_mesh
    from flexsat.properties import mass_properties

    text, out = tilted_hub_h5
    inertia = mass_properties(build_mesh(loads_model(text))).inertia
    with Results(out) as r:
        sigma, offset = orbit.pitch_inertia(r, "antenna")
        t, lam, rod = rod_libration(r)
        _, ref = orbit.libration_reference(r, t)
    alpha = 0.5 * np.arctan2(2 * inertia[0, 1], inertia[0, 0] - inertia[1, 1]) + np.pi / 2
    axis = np.array([np.cos(alpha), np.sin(alpha)])
    A = axis @ inertia[:2, :2] @ axis
    B = np.trace(inertia[:2, :2]) - A
    assert offset == pytest.approx(np.pi / 4 - alpha, abs=1e-12)
    assert np.degrees(offset) == pytest.approx(12.18, abs=0.01)
    assert sigma == pytest.approx((B - A) / inertia[2, 2], rel=1e-12)
    assert np.degrees(np.abs(lam - ref)).max() < 0.1
    assert np.degrees(np.abs(lam - rod)).max() > 90.0
