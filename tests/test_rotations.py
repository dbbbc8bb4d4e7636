"""SO(3) utilities (theory §2)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from flexsat import rotations as rot

rng = np.random.default_rng(1)


def random_vectors(n, scale):
    v = rng.normal(size=(n, 3))
    return scale * v / np.linalg.norm(v, axis=1)[:, None] * rng.uniform(0, 1, (n, 1))


def test_hat_axial():
    a, b = rng.normal(size=3), rng.normal(size=3)
    assert np.allclose(rot.hat(a) @ b, np.cross(a, b), rtol=0, atol=1e-15)
    assert np.array_equal(rot.axial(rot.hat(a)), a)


@pytest.mark.parametrize("angle", [0.0, 1e-12, 1e-5, 0.05, 0.1, 1.0, 3.0, np.pi - 1e-9])
def test_log_inverts_exp(angle):
    for axis in random_vectors(20, 1.0):
        axis /= np.linalg.norm(axis)
        theta = angle * axis
        q = rot.quat_exp(theta)
        assert np.allclose(rot.quat_log(q), theta, rtol=1e-12, atol=1e-15)
        assert np.allclose(rot.expm(theta), rot.quat_to_matrix(q), rtol=0, atol=1e-15)


def test_exp_matches_scipy_and_quaternion_roundtrip():
    for theta in random_vectors(200, 3.1):
        R = Rotation.from_rotvec(theta)
        assert np.allclose(rot.expm(theta), R.as_matrix(), rtol=0, atol=2e-15)
        q = rot.matrix_to_quat(R.as_matrix())
        assert min(np.abs(q - R.as_quat()).max(), np.abs(q + R.as_quat()).max()) < 1e-15
        assert np.allclose(rot.quat_to_matrix(q), R.as_matrix(), rtol=0, atol=2e-15)


def test_shepperd_pivots_all_branches():
    # rotations by ~π about each axis force the diagonal pivots
    for axis in np.eye(3):
        M = rot.expm((np.pi - 1e-3) * axis)
        assert np.allclose(rot.quat_to_matrix(rot.matrix_to_quat(M)), M, atol=1e-15)


def test_quaternion_product_composes_matrices():
    p, q = rot.quat_exp(rng.normal(size=3)), rot.quat_exp(rng.normal(size=3))
    assert np.allclose(rot.quat_to_matrix(rot.quat_mul(p, q)),
                       rot.quat_to_matrix(p) @ rot.quat_to_matrix(q), atol=1e-15)


def test_tangent_inverse_and_determinant():
    for theta in random_vectors(100, 6.0):
        t = np.linalg.norm(theta)
        T = rot.tangent(theta)
        assert np.allclose(T @ rot.tangent_inv(theta), np.eye(3), atol=1e-12)
        assert np.isclose(np.linalg.det(T), 2 * (1 - np.cos(t)) / t**2, rtol=1e-12)
        assert np.allclose(T @ theta, theta, rtol=1e-13)


def _diff_exp(theta, dtheta, eps=1e-6):
    return (rot.expm(theta + eps * dtheta) - rot.expm(theta - eps * dtheta)) / (2 * eps)


def test_tangent_is_the_differential_of_exp():
    """The spatial and material differentials of exp, theory (2.7), by central differences."""
    for theta in random_vectors(30, 3.0):
        E = rot.expm(theta)
        for k in range(3):
            dtheta = np.eye(3)[k]
            D = _diff_exp(theta, dtheta)
            spatial = rot.axial(D @ E.T)
            material = rot.axial(E.T @ D)
            assert np.allclose(spatial, rot.tangent(theta) @ dtheta, atol=1e-9)
            assert np.allclose(material, rot.tangent(theta).T @ dtheta, atol=1e-9)


def _closed_forms(theta):
    """T and T⁻¹ from their closed forms (theory (2.6), (2.9)), evaluated here independently."""
    t = np.linalg.norm(theta)
    h = rot.hat(theta)
    b, c = (1 - np.cos(t)) / t**2, (t - np.sin(t)) / t**3
    d = (1 - 0.5 * t / np.tan(0.5 * t)) / t**2
    return np.eye(3) + b * h + c * h @ h, np.eye(3) - 0.5 * h + d * h @ h


def test_series_branches_meet_the_closed_forms():
    """Just below the switch at |θ| = 0.1 the series branch equals the closed form."""
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    for t in (0.1 - 1e-12, 0.0999, 0.09):
        T, Tinv = _closed_forms(t * axis)
        assert np.abs(rot.tangent(t * axis) - T).max() < 1e-13
        assert np.abs(rot.tangent_inv(t * axis) - Tinv).max() < 1e-13
    t = 1e-4 - 1e-15  # the exponential's series branch
    E = np.eye(3) + np.sin(t) / t * rot.hat(t * axis) + (1 - np.cos(t)) / t**2 * \
        rot.hat(t * axis) @ rot.hat(t * axis)
    assert np.abs(rot.expm(t * axis) - E).max() < 1e-15


def test_orthogonality_survives_many_updates():
    q = np.array([0.0, 0.0, 0.0, 1.0])
    for dtheta in random_vectors(1_000_000, 0.5):  # 10⁶ updates (theory (2.15))
        q = rot.rotate_quat(dtheta, q)
    L = rot.quat_to_matrix(q)
    assert np.abs(L.T @ L - np.eye(3)).max() < 1e-14
