"""Springs and masses at a rigid body ([[springs]] and [[masses]] naming a body, or a point of
a body that no beam end occupies; theory §13.5, §16.9): the oscillator frequencies of the
closed forms (a spring at the centre, √(k/m); at an offset, the coupled translation and
rocking), the exact tangent, the energy of the energy-momentum scheme and the trapezoidal
rule's discrete frequency in a dynamic run."""

import numpy as np
import pytest

from flexsat import loads_model, simulate

from helpers import fd_tangent, history, random_state, rel_err, section, series, system, \
    tangent, term_tangents

M, J33, K, A = 10.0, 3.0, 100.0, 0.5  # the body's mass and I₃₃, the spring, the offset of P
STIFF = section(EA=1e9, GA=1e9, EI=1e7, GJ=1e7, rhoA=1e-3, rhoJ=1e-6)


def body_on_spring(end, analysis, extra="", rest_length=None):
    """A free body (centre at the origin) with its point P = (0, A, 0), which no beam end
    occupies, on the spring from the ground point H = (−1, A, 0) (the clamped stub G–H) to
    `end`: P (along e1, at the offset A from the centre) or the body itself (its centre)."""
    rest = "" if rest_length is None else f"rest_length = {rest_length}\n"
    return f"""
[model]
name = "body on a spring"
{STIFF}
[points]
G = [-2.0, {A}, 0.0]
H = [-1.0, {A}, 0.0]
P = [0.0, {A}, 0.0]

[[beams]]
name = "ground"
from = "G"
to = "H"
section = "s"
elements = 1

[[joints]]
type = "clamp"
at = "G"

[[joints]]
type = "clamp"
at = "H"

[[bodies]]
name = "hub"
center = [0.0, 0.0, 0.0]
mass = {M}
inertia = [[1.0, 0.2, 0.0], [0.2, 2.0, 0.0], [0.0, 0.0, {J33}]]
attach = ["P"]

[[springs]]
name = "link"
between = ["H", "{end}"]
stiffness = {K}
{rest}{extra}
[analysis]
{analysis}
"""


MASS = '\n[[masses]]\nat = "{at}"\nmass = 2.0\ninertia = [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.5]]\n'


def offset_omega(m, j, m_p=0.0):
    """The non-zero frequency of the body (m, I₃₃ = j) with a point mass m_p at P on the
    spring along e1 at P: x_P = x − A θ₃, T = ½(m ẋ² + j θ̇²) + ½ m_p (ẋ − A θ̇)², V = ½k x_P²."""
    mass = np.array([[m + m_p, -m_p * A], [-m_p * A, j + m_p * A ** 2]])
    stiffness = K * np.array([[1.0, -A], [-A, A ** 2]])
    return np.sqrt(np.linalg.eigvals(np.linalg.solve(mass, stiffness)).real.max())


@pytest.mark.parametrize("end, extra, omega", [
    ("hub", "", np.sqrt(K / M)),
    ("P", "", np.sqrt(K * (1 / M + A ** 2 / J33))),
    ("hub", MASS.format(at="hub"), np.sqrt(K / (M + 2.0))),
    ("P", MASS.format(at="hub"), np.sqrt(K * (1 / (M + 2.0) + A ** 2 / (J33 + 0.5)))),
    ("P", MASS.format(at="P").replace("inertia", "# inertia"), offset_omega(M, J33, 2.0))])
def test_modal_frequency_is_the_closed_form(end, extra, omega):
    """Five rigid modes and one frequency: at the centre √(k/m) (the line of the spring through
    the centre: no moment); at P the translation and rocking about e3, ω² = k (1/m + A²/I₃₃);
    a [[masses]] at the body adds its mass and inertia at the centre; one at P moves with P.
    Measured: equal to 0 .. 1.1e-16."""
    modes = simulate(loads_model(body_on_spring(end, 'type = "modal"\nmodes = 6', extra))).modes
    assert modes.rigid_body_modes == 5
    assert abs(modes.omega[5] / omega - 1) < 1e-10, (modes.omega, omega)


def tangent_model(analysis):
    """Both kinds of ends at once, damped and far from rest: a spring H–hub (the body's centre)
    and a spring from a point Q of a free rod to P2, a second point of the body that no beam
    end occupies."""
    extra = ('\n[[springs]]\nbetween = ["Q", "P2"]\nstiffness = 7.0\ndamping = 0.3\n'
             '[[beams]]\nname = "rod"\nfrom = "Q"\nto = "R"\nsection = "s"\nelements = 2\n')
    text = body_on_spring("hub", analysis, extra, rest_length=0.4)
    text = text.replace("stiffness = 100.0", "stiffness = 30.0\ndamping = 0.7")
    text = text.replace('attach = ["P"]', 'attach = ["P", "P2"]').replace(
        "[points]", "[points]\nP2 = [0.3, -0.4, 0.6]\nQ = [1.0, 1.0, 0.5]\nR = [1.5, 1.2, 0.4]")
    return text


@pytest.mark.parametrize("analysis", [
    'type = "static"', 'type = "dynamic"\nt_end = 1.0\ndt = 0.1\nintegrator = "newmark"',
    'type = "dynamic"\nt_end = 1.0\ndt = 0.1\nintegrator = "energy-momentum"'])
def test_tangent_is_exact(analysis):
    """The springs' tangent at a body's centre and at a body's point against central
    differences of their residual at a random state, and the whole model's (the attachment of
    the point that no beam end occupies included). Measured: 5.0e-11 .. 7.2e-11 (springs),
    1.4e-10 .. 3.5e-10 (the whole model)."""
    sys = system(tangent_model(analysis))
    random_state(sys, np.random.default_rng(4))
    Ks, fd = term_tangents(sys, "springs")
    assert rel_err(Ks, fd) < 1e-8
    full = tangent(sys, 1.0)
    assert rel_err(full, fd_tangent(sys, 1.0)) < 1e-8


def test_trapezoidal_rule_has_its_discrete_frequency():
    """Newmark (β = ¼, γ = ½) on the body rocking on the spring at P, from rest with the spring
    compressed by 1e-3: the length's frequency is the trapezoidal rule's 2 arctan(ω h/2)/h of
    the closed form ω (its only error the motion's nonlinearity); measured relative gap 2.9e-7
    at 16 steps a period (1.26e-2 from ω itself), |Re s| = 2.1e-9 ω."""
    omega = np.sqrt(K * (1 / M + A ** 2 / J33))
    h = 2 * np.pi / omega / 16
    analysis = f'type = "dynamic"\nt_end = {48 * h}\ndt = {h}\ntolerance = 1e-12'
    _, records, _ = history(loads_model(body_on_spring("P", analysis, rest_length=1.001)))
    x = series(records, "springs/link/length") - 1.001
    (a, b), *_ = np.linalg.lstsq(np.stack([x[1:-1], x[:-2]], 1), x[2:], rcond=None)
    z = np.roots([1.0, -a, -b])
    s = np.log(z[np.argmax(z.imag)]) / h
    assert abs(s.real) < 1e-6 * omega
    assert abs(s.imag / (2 * np.arctan(omega * h / 2) / h) - 1) < 1e-6


def test_energy_momentum_conserves_the_energy_of_a_body_swinging_on_a_spring():
    """The body pulled far from rest by the spring at P (rest length 0.4 of 1), swinging and
    turning (the length's range 0.80): kinetic + strain energy (the spring's included) kept to
    the Newton tolerance by the discrete gradient, the attachment's forces doing no work.
    Measured 1.9e-13 of the energy."""
    analysis = ('type = "dynamic"\nt_end = 3.0\ndt = 0.05\nintegrator = "energy-momentum"\n'
                'tolerance = 1e-12')
    _, records, _ = history(loads_model(body_on_spring("P", analysis, rest_length=0.4)))
    E = series(records, "energy/kinetic") + series(records, "energy/strain")
    length = series(records, "springs/link/length")
    assert np.ptp(length) > 0.5  # a large motion
    assert np.abs(E - E[0]).max() < 1e-9 * E[0]


def test_a_bodys_point_without_beam_moves_with_the_body(tmp_path):
    """The spring's point P, which no beam end occupies, in the results: /points/P/position is
    x_C + R_C r₀ of the body at every step, a sensor at P reads the body's rotation, and a
    load at P along e3 turns the body about e1 by its moment (the spring's, about e3).
    Measured: 1.1e-16 m and 1.4e-17 off."""
    from flexsat import Results

    analysis = 'type = "dynamic"\nt_end = 1.0\ndt = 0.05\ntolerance = 1e-12'
    extra = ('[[sensors]]\nname = "turn"\nat = "P"\nquantity = "rotation"\n'
             '[[loads]]\nat = "P"\nforce = [0.0, 0.0, 0.5]\n')
    simulate(loads_model(body_on_spring("P", analysis, extra, rest_length=0.9)),
             tmp_path / "r.h5")
    with Results(tmp_path / "r.h5") as r:
        hub, P = r.body("hub"), r.point("P").position
        R = hub.rotation.as_matrix()
        offset = np.array([0.0, A, 0.0])
        assert np.abs(P - hub.position - R @ offset).max() < 1e-10
        assert np.abs(r.file["sensors/turn"][()] - hub.quaternion).max() < 1e-12
        assert np.ptp(hub.quaternion[:, 0]) > 1e-3 and np.ptp(hub.quaternion[:, 2]) > 1e-3


def test_a_wheel_at_a_bodys_point_turns_the_body_as_one_in_the_body():
    """A reaction wheel at P (no beam end there) spun up by its motor on the body on the spring:
    the body turns as with the same wheel in the body itself (the point's rotation is the
    body's); measured: the two runs' body quaternions equal to 2.8e-17, their components
    ranging over 0.04."""
    analysis = 'type = "dynamic"\nt_end = 1.0\ndt = 0.05\ntolerance = 1e-12'
    wheel = ('[[wheels]]\nat = "{at}"\naxis = [0.3, 0.2, 1.0]\ninertia = 0.05\n'
             'torque = "spin"\n[histories.spin]\nt = [0.0, 1.0]\nvalue = [0.0, 2.0]\n')
    runs = [series(history(loads_model(body_on_spring("P", analysis, wheel.format(at=at))))[1],
                   "bodies/hub/rotation") for at in ("P", "hub")]
    assert np.ptp(runs[0][:, 2]) > 1e-2
    assert np.abs(runs[0] - runs[1]).max() < 1e-12


def test_linear_model_of_a_body_on_a_spring_at_its_point():
    """`flexsat linearize` with the input a force and the sensor at P (no beam end there): the
    state-space model lives on the attachment's admissible motions (G basis 1.2e-16 of G) and
    its one oscillation is the closed form's ω² = k (1/m + A²/I₃₃), to 4.4e-16."""
    from flexsat.statespace import linear_model

    extra = ('[[loads]]\nat = "P"\nforce = [1.0, 0.0, 0.0]\ninput = "push"\n'
             '[[sensors]]\nname = "attitude"\nat = "P"\nquantity = "rotation"\n')
    linear = linear_model(loads_model(body_on_spring("P", 'type = "modal"\nmodes = 6', extra)))
    assert np.abs(linear.G @ linear.basis).max() < 1e-14 * np.abs(linear.G).max()
    ev = np.linalg.eigvals(linear.A)
    found = ev.imag[ev.imag > 1e-6]
    assert found.size == 1
    assert abs(found[0] / np.sqrt(K * (1 / M + A ** 2 / J33)) - 1) < 1e-10
