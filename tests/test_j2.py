"""The zonal term J2 of the central body (theory §11.9): its acceleration and Hessian against
the textbook form and finite differences, the near field's tangent, the far field's energy and
polar angular momentum, the nodal regression of an inclined orbit, and the model checks."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flexsat import ModelError, Simulation, loads_model
from flexsat.gravity_gradient import j2_acceleration, j2_point
from flexsat.solvers.dynamic import DynamicSolver, centre_offset

from helpers import Probe, randomize, rel_err, term_tangents
from test_gravity_torque import MU, R1, body_text

J2, RADIUS = 1.08262668e-3, 6378137.0
J2_KEYS = f"J2 = {J2}\nbody_radius = {RADIUS}"
INCLINATION = np.radians(50.0)


def j2(r):
    a, K = np.empty(3), np.empty((3, 3))
    U = j2_point(np.asarray(r, float), MU * J2 * RADIUS**2, a, K)
    return U, a, K


def test_acceleration_is_the_gradient_of_the_potential_in_the_textbook_form():
    """a = −(3/2) J2 μ R²/r⁴ [(1 − 5z²/r²) x/r, (1 − 5z²/r²) y/r, (3 − 5z²/r²) z/r] (Curtis,
    Vallado) = −∇U, U = (μ J2 R²/(2r³))(3z²/r² − 1) (11.32), K = ∇∇U symmetric:
    to 1e-14, and 1e-8 against central differences."""
    rng = np.random.default_rng(2)
    for _ in range(5):
        r = rng.normal(size=3) * R1 / np.sqrt(3)
        U, a, K = j2(r)
        x, y, z = r
        n = np.linalg.norm(r)
        s = 5 * z * z / n**2
        book = -1.5 * J2 * MU * RADIUS**2 / n**4 * np.array([(1 - s) * x / n, (1 - s) * y / n,
                                                              (3 - s) * z / n])
        assert np.abs(a - book).max() <= 1e-14 * np.abs(book).max()
        e = 1.0
        grad = np.array([(j2(r + e * d)[0] - j2(r - e * d)[0]) / (2 * e) for d in np.eye(3)])
        hess = np.array([(j2(r + e * d)[1] - j2(r - e * d)[1]) / (2 * e) for d in np.eye(3)])
        assert np.abs(-grad - a).max() <= 1e-8 * np.abs(a).max()
        assert np.abs(-hess - K).max() <= 1e-8 * np.abs(K).max()
        assert np.abs(K - K.T).max() <= 1e-14 * np.abs(K).max()


def inclined(law="exact", dt=20.0, t_end=100.0, **analysis):
    """The body of test_gravity_torque on a circular orbit of radius R1 inclined by 50°."""
    v = np.sqrt(MU / R1)
    return loads_model(body_text(law, dt=dt, t_end=t_end, orbit_extra=J2_KEYS, **analysis,
                                 velocity=[0.0, v * np.cos(INCLINATION),
                                           v * np.sin(INCLINATION)]))


@pytest.mark.parametrize("law", ["exact", "taylor2"])
def test_near_field_tangent_matches_finite_differences(law):
    """The gravity term with J2 — the difference from the frame's acceleration (exact), its
    gradient at Z (taylor2) — against central differences of its residual at steps of 1e-2
    (measured 9.7e-11 and 1.3e-14)."""
    model = inclined(law)
    probe = Probe(model)
    eq, state = probe.equations, probe.state
    DynamicSolver(eq, state, probe.integrator, model).set_initial_conditions()
    randomize(probe, np.random.default_rng(3), translation=2.0, rotation=0.3)
    K, K_fd = term_tangents(probe, "gravity", eps=1e-2)  # steps above the positions' round-off
    assert rel_err(K, K_fd) < 1e-6


def reference_orbit(t):
    """Ż, Z of the point-mass orbit with J2 from the same start, by scipy (rtol 1e-12)."""
    v = np.sqrt(MU / R1)

    def f(_, y):
        return np.r_[y[3:], -MU * y[:3] / np.linalg.norm(y[:3]) ** 3 + j2_acceleration(
            y[:3], MU, J2, RADIUS)]

    y0 = [R1, 0, 0, 0, v * np.cos(INCLINATION), v * np.sin(INCLINATION)]
    return solve_ivp(f, [0, t[-1]], y0, t_eval=t, rtol=1e-12, atol=1e-6).y


def node(Z, V):
    h = np.cross(Z, V)
    return np.unwrap(np.arctan2(h[..., 0], -h[..., 1]))


def test_nodal_regression_energy_and_polar_momentum():
    """Ten orbits (58300 s, dt = 20 s) of the inclined orbit. The node Ω of the centre of
    mass regresses as that of an independent integration of the point-mass orbit with J2 (the
    slopes of lines fitted to Ω(t) agree to 1e-6), and within 1 % of the mean rate
    −(3/2) n J2 (R/p)² cos i (Curtis, ch. 4), −9.340e-7 rad/s: measured 0.48 % faster. The
    node's short-period oscillation (half an orbit, amplitude ~J2 (R/p)²) biases a fit over few
    orbits (1.25 % over 3), and the rest (0.41 % over 30 orbits) is the orbit's start: circular
    at R1 with osculating, not mean, elements (they differ by order J2 (R/a)² = 9e-4, with
    coefficients of a few). The far field's specific energy ½|Ż|² − μ/|Z| + U_J2 and the polar
    angular momentum (Z × Ż)·e3, integrals of the motion with J2 (axisymmetric about e3),
    drift linearly, as RK4's error of order (n h)⁴ per step does: 8.2e-9 of the energy over
    the ten orbits (2.5e-9 over three), below 1e-9 per orbit."""
    model = inclined(dt=20.0, t_end=58300.0)
    rows = []

    def keep(sim, result):
        s = sim.state
        r, rdot = centre_offset(sim.mesh, s)
        Z, V = s.Z + r, s.V + rdot
        rows.append((sim.time, *Z, *V, 0.5 * V @ V - MU / np.linalg.norm(Z) + j2(Z)[0],
                     np.cross(Z, V)[2]))

    Simulation(model, hooks=[keep]).run()
    rows = np.array(rows)
    t, Z, V, energy, hz = rows[:, 0], rows[:, 1:4], rows[:, 4:7], rows[:, 7], rows[:, 8]
    n = np.sqrt(MU / R1**3)
    rate = -1.5 * n * J2 * (RADIUS / R1) ** 2 * np.cos(INCLINATION)
    slope = np.polyfit(t, node(Z, V), 1)[0]
    y = reference_orbit(t)
    assert slope == pytest.approx(np.polyfit(t, node(y[:3].T, y[3:].T), 1)[0], rel=1e-6)
    assert slope == pytest.approx(rate, rel=1e-2)
    assert np.ptp(energy) <= 1e-8 * abs(energy[0])
    assert np.ptp(hz) <= 1e-8 * abs(hz[0])


@pytest.mark.parametrize("extra, key, words", [
    (f"J2 = {J2}", "orbit.J2", "body_radius"),
    (f"body_radius = {RADIUS}", "orbit.body_radius", "only with J2"),
    (f'{J2_KEYS}\nfar_field = "kepler"', "orbit.far_field", "J2"),
    (f"J2 = {J2}\nbody_radius = -1.0", "orbit.body_radius", "positive"),
])
def test_bad_j2_input_is_refused(extra, key, words):
    with pytest.raises(ModelError) as error:
        loads_model(body_text(orbit_extra=extra))
    assert key in str(error.value) and words in str(error.value)


@pytest.mark.parametrize("integrator", ["energy-momentum", "energy-decaying"])
def test_energy_momentum_schemes_take_j2(integrator):
    """J2 is accepted with every integrator (its discrete gradient: test_em_j2)."""
    model = loads_model(body_text(integrator=integrator, interpolation="director",
                                  orbit_extra=J2_KEYS))
    assert model.orbit["J2"] == J2 and model.analysis.integrator == integrator
