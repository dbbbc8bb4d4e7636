"""Rigid-motion predictor-corrector for free-flying structures (theory §14.2, (14.3)–(14.5)).

The step starts from the state at t_n moved rigidly: every rotation turned by the mean
increment of the rotation slots extrapolated from the last two steps (hw̄ + h²(½−β)ᾱ at the
start), the centre of mass moved by its Newmark displacement; that rigid motion is then refined
by Newton on the six rigid modes (residual and tangent projected on them). Positions are turned
exactly about the centre of mass, so a finite rotation per step costs no strain; Newton then
corrects only the deformation. (The additive update of a finite rotation stretches a stiff
structure by O(θ²), and the ensuing corrections feed the nearly massless spin about a beam's
axis: Newton diverges for the seed's satellite at h = 50–100 s without this.)
"""

import numpy as np
from numba import njit

from ..rotations import expm, quat_conj, quat_log, quat_mul, quats_to_matrices


def rigid_predictor(equations, state, integrator, t, iterations=3):
    m, s = equations.mesh, state
    h, b = integrator.h, integrator.beta
    mass = m.lumped_mass()
    if s.rotation_count == 2:
        theta = 2 * s.rotation_history[1] - s.rotation_history[0]
    else:
        R = quats_to_matrices(s.qR_n)
        w = np.einsum("rij,rj->ri", R, s.WR).mean(axis=0)
        alpha = np.einsum("rij,rj->ri", R, s.aR).mean(axis=0)
        theta = h * w + h * h * (0.5 - b) * alpha
    shift = mass @ (h * s.v + h * h * (0.5 - b) * s.a) / mass.sum()
    move_rigidly(equations, state, shift, theta)
    free = equations.free
    modes = np.zeros((m.n_dofs, 6))  # rigid modes: (Δc, θ̄) ↦ (Δc + θ̄ × x, θ̄)
    nt3 = 3 * m.n_trans
    modes[:nt3, :3] = np.tile(np.eye(3), (m.n_trans, 1))
    modes[nt3:m.lambda_offset, 3:] = np.tile(np.eye(3), (m.n_rot, 1))
    for _ in range(iterations):
        r, values, _ = equations.assemble(state, t)
        x = s.d - mass @ s.d / mass.sum()
        spin = modes[:nt3, 3:].reshape(-1, 3, 3)  # θ̄ × x = −hat(x) θ̄
        spin[:, 0, 1], spin[:, 0, 2], spin[:, 1, 2] = x[:, 2], -x[:, 1], x[:, 0]
        spin[:, 1, 0], spin[:, 2, 0], spin[:, 2, 1] = -x[:, 2], x[:, 1], -x[:, 0]
        on_free = modes[free]
        K = equations.assembler.work_matrix(values)
        y = np.linalg.solve(on_free.T @ (K @ on_free), -on_free.T @ r[free])
        move_rigidly(equations, state, y[:3], y[3:])


def move_rigidly(equations, state, shift, theta):
    """Translate by `shift` and turn by exp[θ^] about the centre of mass: every rotation by the
    uniform increment θ (K_P unchanged), every position exactly."""
    m = equations.mesh
    mass = m.lumped_mass()
    centre = mass @ state.d / mass.sum()
    delta = np.zeros(m.n_dofs)
    delta[3 * m.n_trans:m.lambda_offset] = np.tile(theta, m.n_rot)
    equations.update(state, delta)
    state.d[...] = centre + shift + (state.d - centre) @ expm(theta).T


def record_rotation(state, q_before):
    """Store the mean spatial rotation increment of the slots over the step just taken."""
    inc = rotation_increments(state.qR, q_before)
    if state.rotation_count == 2:
        state.rotation_history[0] = state.rotation_history[1]
    state.rotation_history[min(state.rotation_count, 1)] = inc.mean(axis=0)
    state.rotation_count = min(state.rotation_count + 1, 2)


@njit(cache=True)
def rotation_increments(q, q_before):
    """Spatial rotation vectors log(q ∘ q_before⁻¹) of each slot, (n, 3)."""
    out = np.empty((q.shape[0], 3))
    for k in range(q.shape[0]):
        out[k] = quat_log(quat_mul(q[k], quat_conj(q_before[k])))
    return out
