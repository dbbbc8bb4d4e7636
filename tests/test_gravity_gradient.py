"""The gravity gradient on a long flexible boom (examples/boom-libration.toml, on a coarse
mesh): the tidal axial force of a boom at rest in the orbiting frame, and the pitch libration
frequency (docs/theory.md (18.1))."""

import numpy as np
import pytest
from scipy.special import ellipk

from flexsat import Simulation
from flexsat.post import orbit

from helpers import example

LENGTH = 1000.0


def boom(elements, axis=None, **analysis):
    """The example's boom on `elements` elements, optionally laid along `axis` through its
    centre of mass; its orbital rate n."""
    model = example("boom-libration", **analysis)
    model.beams[0].elements = elements
    if axis is not None:
        e = np.asarray(axis, float)
        model.points = {"A": -0.5 * LENGTH * e, "B": 0.5 * LENGTH * e}
    n = np.sqrt(model.orbit["mu"] / np.linalg.norm(model.orbit["position"]) ** 3)
    return model, n


@pytest.mark.parametrize("axis, k", [([1.0, 0.0, 0.0], 3.0),    # local vertical: tension
                                     ([0.0, 1.0, 0.0], 0.0),    # along track: none
                                     ([0.0, 0.0, 1.0], -1.0)])  # orbit normal: compression
def test_tidal_axial_force_of_a_boom_at_rest_in_the_orbiting_frame(axis, k):
    """A boom turning with the local vertical (angular velocity n about the orbit normal) feels
    per unit mass the tidal acceleration n² (2x, −y, −z) (in the local vertical, along-track and
    normal axes) less the centripetal n² (−x, −y, 0): k n² s along its axis, k = 3, 0, −1.
    With N(±L/2) = 0 the axial force is N(s) = (k/2) n² ρA ((L/2)² − s²). The boom starts
    unstrained; its axial vibration (h ω ≈ 500) is damped by generalized-α (ρ∞ = 0.5) within
    50 steps. Linear elements with consistent loads give the element mean of N exactly; the
    difference, 1.4e-4 of the peak, is the next multipole of taylor2 (order L/R)."""
    elements = 40
    model, n = boom(elements, axis, t_end=1000.0, rho_inf=0.5, output_every=1000)
    sim = Simulation(model).run()
    section = model.sections["tube"]
    N = section.EA * sim.equations["elastic"].strain[:, 2]
    s = np.linspace(-0.5 * LENGTH, 0.5 * LENGTH, elements + 1)
    a, b = s[:-1], s[1:]
    mean = 0.5 * k * n**2 * section.rhoA * (LENGTH**2 / 4 - (a * a + a * b + b * b) / 3)
    peak = 1.5 * n**2 * section.rhoA * LENGTH**2 / 4  # of the radial boom, 0.43 N
    assert np.abs(N - mean).max() < 1e-3 * peak


@pytest.fixture(scope="module")
def librating():
    """The example's boom on 20 elements through its orbit: at every step the time, λ, the
    chord's turn rate φ̇ about e3, the local n² = μ/|Z|³ and the elements' axial forces."""
    model, n = boom(20)
    rows = {"t": [], "lam": [], "turn": [], "n2": [], "N": []}
    EA = model.sections["tube"].EA

    def keep(sim, result):
        s, slots = sim.state, sim.mesh.beams["boom"].slot_t
        chord, rate = s.d[slots[-1]] - s.d[slots[0]], s.v[slots[-1]] - s.v[slots[0]]
        rows["t"].append(sim.time)
        rows["lam"].append(orbit.libration_angle(s.Z, chord))
        rows["turn"].append(np.cross(chord, rate)[2] / (chord @ chord))
        rows["n2"].append(model.orbit["mu"] / np.linalg.norm(s.Z) ** 3)
        rows["N"].append(EA * sim.equations["elastic"].strain[:, 2])

    Simulation(model, hooks=[keep]).run()
    return model, n, {key: np.array(value) for key, value in rows.items()}


def test_pitch_libration_frequency_is_root_three_times_the_orbital_rate(librating):
    """Released 10° off the local vertical at rest in the orbiting frame, the boom librates in
    pitch by (18.1): θ = 2λ is a pendulum, θ̈ = −3 n² sin θ, of small-amplitude frequency √3 n,
    and at the amplitude θ0 = 20° of frequency √3 n π / (2 K(sin² 10°)), 0.76 % lower (K the
    complete elliptic integral of the first kind, parameter m = k²). Its zero crossings over
    one orbit give that frequency to 4e-4 (generalized-α's period error at n h = 0.022); the
    small-amplitude value alone is off by 0.8 %."""
    _, n, run = librating
    lam, times = run["lam"], run["t"]
    assert times[-1] == pytest.approx(2 * np.pi / n, rel=1e-12)  # one orbit
    assert np.degrees(lam[0]) == pytest.approx(10.0, abs=1e-9)
    assert np.degrees(lam.min()) == pytest.approx(-10.0, abs=0.01)  # the swing to the other side
    z = np.flatnonzero(np.sign(lam[1:]) != np.sign(lam[:-1]))
    crossings = times[z] - lam[z] * (times[z + 1] - times[z]) / (lam[z + 1] - lam[z])
    assert len(crossings) == 3  # 1.73 libration periods in an orbit
    omega = np.pi / np.diff(crossings).mean()
    expected = np.sqrt(3.0) * n * np.pi / (2.0 * ellipk(np.sin(np.radians(10.0)) ** 2))
    assert omega == pytest.approx(expected, rel=1e-3)
    assert abs(omega / (np.sqrt(3.0) * n) - 1.0) > 5e-3  # the amplitude is seen


def test_librating_boom_carries_the_tension_of_its_turn_rate(librating):
    """A rigid rod at the angle λ from the local vertical, turning at φ̇ about the orbit
    normal, feels along its axis the tidal n² (3 cos²λ − 1) s and the centripetal −φ̇² s per
    unit mass; the rigid libration's angular acceleration acts across it. So its axial force is
    N(s) = (k/2) n² ρA ((L/2)² − s²) with k = 3 cos²λ − 1 + φ̇²/n²: it swings from 0.36 to
    0.53 N at the middle as λ̇ = φ̇ − n swings through ±0.3 n. After the release (unstrained:
    its axial vibration is damped by generalized-α, ρ∞ = 0.8, to 1e-4 of the peak by 1500 s),
    to 1e-3 of the peak."""
    model, _, run = librating
    rhoA = model.sections["tube"].rhoA
    s = np.linspace(-0.5 * LENGTH, 0.5 * LENGTH, 21)
    a, b = s[:-1], s[1:]
    profile = LENGTH**2 / 4 - (a * a + a * b + b * b) / 3  # element means of (L/2)² − s²
    k = 3 * np.cos(run["lam"]) ** 2 - 1 + run["turn"] ** 2 / run["n2"]
    N = 0.5 * (k * run["n2"] * rhoA)[:, None] * profile
    later = run["t"] >= 1500.0
    peak = np.abs(N[later]).max()
    assert np.ptp(N[later][:, 10]) > 0.3 * peak  # the tension does swing
    assert np.abs(run["N"][later] - N[later]).max() < 1e-3 * peak
