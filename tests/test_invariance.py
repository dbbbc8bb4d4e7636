"""Objectivity of the strains and equivariance of the algorithm (theory (3.5), §5.5)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from flexsat import Simulation, loads_model
from flexsat.rotations import quat_to_matrix

from helpers import randomize, section, system

Q = Rotation.from_rotvec([0.7, -1.9, 1.2]).as_matrix()
C = np.array([3.0, -40.0, 12.5])


def bend(Q=np.eye(3), c=np.zeros(3)):
    """The 45° bend with a follower distributed load, every vector rotated by Q and shifted
    by c (an explicit t1, since the default t1 rule refers to global e3)."""

    def v(x, shift=True):
        y = Q @ np.asarray(x, float) + (c if shift else 0.0)
        return "[" + ", ".join(repr(float(a)) for a in y) + "]"

    return section("sq", EA=1e7, GA=4.1666666666666667e6, EI=8.333333333333333e5,
                   GJ=8.333333333333333e5) + f"""
[model]
name = "bend"
[points]
root = {v([0.0, 0.0, 0.0])}
tip = {v([29.289321881345245, 70.71067811865476, 0.0])}
[[beams]]
name = "bend"
from = "root"
to = "tip"
section = "sq"
elements = 8
arc_center = {v([100.0, 0.0, 0.0])}
t1 = {v([0.0, 0.0, 1.0], shift=False)}
[[joints]]
type = "clamp"
at = "root"
[[loads]]
at = "tip"
force = {v([0.0, 0.0, 600.0], shift=False)}
[[loads]]
beam = "bend"
distributed_force = [0.0, 1.0, 0.0]
frame = "follower"
[analysis]
type = "static"
steps = 12
tolerance = 1e-12
"""


def solve(text):
    return Simulation(loads_model(text)).run()


def test_superposed_rigid_motion_leaves_strains_and_resultants_unchanged():
    """(φ0, Λ) → (c + Qφ0, QΛ) through the Newton update: Γ, K and N, M unchanged."""
    probe = system(bend())
    randomize(probe, np.random.default_rng(2), translation=2.0, rotation=0.4)
    elastic = probe.equations["elastic"]
    probe.assemble(1.0)
    strain, stress = elastic.strain.copy(), elastic.stress.copy()
    m, d = probe.mesh, probe.state.d
    delta = np.zeros(m.n_dofs)
    delta[:3 * m.n_trans] = (d @ Q.T + C - d).ravel()
    delta[3 * m.n_trans:] = np.tile(Rotation.from_matrix(Q).as_rotvec(), m.n_rot)
    probe.update(delta)
    probe.assemble(1.0)
    assert np.abs(stress).max() > 1e3  # a strongly deformed state
    assert np.allclose(elastic.strain, strain, rtol=0, atol=1e-13)
    assert np.allclose(elastic.stress, stress, rtol=0, atol=1e-13 * np.abs(stress).max())


def test_rotating_the_problem_rotates_the_solution():
    """Rotating all data by Q (and shifting by c) rotates the solution, to round-off."""
    a, b = solve(bend()), solve(bend(Q, C))
    scale = 100.0
    assert np.allclose(b.state.d, a.state.d @ Q.T + C, rtol=0, atol=1e-11 * scale)
    Ra = quat_to_matrix(a.node_quaternions("bend")[-1])
    Rb = quat_to_matrix(b.node_quaternions("bend")[-1])
    assert np.allclose(Rb, Q @ Ra, rtol=0, atol=1e-10)
    stress_a, stress_b = a.equations["elastic"].stress, b.equations["elastic"].stress
    assert np.allclose(stress_b, stress_a, rtol=0, atol=1e-11 * np.abs(stress_a).max())
    # and the deformation is large: a real test of the finite-rotation update
    assert np.linalg.norm(a.state.d[-1] - a.mesh.X[-1]) > 30.0


def loop_curvature(increments):
    """Drive the tip rotation of a one-element cantilever (L_e = 1) through `increments`, then
    close the loop exactly; return the stiffness point's curvature K − K0 (theory §17.1)."""
    from flexsat.rotations import quat_conj, quat_log

    from helpers import cantilever

    s = system(cantilever(length=1.0, elements=1, tip="force = [0.0, 0.0, 0.0]"))
    m = s.mesh
    dofs = m.dofs_r(m.beams["beam"].slot_r[-1])

    def turn(theta):
        delta = np.zeros(m.n_dofs)
        delta[dofs] = theta
        s.update(delta)

    for theta in increments:
        turn(np.asarray(theta, float))
    turn(quat_log(quat_conj(s.state.qR[m.beams["beam"].slot_r[-1]])))  # back to the identity
    return s.state.KP[0] - m.kappa0[0]


def test_r1_update_is_path_dependent():
    """The seed's incremental (R1) update: a closed loop of rotations at a node that does not
    retrace itself leaves a curvature |K| ≈ 2.1e-2 (theory §17.1, an independent computation);
    retracing the same increments backwards returns exactly. This documents §9.1."""
    loop = [[0.5, 0, 0], [0, 0.5, 0], [-0.5, 0, 0], [0, -0.5, 0]]
    assert np.linalg.norm(loop_curvature(loop)) == pytest.approx(2.1e-2, rel=0.02)
    back = [[0.5, 0, 0], [0, 0.5, 0], [0, -0.5, 0], [-0.5, 0, 0]]
    assert np.linalg.norm(loop_curvature(back)) < 1e-14
