"""Time integration: the generalized Newmark algorithm on R³ × SO(3) (THEORY §4.4, Box 2).

Translations follow classical Newmark at the nodes. Rotations follow the material form of Box 2
at every inertia point: Λ_{n+1} = Λ_n exp[Θ], with A, W recovered from the closed forms in each
Newton iteration (never accumulated). The inertia force Λ(JA + W × JW) and its consistent
tangent [A.2b] enter the Newton system; rotation slots carry the same kinematics for output.
"""

import numpy as np
from numba import njit

from .rotations import cross, hat, quat_conj, quat_log, quat_mul, quat_to_matrix, tangent_inv


@njit(cache=True)
def material_newmark(qn, q, Wn, An, h, beta, gamma, W, A):
    """Box 2 closed forms: Θ = log(Λ_n^T Λ), A = (Θ − hW_n − h²(½−β)A_n)/(βh²),
    W = W_n + h[(1−γ)A_n + γA], for each point. Returns the largest |Θ|."""
    largest = 0.0
    for p in range(q.shape[0]):
        theta = quat_log(quat_mul(quat_conj(qn[p]), q[p]))
        largest = max(largest, np.sqrt(theta @ theta))
        A[p] = (theta - h * Wn[p] - h * h * (0.5 - beta) * An[p]) / (beta * h * h)
        W[p] = Wn[p] + h * ((1.0 - gamma) * An[p] + gamma * A[p])
    return largest


@njit(cache=True)
def rotational_inertia(qn, q, W, A, J, weight, N, h, beta, gamma, res, tan):
    """Inertia moment w Λ(JA + W × JW) at each point, shared out by N_I (res (n, 2, 3)), and
    its tangent w N_I N_J 𝓜_rot of eq. A.2b (tan (n, 2, 2, 3, 3))."""
    for p in range(q.shape[0]):
        Lam_n = quat_to_matrix(qn[p])
        Lam = quat_to_matrix(q[p])
        theta = quat_log(quat_mul(quat_conj(qn[p]), q[p]))
        JW = J[p] @ W[p]
        f = Lam @ (J[p] @ A[p] + cross(W[p], JW))
        Minc = Lam @ (J[p] + gamma * h * (hat(W[p]) @ J[p] - hat(JW))) @ Lam_n.T
        Mrot = -hat(f) + (Minc @ tangent_inv(Lam_n @ theta)) / (beta * h * h)  # A.2b
        for i in range(2):
            res[p, i] = weight[p] * N[p, i] * f
            for j in range(2):
                tan[p, i, j] = weight[p] * N[p, i] * N[p, j] * Mrot


class Newmark:
    """State at t_n and the inertia terms of the step t_n → t_{n+1} = t_n + h."""

    def __init__(self, system, beta, gamma):
        self.beta, self.gamma = beta, gamma
        m = system.mesh
        ip = m.inertia
        self.h = None
        self.frame_acceleration = np.zeros(3)  # Z̈_{n+1} of the floating frame
        # state at t_n: nodes (d, v, a), inertia points (Λ, W, A), rotation slots (R, W, A)
        self.d = system.d.copy()
        self.v = np.zeros_like(self.d)
        self.a = np.zeros_like(self.d)
        self.qI = system.qI.copy()
        self.WI = np.zeros((len(ip), 3))
        self.AI = np.zeros((len(ip), 3))
        self.qR = system.qR.copy()
        self.WR = np.zeros((m.n_rot, 3))
        self.AR = np.zeros((m.n_rot, 3))
        # trial values of the step (updated with every configuration)
        self.W, self.A = self.WI.copy(), self.AI.copy()
        self.res_rot = np.zeros((len(ip), 2, 3))
        self.tan_rot = np.zeros((len(ip), 2, 2, 3, 3))
        # translational consistent mass, pattern (n, 2, 2) × 1₃, constant
        self.mass_blocks = (ip.weight * ip.rhoA)[:, None, None] * ip.N[:, :, None] * \
            ip.N[:, None, :]
        self.largest_rotation = 0.0

    # -- the inertia pattern of the Newton tangent
    @staticmethod
    def pattern(mesh):
        ip = mesh.inertia
        ut, th = mesh.dofs_t(ip.slot_t), mesh.dofs_r(ip.slot_r)  # (n, 2, 3)
        shape = (len(ip), 2, 2, 3, 3)
        rows = [np.broadcast_to(ut[:, :, None, :, None], shape),
                np.broadcast_to(th[:, :, None, :, None], shape)]
        cols = [np.broadcast_to(ut[:, None, :, None, :], shape),
                np.broadcast_to(th[:, None, :, None, :], shape)]
        return rows, cols

    def kinematics(self, system, h):
        """Newmark closed forms for the current trial configuration: nodal a, v."""
        b, g = self.beta, self.gamma
        a = (system.d - self.d - h * self.v - h * h * (0.5 - b) * self.a) / (b * h * h)
        v = self.v + h * ((1 - g) * self.a + g * a)
        return a, v

    def inertia(self, system):
        """Inertia residual (all DOFs) and tangent values, in pattern order."""
        m, h, b = system.mesh, self.h, self.beta
        ip = m.inertia
        a, _ = self.kinematics(system, h)
        self.largest_rotation = material_newmark(self.qI, system.qI, self.WI, self.AI, h, b,
                                                 self.gamma, self.W, self.A)
        rotational_inertia(self.qI, system.qI, self.W, self.A, ip.J, ip.weight, ip.N, h, b,
                           self.gamma, self.res_rot, self.tan_rot)
        # translational: Σ_J M_IJ (a_J + Z̈)   (A.1a, A.2a)
        acc = np.einsum("pij,pjk->pik", self.mass_blocks, a[ip.slot_t] + self.frame_acceleration)
        r = np.bincount(m.dofs_t(ip.slot_t).ravel(), acc.ravel(), minlength=m.n_dofs)
        r += np.bincount(m.dofs_r(ip.slot_r).ravel(), self.res_rot.ravel(), minlength=m.n_dofs)
        eye = np.eye(3)
        trans = self.mass_blocks[:, :, :, None, None] * eye / (b * h * h)
        return r, np.concatenate([trans.ravel(), self.tan_rot.ravel()])

    def mass_values(self, system):
        """Values of the mass operator M⁰ = ∫ N_I N_J diag(A_ρ 1, I_ρ) (THEORY §4.14)."""
        ip = system.mesh.inertia
        eye = np.eye(3)
        trans = self.mass_blocks[:, :, :, None, None] * eye
        Lam = np.array([quat_to_matrix(q) for q in system.qI]).reshape(-1, 3, 3)
        Irho = Lam @ ip.J @ Lam.transpose(0, 2, 1)  # I_ρ = Λ J Λ^T
        share = ip.weight[:, None, None] * ip.N[:, :, None] * ip.N[:, None, :]
        rot = share[..., None, None] * Irho[:, None, None]
        return np.concatenate([trans.ravel(), rot.ravel()])

    def gyroscopic(self, system):
        """Residual of the inertia moments with A = 0: w Λ(W × JW) (for initial accelerations)."""
        m = system.mesh
        ip = m.inertia
        f = np.zeros((len(ip), 2, 3))
        for p in range(len(ip)):
            Lam = quat_to_matrix(system.qI[p])
            f[p] = ip.weight[p] * ip.N[p][:, None] * (Lam @ np.cross(self.WI[p],
                                                                     ip.J[p] @ self.WI[p]))
        return np.bincount(m.dofs_r(ip.slot_r).ravel(), f.ravel(), minlength=m.n_dofs)

    def set_initial_accelerations(self, system, a, alpha):
        """Nodal a and spatial α (per rotation slot) → the stored material accelerations."""
        ip = system.mesh.inertia
        self.a[...] = a
        alpha_ip = ip.N[:, 0, None] * alpha[ip.slot_r[:, 0]] + ip.N[:, 1, None] * \
            alpha[ip.slot_r[:, 1]]
        for p in range(len(ip)):
            self.AI[p] = quat_to_matrix(system.qI[p]).T @ alpha_ip[p]
        for r in range(system.mesh.n_rot):
            self.AR[r] = quat_to_matrix(system.qR[r]).T @ alpha[r]

    def commit(self, system):
        """Accept the converged trial as the state at t_{n+1}."""
        h = self.h
        a, v = self.kinematics(system, h)
        material_newmark(self.qI, system.qI, self.WI, self.AI, h, self.beta, self.gamma,
                         self.W, self.A)
        WR, AR = np.empty_like(self.WR), np.empty_like(self.AR)
        material_newmark(self.qR, system.qR, self.WR, self.AR, h, self.beta, self.gamma, WR,
                         AR)
        self.d[...], self.v[...], self.a[...] = system.d, v, a
        self.qI[...], self.WI[...], self.AI[...] = system.qI, self.W, self.A
        self.qR[...], self.WR[...], self.AR[...] = system.qR, WR, AR
