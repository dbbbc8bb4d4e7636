"""Central gravity with the energy-momentum scheme (theory §11.6): the point law's discrete
gradient, the Galilean floating frame, what the model check takes, and the satellite's orbit:
total energy, angular momentum about the body and the libration."""

import numpy as np
import pytest

from flexsat import ModelError, Simulation, loads_model
from flexsat.farfield import GalileanFrame
from flexsat.gravity import FULL, gravity_forces, midpoint_gravity_forces
from flexsat.post import orbit
from flexsat.solvers.dynamic import DynamicSolver, centre_offset

from helpers import EXAMPLES, Probe, example, fd_tangent, randomize, rel_err, without_keys
from test_satellite import libration_ode

MU, R1 = 3.984e14, 7.0e6


def random_points(rng, n=40, step=1e6):
    """Absolute positions y_n on a sphere of radius R1, steps y − y_n of size `step`, masses."""
    y_n = rng.normal(size=(n, 3))
    y_n *= R1 / np.linalg.norm(y_n, axis=1)[:, None]
    return y_n, y_n + step * rng.normal(size=(n, 3)), rng.uniform(0.5, 2.0, n)


def midpoint(y_n, y, mass):
    f, K = np.empty_like(y), np.empty(y.shape + (3,))
    potential = midpoint_gravity_forces(y_n, y, MU, mass, f, K)
    return f, K, potential


# ----------------------------------------------------------------------------- the kernel
@pytest.mark.parametrize("step", [1e3, 1e5, 2e6])
def test_work_of_the_discrete_gradient_is_the_fall_of_the_potential(step):
    """f·(y − y_n) = −(U(y) − U(y_n)), U = −mμ/r, for steps up to a third of the radius
    (theory (11.14)): to a few round-offs of the work's terms, |f||y − y_n| (measured: 8e-16 of
    it; relative to the fall itself, 2e-15 to 1.4e-14 for a step nearly along the sphere); the
    reference in extended precision."""
    y_n, y, mass = random_points(np.random.default_rng(1), step=step)
    f, _, potential = midpoint(y_n, y, mass)
    yl, ynl = y.astype(np.longdouble), y_n.astype(np.longdouble)
    a, b = np.sqrt((ynl**2).sum(axis=1)), np.sqrt((yl**2).sum(axis=1))
    fall = MU * mass * (1 / b - 1 / a)  # U(y_n) − U(y)
    work = (f.astype(np.longdouble) * (yl - ynl)).sum(axis=1)
    scale = np.linalg.norm(f, axis=1) * np.linalg.norm(y - y_n, axis=1)
    assert np.all(np.abs(work - fall) <= 2e-15 * scale)
    assert np.median(np.abs(work - fall) / np.abs(fall)) < 1e-15
    assert potential == pytest.approx(float(-(MU * mass / b).sum()), rel=1e-15)


def test_discrete_gradient_is_central():
    """f is along ȳ = ½(y_n + y): no moment about the central body."""
    y_n, y, mass = random_points(np.random.default_rng(2))
    f, _, _ = midpoint(y_n, y, mass)
    mean = 0.5 * (y_n + y)
    scale = np.linalg.norm(f, axis=1) * np.linalg.norm(mean, axis=1)
    assert np.all(np.linalg.norm(np.cross(mean, f), axis=1) <= 1e-15 * scale)


def test_discrete_gradient_tends_to_the_point_law_at_the_midpoint():
    """As the step shrinks, f − f_point(ȳ) falls like the step squared (second order about the
    midpoint), and f → −mμ y/|y|³."""
    rng = np.random.default_rng(3)
    y_n, y, mass = random_points(rng)
    direction = y - y_n
    errors = []
    for s in (1e-1, 5e-2, 2.5e-2):
        y = y_n + s * direction
        f, _, _ = midpoint(y_n, y, mass)
        point, K = np.empty_like(y), np.empty(y.shape + (3,))
        gravity_forces(0.5 * (y_n + y), np.zeros(3), MU, mass, FULL, point, K)
        errors.append(np.abs(f - point).max() / np.abs(point).max())
    orders = np.log2(np.array(errors[:-1]) / errors[1:])
    assert np.all(np.abs(orders - 2.0) < 0.05), orders
    f, _, _ = midpoint(y, y, mass)
    point = np.empty_like(y)
    gravity_forces(y, np.zeros(3), MU, mass, FULL, point, K)
    assert np.abs(f - point).max() <= 1e-15 * np.abs(point).max()


def stiffness_error(forces, y_n, y, mass, eps=10.0):
    """The stiffness of a discrete gradient `forces(y_n, y, mass)` → (f, K, potential) against
    central differences of f in y at steps of eps."""
    K = forces(y_n, y, mass)[1]
    K_fd = np.empty_like(K)
    for j in range(3):
        e = np.zeros(3)
        e[j] = eps
        K_fd[:, :, j] = -(forces(y_n, y + e, mass)[0] - forces(y_n, y - e, mass)[0]) / (2 * eps)
    return rel_err(K, K_fd)


def test_discrete_gradient_stiffness_matches_finite_differences():
    """−∂f/∂y at fixed y_n (theory (11.15)) against central differences, steps of 1000 km."""
    assert stiffness_error(midpoint, *random_points(np.random.default_rng(4))) < 1e-6


# ----------------------------------------------------------------------------- the term
def midpoint_probe(frame="floating", **orbit):
    """The satellite with the energy-momentum scheme (set through the API: no director
    element needed for the gravity term) at its initial conditions; `orbit`: [orbit] keys."""
    model = example("satellite-libration", integrator="energy-momentum",
                    interpolation="director", frame=frame)
    model.orbit.update(gravity="exact", **orbit)
    probe = Probe(model)
    DynamicSolver(probe.equations, probe.state, probe.integrator, model).set_initial_conditions()
    return probe


def random_midpoint_state(probe, rng, h=100.0):
    """A deformed trial at t_{n+1}, a state at t_n a step h back along the orbit."""
    randomize(probe, rng, translation=2.0, rotation=0.3)
    s = probe.state
    s.d_n[...] = s.d - h * s.v + 5.0 * rng.normal(size=s.d.shape)
    s.Z[...] += h * s.V
    probe.integrator.h = h


def term_tangent_error(probe):
    """The gravity term's tangent against central differences of its residual at a random
    trial, steps of 1 m."""
    random_midpoint_state(probe, np.random.default_rng(5))
    eq = probe.equations
    gravity, part = eq["gravity"], eq.slices["gravity"]
    values = np.zeros(eq.n_values)

    def residual():
        r = np.zeros(probe.mesh.n_dofs)
        gravity.add(probe.state, 1.0, r, values[part])
        return r

    residual()
    K = probe.matrix(values).toarray()  # the gravity blocks alone
    return rel_err(K, fd_tangent(probe, 1.0, residual=residual, eps=1.0))


def test_term_tangent_matches_finite_differences():
    """The term's tangent N_I N_J K (theory (11.15)) against central differences of its
    residual; steps of 1 m, since the absolute positions ~7e6 m hold the differences only to
    1e-9 m."""
    assert term_tangent_error(midpoint_probe()) < 1e-6


@pytest.mark.parametrize("frame", ["floating", "inertial"])
def test_term_work_on_the_absolute_step_is_the_fall_of_the_potential(frame):
    """The residual's work on Δy = Δd + h Ż (Ż ≠ 0 in the Galilean frame) equals the fall of
    the potential between the configurations at t_n and t_{n+1}; the resultant moment of the
    forces about the central body at the midpoint positions is zero (theory (11.16)). The
    work to 1e-13 of the fall (measured 1.2e-14 floating, 1.3e-15 inertial): in the Galilean
    frame Z_n = Z − h Ż is recovered to the last bit of Z, 1e-9 m."""
    probe = midpoint_probe(frame)
    random_midpoint_state(probe, np.random.default_rng(6))
    s, h, nt = probe.state, probe.integrator.h, probe.mesh.n_trans
    gravity = probe.equations["gravity"]
    r, values = np.zeros(probe.mesh.n_dofs), np.zeros(probe.equations.n_values)
    gravity.add(s, 1.0, r, values[probe.equations.slices["gravity"]])
    U = gravity.potential
    F = -r[:3 * nt].reshape(-1, 3)  # the gravity force at the translation slots
    dy = s.d - s.d_n + h * s.V
    work = (F * dy).sum()
    moment = np.cross(s.Z - 0.5 * h * s.V + 0.5 * (s.d + s.d_n), F).sum(axis=0)
    Z, d = s.Z.copy(), s.d.copy()
    s.Z[...] -= h * s.V
    s.d[...] = s.d_n
    probe.integrator.h = None  # the point law at the state of t_n
    gravity.add(s, 1.0, np.zeros(probe.mesh.n_dofs), values[probe.equations.slices["gravity"]])
    U_n = gravity.potential
    s.Z[...], s.d[...] = Z, d
    assert abs(work + (U - U_n)) <= 1e-13 * abs(U - U_n)
    scale = np.linalg.norm(F, axis=1).sum() * np.linalg.norm(s.Z + s.d, axis=1).max()
    assert np.linalg.norm(moment) <= 1e-16 * scale  # measured 6e-18


# ----------------------------------------------------------------------------- the frame
def test_galilean_frame_moves_uniformly_and_feels_nothing():
    frame = GalileanFrame()
    probe = midpoint_probe()
    s = probe.state
    Z, V = s.Z.copy(), s.V.copy()
    a = frame.step(s, 0.0, 100.0, lambda t: np.array([1.0, 2.0, 3.0]))
    assert np.all(a == 0.0) and np.all(frame.gravity(s.Z) == 0.0)
    assert np.all(s.Z == Z + 100.0 * V) and np.all(s.V == V)


def test_the_floating_frame_of_the_scheme_is_galilean():
    model = example("satellite-libration", integrator="energy-momentum",
                    interpolation="director")
    model.orbit["gravity"] = "exact"
    assert isinstance(Simulation(model).solver.frame, GalileanFrame)


# ----------------------------------------------------------------------------- the check
def em_text(orbit_lines=None):
    """The satellite example's text with the energy-momentum scheme; its [orbit] lines
    gravity and far_field replaced by `orbit_lines`."""
    text = without_keys((EXAMPLES / "satellite-libration.toml").read_text(),
                        ("integrator", "interpolation", "rho_inf", "gravity", "far_field"))
    text = text.replace(
        "[analysis]\n", '[analysis]\nintegrator = "energy-momentum"\n'
                        'interpolation = "director"\n')
    return text.replace("[orbit]\n", "[orbit]\n" + (orbit_lines or 'gravity = "exact"\n'))


@pytest.mark.parametrize("lines", ['gravity = "exact"\n', "\n"])  # exact, the default
def test_check_takes_the_orbit_with_exact_gravity(lines):
    model = loads_model(em_text(lines))
    assert model.analysis.frame == "floating" and model.orbit["gravity"] == "exact"


@pytest.mark.parametrize("lines, key", [
    ('gravity = "taylor2"\n', "orbit.gravity"),
    ('gravity = "exact"\nfar_field = "rk4"\n', "orbit.far_field"),
    ('gravity = "exact"\nfar_field = "kepler"\n', "orbit.far_field")])
def test_check_refuses_truncated_gravity_and_a_far_field(lines, key):
    with pytest.raises(ModelError) as error:
        loads_model(em_text(lines))
    assert error.value.key == key


def test_repositioning_is_an_exact_change_of_variables():
    """A step from a frame 3.6 km off the centre of mass (three steps of 10 s without
    re-centring: the structure falls from the uniformly moving origin) and the same step after
    re-centring give the same inertial positions and velocities, to round-off of |y| and |u|
    (measured 1.3e-16, 1.2e-16), and the same strains, to the round-off of the larger relative
    positions."""
    model = loads_model(em_text())
    model.orbit["reposition"] = "never"
    sim = Simulation(model)
    for _ in range(3):
        sim.step()
    s, saved = sim.state, sim.state.copy()
    ends = []
    for reposition in (False, True):
        s.assign(saved)
        if reposition:
            sim.solver.reposition()
        sim.solver.advance(sim.time, model.analysis.dt)
        ends.append((s.Z + s.d, s.V + s.v, sim.equations["elastic"].strain.copy()))
    (y, u, strain), (y_r, u_r, strain_r) = ends
    assert np.linalg.norm(saved.d.mean(axis=0)) > 3e3
    assert np.abs(y - y_r).max() <= 4e-16 * np.abs(y).max()
    assert np.abs(u - u_r).max() <= 4e-16 * np.abs(u).max()
    # the strains to ε of the chord at positions 3.7 km from the origin (measured 6e-15)
    chord_roundoff = np.finfo(float).eps * np.abs(saved.d).max() / sim.mesh.length.min()
    assert np.abs(strain - strain_r).max() <= chord_roundoff


# ----------------------------------------------------------------------------- the orbit
def libration_run(frame="floating", dt=100.0):
    """The satellite over two orbits with the energy-momentum scheme in `frame`: at every step
    the records' total energy T + V + V_g and angular momentum about the central body, the
    libration energy (kinetic energy relative to the centre of mass, plus strain energy), the
    angular momentum about the centre of mass (the spin) and the libration angle."""
    model = loads_model(em_text())
    model.analysis.dt, model.analysis.frame = dt, frame  # inertial: API only
    rows = {key: [] for key in ("t", "E", "L", "libration", "spin", "lam")}

    def keep(sim, result):
        record, s = sim.record(sim.time, result), sim.state
        r, rdot = centre_offset(sim.mesh, s)
        _, spin, kinetic = sim.equations["inertia"].measure(s, -r, np.zeros(3), s.v - rdot)
        slots = sim.mesh.beams["beam"].slot_t
        rows["t"].append(sim.time)
        rows["E"].append(record["energy/kinetic"] + record["energy/strain"]
                         + record["energy/potential"])
        rows["L"].append(record["momentum/angular"])
        rows["libration"].append(kinetic + record["energy/strain"])
        rows["spin"].append(np.linalg.norm(spin))
        rows["lam"].append(orbit.libration_angle(s.Z + r, s.d[slots[-1]] - s.d[slots[0]]))

    Simulation(model, hooks=[keep]).run()
    return {key: np.array(value) for key, value in rows.items()}


@pytest.fixture(scope="module", params=["floating", "inertial"])
def orbiting(request):
    return request.param, libration_run(request.param)


# the largest changes over two orbits at dt = 100 s relative to the libration's scale
# (measured: energy 1.2e-5 floating, 1.1e-4 inertial; angular momentum 1.3e-5, 1.3e-4)
LIBRATION_SCALE_TOLERANCE = {"floating": 5e-5, "inertial": 5e-4}


def test_total_energy_is_conserved(orbiting):
    """T + V + V_g (theory (11.17)) is about −4.0e9 J, T 4.0e9 J, and the libration energy
    0.9 J: a scheme whose elastic force is not the midpoint one keeps T + V + V_g to 2e-10 of
    T but changes it by more than the libration energy, so the libration's scale is the measure.
    The change stays at the round-off of the sum, ε T ≈ 1e-6 of the libration energy per
    record (2.6e-15 of T floating, 2.4e-14 inertial, where the increments of positions ~7e6 m
    lose a digit more)."""
    frame, run = orbiting
    change = np.abs(run["E"] - run["E"][0]).max()
    assert run["libration"].max() > 0.5
    assert change <= LIBRATION_SCALE_TOLERANCE[frame] * run["libration"].max()


def test_angular_momentum_about_the_body_is_conserved(orbiting):
    """|L| ≈ 7.5e12 kg m²/s, the spin about the centre of mass 660: measured on the spin (ε|L| is
    2.5e-6 of it)."""
    frame, run = orbiting
    change = np.abs(run["L"] - run["L"][0]).max()
    assert run["spin"].max() > 500.0
    assert change <= LIBRATION_SCALE_TOLERANCE[frame] * run["spin"].max()


def test_libration_follows_the_rigid_rod_equation(orbiting):
    """λ(t) within 4.2° of ODE 5.4 over two orbits at dt = 100 s, the midpoint rule's O(h²)
    phase error: four times the 0.97° at 50 s (next test); measured 3.87° floating, 2.0° in the
    first orbit (generalized-α is off by 3° to 10° there); the energy-decaying scheme gives the
    same 3.87° to 1e-8°. With the amplitude 65.9° of the ODE to 0.1°. (This scheme leaves the
    unresolved axial modes, h ω ~ 2000, undamped, and their phase chaotic: moving B by 1e-9 m
    gave 1.58°, another machine's round-off 3.0°; energy-decaying stays at 3.87°.)"""
    _, run = orbiting
    t, lam = run["t"], run["lam"]
    assert t[-1] == pytest.approx(11660.0)
    error = np.degrees(np.abs(lam - libration_ode(t[-1]).sol(t)[0]))
    assert error.max() < 4.2
    assert np.degrees(np.abs(lam).max()) == pytest.approx(np.degrees(0.5 * np.arccos(-2 / 3)),
                                                          abs=0.1)


def test_libration_error_is_second_order():
    """Halving the step from 50 s to 25 s divides the largest error of λ(t) by 3.9 (0.97° to
    0.25°; 3.0° at 100 s): the energy-momentum scheme is second order with gravity."""
    errors = []
    for dt in (50.0, 25.0):
        run = libration_run(dt=dt)
        errors.append(np.abs(run["lam"] - libration_ode(run["t"][-1]).sol(run["t"])[0]).max())
    assert 3.5 < errors[0] / errors[1] < 4.5
