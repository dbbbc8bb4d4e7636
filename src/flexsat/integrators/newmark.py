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

from ..rotations import (cross, hat, quat_conj, quat_log, quat_mul, quat_to_matrix,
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


class Newmark:
    """The Newmark family on R³ × SO(3) (Box 2) and its generalized-α extension: the closed
    forms that recover velocities and accelerations from the trial configuration, the inertia
    term they define, and the commit of a converged step into the State."""

    def __init__(self, beta, gamma, alpha_m=0.0, alpha_f=0.0):
        self.beta, self.gamma, self.alpha_m, self.alpha_f = beta, gamma, alpha_m, alpha_f
        self.h = None  # the step under way; None: none (initial accelerations)
        self.largest_rotation = 0.0  # largest |Θ| of the inertia points in the current trial

    @classmethod
    def from_analysis(cls, analysis):
        if analysis.integrator == "newmark":
            return cls(analysis.beta, analysis.gamma)
        alpha_m, alpha_f, beta, gamma = generalized_alpha(analysis.rho_inf)
        return cls(beta, gamma, alpha_m, alpha_f)

    def begin(self, h):
        self.h = h

    def acceleration(self, a, a_n, acc_n):
        """True acceleration from the scheme variable: ((1−α_m)a + α_m a_n − α_f A_n)/(1−α_f)."""
        am, af = self.alpha_m, self.alpha_f
        return ((1 - am) * a + am * a_n - af * acc_n) / (1 - af)

    @property
    def c_acc(self):
        """∂A_{n+1}/∂Θ: (1−α_m)/((1−α_f) β h²)."""
        return (1 - self.alpha_m) / ((1 - self.alpha_f) * self.beta * self.h ** 2)

    @property
    def c_vel(self):
        """∂v_{n+1}/∂d_{n+1}: γ/(βh)."""
        return self.gamma / (self.beta * self.h)

    def rates(self, x, x_n, v_n, a_n):
        """Closed forms for a trial value x of any vector quantity: scheme variable a, v."""
        b, g, h = self.beta, self.gamma, self.h
        a = (x - x_n - h * v_n - h * h * (0.5 - b) * a_n) / (b * h * h)
        return a, v_n + h * ((1 - g) * a_n + g * a)

    def inertia_term(self, mesh, model):
        return NewmarkInertia(mesh, self)

    def commit(self, state):
        """Accept the converged trial as the state at t_{n+1}."""
        h, b, g = self.h, self.beta, self.gamma
        s = state
        a, v = self.rates(s.d, s.d_n, s.v, s.a)
        s.acc[...] = self.acceleration(a, s.a, s.acc)
        s.d_n[...], s.v[...], s.a[...] = s.d, v, a
        W, aI = np.empty_like(s.WI), np.empty_like(s.aI)
        material_kinematics(s.qI_n, s.qI, s.WI, s.aI, h, b, g, W, aI)
        s.AI[...] = self.acceleration(aI, s.aI, s.AI)
        s.qI_n[...], s.WI[...], s.aI[...] = s.qI, W, aI
        WR, aR = np.empty_like(s.WR), np.empty_like(s.aR)
        material_kinematics(s.qR_n, s.qR, s.WR, s.aR, h, b, g, WR, aR)
        s.AR[...] = self.acceleration(aR, s.aR, s.AR)
        s.qR_n[...], s.WR[...], s.aR[...] = s.qR, WR, aR

    def set_initial_accelerations(self, state, mesh, a, alpha):
        """Nodal a and spatial α (per rotation slot) → the stored accelerations; the scheme
        variables start equal to them (THEORY §9.3)."""
        ip, s = mesh.inertia, state
        s.acc[...] = s.a[...] = a
        alpha_ip = ip.N[:, 0, None] * alpha[ip.slot_r[:, 0]] + ip.N[:, 1, None] * \
            alpha[ip.slot_r[:, 1]]
        s.AI[...] = np.einsum("pji,pj->pi", quats_to_matrices(s.qI), alpha_ip)
        s.AR[...] = np.einsum("rji,rj->ri", quats_to_matrices(s.qR), alpha)
        s.aI[...], s.aR[...] = s.AI, s.AR


class NewmarkInertia:
    """Inertia term of the Newmark family: translational Σ M_IJ (acc_J + Z̈) with the
    consistent mass, rotational w Λ(JA + W × JW) with its tangent [A.2b]; named operator
    "mass" M⁰ = ∫ N_I N_J diag(A_ρ 1, I_ρ) (THEORY §4.14)."""

    name = "inertia"

    def __init__(self, mesh, integrator):
        self.mesh, self.integrator = mesh, integrator
        ip = mesh.inertia
        self.dofs_t, self.dofs_r = mesh.dofs_t(ip.slot_t), mesh.dofs_r(ip.slot_r)  # (n, 2, 3)
        # translational consistent mass, pattern (n, 2, 2) × 1₃, constant
        self.mass_blocks = (ip.weight * ip.rhoA)[:, None, None] * ip.N[:, :, None] * \
            ip.N[:, None, :]
        self.W, self.a_trial = np.zeros((len(ip), 3)), np.zeros((len(ip), 3))
        self.res_rot = np.zeros((len(ip), 2, 3))
        self.tan_rot = np.zeros((len(ip), 2, 2, 3, 3))
        self.operators = {"mass": self.mass_values}

    active = True

    def pattern(self):
        shape = (len(self.mesh.inertia), 2, 2, 3, 3)
        ut, th = self.dofs_t, self.dofs_r
        rows = [np.broadcast_to(ut[:, :, None, :, None], shape),
                np.broadcast_to(th[:, :, None, :, None], shape)]
        cols = [np.broadcast_to(ut[:, None, :, None, :], shape),
                np.broadcast_to(th[:, None, :, None, :], shape)]
        return (np.concatenate([x.ravel() for x in rows]),
                np.concatenate([x.ravel() for x in cols]))

    def add(self, state, t, r, values):
        """Inertia residual and tangent values; nothing while no step is under way."""
        ig, m, s = self.integrator, self.mesh, state
        if ig.h is None:
            values[...] = 0.0
            return 0.0
        ip = m.inertia
        h, b = ig.h, ig.beta
        a, _ = ig.rates(s.d, s.d_n, s.v, s.a)
        acc = ig.acceleration(a, s.a, s.acc)
        ig.largest_rotation = material_kinematics(s.qI_n, s.qI, s.WI, s.aI, h, b, ig.gamma,
                                                  self.W, self.a_trial)
        A = ig.acceleration(self.a_trial, s.aI, s.AI)
        rotational_inertia(s.qI_n, s.qI, self.W, A, ip.J, ip.weight, ip.N, ig.c_acc,
                           ig.gamma / (b * h), self.res_rot, self.tan_rot)
        # translational: Σ_J M_IJ (acc_J + Z̈)   (A.1a, A.2a)
        force = np.einsum("pij,pjk->pik", self.mass_blocks,
                          acc[ip.slot_t] + s.frame_acceleration)
        inertia = np.bincount(self.dofs_t.ravel(), force.ravel(), minlength=m.n_dofs)
        inertia += np.bincount(self.dofs_r.ravel(), self.res_rot.ravel(), minlength=m.n_dofs)
        r += inertia
        trans = self.mass_blocks[:, :, :, None, None] * np.eye(3) * ig.c_acc
        values[...] = np.concatenate([trans.ravel(), self.tan_rot.ravel()])
        return float(np.linalg.norm(inertia))

    def mass_values(self, state, t):
        """Values of the mass operator M⁰ in this term's pattern."""
        ip = self.mesh.inertia
        trans = self.mass_blocks[:, :, :, None, None] * np.eye(3)
        Lam = quats_to_matrices(state.qI)
        Irho = Lam @ ip.J @ Lam.transpose(0, 2, 1)  # I_ρ = Λ J Λ^T
        share = ip.weight[:, None, None] * ip.N[:, :, None] * ip.N[:, None, :]
        rot = share[..., None, None] * Irho[:, None, None]
        return np.concatenate([trans.ravel(), rot.ravel()])

    def gyroscopic(self, state):
        """Residual of the inertia moments with A = 0: w Λ(W × JW) (initial accelerations)."""
        m = self.mesh
        ip = m.inertia
        Lam = quats_to_matrices(state.qI)
        JW = np.einsum("pij,pj->pi", ip.J, state.WI)
        f = ip.weight[:, None, None] * ip.N[:, :, None] * \
            np.einsum("pij,pj->pi", Lam, np.cross(state.WI, JW))[:, None, :]
        return np.bincount(self.dofs_r.ravel(), f.ravel(), minlength=m.n_dofs)
