"""Prescribed motion ([[drivers]], theory §13.6): the driven slots follow the motion exactly
with every scheme, the reaction of a stiff rod spun up is I α and (m L/2)(α, −ω²) at second
order in dt, the energy-momentum scheme's reaction moment is exactly the change of angular
momentum per step, a driven base excites the mass-spring oscillator as the closed form says,
and the driver's initial motion is the rigid motion at its rates."""

import numpy as np
import pytest

from flexsat import loads_model
from flexsat.rotations import quat_conj, quat_exp, quat_log, quat_mul

from helpers import history, series
from test_springs import K_SPRING, M1, M2, ROD, dynamic, two_masses

OMEGA, T_S = 2.0, 2.0  # the spin-up's final rate and duration (Kane et al.'s profile)
I_ROD = 1.2 * 10.0 ** 3 / 3 + 6e-4 * 10.0  # ρA L³/3 + ρJ1 L about the hub's axis e3
M_ROD = 1.2 * 10.0


def phi(t, order=0):
    """φ(t) = (Ω/T)[t²/2 + (T/2π)²(cos(2πt/T) − 1)] and its rate and acceleration."""
    c, k = OMEGA / T_S, 2 * np.pi / T_S
    return [c * (t ** 2 / 2 + (np.cos(k * t) - 1) / k ** 2), c * (t - np.sin(k * t) / k),
            c * (1 - np.cos(k * t))][order]


def table(values, t):
    return f"t = {t.tolist()}\nvalue = {values.tolist()}\ninterpolation = \"cubic\"\n"


def spun_rod(analysis, EI=1.4e8, EA=2.8e9, GA=1e9, elements=4, angle=None):
    """A rod of 10 m along e1 from the hub, driven in rotation about e3 by φ(t) (a cubic table
    of knots every 5 ms): the stiff version of the spin-up beam."""
    t = np.arange(0.0, 2.0 + 1e-9, 0.005)
    angle = phi(t) if angle is None else angle(t)
    driver = ('[[drivers]]\nat = "hub"\naxis = [0.0, 0.0, 2.0]\nangle = "spin"\n'
              f'name = "motor"\n[histories.spin]\n{table(angle, t)}')
    return kane_beam(analysis, driver, elements, EI=EI, EA=EA, GA=GA)


def run(text):
    times, records, sim = history(loads_model(text))
    return times, records, sim


def rotating(records, t, key):
    """The driver's force in the hub's rotating axes (radial, tangential)."""
    F = series(records, key)
    p = phi(t)
    return np.cos(p) * F[:, 0] + np.sin(p) * F[:, 1], -np.sin(p) * F[:, 0] + np.cos(p) * F[:, 1]


@pytest.mark.parametrize("integrator", ["newmark", "generalized-alpha", "energy-momentum",
                                        "energy-decaying"])
def test_driven_slot_follows_the_motion_exactly_and_a_stiff_rod_rigidly(integrator):
    """Every scheme: the hub's triad is exp[φ(t) e3^] Λ0 to round-off and
    stays at the origin; the stiff rod's tip follows R(t) X_tip but for its quasi-static
    bending under the inertia load ρA α x, 11 ρA α L⁵/(120 EI) = 7.86e-5 m at t = 0.5 s
    (measured 7.82e-5 m with each scheme); the angle is written."""
    t, records, _ = run(spun_rod(f'type = "dynamic"\nt_end = 0.5\ndt = 0.01\nintegrator = '
                                 f'"{integrator}"\ntolerance = 1e-12', EI=1.4e8))
    q = series(records, "beams/beam/rotation")[:, 0]  # the hub node's triad R Λ0
    p = phi(t)
    expected = np.array([quat_mul(quat_exp(np.array([0.0, 0.0, a])), q[0]) for a in p])
    assert np.abs(q - expected).max() < 1e-14
    assert np.abs(series(records, "beams/beam/position")[:, 0]).max() < 1e-14
    tip = series(records, "beams/beam/position")[:, -1]
    rigid = 10.0 * np.stack([np.cos(p), np.sin(p), 0 * p], 1)
    # the quasi-static bending under the inertia load ρA α x: 11 ρA α L⁵/(120 EI), α(0.5) = 1
    lag = 11 * 1.2 * phi(0.5, 2) * 1e5 / (120 * 1.4e8)
    assert abs(np.abs(tip - rigid).max() - lag) < 0.02 * lag
    assert np.abs(series(records, "drivers/motor/angle") - p).max() < 1e-12


def test_reaction_of_a_stiff_rod_spun_up_is_I_alpha_at_second_order():
    """Generalized-α (ρ∞ = 0), dt = 0.01, 0.005, 0.0025: the moment and the force in the
    rotating axes converge as dt² (measured orders of the successive differences over
    t ≥ 0.1 s: 1.96, 1.94, 1.96; a finer dt resolves the rod's second bending mode, 2400
    rad/s, and its start-up vibration: 1.36 at dt = 0.00125) to limits
    within the rod's flexibility of the rigid I α(t) and (m L/2)(−ω², α): measured
    |limit − I α| = 0.025 N m (of I α ≤ 400 N m; the lag of the first bending mode,
    I |α''|/ω1² ≈ 0.03 N m), radial 8.4e-4 N, tangential 3.5e-3 N (of 60 N)."""
    runs = []
    for dt in (0.01, 0.005, 0.0025):
        t, records, _ = run(spun_rod(f'type = "dynamic"\nt_end = 0.5\ndt = {dt}\nintegrator = '
                                     '"generalized-alpha"\nrho_inf = 0.0\ntolerance = 1e-12'))
        moment = series(records, "drivers/motor/moment")
        assert np.abs(moment[:, :2]).max() < 1e-6 * I_ROD
        every = round(0.01 / dt)
        runs.append(np.stack([moment[:, 2], *rotating(records, t, "drivers/motor/force")],
                             1)[::every])
    # after the start-up of generalized-α (a_0 = A_0, theory (9.5): an O(h) transient of the
    # scheme variable that ρ∞ = 0 removes within a few steps)
    later = t[::every] >= 0.1
    t = t[::every][later]
    runs = [r[later] for r in runs]
    diffs = np.abs(np.diff(np.array(runs), axis=0)).max(axis=1)  # (3 pairs, 3 quantities)
    rates = np.log2(diffs[:-1] / diffs[1:])
    assert np.all(np.abs(rates - 2) < 0.15), (diffs, rates)
    limit = runs[-1] + (runs[-1] - runs[-2]) / 3  # Richardson
    rigid = np.stack([I_ROD * phi(t, 2), -M_ROD * 5.0 * phi(t, 1) ** 2, M_ROD * 5.0 *
                      phi(t, 2)], 1)
    err = np.abs(limit - rigid).max(axis=0)
    assert err[0] < 0.05 and np.all(err[1:] < 0.05 / 5.0), err


def test_energy_momentum_reaction_moment_is_the_change_of_angular_momentum():
    """The midpoint balance of angular momentum (theory (13.17)): with the driver at the
    origin, (L_{n+1} − L_n)/h = M exactly (a flexible rod, EI = 1.4e4: measured 1.6e-9 of
    max |M|)."""
    dt = 0.01
    t, records, _ = run(spun_rod(f'type = "dynamic"\nt_end = 0.5\ndt = {dt}\nintegrator = '
                                 '"energy-momentum"\ntolerance = 1e-12', EI=1.4e4))
    L = series(records, "momentum/angular")
    M = series(records, "drivers/motor/moment")
    change = np.diff(L, axis=0) / dt
    assert np.abs(change - M[1:]).max() < 1e-8 * np.abs(M).max()


BODY_CENTRE = np.array([-0.5, 0.0, 0.0])


def test_a_driven_body_carries_its_attachments_and_balances_the_momentum():
    """A rigid hub centred 0.5 m behind the rod's root, the root attached to it, the hub
    driven about its centre (energy-momentum): the body's rotation is exp[φ e3^] to round-off,
    the root stays at C + R(φ)(X − C) (its offset turned with the body, to 1e-12), and the
    midpoint balance (L_{n+1} − L_n)/h = M + C × F of the driver's moment and force about the
    origin holds to the residual Newton leaves (its round-off floor, up to 9e-6 of
    max |M| = 153 with the attachment's rows scaled by EA/L = 1e9; 1e-8 relative)."""
    dt = 0.01
    body = ('[[bodies]]\nname = "hub_body"\ncenter = [-0.5, 0.0, 0.0]\nmass = 20.0\n'
            'inertia = [[2.0, 0, 0], [0, 3.0, 0], [0, 0, 4.0]]\nattach = ["hub"]\n')
    text = spun_rod(f'type = "dynamic"\nt_end = 0.5\ndt = {dt}\nintegrator = '
                    '"energy-momentum"\ntolerance = 1e-12', EI=1.4e4)
    text = text.replace('[[drivers]]\nat = "hub"', body + '[[drivers]]\nat = "hub_body"')
    t, records, _ = run(text)
    p = phi(t)
    q = series(records, "bodies/hub_body/rotation")
    expected = np.array([quat_exp(np.array([0.0, 0.0, a])) for a in p])
    assert np.abs(np.abs(np.einsum("ni,ni->n", q, expected)) - 1.0).max() < 1e-14
    R = np.stack([np.stack([np.cos(p), -np.sin(p), 0 * p], 1),
                  np.stack([np.sin(p), np.cos(p), 0 * p], 1), np.tile([0.0, 0, 1], (len(p), 1))],
                 1)
    root = series(records, "beams/beam/position")[:, 0]
    assert np.abs(root - (BODY_CENTRE + R @ -BODY_CENTRE)).max() < 1e-12
    L = series(records, "momentum/angular")
    M = series(records, "drivers/motor/moment")
    F = series(records, "drivers/motor/force")
    about_origin = M + np.cross(BODY_CENTRE, F)
    imbalance = np.linalg.norm(np.diff(L, axis=0) / dt - about_origin[1:], axis=1)
    left = series(records, "solver/residual")[1:]
    assert np.all(imbalance <= 1.5 * left + 1e-10 * np.abs(M).max())


def base_driven_oscillator(dt, t_end, integrator):
    """The two-mass oscillator of tests/test_springs.py, spring B–C unstretched, with B (its
    mass M1 and the light rod A–B) driven along e1 by x_B = U t²/2: the spring's elongation
    u = ℓ − ℓ0 obeys u'' + ω² u = −U, u(0) = u'(0) = 0, ω² = k/(M2 + m_rod)."""
    t = np.arange(0.0, 2 * t_end, 0.05)
    driver = ('[[drivers]]\nat = "B"\ndisplacement = [0.2, 0.0, 0.0]\n'
              f'displacement_history = "move"\n[histories.move]\n{table(t ** 2 / 2, t)}')
    return two_masses(dynamic(dt, t_end, integrator), rest_length=1.0, extra=driver)


@pytest.mark.parametrize("integrator", ["newmark", "energy-momentum"])
def test_driven_base_gives_the_closed_form_forced_response(integrator):
    """u = (U/ω²)(cos ωt − 1), ω² = k/(M + m_rod): the run's elongation approaches it as dt²
    (measured max errors 8.3e-4, 2.1e-4, 5.3e-5 of U/ω² = 6e-3 at 16, 32, 64 steps per
    period, orders 1.97, 1.99, with both schemes); the driver's force balances the spring's
    pull on B (at t_{n+1}; the midpoint's with energy-momentum) and the driven rod's m a."""
    omega = np.sqrt(K_SPRING / (M2 + ROD))
    period = 2 * np.pi / omega
    errors = []
    for steps in (16, 32, 64):
        dt = period / steps
        t, records, _ = run(base_driven_oscillator(dt, round(2 * period / dt) * dt,
                                                   integrator))
        u = series(records, "springs/link/length") - 1.0
        exact = 0.2 / omega ** 2 * (np.cos(omega * t) - 1)
        errors.append(np.abs(u - exact).max())
        force = series(records, "drivers/driver1/force")[1:, 0]
        tension = series(records, "springs/link/force")
        # the spring's pull on B at t_{n+1}, or the step's midpoint value (energy-momentum)
        pull = tension[1:] if integrator == "newmark" else 0.5 * (tension[1:] + tension[:-1])
        assert np.abs(force + pull - (M1 + ROD) * 0.2).max() < 1e-2 * np.abs(tension).max()
    rates = np.log2(np.array(errors[:-1]) / errors[1:])
    print(errors, rates)
    assert np.all(np.abs(rates - 2) < 0.2), (errors, rates)


def test_initial_motion_is_the_drivers_rigid_motion():
    """A driver already turning at t = 0 (φ = 0.3 + 2 t): the structure starts turned by 0.3
    about the hub with ω0 = 2 e3, so that a uniform rotation of a stiff rod is steady from
    the first step (tip speed 20 m/s; measured |tip − R(t) X_tip| ≤ 2e-6 m)."""
    t, records, _ = run(spun_rod('type = "dynamic"\nt_end = 0.2\ndt = 0.01\nintegrator = '
                                 '"generalized-alpha"\ntolerance = 1e-12',
                                 angle=lambda t: 0.3 + 2.0 * t))
    p = 0.3 + 2.0 * t
    tip = series(records, "beams/beam/position")[:, -1]
    v = series(records, "beams/beam/velocity")[:, -1]
    assert np.abs(tip - 10 * np.stack([np.cos(p), np.sin(p), 0 * p], 1)).max() < 1e-5
    assert np.abs(v[0] - 20 * np.array([-np.sin(0.3), np.cos(0.3), 0])).max() < 1e-12


def kane_beam(analysis, extra="", elements=10, EI=1.4e4, EA=2.8e7, GA=1.0e7):
    """The spin-up beam of Kane et al. (examples/spin-up.toml; or other stiffnesses) from a
    hub at the origin along e1, with this [analysis] and, in `extra`, its driver or clamp."""
    return f"""
[model]
name = "kane beam"
[sections.beam]
EA = {EA}
GA1 = {GA}
GA2 = {GA}
EI1 = {EI}
EI2 = {EI}
GJ = {EI}
rhoA = 1.2
rhoJ1 = 6.0e-4
rhoJ2 = 6.0e-4
[points]
hub = [0.0, 0.0, 0.0]
tip = [10.0, 0.0, 0.0]
[[beams]]
name = "beam"
from = "hub"
to = "tip"
section = "beam"
elements = {elements}
{extra}
[analysis]
{analysis}
"""


def test_spin_up_ends_on_the_centrifugally_stiffened_static_solution():
    """The shipped spin-up (to 6 rad/s in 15 s, then held to 20 s): after the spin-up the
    tip's mean radial stretch in the hub frame is the static solution in the frame spinning at
    6 rad/s ([analysis] spin; itself ρA Ω² L³/(3 EA) = 5.1429e-4 m to 1e-4): measured
    5.1421e-4 m against 5.1432e-4 m (2e-4 of it), and the tip deflection normal to the beam,
    which peaked at -0.5747 m at t = 6.77 s, is left oscillating about 0 within ±3.87e-3 m.
    The hub follows the closed-form angle of its formula history: the recorded angle to
    7.1e-15 rad and the hub's triad, exp[φ(t) e3^] Λ0, to 8.8e-15 rad (of angles up to 75 rad)."""
    static = loads_model(kane_beam('type = "static"\nspin = [0.0, 0.0, 6.0]\nsteps = 2',
                                   '[[joints]]\ntype = "clamp"\nat = "hub"\n'))
    _, records, _ = history(static)
    expected = series(records, "beams/beam/position")[-1, -1, 0] - 10.0
    assert abs(expected - 1.2 * 36 * 1000 / (3 * 2.8e7)) < 1e-4 * expected
    from helpers import example
    t, records, _ = history(example("spin-up"))
    tip = series(records, "beams/beam/position")[:, -1]
    p = series(records, "drivers/hub/angle")
    radial = np.cos(p) * tip[:, 0] + np.sin(p) * tip[:, 1] - 10.0
    normal = -np.sin(p) * tip[:, 0] + np.cos(p) * tip[:, 1]
    after = t > 15.0
    print(expected, radial[after].mean(), normal.min(), t[np.argmin(normal)],
          np.abs(normal[after]).max())
    assert abs(radial[after].mean() - expected) < 1e-3 * expected
    assert -0.6 < normal.min() < -0.55 and 6.5 < t[np.argmin(normal)] < 7.1
    assert np.abs(normal[after]).max() < 5e-3
    assert np.abs(p - hub_angle(t)).max() < 1e-10
    q = series(records, "beams/beam/rotation")[:, 0]  # the hub's section triad
    turned = np.array([quat_log(quat_mul(qk, quat_conj(q[0]))) for qk in q])
    lag = np.angle(np.exp(1j * (turned[:, 2] - hub_angle(t))))  # wrapped to (-π, π]
    print(np.abs(p - hub_angle(t)).max(), np.abs(lag).max(), np.abs(turned[:, :2]).max())
    assert np.abs(lag).max() < 1e-10 and np.abs(turned[:, :2]).max() < 1e-10


def hub_angle(t):
    """Kane et al.'s hub angle: (6/15)[t²/2 + (15/2π)²(cos(2πt/15) − 1)] to 15 s, 6t − 45 after."""
    return np.where(t <= 15.0, 0.4 * (t ** 2 / 2 + (15 / (2 * np.pi)) ** 2 *
                                      (np.cos(2 * np.pi * t / 15) - 1)), 6.0 * t - 45.0)


def test_spin_up_converges_at_second_order_in_dt():
    """The shipped spin-up (energy-decaying scheme) over its first 4 s: the tip's transverse
    deflection in the hub frame at t = 4 s, dt = 0.04, 0.02, 0.01 (-0.34232, -0.34222,
    -0.34219 m) converges at order 2 (measured differences 1.07e-4, 2.62e-5 m: 2.03)."""
    from helpers import example
    values = []
    for dt in (0.04, 0.02, 0.01):
        model = example("spin-up", t_end=4.0, dt=dt, output_every=1)
        t, records, _ = history(model)
        tip = series(records, "beams/beam/position")[:, -1]
        p = series(records, "drivers/hub/angle")
        values.append((-np.sin(p) * tip[:, 0] + np.cos(p) * tip[:, 1])[-1])
    diffs = np.abs(np.diff(values))
    rate = np.log2(diffs[0] / diffs[1])
    print(values, diffs, rate)
    assert abs(rate - 2) < 0.2, (values, rate)


def test_static_end_rotation_gives_the_clamped_clamped_end_moment_and_force():
    """Statics: the tip of the cantilever turned by θ = 1e-4 about e3 at the load factor 1
    (position held): the reactions at the driven end tend to the clamped-clamped Timoshenko
    beam's, moment (EI θ/L)(4 + Φ)/(1 + Φ) and force −6 EI θ/(L²(1 + Φ)) along e2,
    Φ = 12 EI/(GA L²), both as 1/N²: measured errors of the moment 7.6e-3, 1.9e-3, 4.7e-4 and
    of the force 1.0e-2, 2.5e-3, 6.3e-4 at 10, 20, 40 elements (orders 2.01, 1.99), their
    Richardson limits within 3.3e-6 and 6.5e-7 of the closed form."""
    theta = 1e-4
    EI, L = 1.4e4, 10.0
    phi_s = 12 * EI / (1e7 * L ** 2)  # the shear parameter Φ of the Timoshenko beam
    errors = []
    for n in (10, 20, 40):
        model = loads_model(kane_beam('type = "static"\nsteps = 1\ntolerance = 1e-12',
                                      '[[joints]]\ntype = "clamp"\nat = "hub"\n[[drivers]]\n'
                                      'at = "tip"\naxis = [0.0, 0.0, 1.0]\nangle = "turn"\n'
                                      f'name = "end"\n[histories.turn]\nt = [0.0, 1.0]\n'
                                      f'value = [0.0, {theta}]\n', elements=n))
        _, records, _ = history(model)
        moment = series(records, "drivers/end/moment")[-1]
        force = series(records, "drivers/end/force")[-1]
        errors.append([moment[2] / (EI * theta / L * (4 + phi_s) / (1 + phi_s)) - 1,
                       force[1] / (-6 * EI * theta / L ** 2 / (1 + phi_s)) - 1])
        assert series(records, "drivers/end/angle")[-1] == pytest.approx(theta, rel=1e-14)
    errors = np.array(errors)
    print(errors)
    rates = np.log2(errors[:-1] / errors[1:])
    print(rates, errors[2] - (errors[1] - errors[2]) / 3)
    assert np.all(np.abs(rates - 2) < 0.1), rates
    assert np.all(np.abs(errors[2] - (errors[1] - errors[2]) / 3) < 5e-5)


def test_modes_about_the_reference_hold_the_driven_point_as_a_clamp():
    """A modal analysis about the reference: a driver is a clamp there (its motion is not
    applied), so the driven cantilever's frequencies are the clamped one's exactly."""
    from flexsat import Simulation
    modal = 'type = "modal"\nmodes = 4'
    clamped = Simulation(loads_model(kane_beam(modal, '[[joints]]\ntype = "clamp"\n'
                                                      'at = "hub"\n'))).run()
    driven = Simulation(loads_model(kane_beam(modal, '[[drivers]]\nat = "hub"\naxis = '
                                                     '[0.0, 0.0, 1.0]\nangle = "s"\n'
                                                     '[histories.s]\nt = [0.0, 1.0]\n'
                                                     'value = [0.5, 1.0]\n'))).run()
    assert np.allclose(driven.modes.omega, clamped.modes.omega, rtol=1e-12, atol=0)


class _Driven:
    """A Simulation's pieces in the form of helpers.Probe, for fd_tangent."""

    def __init__(self, sim):
        self.sim, self.mesh, self.free = sim, sim.mesh, sim.equations.free

    def assemble(self, t):
        return self.sim.equations.assemble(self.sim.state, t)

    def update(self, delta):
        self.sim.equations.update(self.sim.state, delta)

    def snapshot(self):
        return self.sim.state.configuration()

    def restore(self, saved):
        self.sim.state.restore_configuration(saved)

    def matrix(self, values):
        return self.sim.equations.matrix(values)


@pytest.mark.parametrize("integrator", ["generalized-alpha", "energy-momentum"])
def test_tangent_after_the_drivers_increment_is_the_derivative_of_the_residual(integrator):
    """Mid spin-up (t = 2 s, dt = 0.05), with the step's driven increment applied as before a
    Newton solve: the tangent on the free DOFs equals central differences of the residual
    (measured relative errors 3.0e-10, 2.8e-10), so Newton from the driven start converges
    as from any other. (Not energy-decaying: its g_k of (8.25) is a ratio of round-off for
    the strain components that a planar motion leaves at 1e-16, whose derivative no finite
    difference sees: 4.5e-4 here, 2.6e-11 at the first step.)"""
    from flexsat import Simulation
    from helpers import example, fd_tangent, rel_err, tangent
    model = example("spin-up", t_end=3.0, dt=0.05, integrator=integrator)
    if integrator == "generalized-alpha":
        model.analysis.interpolation = "objective"
    sim = Simulation(model)
    for _ in range(40):
        sim.step()
    solver, h = sim.solver, 0.05
    solver.integrator.begin(h)
    solver.drivers.impose(sim.equations, sim.state, sim.time + h)
    probe = _Driven(sim)
    t = sim.time + h
    err = rel_err(tangent(probe, t), fd_tangent(probe, t))
    print(err)
    assert err < 1e-6


def test_spin_up_converges_at_second_order_in_the_mesh():
    """The shipped spin-up over its first 4 s (dt = 0.01): the tip's transverse deflection in
    the hub frame on 4, 8, 16 elements (-0.33997, -0.34168, -0.34212 m at t = 4 s) converges
    at order 2 in the element length: measured max over the run of the successive
    differences 1.96e-3, 5.07e-4 m (order 1.95; at t = 4 s 1.71e-3, 4.45e-4 m: 1.94; the
    step's own error, 2.6e-5 m at dt = 0.01, is 5 % of the finer difference)."""
    from helpers import example
    runs = []
    for n in (4, 8, 16):
        model = example("spin-up", t_end=4.0, dt=0.01, output_every=1)
        model.beams[0].elements = n
        t, records, _ = history(model)
        tip = series(records, "beams/beam/position")[:, -1]
        p = series(records, "drivers/hub/angle")
        runs.append(-np.sin(p) * tip[:, 0] + np.cos(p) * tip[:, 1])
    diffs = np.abs(np.diff(runs, axis=0)).max(axis=1)
    ends = np.abs(np.diff(np.array(runs)[:, -1]))
    rate = np.log2(diffs[0] / diffs[1])
    print(np.array(runs)[:, -1], diffs, ends, rate, np.log2(ends[0] / ends[1]))
    assert abs(rate - 2) < 0.2, (diffs, rate)
