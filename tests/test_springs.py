"""Spring-dampers between two points ([[springs]], theory §16.9): the two-mass oscillator's
frequency and damping against their closed forms at second order in dt, the exact tangent
(static, Newmark, generalized-α, energy-momentum), the modal analysis' K and D, and the energy
of the energy-momentum scheme conserved (undamped) or dissipated by exactly c (Δℓ)²/h."""

import numpy as np
import pytest

from flexsat import loads_model

from helpers import dynamic, history, random_state, rel_err, section, series, system, term_tangents

M1, M2 = 2.0, 3.0  # the concentrated masses
ROD = 1e-4  # mass of each of the short stiff rods that carry them (rhoA 1e-3, length 0.1)
K_SPRING = 100.0
STIFF = section(EA=1e9, GA=1e9, EI=1e7, GJ=1e7, rhoA=1e-3, rhoJ=1e-6)


def two_masses(analysis, damping=0.0, rest_length=1.01, stiffness=K_SPRING, extra=""):
    """Two short stiff rods in free flight along e1, masses M1 at B and M2 at C, joined by the
    spring B–C (reference distance 1, compressed to start): the relative motion along e1 is
    a linear oscillator of the reduced mass μ of the two bodies."""
    return f"""
[model]
name = "two masses"
{STIFF}
[points]
A = [-0.1, 0.0, 0.0]
B = [0.0, 0.0, 0.0]
C = [1.0, 0.0, 0.0]
D = [1.1, 0.0, 0.0]

[[beams]]
name = "left"
from = "A"
to = "B"
section = "s"
elements = 1

[[beams]]
name = "right"
from = "C"
to = "D"
section = "s"
elements = 1

[[masses]]
at = "B"
mass = {M1}

[[masses]]
at = "C"
mass = {M2}

[[springs]]
between = ["B", "C"]
stiffness = {stiffness}
damping = {damping}
rest_length = {rest_length}
name = "link"
{extra}
[analysis]
{analysis}
"""


def reduced_mass():
    m1, m2 = M1 + ROD, M2 + ROD
    return m1 * m2 / (m1 + m2)



def oscillation(dt, periods=3.0, integrator="newmark", damping=0.0):
    """(h, x_n = ℓ_n − ℓ0) of a run of the two-mass oscillator."""
    omega = np.sqrt(K_SPRING / reduced_mass())
    t_end = periods * 2 * np.pi / omega
    model = loads_model(two_masses(dynamic(dt, round(t_end / dt) * dt, integrator), damping))
    _, records, _ = history(model)
    return dt, series(records, "springs/link/length") - 1.01


def discrete_eigenvalue(h, x):
    """s of the sampled x_n = Re(A z^n), z = exp(s h), from the recurrence x_{n+1} = a x_n +
    b x_{n−1} that every such sequence satisfies (least squares over the run)."""
    (a, b), *_ = np.linalg.lstsq(np.stack([x[1:-1], x[:-2]], 1), x[2:], rcond=None)
    z = np.roots([1.0, -a, -b])
    return np.log(z[np.argmax(z.imag)]) / h


@pytest.mark.parametrize("integrator", ["newmark", "energy-momentum"])
def test_two_mass_oscillator_frequency_is_the_closed_form_at_second_order(integrator):
    """ω = √(k (m1 + m2)/(m1 m2)) of the relative motion; the run's frequency (from its
    sampled lengths) approaches it as dt²."""
    omega = np.sqrt(K_SPRING / reduced_mass())
    errors = []
    for steps in (16, 32, 64):  # steps per period
        h, x = oscillation(2 * np.pi / omega / steps, integrator=integrator)
        s = discrete_eigenvalue(h, x)
        # undamped: the amplitude is kept (measured |Re s| ≤ 4e-9 ω: the fit's noise, the
        # rods' axial vibration of ~1e-12 m on the amplitude 1e-2)
        assert abs(s.real) < 2e-8 * omega
        errors.append(abs(s.imag / omega - 1.0))
    rates = np.log2(np.array(errors[:-1]) / errors[1:])
    assert np.all(np.abs(rates - 2.0) < 0.05), (errors, rates)
    assert errors[-1] < 1e-3


def test_damped_spring_logarithmic_decrement_is_the_closed_form():
    """c gives ζ = c/(2√(k μ)) of the relative motion: the decrement per period
    δ = 2πζ/√(1 − ζ²) of the run approaches it as dt²."""
    mu = reduced_mass()
    zeta = 0.05
    c = 2 * zeta * np.sqrt(K_SPRING * mu)
    omega = np.sqrt(K_SPRING / mu)
    expected = 2 * np.pi * zeta / np.sqrt(1 - zeta ** 2)
    errors = []
    for steps in (16, 32, 64):
        h, x = oscillation(2 * np.pi / omega / steps, damping=c)
        s = discrete_eigenvalue(h, x)
        errors.append(abs(-2 * np.pi * s.real / s.imag / expected - 1.0))
    rates = np.log2(np.array(errors[:-1]) / errors[1:])
    assert np.all(np.abs(rates - 2.0) < 0.1), (errors, rates)
    assert errors[-1] < 0.25 * (2 * np.pi / 64) ** 2  # measured 0.17 (ω h)²


def tangent_model(analysis):
    """The two masses with a third rod A–E and a second spring E–D, both springs damped and
    far from their rest lengths, at a random state."""
    extra = ('[[beams]]\nname = "arm"\nfrom = "A"\nto = "E"\nsection = "s"\nelements = 2\n\n'
             '[[springs]]\nbetween = ["E", "D"]\nstiffness = 7.0\ndamping = 0.3\n')
    if "static" in analysis:
        extra += '\n[[joints]]\ntype = "clamp"\nat = "A"\n'
    text = two_masses(analysis, damping=0.7, rest_length=0.4, stiffness=30.0, extra=extra)
    return text.replace("[points]", "[points]\nE = [0.3, 0.8, -0.4]")


@pytest.mark.parametrize("analysis", [
    'type = "static"',
    dynamic(0.1, 1.0, "newmark"), dynamic(0.1, 1.0, "generalized-alpha"),
    dynamic(0.1, 1.0, "energy-momentum"), dynamic(0.1, 1.0, "energy-decaying")])
def test_tangent_is_exact(analysis):
    """The springs' tangent against central differences of their residual at a random state:
    the geometric part, and in a step under way the damping through the scheme's closed form
    of the velocities (Newmark family) or the discrete gradient (energy-momentum schemes)."""
    sys = system(tangent_model(analysis))
    random_state(sys, np.random.default_rng(3))
    K, fd = term_tangents(sys, "springs")
    assert rel_err(K, fd) < 1e-8
    if sys.integrator is not None:  # no step under way: the elastic point law alone
        sys.integrator.h = None
        K, fd = term_tangents(sys, "springs")
        assert rel_err(K, fd) < 1e-8


def test_linearization_has_the_springs_k_in_K_and_c_in_D():
    """K and D of a modal analysis (and of `flexsat linearize`) about a prestressed state:
    with the springs, K gains the blocks ±[k e⊗e + k(1 − ℓ0/ℓ)(1 − e⊗e)] and D the blocks
    ±c e⊗e between the two points, and nothing else."""
    from flexsat.linearization import operator_equations, system_matrices

    k, c, rest = K_SPRING, 3.0, 0.6
    text = two_masses('type = "modal"', damping=c, rest_length=rest,
                      extra='[[joints]]\ntype = "clamp"\nat = "A"\n')
    with_springs, without = system(text), system(text[:text.index("[[springs]]")] +
                                                 text[text.index("[[joints]]"):])
    found = [system_matrices(p.equations, operator_equations(p.mesh, p.model), p.state, 0.0)
             for p in (with_springs, without)]
    K = (found[0].K - found[1].K).toarray()
    D = found[0].D.toarray()
    assert found[1].D.nnz == 0 or abs(found[1].D).max() == 0
    e = np.array([1.0, 0.0, 0.0])  # B → C
    block = k * np.outer(e, e) + k * (1 - rest / 1.0) * (np.eye(3) - np.outer(e, e))
    m = with_springs.mesh
    index = {dof: i for i, dof in enumerate(with_springs.free)}
    rows = [[index[d] for d in m.dofs_t(m.points[p])] for p in ("B", "C")]
    expected_K, expected_D = np.zeros_like(K), np.zeros_like(D)
    for a in range(2):
        for b in range(2):
            sign = 1.0 if a == b else -1.0
            expected_K[np.ix_(rows[a], rows[b])] = sign * block
            expected_D[np.ix_(rows[a], rows[b])] = sign * c * np.outer(e, e)
    assert np.abs(K - expected_K).max() < 1e-12 * np.abs(found[1].K).max()
    assert np.array_equal(D, expected_D)


def energy_run(damping, integrator="energy-momentum"):
    """Two flexible rods joined by a stretched spring, tumbling in free flight: records."""
    flexible = section(EA=1e4, GA=1e4, EI=20.0, GJ=20.0, rhoA=1.0, rhoJ=0.01)
    text = two_masses(dynamic(0.05, 4.0, integrator, 1e-12), damping=damping, rest_length=0.5,
                      stiffness=40.0, extra="[initial]\nangular_velocity = [0.3, 0.5, 2.0]\n")
    text = text.replace(STIFF, flexible).replace("elements = 1", "elements = 3").replace(
        "D = [1.1, 0.0, 0.0]", "D = [1.6, 0.4, 0.3]").replace(
        "A = [-0.1, 0.0, 0.0]", "A = [-0.6, 0.3, 0.0]")
    return history(loads_model(text))[1]


def total_energy(records):
    return series(records, "energy/kinetic") + series(records, "energy/strain")


@pytest.mark.parametrize("integrator", ["energy-momentum", "energy-decaying"])
def test_energy_momentum_scheme_conserves_the_springs_energy(integrator):
    """Undamped: kinetic + strain energy (the spring's ½k(ℓ − ℓ0)² included) conserved to the
    Newton tolerance by the discrete gradient (energy-momentum; energy-decaying dissipates only
    in the rods: the energy never grows), both momenta too."""
    records = energy_run(0.0, integrator)
    E = total_energy(records)
    spring = 0.5 * 40.0 * (series(records, "springs/link/length") - 0.5) ** 2
    assert spring.max() > 0.1 * E[0]  # the spring takes part
    if integrator == "energy-momentum":
        assert np.abs(E - E[0]).max() < 1e-9 * E[0]
    else:
        assert np.all(np.diff(E) < 1e-9 * E[0]) and E[-1] < E[0]
    L = series(records, "momentum/angular")
    assert np.abs(L - L[0]).max() < 1e-10 * np.linalg.norm(L[0])


def test_energy_momentum_scheme_dissipates_the_dashpots_work():
    """Damped: each step loses exactly c ((ℓ_{n+1} − ℓ_n)/h)² h (theory (16.27))."""
    c, h = 2.0, 0.05
    records = energy_run(c)
    E = total_energy(records)
    length = series(records, "springs/link/length")
    loss = c * np.diff(length) ** 2 / h
    assert loss.sum() > 0.05 * E[0]
    assert np.abs(-np.diff(E) - loss).max() < 1e-9 * E[0]


def test_force_and_length_in_the_results(tmp_path):
    """/springs/NAME/length is |x_C − x_B|, /springs/NAME/force the tension k(ℓ − ℓ0) + c ℓ̇
    with ℓ̇ = e·(v_C − v_B) of the recorded velocities."""
    from flexsat import Results, simulate

    c = 0.8
    simulate(loads_model(two_masses(dynamic(0.02, 0.4), damping=c)), tmp_path / "r.h5")
    with Results(tmp_path / "r.h5") as r:
        assert r.springs == ["link"]
        link = r.spring("link")
        xB, xC = r.point("B").position, r.point("C").position
        vB, vC = r.beam("left").velocity[:, -1], r.beam("right").velocity[:, 0]
        assert np.allclose(link.length, np.linalg.norm(xC - xB, axis=1), rtol=1e-14)
        e = (xC - xB) / link.length[:, None]
        tension = K_SPRING * (link.length - 1.01) + c * np.einsum("ni,ni->n", e, vC - vB)
        assert np.allclose(link.force, tension, rtol=1e-12, atol=1e-12)
        assert np.ptp(link.force) > 0.1
