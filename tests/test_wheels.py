"""Reaction wheels ([[wheels]], theory §16.10): the carrier's moment d/dt(η a) with its exact
tangent (Newmark, generalized-α, energy-momentum), the total angular momentum and the energy of
the energy-momentum scheme, a rigid gyrostat against the gyrostat equations at second order in
dt, and the nutation frequency of a modal analysis."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flexsat import loads_model
from flexsat.properties import mass_properties
from flexsat.rotations import quat_exp, quat_mul

from helpers import dynamic, history, random_step, rel_err, section, series, system, term_tangents

HUB = np.array([2.0, 1.5, 1.0])  # the hub mass' principal inertias
STIFF = section(EA=1e8, GA=1e8, EI=1e6, GJ=1e6, rhoA=1e-3, rhoJ=1e-6)
FLEXIBLE = section(EA=1e4, GA=1e4, EI=5.0, GJ=5.0, rhoA=1.0, rhoJ=1e-3)
I_W = 0.05


def gyrostat(analysis, wheel="", sec=STIFF, extra="", inertia=HUB, elements=1):
    """A hub mass at the origin with two short rods along ±e1 (stiff and light: a rigid
    carrier, or flexible), in free flight, with the wheel(s) `wheel`."""
    J = np.diag(inertia).tolist()
    return f"""
[model]
name = "gyrostat"
{sec}
[points]
hub = [0.0, 0.0, 0.0]
A = [0.3, 0.0, 0.0]
B = [-0.2, 0.1, 0.0]

[[beams]]
name = "right"
from = "hub"
to = "A"
section = "s"
elements = {elements}

[[beams]]
name = "left"
from = "hub"
to = "B"
section = "s"
elements = {elements}

[[masses]]
at = "hub"
mass = 10.0
inertia = {J}
{wheel}
{extra}
[analysis]
{analysis}
"""



def wheel(axis=(0.0, 0.0, 1.0), speed=0.0, torque=None, name="w", at="hub"):
    line = f'torque = "{torque}"\n' if torque else ""
    return (f'\n[[wheels]]\nname = "{name}"\nat = "{at}"\naxis = {list(map(float, axis))}\n'
            f"inertia = {I_W}\nspeed = {speed}\n{line}")


MOTOR = "\n[histories.motor]\nt = [0.0, 0.4, 1.2, 2.0]\nvalue = [0.0, 0.4, -0.2, 0.3]\n"


@pytest.mark.parametrize("integrator", ["newmark", "generalized-alpha", "energy-momentum"])
def test_tangent_is_exact(integrator):
    """The wheels' tangent against central differences of their residual at a random trial
    with a random state at t_n (rotations, W, a of the slots; η), a motor torque and two wheels
    on one carrier and one at a rod's end: in a step under way (the closed form's ω, or the
    momentum difference) and with none (the moment at the state). Measured relative errors:
    Newmark 1.3e-10, generalized-α 1.4e-10, energy-momentum 8.5e-11 (no step: 1.7e-10)."""
    wheels = wheel((0.3, -1.0, 0.5), 20.0, "motor", "w1") + \
        wheel((1.0, 0.2, 0.0), -7.0, None, "w2") + wheel((0.0, 1.0, 1.0), 3.0, "motor", "w3", "A")
    sys = system(gyrostat(dynamic(0.1, 1.0, integrator), wheels, FLEXIBLE, MOTOR, elements=2))
    rng = np.random.default_rng(7)
    random_step(sys, rng)
    s = sys.state
    for k in range(len(s.qR_n)):
        s.qR_n[k] = quat_mul(quat_exp(0.3 * rng.normal(size=3)), s.qR[k])
    s.WR[...], s.aR[...] = rng.normal(size=s.WR.shape), rng.normal(size=s.aR.shape)
    s.wheel_momentum[...] = rng.normal(size=3)
    K, fd = term_tangents(sys, "wheels", t=0.75)
    assert np.abs(K).max() > 1.0
    assert rel_err(K, fd) < 1e-8
    sys.integrator.h = None
    K, fd = term_tangents(sys, "wheels", t=0.75)
    assert rel_err(K, fd) < 1e-8


def total_energy(records):
    return series(records, "energy/kinetic") + series(records, "energy/strain")


def test_energy_momentum_conserves_angular_momentum_while_the_motor_turns_the_carrier():
    """Energy-momentum, a tumbling flexible carrier whose wheel's motor (torque history up to
    1.2) turns it the other way: the total angular momentum (the slots', the translations' and
    η a) is conserved by the discrete balance; measured max |L − L0| = 1.4e-13 |L0| while η
    changes by 0.69 |L0| (the carrier's own momentum by as much)."""
    motor = MOTOR.replace("[0.0, 0.4, -0.2, 0.3]", "[0.0, 1.2, -0.6, 0.9]")
    text = gyrostat(dynamic(0.02, 2.0, "energy-momentum"), wheel((0.2, 0.3, 1.0)), FLEXIBLE,
                    motor + "[initial]\nangular_velocity = [0.3, 0.2, 0.5]\n", elements=2)
    text = text.replace('speed = 0.0\n', 'speed = 0.0\ntorque = "motor"\n')
    records = history(loads_model(text))[1]
    L = series(records, "momentum/angular")
    eta = series(records, "wheels/w/momentum")
    scale = np.linalg.norm(L[0])
    assert np.ptp(eta) > 0.3 * scale
    assert np.abs(L - L[0]).max() < 1e-10 * scale


def test_energy_momentum_conserves_the_energy_of_a_spinning_wheel_on_a_tumbling_carrier():
    """Energy-momentum, τ = 0, a wheel at 100 rad/s (η²/(2 I_w) = 250) on a flexible carrier
    tumbling at 0.6 rad/s: η stays exact, so the carrier's kinetic + strain energy (the total
    less the rotor's constant η²/(2 I_w)) is conserved to the Newton tolerance — measured
    2.3e-13 of itself — while the rotor's speed relative to the carrier varies (by 0.096 rad/s)
    as the wheel's gyroscopic moment turns the carrier, and the rods deform (strain energy
    2.3e-6 of the carrier's)."""
    text = gyrostat(dynamic(0.02, 2.0, "energy-momentum"), wheel((0.2, 0.3, 1.0), 100.0),
                    FLEXIBLE, "[initial]\nangular_velocity = [0.3, 0.2, 0.5]\n", elements=2)
    records = history(loads_model(text))[1]
    eta = series(records, "wheels/w/momentum")
    assert np.ptp(eta) <= 1e-14 * abs(eta[0])
    carrier = total_energy(records) - eta ** 2 / (2 * I_W)
    assert np.abs(carrier - carrier[0]).max() < 1e-9 * carrier[0]
    assert np.ptp(series(records, "wheels/w/speed")) > 0.05
    assert np.ptp(series(records, "energy/strain")) > 1e-6 * carrier[0]


def gyrostat_ode(J, a0, omega0, eta0, torque, t_end):
    """ω (body frame) and η at t_end of J ω̇ + ω × (J ω + η a) = −τ a, η̇ = τ (solve_ivp)."""
    def rates(t, y):
        w, eta = y[:3], y[3]
        tau = torque(t)
        return np.concatenate([np.linalg.solve(J, -np.cross(w, J @ w + eta * a0) - tau * a0),
                               [tau]])
    sol = solve_ivp(rates, (0.0, t_end), np.concatenate([omega0, [eta0]]), method="DOP853",
                    rtol=1e-12, atol=1e-14, max_step=0.01)
    return sol.y[:3, -1], sol.y[3, -1]


def test_rigid_gyrostat_against_the_gyrostat_equations_at_second_order():
    """A stiff carrier (principal inertias ~ 2, 1.5, 1) with a wheel along (0.3, −0.2, 1)
    spinning at 40 rad/s and the motor history, generalized-α: the carrier's body angular
    velocity W at t = 2 against solve_ivp of the gyrostat equations with the carrier's inertia
    about its centre of mass; measured errors 1.35e-4, 3.38e-5, 8.47e-6 at dt 0.04, 0.02, 0.01
    (rates 2.00); η equals the torque's integral to round-off (trapezoid of a
    piecewise-linear history)."""
    from flexsat import Simulation

    axis, omega0 = np.array([0.3, -0.2, 1.0]), np.array([0.3, 0.1, 0.6])
    errors = []
    for dt in (0.04, 0.02, 0.01):
        text = gyrostat(dynamic(dt, 2.0, "generalized-alpha"), wheel(axis, 40.0, "motor"),
                        extra=MOTOR + f"[initial]\nangular_velocity = {omega0.tolist()}\n")
        sim = Simulation(loads_model(text)).run()
        a0 = axis / np.linalg.norm(axis)
        J = mass_properties(sim.mesh).inertia
        motor = sim.model.histories["motor"]
        w, eta = gyrostat_ode(J, a0, omega0, I_W * (40.0 + a0 @ omega0), motor, 2.0)
        slot = next(iter(sim.mesh.point_rot["hub"].values()))
        errors.append(np.linalg.norm(sim.state.WR[slot] - w) / np.linalg.norm(w))
        assert abs(sim.state.wheel_momentum[0] - eta) < 1e-12 * abs(eta)
    rates = np.log2(np.array(errors[:-1]) / errors[1:])
    assert np.all(np.abs(rates - 2.0) < 0.15), (errors, rates)
    assert errors[-1] < 1e-4


def test_modal_analysis_finds_the_nutation_of_a_carrier_at_rest_with_a_spinning_wheel():
    """About the reference at rest (no initial motion: the wheel's η = I_w ϖ0 is the state),
    a stiff carrier with a wheel along e3 at ϖ0 = 100: the lowest non-zero mode is the
    nutation of the rigid gyrostat, s = ±i η √(J33/det J) (= η/√(I1 I2) on principal axes,
    theory (16.35)); measured relative error 8e-15, the real part exactly 0."""
    from flexsat import Simulation

    rods = section(EA=1e5, GA=1e5, EI=1e3, GJ=1e3, rhoA=1e-3, rhoJ=1e-6)
    sim = Simulation(loads_model(gyrostat('type = "modal"\nmodes = 8', wheel(speed=100.0),
                                          rods))).run()
    J = mass_properties(sim.mesh).inertia
    expected = I_W * 100.0 * np.sqrt(J[2, 2] / np.linalg.det(J))
    modes = sim.modes
    omega = modes.omega[modes.rigid_body_modes:]
    assert abs(omega[0] / expected - 1.0) < 1e-6, (modes.s, expected)
    assert modes.s[modes.rigid_body_modes].real == 0 and modes.unstable_modes == 0
    assert modes.rigid_body_modes == 6  # 3 translations, the turn about a, the gyroscopic pair


def test_input_control_law_and_results(tmp_path):
    """A wheel's `input` is a program input (Simulation.inputs, set_input, /inputs/NAME): a
    torque u held over a step adds exactly h u to η; a control law as `torque` (a model built
    in Python) is sampled at the start of each step and held, its input named after the wheel;
    /wheels/NAME/{speed, momentum} through Results, the speed at t = 0 the given ϖ0."""
    from flexsat import Results, Simulation

    h = 0.05
    wheels = wheel((0.0, 1.0, 1.0), 12.0, name="rw").replace("speed", 'input = "cmd"\nspeed') + \
        wheel((1.0, 0.0, 0.0), -3.0, name="law")
    model = loads_model(gyrostat(dynamic(h, 0.5, "energy-decaying"), wheels, FLEXIBLE,
                                 "[initial]\nangular_velocity = [0.1, 0.2, 0.3]\n"))
    model.wheels[1].torque = lambda t, sensors: 0.2 + t
    sim = Simulation(model, output=tmp_path / "r.h5")
    assert sim.inputs == {"cmd": 0.0, "law": 0.2}
    with pytest.raises(KeyError, match="no load takes input 'rw', nor a wheel"):
        sim.set_input("rw", 1.0)
    eta = [sim.state.wheel_momentum.copy()]
    commands = [0.3, -0.1, 0.7, 0.0, 0.2, -0.4, 0.1, 0.5, 0.0, 0.6]
    for u in commands:
        sim.set_input("cmd", u)
        t0 = sim.time
        sim.step()
        eta.append(sim.state.wheel_momentum.copy())
        assert abs(eta[-1][0] - eta[-2][0] - h * u) < 1e-15 * abs(eta[-1][0]) + 1e-15
        assert abs(eta[-1][1] - eta[-2][1] - h * (0.2 + t0)) < 1e-14
    sim.close()
    with Results(tmp_path / "r.h5") as r:
        assert r.wheels == ["law", "rw"]
        rw = r.wheel("rw")
        assert np.array_equal(rw.momentum, np.array(eta)[:, 0])
        assert abs(rw.speed[0] - 12.0) < 1e-12 and abs(r.wheel("law").speed[0] + 3.0) < 1e-12
        assert np.allclose(r.file["inputs/cmd"][1:], commands, rtol=0, atol=0)


def test_linearize_refuses_a_wheel_driven_by_an_input():
    """The linear model holds the structure's states only: a wheel whose torque is an input
    would add its momentum as a state, and is refused by name."""
    from flexsat import ModelError
    from flexsat.statespace import linear_model

    model = loads_model(gyrostat('type = "modal"', wheel().replace("speed", 'input = "u"\nspeed')))
    with pytest.raises(ModelError, match=r"wheels\[1\].input"):
        linear_model(model)


def test_a_wheel_in_a_body_slews_the_craft_the_other_way_at_constant_momentum():
    """The slew-manoeuvre craft (a [[bodies]] hub with two tube booms) with its torque load
    replaced by a wheel in the hub whose motor spins it up about e3 (energy-momentum): the
    total angular momentum stays zero to 1e-10 of the wheel's η while the hub turns the
    other way, as the rigid craft would, θ = −∫η dt/I_z, but for the booms' vibration (1.5e-4
    rad at most, 0.8 % of the final −0.01867 rad)."""
    from importlib.resources import files
    text = (files("flexsat") / "examples" / "slew-manoeuvre.toml").read_text()
    text = text.replace('moment = [0.0, 0.0, 10.0]', 'moment = [0.0, 0.0, 0.0]')
    text = text.replace("t_end = 40.0\ndt = 0.02", 't_end = 6.0\ndt = 0.05\n'
                        'integrator = "energy-momentum"')
    text += ('\n[[wheels]]\nname = "rw"\nat = "hub"\naxis = [0.0, 0.0, 1.0]\ninertia = 0.05\n'
             'torque = "spin"\n[histories.spin]\nt = [0.0, 4.0, 6.0]\nvalue = [1.0, 1.0, 0.0]\n')
    model = loads_model(text)
    records = history(model)[1]
    L = series(records, "momentum/angular")
    eta = series(records, "wheels/rw/momentum")
    assert np.abs(eta).max() > 4.0
    assert np.abs(L).max() < 1e-10 * np.abs(eta).max()
    from flexsat.mesh import build_mesh
    from flexsat.properties import mass_properties
    inertia = mass_properties(build_mesh(model)).inertia[2, 2]
    t = np.array([r["time"] for r in records])
    q = series(records, "bodies/hub/rotation")
    angle = 2 * np.arctan2(q[:, 2], q[:, 3])
    rigid = -np.concatenate([[0.0], np.cumsum(np.diff(t) * 0.5 * (eta[1:] + eta[:-1]))]) / inertia
    assert np.abs(angle - rigid).max() < 1e-2 * abs(rigid[-1])
