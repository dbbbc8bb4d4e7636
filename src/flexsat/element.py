"""The 2-node geometrically exact rod element (THEORY §4.7–4.11), Simo–Vu-Quoc update (R1).

Stiffness terms use one-point Gauss integration at the element midpoint (no shear locking,
exact pure bending). The stiffness point stores its rotation Λ_P and material curvature K_P,
updated incrementally from interpolated spatial increments (THEORY §4.5), for which the
tangent S + G of eqs. A.3–A.4 is the exact linearization. Element DOF order: (u1, θ1, u2, θ2).
"""

import numpy as np
from numba import njit

from .rotations import cross, hat, quat_to_matrix, rotate_quat, tangent

_E3 = np.array([0.0, 0.0, 1.0])


@njit(cache=True)
def element_forces(d, qP, KP, conn_t, length, gamma0, kappa0, C, res, tan, strain, stress):
    """Internal force P_I (A.1a, stiffness part), tangent S + G (A.3, A.4) per element.

    Writes res (ne, 12), tan (ne, 12, 12), strain (ne, 6) = (Γ − Γ0, K − K0) and
    stress (ne, 6) = material resultants (N, M); returns the strain energy of each element.
    """
    ne = length.shape[0]
    energy = np.empty(ne)
    eye = np.eye(3)
    dN = np.empty(2)
    Nm = np.array([0.5, 0.5])
    for e in range(ne):
        Le = length[e]
        dN[0] = -1.0 / Le
        dN[1] = 1.0 / Le
        dphi = (d[conn_t[e, 1]] - d[conn_t[e, 0]]) / Le  # φ' at the midpoint
        Lam = quat_to_matrix(qP[e])
        gam = Lam.T @ dphi - _E3 - gamma0[e]  # Γ (Box 1), relative to the reference
        kap = KP[e] - kappa0[e]
        Nmat = C[e, :3] * gam  # N = C_N Γ, M = C_M K (eq. 2.4)
        Mmat = C[e, 3:] * kap
        n = Lam @ Nmat
        m = Lam @ Mmat
        strain[e, :3] = gam
        strain[e, 3:] = kap
        stress[e, :3] = Nmat
        stress[e, 3:] = Mmat
        energy[e] = 0.5 * Le * (gam @ Nmat + kap @ Mmat)
        # residual Le B_I^T [n; m] = Le [N_I' n; N_I' m − N_I φ' × n]   (A.1a, A.1b)
        pxn = cross(dphi, n)
        for i in range(2):
            for k in range(3):
                res[e, 6 * i + k] = Le * dN[i] * n[k]
                res[e, 6 * i + 3 + k] = Le * (dN[i] * m[k] - Nm[i] * pxn[k])
        # material stiffness S = Le B^T c B, c = Π C Π^T   (A.3)
        B = np.zeros((6, 12))
        hp = hat(dphi)
        for i in range(2):
            B[0:3, 6 * i:6 * i + 3] = dN[i] * eye
            B[0:3, 6 * i + 3:6 * i + 6] = Nm[i] * hp
            B[3:6, 6 * i + 3:6 * i + 6] = dN[i] * eye
        c = np.zeros((6, 6))
        c[0:3, 0:3] = (Lam * C[e, :3]) @ Lam.T
        c[3:6, 3:6] = (Lam * C[e, 3:]) @ Lam.T
        # geometric stiffness G = Le Ψ^T 𝔹 Ψ   (A.4a–c)
        Psi = np.zeros((9, 12))
        for i in range(2):
            Psi[0:3, 6 * i:6 * i + 3] = dN[i] * eye
            Psi[3:6, 6 * i + 3:6 * i + 6] = dN[i] * eye
            Psi[6:9, 6 * i + 3:6 * i + 6] = Nm[i] * eye
        Bg = np.zeros((9, 9))
        hn = hat(n)
        Bg[0:3, 6:9] = -hn
        Bg[3:6, 6:9] = -hat(m)
        Bg[6:9, 0:3] = hn
        Bg[6:9, 6:9] = np.outer(n, dphi) - (n @ dphi) * eye
        tan[e] = Le * (B.T @ (c @ B) + Psi.T @ (Bg @ Psi))
    return energy


@njit(cache=True)
def update_configuration(delta, n_trans, d, qR, qP, KP, qI, conn_r, length, ip_slot_r, ip_N):
    """Newton update on the manifold (THEORY §4.5 steps 1–3).

    d ← d + Δu at the translation slots; Λ ← exp[Δθ] Λ at the rotation slots, the stiffness
    points and the inertia points (interpolated increments); K_P ← K_P + Λ_P^T T(Δθ_P)^T Δθ_P'.
    """
    for s in range(d.shape[0]):
        d[s] += delta[3 * s:3 * s + 3]
    off = 3 * n_trans
    for r in range(qR.shape[0]):
        qR[r] = rotate_quat(delta[off + 3 * r:off + 3 * r + 3], qR[r])
    for e in range(length.shape[0]):
        a = off + 3 * conn_r[e, 0]
        b = off + 3 * conn_r[e, 1]
        th1 = delta[a:a + 3]
        th2 = delta[b:b + 3]
        thP = 0.5 * (th1 + th2)
        dthP = (th2 - th1) / length[e]
        KP[e] += quat_to_matrix(qP[e]).T @ (tangent(thP).T @ dthP)
        qP[e] = rotate_quat(thP, qP[e])
    for p in range(qI.shape[0]):
        a = off + 3 * ip_slot_r[p, 0]
        b = off + 3 * ip_slot_r[p, 1]
        qI[p] = rotate_quat(ip_N[p, 0] * delta[a:a + 3] + ip_N[p, 1] * delta[b:b + 3], qI[p])
