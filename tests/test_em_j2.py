"""J2 in the energy-momentum schemes (theory (11.36)–(11.39)): the discrete gradient's work is
the fall of the potential and it has no moment about the pole, its stiffness and the term's
tangent against finite differences, the total energy and polar angular momentum of a flexible
satellite on an inclined orbit, and the node's regression with the default integrator."""

import numpy as np
import pytest

from flexsat import Simulation, loads_model
from flexsat.gravity import FULL, j2_forces, midpoint_j2_forces
from flexsat.solvers.dynamic import centre_offset

from test_em_gravity import (MU, em_text, midpoint_probe, random_points, stiffness_error,
                             term_tangent_error)
from test_j2 import INCLINATION, J2, J2_KEYS, RADIUS, inclined, j2, node, reference_orbit

C = MU * J2 * RADIUS**2


def midpoint(y_n, y, mass):
    f, K = np.zeros_like(y), np.zeros(y.shape + (3,))
    potential = midpoint_j2_forces(y_n, y, C, mass, f, K)
    return f, K, potential


def point_law(y, mass):
    f, K = np.zeros_like(y), np.zeros(y.shape + (3,))
    potential = j2_forces(y, np.zeros(3), C, mass, FULL, f, K)
    return f, K, potential


# ----------------------------------------------------------------------------- the kernel
@pytest.mark.parametrize("step", [1e3, 1e5, 2e6])
def test_work_is_the_fall_of_the_potential_and_no_moment_about_the_pole(step):
    """f·(y − y_n) = −m (U_J2(y) − U_J2(y_n)) for steps up to a third of the radius, to the
    round-off of the work's terms |f||Δy| (measured 1.6e-15 of it at most; median 3.3e-16 to
    7.2e-16 of the fall), the reference in extended precision; the potential to 5e-17 of the
    sum of its terms' sizes; e3·(ȳ × f) = 0 (measured 6.8e-17 of |ȳ||f| at most)."""
    y_n, y, mass = random_points(np.random.default_rng(1), step=step)
    f, _, potential = midpoint(y_n, y, mass)

    def potentials(p):
        r = np.sqrt((p**2).sum(axis=1))
        return mass * 0.5 * C * (3 * p[:, 2] ** 2 / r**5 - 1 / r**3)

    yl, ynl = y.astype(np.longdouble), y_n.astype(np.longdouble)
    fall = potentials(ynl) - potentials(yl)
    work = (f.astype(np.longdouble) * (yl - ynl)).sum(axis=1)
    scale = np.linalg.norm(f, axis=1) * np.linalg.norm(y - y_n, axis=1)
    assert np.all(np.abs(work - fall) <= 4e-15 * scale)
    assert np.median(np.abs(work - fall) / np.abs(fall)) < 2e-15
    terms = potentials(yl)  # of both signs: the sum to the round-off of the terms
    assert abs(potential - float(terms.sum())) <= 1e-15 * float(np.abs(terms).sum())
    mean = 0.5 * (y_n + y)
    moment = np.cross(mean, f)[:, 2]
    assert np.all(np.abs(moment) <= 1e-15 * np.linalg.norm(f, axis=1)
                  * np.linalg.norm(mean, axis=1))


def test_discrete_gradient_tends_to_j2_at_the_midpoint():
    """At y_n = y the force is J2's (11.33) and the stiffness half of (11.34) (measured 4.7e-16,
    2.0e-15); as the step shrinks, f − f(ȳ) falls like its square (orders 2.038, 2.018)."""
    rng = np.random.default_rng(3)
    y_n, y, mass = random_points(rng)
    f, K, U = midpoint(y, y, mass)
    f_p, K_p, U_p = point_law(y, mass)
    assert np.abs(f - f_p).max() <= 1e-14 * np.abs(f_p).max()
    assert np.abs(2 * K - K_p).max() <= 1e-14 * np.abs(K_p).max()
    assert U == pytest.approx(U_p, rel=1e-15)
    errors = []
    for s in (1e-1, 5e-2, 2.5e-2):
        y_s = y_n + s * (y - y_n)
        f_s = midpoint(y_n, y_s, mass)[0]
        f_p = point_law(0.5 * (y_n + y_s), mass)[0]
        errors.append(np.abs(f_s - f_p).max() / np.abs(f_p).max())
    orders = np.log2(np.array(errors[:-1]) / errors[1:])
    assert np.all(np.abs(orders - 2.0) < 0.05), orders


@pytest.mark.parametrize("step", [1e3, 1e6])
def test_discrete_gradient_stiffness_matches_finite_differences(step):
    """−∂f/∂y at fixed y_n (11.39) against central differences at 10 m (measured 1.4e-10 at
    steps of 1 km, 1.0e-10 at 1000 km)."""
    points = random_points(np.random.default_rng(4), step=step)
    assert stiffness_error(midpoint, *points) < 1e-6


# ----------------------------------------------------------------------------- the term
def test_term_tangent_with_j2_matches_finite_differences():
    """The gravity term of the energy-momentum scheme with J2, on the satellite inclined by
    50° (an API model), at a deformed trial a step of 100 s after a perturbed t_n: its tangent
    against central differences of its residual at steps of 1 m (measured 1.6e-9)."""
    v = np.sqrt(MU / 7.0e6)
    probe = midpoint_probe(J2=J2, body_radius=RADIUS, velocity=np.array(
        [0.0, v * np.cos(INCLINATION), v * np.sin(INCLINATION)]))
    assert probe.equations["gravity"].params.j2 == C
    assert term_tangent_error(probe) < 1e-6


# ----------------------------------------------------------------------------- the satellite
def inclined_satellite_run(dt=100.0):
    """The flexible satellite of test_em_gravity (four director elements, 141 m, librating) with
    J2 on the circular orbit inclined by 50°, energy-momentum scheme, two orbits: T + V + V_g
    (J2's potential in V_g), the polar angular momentum (the e3 component of the one about the
    central body), J2's potential of the whole mass at the centre, the libration energy."""
    v = np.sqrt(MU / 7.0e6)
    text = em_text('gravity = "exact"\n' + J2_KEYS + "\n").replace(
        "velocity = [0.0, 7544.1557, 0.0]",
        f"velocity = [0.0, {float(v * np.cos(INCLINATION))!r}, "
        f"{float(v * np.sin(INCLINATION))!r}]")
    model = loads_model(text)
    model.analysis.dt = dt
    rows = []

    def keep(sim, result):
        record, s = sim.record(sim.time, result), sim.state
        r, rdot = centre_offset(sim.mesh, s)
        _, _, kinetic = sim.equations["inertia"].measure(s, -r, np.zeros(3), s.v - rdot)
        mass = sim.mesh.inertia.weight @ sim.mesh.inertia.rhoA
        rows.append((record["energy/kinetic"] + record["energy/strain"]
                     + record["energy/potential"], *record["momentum/angular"],
                     mass * j2(s.Z + r)[0], kinetic + record["energy/strain"]))

    Simulation(model, hooks=[keep]).run()
    return np.array(rows).T


def test_energy_and_polar_momentum_are_conserved_with_j2():
    """Over two orbits at dt = 100 s J2's potential of the satellite changes by 6.4e6 J, its
    libration energy is 0.80 J: T + V + V_g with J2 changes by 1.3e-5 of the libration energy
    (measured; 1.2e-5 without J2, test_em_gravity), the round-off of its terms of 4e9 J; J2's
    gradient at the midpoint alone would miss the fall of its potential by up to 5e3 J a step,
    4.6e4 J accumulated (its work defect along the circular orbit, computed apart). The
    polar angular momentum, 4.8e12 kg m²/s, changes by 1.2e-15 of itself (measured), while J2's
    torque changes the in-plane components by 6.2e10 (8e-3 of |L| = 7.5e12)."""
    energy, *momentum, j2_potential, libration = inclined_satellite_run()
    momentum = np.array(momentum)
    assert np.ptp(j2_potential) > 1e6 * libration.max()
    assert np.abs(energy - energy[0]).max() <= 5e-5 * libration.max()
    polar = momentum[2]
    assert np.abs(polar - polar[0]).max() <= 1e-13 * abs(polar[0])
    in_plane = np.abs(momentum[:2] - momentum[:2, :1]).max()
    assert in_plane > 1e-3 * np.linalg.norm(momentum[:, 0])


def node_rate(dt):
    """The fitted rate of the node of the inclined body of test_j2, default energy-decaying
    scheme (director elements), over ten orbits at dt; that of the reference orbit."""
    model = inclined(dt=dt, t_end=58320.0, integrator="energy-decaying",
                     interpolation="director")
    rows = []

    def keep(sim, result):
        s = sim.state
        r, rdot = centre_offset(sim.mesh, s)
        rows.append((sim.time, *(s.Z + r), *(s.V + rdot)))

    Simulation(model, hooks=[keep]).run()
    rows = np.array(rows)
    t, Z, V = rows[:, 0], rows[:, 1:4], rows[:, 4:7]
    y = reference_orbit(t)
    return np.polyfit(t, node(Z, V), 1)[0], np.polyfit(t, node(y[:3].T, y[3:].T), 1)[0]


def test_nodal_regression_with_the_default_integrator():
    """Ten orbits of the inclined body with the default integrator (the whole run 2 s at
    dt = 60 s, 5 s at 20 s): the node regresses within 1 % of −(3/2) n J2 (R/p)² cos i =
    −9.340e-7 rad/s (measured 0.37 % faster at 60 s, 0.47 % at 20 s; 0.48 % with RK4's far
    field, test_j2), and the fitted rate differs from the independent integration's by the
    midpoint rule's O(h²) error: 1.04e-3 at 60 s, 1.16e-4 at 20 s (ratio 8.98 for h/3)."""
    n = np.sqrt(MU / 7.0e6**3)
    rate = -1.5 * n * J2 * (RADIUS / 7.0e6) ** 2 * np.cos(INCLINATION)
    errors = []
    for dt in (60.0, 20.0):
        slope, reference = node_rate(dt)
        assert slope == pytest.approx(rate, rel=1e-2)
        errors.append(abs(slope / reference - 1.0))
    assert errors[1] < 2e-4
    assert 8.0 < errors[0] / errors[1] < 10.0
