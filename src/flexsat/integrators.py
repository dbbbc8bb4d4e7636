"""Time integration on R³ × SO(3): the Newmark algorithm of Box 2 and its Lie-group
generalized-α extension (THEORY §4.4, §9.3).

Translations are integrated at the nodes, rotations in the material form at every inertia
point: Λ_{n+1} = Λ_n exp[Θ], Θ = hW_n + h²[(½−β)a_n + β a_{n+1}], W_{n+1} = W_n +
h[(1−γ)a_n + γ a_{n+1}], where a is the acceleration-like variable of the scheme, related to the
true acceleration A by (1−α_m) a_{n+1} + α_m a_n = (1−α_f) A_{n+1} + α_f A_n (Arnold & Brüls
2007; equilibrium at t_{n+1}). Newmark (Box 2) is α_m = α_f = 0, where a = A. All quantities
are recovered from the trial configuration in each Newton iteration (never accumulated). The
inertia force Λ(JA + W × JW) and its consistent tangent [A.2b] enter the Newton system; the
rotation slots carry the same kinematics for output.
"""

import numpy as np
from numba import njit

from .rotations import (cross, hat, quat_conj, quat_log, quat_mul, quat_to_matrix,
                        quats_to_matrices, tangent_inv)


def generalized_alpha(rho_inf):
    """α_m, α_f, β, γ of the generalized-α method for a spectral radius ρ∞ at infinite
    frequency (Chung & Hulbert 1993; THEORY §9.3): second order, dissipative for ρ∞ < 1."""
    alpha_m = (2 * rho_inf - 1) / (rho_inf + 1)
    alpha_f = rho_inf / (rho_inf + 1)
    gamma = 0.5 + alpha_f - alpha_m
    return alpha_m, alpha_f, 0.25 * (gamma + 0.5) ** 2, gamma


@njit(cache=True)
def material_kinematics(qn, q, Wn, an, h, beta, gamma, W, a):
    """Box 2 closed forms: Θ = log(Λ_n^T Λ), a = (Θ − hW_n − h²(½−β)a_n)/(βh²),
    W = W_n + h[(1−γ)a_n + γa], for each point. Returns the largest |Θ|."""
    largest = 0.0
    for p in range(q.shape[0]):
        theta = quat_log(quat_mul(quat_conj(qn[p]), q[p]))
        largest = max(largest, np.sqrt(theta @ theta))
        a[p] = (theta - h * Wn[p] - h * h * (0.5 - beta) * an[p]) / (beta * h * h)
        W[p] = Wn[p] + h * ((1.0 - gamma) * an[p] + gamma * a[p])
    return largest


@njit(cache=True)
def rotational_inertia(qn, q, W, A, J, weight, N, c_acc, c_vel, res, tan):
    """Inertia moment w Λ(JA + W × JW) at each point, shared out by N_I (res (n, 2, 3)), and
    its tangent w N_I N_J 𝓜_rot (tan (n, 2, 2, 3, 3)): eq. A.2b with ∂A/∂Θ = c_acc and
    ∂W/∂Θ = c_vel (Newmark: 1/(βh²), γ/(βh))."""
    for p in range(q.shape[0]):
        Lam_n = quat_to_matrix(qn[p])
        Lam = quat_to_matrix(q[p])
        theta = quat_log(quat_mul(quat_conj(qn[p]), q[p]))
        JW = J[p] @ W[p]
        f = Lam @ (J[p] @ A[p] + cross(W[p], JW))
        Minc = Lam @ (c_acc * J[p] + c_vel * (hat(W[p]) @ J[p] - hat(JW))) @ Lam_n.T
        Mrot = -hat(f) + Minc @ tangent_inv(Lam_n @ theta)  # A.2b
        for i in range(2):
            res[p, i] = weight[p] * N[p, i] * f
            for j in range(2):
                tan[p, i, j] = weight[p] * N[p, i] * N[p, j] * Mrot


class Integrator:
    """State at t_n and the inertia terms of the step t_n → t_{n+1} = t_n + h.

    Per node: d, v, the scheme variable a and the acceleration acc; per inertia point and per
    rotation slot: Λ, W, a and A (material)."""

    def __init__(self, system, beta, gamma, alpha_m=0.0, alpha_f=0.0):
        self.beta, self.gamma, self.alpha_m, self.alpha_f = beta, gamma, alpha_m, alpha_f
        m = system.mesh
        ip = m.inertia
        self.h = None
        self.frame_acceleration = np.zeros(3)  # Z̈_{n+1} of the floating frame (non-gravity)
        self.d = system.d.copy()
        self.v, self.a, self.acc = (np.zeros_like(self.d) for _ in range(3))
        self.qI = system.qI.copy()
        self.WI, self.aI, self.AI = (np.zeros((len(ip), 3)) for _ in range(3))
        self.qR = system.qR.copy()
        self.WR, self.aR, self.AR = (np.zeros((m.n_rot, 3)) for _ in range(3))
        # trial values of the step
        self.W, self.a_trial = self.WI.copy(), self.aI.copy()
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

    def acceleration(self, a, a_n, acc_n):
        """True acceleration from the scheme variable: ((1−α_m)a + α_m a_n − α_f A_n)/(1−α_f)."""
        am, af = self.alpha_m, self.alpha_f
        return ((1 - am) * a + am * a_n - af * acc_n) / (1 - af)

    @property
    def c_acc(self):
        """∂A_{n+1}/∂Θ: (1−α_m)/((1−α_f) β h²)."""
        return (1 - self.alpha_m) / ((1 - self.alpha_f) * self.beta * self.h ** 2)

    def kinematics(self, system, h):
        """Closed forms for the current trial configuration: nodal a, v."""
        b, g = self.beta, self.gamma
        a = (system.d - self.d - h * self.v - h * h * (0.5 - b) * self.a) / (b * h * h)
        v = self.v + h * ((1 - g) * self.a + g * a)
        return a, v

    def inertia(self, system):
        """Inertia residual (all DOFs) and tangent values, in pattern order."""
        m, h, b = system.mesh, self.h, self.beta
        ip = m.inertia
        a, _ = self.kinematics(system, h)
        acc = self.acceleration(a, self.a, self.acc)
        self.largest_rotation = material_kinematics(self.qI, system.qI, self.WI, self.aI, h, b,
                                                    self.gamma, self.W, self.a_trial)
        A = self.acceleration(self.a_trial, self.aI, self.AI)
        rotational_inertia(self.qI, system.qI, self.W, A, ip.J, ip.weight, ip.N, self.c_acc,
                           self.gamma / (b * h), self.res_rot, self.tan_rot)
        # translational: Σ_J M_IJ (acc_J + Z̈)   (A.1a, A.2a)
        force = np.einsum("pij,pjk->pik", self.mass_blocks,
                          acc[ip.slot_t] + self.frame_acceleration)
        r = np.bincount(m.dofs_t(ip.slot_t).ravel(), force.ravel(), minlength=m.n_dofs)
        r += np.bincount(m.dofs_r(ip.slot_r).ravel(), self.res_rot.ravel(), minlength=m.n_dofs)
        trans = self.mass_blocks[:, :, :, None, None] * np.eye(3) * self.c_acc
        return r, np.concatenate([trans.ravel(), self.tan_rot.ravel()])

    def mass_values(self, system):
        """Values of the mass operator M⁰ = ∫ N_I N_J diag(A_ρ 1, I_ρ) (THEORY §4.14)."""
        ip = system.mesh.inertia
        trans = self.mass_blocks[:, :, :, None, None] * np.eye(3)
        Lam = quats_to_matrices(system.qI)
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
        """Nodal a and spatial α (per rotation slot) → the stored accelerations; the scheme
        variables start equal to them (THEORY §9.3)."""
        ip = system.mesh.inertia
        self.acc[...] = self.a[...] = a
        alpha_ip = ip.N[:, 0, None] * alpha[ip.slot_r[:, 0]] + ip.N[:, 1, None] * \
            alpha[ip.slot_r[:, 1]]
        for p in range(len(ip)):
            self.AI[p] = quat_to_matrix(system.qI[p]).T @ alpha_ip[p]
        for r in range(system.mesh.n_rot):
            self.AR[r] = quat_to_matrix(system.qR[r]).T @ alpha[r]
        self.aI[...], self.aR[...] = self.AI, self.AR

    def commit(self, system):
        """Accept the converged trial as the state at t_{n+1}."""
        h, b, g = self.h, self.beta, self.gamma
        a, v = self.kinematics(system, h)
        self.acc[...] = self.acceleration(a, self.a, self.acc)
        self.d[...], self.v[...], self.a[...] = system.d, v, a
        material_kinematics(self.qI, system.qI, self.WI, self.aI, h, b, g, self.W, self.a_trial)
        self.AI[...] = self.acceleration(self.a_trial, self.aI, self.AI)
        self.qI[...], self.WI[...], self.aI[...] = system.qI, self.W, self.a_trial
        WR, aR = np.empty_like(self.WR), np.empty_like(self.aR)
        material_kinematics(self.qR, system.qR, self.WR, self.aR, h, b, g, WR, aR)
        self.AR[...] = self.acceleration(aR, self.aR, self.AR)
        self.qR[...], self.WR[...], self.aR[...] = system.qR, WR, aR
