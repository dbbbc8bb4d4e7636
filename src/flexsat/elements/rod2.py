"""The 2-node geometrically exact rod element (theory §5, §6), Simo–Vu-Quoc update (R1).

The element is declared by its nodes and its two quadrature rules (``NODES``,
``STIFFNESS_RULE``, ``INERTIA_RULE``); the mesh, the inertia and the distributed loads read them
from here. Stiffness terms use one-point Gauss integration at the element midpoint (no shear
locking, exact pure bending). The stiffness point stores its rotation Λ_P and material
curvature K_P, updated incrementally from interpolated spatial increments (theory §5.5), for which
the tangent S + G of theory (6.3)–(6.6) is the exact linearization. Element DOF order:
(u1, θ1, u2, θ2).

Both kernels run once per Newton iteration over all elements, so they work on scalars and on
small scratch arrays allocated once per call: nothing is allocated inside the element loop.
"""

import numpy as np
from numpy.polynomial.legendre import leggauss

from ..jit import kernel
from ..rotations import hat_into, quat_to_matrix_into, rotate_quat_inplace, tangent_transpose_apply

NODES = 2  # linear shape functions N_1 = 1 − ξ, N_2 = ξ on ξ ∈ [0, 1]
DOFS = ("u1", "θ1", "u2", "θ2")  # element DOF order, 3 components each
# (ξ, weight) on [0, 1]: stiffness at the midpoint, inertia and distributed loads by 2-point Gauss
STIFFNESS_RULE = (np.array([0.5]), np.array([1.0]))
INERTIA_RULE = (0.5 * (leggauss(2)[0] + 1.0), 0.5 * leggauss(2)[1])

# Shape functions at the stiffness point (the midpoint): N_1 = N_2 = 1/2, N_I' = ∓1/L_e.
_N_MID = 0.5


@kernel
def element_forces(d, qP, KP, conn_t, length, gamma0, kappa0, C, res, tan, strain, stress):
    """Internal force P_I (theory (5.8)), tangent S + G (theory (6.3), (6.4)) per element.

    Writes res (ne, 12), tan (ne, 12, 12), strain (ne, 6) = (Γ − Γ0, K − K0) and
    stress (ne, 6) = material resultants (N, M) = C (Γ − Γ0, K − K0) (theory (5.7)); returns the
    strain energy of each element.
    """
    ne = length.shape[0]
    energy = np.empty(ne)
    Lam = np.empty((3, 3))  # Λ_P, scratch reused by every element
    dphi = np.empty(3)  # φ' at the midpoint
    work = np.empty((8, 3, 3))
    for e in range(ne):
        midpoint_strains(e, d, qP, KP, conn_t, length, gamma0, kappa0, Lam, dphi, strain[e])
        en = 0.0
        for k in range(6):
            stress[e, k] = C[e, k] * strain[e, k]
            en += strain[e, k] * stress[e, k]
        energy[e] = 0.5 * length[e] * en
        resultant_forces(length[e], Lam, dphi, stress[e], C[e], res[e], tan[e], work)
    return energy


@kernel
def midpoint_strains(e, d, qP, KP, conn_t, length, gamma0, kappa0, Lam, dphi, strain):
    """Λ_P, φ' and the material strains (Γ − Γ0, K − K0) of element e at its stiffness point,
    Γ = Λ^T φ' − E3, K = K_P (theory (5.6)); into Lam, dphi, strain (6,)."""
    Le = length[e]
    t0 = conn_t[e, 0]
    t1 = conn_t[e, 1]
    for k in range(3):
        dphi[k] = (d[t1, k] - d[t0, k]) / Le
    quat_to_matrix_into(qP[e], Lam)
    for k in range(3):
        g = Lam[0, k] * dphi[0] + Lam[1, k] * dphi[1] + Lam[2, k] * dphi[2]
        if k == 2:
            g -= 1.0
        strain[k] = g - gamma0[e, k]
        strain[3 + k] = KP[e, k] - kappa0[e, k]


@kernel
def resultant_forces(Le, Lam, dphi, S, Cm, res, tan, work):
    """Nodal forces L_e B^T [n; m] of material resultants S = (N, M) at the stiffness point and
    their tangent for resultants whose material stiffness is diag(Cm): S + G (theory (6.3),
    (6.4)); for the damping resultants, the damping part of theory (15.9).

    The 12x12 tangent is written block by block, in closed form, instead of multiplying the
    sparse 6x12 B and 9x12 Ψ. With c_n = Λ C_N Λ^T, c_m = Λ C_M Λ^T (the blocks of c, theory
    (3.10)), the 6x6 block of nodes I, J of L_e (B_I^T c B_J + Ψ_I^T 𝔹 Ψ_J) (theory (6.2)–(6.6))
    is L_e times (theory (6.7))

        uu:  N_I' N_J' c_n
        uθ:  N_I' N_J (c_n hat(φ') − hat(n))
        θu:  N_I N_J' (hat(φ')^T c_n + hat(n))
        θθ:  N_I' N_J' c_m − N_I' N_J hat(m) + N_I N_J D,
             D = hat(φ')^T c_n hat(φ') + n ⊗ φ' − (n·φ') 1

    where the c_n, c_m terms are S and the hat(n), hat(m), n ⊗ φ' − (n·φ') 1 terms are G.
    `work` (8, 3, 3) is scratch; nothing is allocated here.
    """
    cn, cm, hp, hn, hm, cnh, D, nm = (work[0], work[1], work[2], work[3], work[4], work[5],
                                      work[6], work[7])
    n = nm[0]  # spatial resultants n = Λ N, m = Λ M
    m = nm[1]
    N_I = _N_MID  # N_I at the midpoint, the same for both nodes
    dN = (-1.0 / Le, 1.0 / Le)  # N_I'
    for i in range(3):
        n[i] = 0.0
        m[i] = 0.0
        for k in range(3):
            n[i] += Lam[i, k] * S[k]
            m[i] += Lam[i, k] * S[3 + k]

    # residual L_e B_I^T [n; m] = L_e [N_I' n; N_I' m − N_I φ' × n]   (theory (5.8))
    pxn0 = dphi[1] * n[2] - dphi[2] * n[1]
    pxn1 = dphi[2] * n[0] - dphi[0] * n[2]
    pxn2 = dphi[0] * n[1] - dphi[1] * n[0]
    for i in range(2):
        res[6 * i] = Le * dN[i] * n[0]
        res[6 * i + 1] = Le * dN[i] * n[1]
        res[6 * i + 2] = Le * dN[i] * n[2]
        res[6 * i + 3] = Le * (dN[i] * m[0] - N_I * pxn0)
        res[6 * i + 4] = Le * (dN[i] * m[1] - N_I * pxn1)
        res[6 * i + 5] = Le * (dN[i] * m[2] - N_I * pxn2)

    # spatial elasticities c_n = Λ C_N Λ^T, c_m = Λ C_M Λ^T (the blocks of c, theory (3.10))
    for i in range(3):
        for j in range(i, 3):
            sn = 0.0
            sm = 0.0
            for k in range(3):
                sn += Lam[i, k] * Cm[k] * Lam[j, k]
                sm += Lam[i, k] * Cm[3 + k] * Lam[j, k]
            cn[i, j] = sn
            cn[j, i] = sn
            cm[i, j] = sm
            cm[j, i] = sm
    hat_into(dphi, hp)
    hat_into(n, hn)
    hat_into(m, hm)
    for i in range(3):  # c_n hat(φ'), and below hat(φ')^T c_n = (c_n hat(φ'))^T
        for j in range(3):
            cnh[i, j] = cn[i, 0] * hp[0, j] + cn[i, 1] * hp[1, j] + cn[i, 2] * hp[2, j]
    ndp = n[0] * dphi[0] + n[1] * dphi[1] + n[2] * dphi[2]
    for i in range(3):  # D = hat(φ')^T (c_n hat(φ')) + n ⊗ φ' − (n·φ') 1
        for j in range(3):
            D[i, j] = (hp[0, i] * cnh[0, j] + hp[1, i] * cnh[1, j] + hp[2, i] * cnh[2, j]
                       + n[i] * dphi[j])
        D[i, i] -= ndp

    # tangent S + G = L_e (B^T c B + Ψ^T 𝔹 Ψ), block (I, J) as in the docstring  (theory (6.7))
    for I in range(2):
        for J in range(2):
            w_dd = Le * dN[I] * dN[J]  # L_e N_I' N_J'
            w_dn = Le * dN[I] * N_I  # L_e N_I' N_J
            w_nd = Le * N_I * dN[J]  # L_e N_I N_J'
            w_nn = Le * N_I * N_I  # L_e N_I N_J
            r = 6 * I
            c = 6 * J
            for i in range(3):
                for j in range(3):
                    tan[r + i, c + j] = w_dd * cn[i, j]
                    tan[r + i, c + 3 + j] = w_dn * (cnh[i, j] - hn[i, j])
                    tan[r + 3 + i, c + j] = w_nd * (cnh[j, i] + hn[i, j])
                    tan[r + 3 + i, c + 3 + j] = (w_dd * cm[i, j] - w_dn * hm[i, j]
                                                 + w_nn * D[i, j])


@kernel
def update_configuration(delta, n_trans, d, qR, qP, KP, qI, conn_r, length, ip_slot_r, ip_N):
    """Newton update on the manifold (theory (5.10)–(5.12)).

    d ← d + Δu at the translation slots; Λ ← exp[Δθ] Λ at the rotation slots, the stiffness
    points and the inertia points (interpolated increments); K_P ← K_P + Λ_P^T T(Δθ_P)^T Δθ_P'.
    Rotations are quaternions, updated in place by the product q(Δθ) ∘ q (theory (2.15)).
    """
    # step 1: nodes, d_I ← d_I + Δu_I and Λ_I ← exp[Δθ_I^] Λ_I
    for s in range(d.shape[0]):
        for k in range(3):
            d[s, k] += delta[3 * s + k]
    off = 3 * n_trans
    for r in range(qR.shape[0]):
        a = off + 3 * r
        rotate_quat_inplace(qR[r], delta[a], delta[a + 1], delta[a + 2])
    # steps 2–3: stiffness points (midpoint, N_I = 1/2, N_I' = ∓1/L_e)
    Lam = np.empty((3, 3))  # scratch for Λ_P (old)
    for e in range(length.shape[0]):
        a = off + 3 * conn_r[e, 0]
        b = off + 3 * conn_r[e, 1]
        Le = length[e]
        thP = (0.5 * (delta[a] + delta[b]), 0.5 * (delta[a + 1] + delta[b + 1]),
               0.5 * (delta[a + 2] + delta[b + 2]))  # Δθ_P = Σ N_I Δθ_I
        dthP = ((delta[b] - delta[a]) / Le, (delta[b + 1] - delta[a + 1]) / Le,
                (delta[b + 2] - delta[a + 2]) / Le)  # Δθ_P' = Σ N_I' Δθ_I
        w = tangent_transpose_apply(thP, dthP)  # T(Δθ_P)^T Δθ_P'
        quat_to_matrix_into(qP[e], Lam)
        for k in range(3):  # K_P ← K_P + Λ_P^T T^T Δθ_P', with the old Λ_P
            KP[e, k] += Lam[0, k] * w[0] + Lam[1, k] * w[1] + Lam[2, k] * w[2]
        rotate_quat_inplace(qP[e], thP[0], thP[1], thP[2])
    # step 2: inertia points, Λ_P ← exp[Δθ(S_P)^] Λ_P with Δθ(S_P) = Σ N_I(S_P) Δθ_I
    for p in range(qI.shape[0]):
        a = off + 3 * ip_slot_r[p, 0]
        b = off + 3 * ip_slot_r[p, 1]
        Na = ip_N[p, 0]
        Nb = ip_N[p, 1]
        rotate_quat_inplace(qI[p], Na * delta[a] + Nb * delta[b],
                            Na * delta[a + 1] + Nb * delta[b + 1],
                            Na * delta[a + 2] + Nb * delta[b + 2])
