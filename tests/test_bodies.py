"""Rigid bodies ([[bodies]], theory §13.5): the exact tangent of the attachment constraints,
energy and both momenta of the energy–momentum scheme, the limit of very stiff beams from the
centre to the attachment points, a torque slew, the torque-free rigid body against Euler's
equations, and the modes of a hub with two booms against the clamped cantilever."""

import sys
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flexsat import Simulation, load_model, loads_model, simulate
from flexsat.rotations import quat_exp, quat_mul, quat_to_matrix

from helpers import dynamic, fd_tangent, history, random_step, randomize, rel_err, section, \
    series, system, tangent, term_tangents

# the gallery's figure script reads the slew: the example's test
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs" / "figures"))
import make_slew_manoeuvre as gallery  # noqa: E402

INERTIA = [[40.0, 1.0, 0.5], [1.0, 30.0, -2.0], [0.5, -2.0, 25.0]]


def hub(analysis, extra="", sec=None, center=(0.1, -0.2, 0.05), mass=50.0, inertia=INERTIA,
        elements=3):
    """A body with two beams attached at faces offset from its centre (P1, P2), their tips
    T1, T2 free."""
    return (sec or section(EA=1e4, GA=1e4, EI=50.0, GJ=40.0, rhoA=1.0, rhoJ=0.02)) + f"""
[model]
name = "hub"
[points]
P1 = [1.0, 0.0, 0.0]
T1 = [4.0, 0.5, 0.0]
P2 = [-0.8, 0.3, 0.2]
T2 = [-3.0, 1.0, -0.5]
[[beams]]
name = "b1"
from = "P1"
to = "T1"
section = "s"
elements = {elements}
[[beams]]
name = "b2"
from = "P2"
to = "T2"
section = "s"
elements = {elements}
[[bodies]]
name = "hub"
center = {list(map(float, center))}
mass = {mass}
inertia = {inertia}
attach = ["P1", "P2"]
{extra}
[analysis]
{analysis}
"""



@pytest.mark.parametrize("analysis", [
    'type = "static"', dynamic(0.1, 1.0, "newmark"), dynamic(0.1, 1.0, "generalized-alpha"),
    dynamic(0.1, 1.0, "energy-momentum"), dynamic(0.1, 1.0, "energy-decaying")])
def test_tangent_is_exact(analysis):
    """The attachments' tangent (the constraint rows, the multiplier forces and their Hessian)
    against central differences of their residual, and the whole tangent against those of the
    whole residual, at a random state with random multipliers and, in a step under way, a
    random state at t_n (the midpoint forces of the energy–momentum schemes). Measured: term
    alone 9.6e-11 (static), 1.2e-10 (Newmark, generalized-α, energy–momentum and -decaying);
    whole 4.3e-10, 3.9e-10, 4.0e-10, 2.2e-10, 2.1e-10."""
    extra = '[[joints]]\ntype = "clamp"\nat = "T1"\n' if "static" in analysis else ""
    probe = system(hub(analysis, extra))
    rng = np.random.default_rng(1)
    if probe.integrator is None:
        randomize(probe, rng)
    else:
        random_step(probe, rng)
        s = probe.state
        for k in range(len(s.qR_n)):
            s.qR_n[k] = quat_mul(quat_exp(0.3 * rng.normal(size=3)), s.qR[k])
    probe.state.lam[...] = rng.normal(size=probe.state.lam.shape)
    K, fd = term_tangents(probe, "bodies")
    assert rel_err(K, fd) < 1e-8
    K, fd = tangent(probe, 0.5), fd_tangent(probe, 0.5)
    assert rel_err(K, fd) < 1e-8


def test_energy_momentum_conserves_energy_and_both_momenta():
    """A free body with two flexible beams at offset faces, tumbling (initial angular velocity
    [0.3, 0.5, 2.0], velocity [0.1, 0, 0.2]) without loads: 200 steps of dt = 0.1 (the beams'
    highest frequencies far beyond 1/dt). The constraint forces do no work and are
    self-equilibrated about the midpoint positions (theory (13.14)): measured drifts of the
    energy 1.3e-14, of the linear momentum 1.2e-13 and of the angular momentum 3.0e-14
    (relative), the strain energy up to 3.4 % of the total, the constraints held to 1.7e-16."""
    text = hub(dynamic(0.1, 20.0, "energy-momentum"), elements=4,
               extra="[initial]\nangular_velocity = [0.3, 0.5, 2.0]\nvelocity = [0.1, 0.0, 0.2]\n")
    _, records, sim = history(loads_model(text))
    energy = series(records, "energy/kinetic") + series(records, "energy/strain")
    linear, angular = series(records, "momentum/linear"), series(records, "momentum/angular")
    assert series(records, "energy/strain").max() > 1e-2 * energy[0]  # the beams deform
    assert np.abs(energy - energy[0]).max() < 1e-11 * energy[0]
    assert np.abs(linear - linear[0]).max() < 1e-11 * np.abs(linear[0]).max()
    assert np.abs(angular - angular[0]).max() < 1e-11 * np.linalg.norm(angular[0])
    assert np.abs(sim.equations["bodies"].constraint).max() < 1e-12


def stiff_beams(text, factor):
    """The hub of `text` built instead from a point C at its centre carrying its mass and
    inertia ([[masses]]) and beams C–P1, C–P2 of `factor` times the stiffness of the others."""
    stiff = section("stiff", EA=1e4 * factor, GA=1e4 * factor, EI=50.0 * factor,
                    GJ=40.0 * factor, rhoA=1e-3, rhoJ=1e-5)
    start, end = text.index("[[bodies]]"), text.index('attach = ["P1", "P2"]\n')
    beams = "".join(f'[[beams]]\nname = "c{k}"\nfrom = "C"\nto = "P{k}"\nsection = "stiff"\n'
                    'elements = 1\n' for k in (1, 2))
    body = f'{beams}[[masses]]\nat = "C"\nmass = 50.0\ninertia = {INERTIA}\n{stiff}'
    text = text[:start] + body + text[end + len('attach = ["P1", "P2"]\n'):]
    return text.replace("[points]", "[points]\nC = [0.1, -0.2, 0.05]").replace(
        'at = "hub"', 'at = "C"')


STATIC_LOAD = """[[loads]]
at = "hub"
force = [0.0, 20.0, 10.0]
moment = [5.0, -3.0, 8.0]
[[joints]]
type = "clamp"
at = "T1"
"""


def test_attachment_offsets_are_the_limit_of_stiff_beams():
    """Beam 1 clamped at its tip, a force and moment at the body's centre (a load `at` the
    body): the free tip T2 moves by (4.2, 5.1, 2.5), far into the nonlinear range. The same
    body built from beams from the centre to the attachment points, 10², 10³, 10⁴ times
    stiffer than the others, differs by their compliance: measured 2.28e-3, 2.28e-4,
    2.28e-5 at T2 and 7.2e-5, 7.2e-6, 7.2e-7 at the centre, in proportion to 1/stiffness."""
    analysis = 'type = "static"\nsteps = 4\ntolerance = 1e-12'
    text = hub(analysis, STATIC_LOAD)
    body = simulate(loads_model(text))
    tip = body.state.d[body.mesh.points["T2"]]
    centre = body.state.d[body.mesh.bodies.slot_t[0]]
    assert np.linalg.norm(tip - [-3.0, 1.0, -0.5]) > 5.0
    gaps = []
    for factor in (1e2, 1e3, 1e4):
        stiff = simulate(loads_model(stiff_beams(text, factor)))
        d = stiff.state.d
        gaps.append([np.abs(d[stiff.mesh.points["T2"]] - tip).max(),
                     np.abs(d[stiff.mesh.points["C"]] - centre).max()])
    gaps = np.array(gaps)
    ratios = gaps[:-1] / gaps[1:]
    assert np.all(np.abs(ratios - 10.0) < 0.05), (gaps, ratios)
    assert gaps[-1, 0] < 3e-5


SLEW = [0.0, 1.0, 9.0, 11.0, 19.0, 20.0], [0.0, 1.0, 1.0, -1.0, -1.0, 0.0]


def slew(dt, integrator):
    """A hub (mass 500, inertia diag(400, 400, 300)) with booms along ±e1 at offsets ±e1,
    slewed about e3 by a torque of ±10 N·m (ramped in 1 s, reversed at t = 10, off at 20)."""
    extra = ('[[loads]]\nat = "hub"\nmoment = [0.0, 0.0, 10.0]\nhistory = "slew"\n'
             f"[histories.slew]\nt = {SLEW[0]}\nvalue = {SLEW[1]}\n")
    text = hub(dynamic(dt, 25.0, integrator), extra=extra, center=(0, 0, 0), mass=500.0,
               inertia=[[400.0, 0, 0], [0, 400.0, 0], [0, 0, 300.0]], elements=4,
               sec=section(EA=1e6, GA=1e6, EI=1e4, GJ=1e4, rhoA=1.0, rhoJ=0.01))
    for old, new in (("[1.0, 0.0, 0.0]", "[1.0, 0.0, 0.0]"), ("[4.0, 0.5, 0.0]", "[5.0, 0, 0]"),
                     ("[-0.8, 0.3, 0.2]", "[-1.0, 0, 0]"), ("[-3.0, 1.0, -0.5]", "[-5.0, 0, 0]")):
        text = text.replace(old, new)
    return history(loads_model(text))


def torque_integrals(t):
    """∫₀ᵗ M dt and ∫₀ᵗ∫₀ˢ M of the slew's piecewise-linear torque (exact: trapezoids on a fine
    grid holding every kink)."""
    from scipy.integrate import cumulative_trapezoid
    fine = np.linspace(0.0, 25.0, 250001)
    torque = 10.0 * np.interp(fine, *SLEW)
    impulse = cumulative_trapezoid(torque, fine, initial=0.0)
    return np.interp(t, fine, impulse), np.interp(t, fine, cumulative_trapezoid(
        impulse, fine, initial=0.0))


@pytest.mark.parametrize("integrator", ["newmark", "energy-momentum"])
def test_torque_slew_angular_momentum_is_the_impulse(integrator):
    """The angular momentum about the centre of mass (at rest at the origin) equals ∫M dt:
    with the energy–momentum scheme to the Newton tolerance (measured 7.9e-11, 6.1e-10 N·m·s
    of a peak 95 at dt = 0.5, 0.25), with Newmark at second order (6.8e-2, 1.7e-2). The hub's
    attitude, read from /bodies/hub/rotation, follows the rigid slew ∫∫M/I₃₃ (2.3514 rad) but
    for the booms' flexibility, its deviation at second order in dt (measured 2.0e-3, 5.2e-4
    rad with energy–momentum, 1.8e-3, 4.7e-4 with Newmark)."""
    from flexsat.properties import mass_properties

    errors, deviations = [], []
    for dt in (0.5, 0.25):
        t, records, sim = slew(dt, integrator)
        impulse, twice = torque_integrals(t)
        H = series(records, "momentum/angular")
        assert np.abs(H[:, :2]).max() < 1e-12 * impulse.max()
        errors.append(np.abs(H[:, 2] - impulse).max())
        q = series(records, "bodies/hub/rotation")  # x y z w: a turn about e3
        assert np.abs(q[:, :2]).max() < 1e-12
        angle = np.unwrap(2.0 * np.arctan2(q[:, 2], q[:, 3]))
        deviations.append(np.abs(angle - twice / mass_properties(sim.mesh)[2][2, 2]).max())
    assert abs(twice[-1] / mass_properties(sim.mesh)[2][2, 2] - 2.3514) < 1e-4
    if integrator == "energy-momentum":
        assert max(errors) < 1e-8
    else:
        assert abs(errors[0] / errors[1] - 4.0) < 0.1, errors
    assert abs(deviations[0] / deviations[1] - 4.0) < 0.3 and deviations[1] < 6e-4, deviations


def test_torque_free_body_matches_euler_equations():
    """A body (inertia with products) spinning torque-free at [0.3, 1.0, 0.2] rad/s, about no
    principal axis, with two light stiff beams: its angular velocity and attitude against
    the rigid body of the same inertia (solve_ivp of Ṙ = ω^R, ω = R I⁻¹ Rᵀ H, tolerance
    1e-12) over 6 s. Energy–momentum errs at second order: measured ω 3.5e-4, 8.6e-5 (relative)
    and R 1.4e-3, 3.4e-4 at dt = 0.05, 0.025."""
    from flexsat.properties import mass_properties

    w0 = np.array([0.3, 1.0, 0.2])
    errors = []
    for dt in (0.05, 0.025):
        text = hub(dynamic(dt, 6.0, "energy-momentum"), elements=1,
                   sec=section(EA=1e5, GA=1e5, EI=1e3, GJ=1e3, rhoA=1e-4, rhoJ=1e-6),
                   extra=f"[initial]\nangular_velocity = {list(map(float, w0))}\n")
        t, records, sim = history(loads_model(text))
        inertia = mass_properties(sim.mesh)[2]
        H = inertia @ w0

        def rate(_, y):
            R = y.reshape(3, 3)
            w = R @ np.linalg.solve(inertia, R.T @ H)
            return (np.cross(w, R.T).T).ravel()  # ω × each column of R
        exact = solve_ivp(rate, (0.0, t[-1]), np.eye(3).ravel(), t_eval=t, rtol=1e-12,
                          atol=1e-12).y.T.reshape(-1, 3, 3)
        w_exact = np.einsum("nij,jk,nlk,l->ni", exact, np.linalg.inv(inertia), exact, H)
        w = series(records, "bodies/hub/angular_velocity")
        R = np.array([quat_to_matrix(q) for q in series(records, "bodies/hub/rotation")])
        errors.append([np.abs(w - w_exact).max() / np.linalg.norm(w0),
                       np.abs(R - exact).max()])
    errors = np.array(errors)
    assert np.all(np.abs(errors[0] / errors[1] - 4.0) < 0.1), errors
    assert np.all(errors[1] < [1e-4, 4e-4]), errors


def booms(analysis, scale=1.0, extra=""):
    """A hub with two 4 m booms (8 elements) cantilevered along ±e1 from its faces at ±e1;
    `scale` multiplies its mass 500 and inertia diag(400, 400, 300)."""
    text = hub(analysis, extra=extra, center=(0, 0, 0), mass=500.0 * scale, elements=8,
               inertia=f"[[{400 * scale}, 0, 0], [0, {400 * scale}, 0], [0, 0, {300 * scale}]]",
               sec=section(EA=1e6, GA=1e6, EI=100.0, GJ=100.0, rhoA=1.0, rhoJ=1e-4))
    for old, new in (("[4.0, 0.5, 0.0]", "[5.0, 0, 0]"), ("[-0.8, 0.3, 0.2]", "[-1.0, 0, 0]"),
                     ("[-3.0, 1.0, -0.5]", "[-5.0, 0, 0]")):
        text = text.replace(old, new)
    return text


def test_modes_of_a_hub_with_booms_tend_to_the_clamped_cantilever():
    """Free hub with two booms: six rigid modes (zero), then the four first bending modes of
    the booms (two planes, in and out of phase), which approach the clamped cantilever's
    (the same boom meshed alone, clamped: 2.20156 rad/s; Euler–Bernoulli 1.8751² √(EI/ρA L⁴)
    = 2.19750) as the hub grows heavy: measured relative gaps 4.9e-6 .. 1.25e-4, 4.9e-7 ..
    1.25e-5, 4.9e-8 .. 1.25e-6 at 10³, 10⁴, 10⁵ times the hub's mass and inertia, in
    proportion to 1/(hub mass)."""
    text = booms('type = "modal"\nmodes = 14')
    start, end = text.index('[[beams]]\nname = "b2"'), text.index("[analysis]")
    clamped = text[:start] + '[[joints]]\ntype = "clamp"\nat = "P1"\n' + text[end:]
    clamped = clamped.replace('P2 = [-1.0, 0, 0]\nT2 = [-5.0, 0, 0]\n', "").replace(
        "modes = 14", "modes = 4")
    cantilever = simulate(loads_model(clamped)).modes.omega[0]
    assert abs(cantilever / (1.8751 ** 2 * np.sqrt(100.0 / 4 ** 4)) - 1) < 2e-3
    gaps = []
    for scale in (1e3, 1e4, 1e5):
        modes = simulate(loads_model(booms('type = "modal"\nmodes = 14', scale))).modes
        assert modes.rigid_body_modes == 6 and np.all(modes.omega[:6] == 0)
        gaps.append(modes.omega[6:10] / cantilever - 1)
    gaps = np.array(gaps)
    assert np.all(gaps > 0)  # a hub of finite mass recoils: the frequencies lie above
    assert np.all(np.abs(gaps[:-1] / gaps[1:] - 10.0) < 0.1), gaps
    assert gaps[-1].max() < 2e-6


def test_linear_model_has_the_modal_frequencies_and_reads_the_body():
    """`flexsat linearize` of the hub with booms (scale 1): the state-space model lives on
    the attachments' admissible motions (G basis = 0 to 1e-15 of G), its ±iω are the modal
    analysis' to 1e-8, and a sensor at the body reads its rotation: under a unit step torque
    at the body's centre the assembly slews as one rigid body, θ₃ = t²/(2 I₃₃) with
    I₃₃ = 382.67, plus the booms' bounded vibration (measured deviations 2.1e-4 and 2.1e-5
    rad at t = 50 and 100, where θ₃ = 3.27 and 13.07 rad)."""
    from scipy.linalg import expm

    from flexsat.properties import mass_properties
    from flexsat.statespace import linear_model

    extra = ('[[loads]]\nat = "hub"\nmoment = [0.0, 0.0, 1.0]\ninput = "torque"\n'
             '[[sensors]]\nname = "attitude"\nat = "hub"\nquantity = "rotation"\n')
    model = loads_model(booms('type = "modal"\nmodes = 14', extra=extra))
    sim = simulate(model)
    modes = sim.modes
    linear = linear_model(model)
    assert np.abs(linear.G @ linear.basis).max() < 1e-15 * np.abs(linear.G).max()
    ev = np.linalg.eigvals(linear.A)
    found = np.sort(ev.imag[ev.imag > 1e-3])[:len(modes.omega) - 6]
    assert np.allclose(found, modes.omega[6:], rtol=1e-8)
    n = linear.A.shape[0]
    step = np.zeros((n + 1, n + 1))  # x(t) = ∫₀ᵗ exp(A s) ds B of a unit step
    step[:n, :n], step[:n, n] = linear.A, linear.B[:, 0]
    inertia = mass_properties(sim.mesh)[2][2, 2]
    for t in (50.0, 100.0):
        theta = linear.C @ expm(step * t)[:n, n]
        assert np.abs(theta[:2]).max() < 1e-5 * theta[2]  # the round-off of expm: 7e-6
        assert abs(theta[2] - t ** 2 / (2 * inertia)) < 3e-3, (theta, t ** 2 / (2 * inertia))


def test_results_file_and_check_show_the_body(tmp_path, capsys):
    """`flexsat check` and `flexsat info` list the body; a run writes /bodies/hub/{position,
    rotation, velocity, angular_velocity} of shapes (nt, 3), (nt, 4), (nt, 3), (nt, 3), read
    by Results.body: at rest at t = 0 the rotation is the identity, and a body spun at ω
    reads ω at once."""
    from flexsat import Results
    from flexsat.cli import main

    path = tmp_path / "hub.toml"
    path.write_text(hub(dynamic(0.1, 0.5, "energy-momentum"),
                        extra="[initial]\nangular_velocity = [0.0, 0.0, 0.5]\n"))
    assert main(["check", str(path)]) == 0
    assert "bodies     1  (hub: 2 attached)" in capsys.readouterr().out
    simulate(loads_model(path.read_text()), output=tmp_path / "hub.h5")
    assert main(["info", str(tmp_path / "hub.h5")]) == 0
    out = capsys.readouterr().out
    assert "bodies     1: hub" in out
    assert "/bodies/NAME: angular_velocity, position, rotation, velocity" in out
    with Results(tmp_path / "hub.h5") as r:
        assert r.bodies == ["hub"]
        body = r.body("hub")
        nt = len(r.time)
        assert body.position.shape == (nt, 3) and body.quaternion.shape == (nt, 4)
        assert body.velocity.shape == (nt, 3) and body.angular_velocity.shape == (nt, 3)
        assert np.array_equal(body.quaternion[0], [0.0, 0.0, 0.0, 1.0])
        assert np.allclose(body.angular_velocity[0], [0.0, 0.0, 0.5], atol=1e-14)
        assert np.allclose(body.position[0], [0.1, -0.2, 0.05], atol=1e-14)
        angle = body.rotation[-1].magnitude()
        assert 0.0 < angle < 0.5 * 0.5 + 1e-3


def test_the_slew_manoeuvre_example_slews_the_craft_and_leaves_the_booms_vibrating(tmp_path):
    """The shipped slew (hub with two tube booms at its faces, ±10 N m for 10 s each): the
    hub's attitude from /bodies/hub/rotation ends 0.04° short of the rigid craft's 61.716°
    (measured 61.675°: the booms' lag), the angular momentum returns to zero within 1e-9 of
    its mid-slew 99.9 N m s (7.7e-10), and the booms keep a 13.8 mm tip vibration."""
    model = load_model(files("flexsat") / "examples" / "slew-manoeuvre.toml")
    Simulation(model, output=tmp_path / "slew.h5").run()
    t, angle, tip, H = gallery.slew(tmp_path / "slew.h5")
    rigid = gallery.rigid_angle(model, t)
    assert 0.0 < np.degrees(rigid[-1] - angle[-1]) < 0.1
    assert np.abs(H[t > 20.0]).max() < 1e-9 * np.abs(H).max()
    assert np.abs(tip[t > 20.0]).max() == pytest.approx(0.0138, abs=5e-4)
