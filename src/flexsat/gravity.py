"""Gravity of a central body on the near field (theory §11).

The near field is loaded in the *tidal form*: the monopole μ/R² p, common to the far field and
every point, cancels against the gravity part of A_ρ Z̈ and is left out of both (theory (10.6)).
What remains is, at a point x = φ^Z relative to the frame origin Z (R = |Z|, p = Z/R):

* ``taylor2`` — the ε¹ and ε² terms of the seed's expansion (theory (11.3), in tidal form
  (11.4)), with the load stiffness (A_ρ μ/R³) H(x) of theory (11.6); H is symmetric (the
  truncated force is a gradient), which corrects the seed's claim that it is not (theory §11.3,
  §17.7);
* ``exact`` — Battin's cancellation-free form of the exact tidal force,
  (A_ρ μ/R³)[f(q)(Z + x) − x], with the exact stiffness A_ρ μ (1/r³ − 3 r⊗r/r⁵), r = Z + x.

With the inertial frame (Z ≡ 0) the exact point law −A_ρ μ x/|x|³ acts in full. Gravity acts at
the inertia points (two Gauss points per element and the concentrated masses).

The energy–momentum scheme takes the point law's discrete gradient between the absolute
positions of a step (theory §11.6), and J2's in the invariants |y|², z (theory (11.36)): their
work on the step is the fall of the potential exactly.
"""

import numpy as np

from .gravity_gradient import j2_point
from .jit import kernel

TAYLOR2, EXACT, FULL = 0, 1, 2  # tidal expansion, tidal exact (Battin), full point law


@kernel
def battin_f(q):
    """f(q) = 1 − (1 + q)^(−3/2) without cancellation (theory (11.8))."""
    s = (1.0 + q) ** 1.5
    return q * (3.0 + 3.0 * q + q * q) / (s * (1.0 + s))


@kernel
def gravity_forces(x, Z, mu, mass, law, force, stiffness):
    """Gravity force on each point (force (n, 3)) and its load stiffness −∂f/∂x
    (stiffness (n, 3, 3)); returns the potential energy −Σ m μ/|Z + x| (theory (11.12))."""
    R = np.sqrt(Z @ Z)
    p = Z / R if R > 0.0 else np.zeros(3)
    potential = 0.0
    r = np.empty(3)
    for k in range(x.shape[0]):
        xk = x[k]
        for i in range(3):
            r[i] = Z[i] + xk[i]
        rn = np.sqrt(r @ r)
        potential -= mass[k] * mu / rn
        if law == TAYLOR2:
            px = p @ xk
            xx = xk @ xk
            c = mass[k] * mu / R**3
            for i in range(3):  # theory (11.4)
                force[k, i] = -c * (xk[i] - 3.0 * px * p[i] + (7.5 * px * px * p[i]
                                    - 1.5 * xx * p[i] - 3.0 * px * xk[i]) / R)
                for j in range(3):  # c H, theory (11.6)
                    H = (3.0 / R) * (5.0 * px * p[i] * p[j] - p[i] * xk[j] - xk[i] * p[j]) \
                        - 3.0 * p[i] * p[j]
                    if i == j:
                        H += 1.0 - 3.0 * px / R
                    stiffness[k, i, j] = c * H
        else:
            if law == EXACT:
                q = xk @ (xk + 2.0 * Z) / (R * R)
                f = battin_f(q)
                for i in range(3):
                    force[k, i] = mass[k] * mu / R**3 * (f * r[i] - xk[i])
            else:
                for i in range(3):
                    force[k, i] = -mass[k] * mu * r[i] / rn**3
            for i in range(3):
                for j in range(3):
                    K = -3.0 * r[i] * r[j] / rn**5
                    if i == j:
                        K += 1.0 / rn**3
                    stiffness[k, i, j] = mass[k] * mu * K
    return potential


@kernel
def midpoint_gravity_forces(y_n, y, mu, mass, force, stiffness):
    """Discrete gradient of the point law between the absolute positions y_n, y of each point
    at t_n and t_{n+1}: f = −m μ (y_n + y)/(a b (a + b)), a = |y_n|, b = |y| (theory (11.13)),
    whose work on y − y_n is the fall of −m μ/r exactly, and its stiffness −∂f/∂y at fixed y_n
    (theory (11.15)). Returns the potential energy −Σ m μ/|y| at t_{n+1}."""
    potential = 0.0
    for k in range(y.shape[0]):
        a = np.sqrt(y_n[k] @ y_n[k])
        b = np.sqrt(y[k] @ y[k])
        c = mass[k] * mu / (a * b * (a + b))
        e = (a + 2.0 * b) / (b * b * (a + b))
        potential -= mass[k] * mu / b
        for i in range(3):
            s = y_n[k, i] + y[k, i]
            force[k, i] = -c * s
            for j in range(3):
                stiffness[k, i, j] = c * ((1.0 if i == j else 0.0) - e * s * y[k, j])
    return potential


@kernel
def j2_forces(x, Z, c, mass, law, force, stiffness):
    """Add the zonal term J2 (c = μ J2 R²) to the forces and stiffness of gravity_forces, in the
    same form as its law (theory (11.35)): the difference from the frame origin's acceleration
    in tidal form (exact), its gradient at Z (taylor2), the whole at x (the point law, Z = 0).
    Returns the potential Σ m U_J2(Z + x) (11.32)."""
    a, K, a0, K0, r = np.empty(3), np.empty((3, 3)), np.zeros(3), np.empty((3, 3)), np.empty(3)
    if law != FULL:
        j2_point(Z, c, a0, K0)
    potential = 0.0
    for k in range(x.shape[0]):
        for i in range(3):
            r[i] = Z[i] + x[k, i]
        potential += mass[k] * j2_point(r, c, a, K)
        for i in range(3):
            if law == TAYLOR2:
                force[k, i] -= mass[k] * (K0[i, 0] * x[k, 0] + K0[i, 1] * x[k, 1]
                                          + K0[i, 2] * x[k, 2])
            else:
                force[k, i] += mass[k] * (a[i] - a0[i])
            for j in range(3):
                stiffness[k, i, j] += mass[k] * (K0[i, j] if law == TAYLOR2 else K[i, j])
    return potential


@kernel
def j2_potential(y, c, mass):
    """Σ m U_J2(y) (11.32)."""
    potential = 0.0
    for k in range(y.shape[0]):
        rr = y[k] @ y[k]
        rn = np.sqrt(rr)
        potential += mass[k] * 0.5 * c * (3.0 * y[k, 2] ** 2 / (rn * rr * rr) - 1.0 / (rn * rr))
    return potential


@kernel
def midpoint_j2_forces(y_n, y, c, mass, force, stiffness):
    """Add J2's discrete gradient (c = μ J2 R²) between y_n and y, f = −m (F_u (y_n + y) + F_w e3)
    (theory (11.36)–(11.38)): its work on y − y_n is the fall of m U_J2 exactly, it has no
    moment about e3 at the midpoint, and it is formed without differences of nearly equal
    numbers; with its stiffness −∂f/∂y at fixed y_n (11.39). Returns Σ m U_J2(y)."""
    for k in range(y.shape[0]):
        a = np.sqrt(y_n[k] @ y_n[k])
        b = np.sqrt(y[k] @ y[k])
        w0, w1 = y_n[k, 2], y[k, 2]
        s, ab, a2, b2 = a + b, a * b, a * a, b * b
        P2 = a2 + ab + b2
        P4 = a2 * a2 + a2 * ab + ab * ab + ab * b2 + b2 * b2
        Dh = -P2 / (ab**3 * s)  # the divided differences of u^(−3/2), u^(−5/2) in u (11.37)
        Dg = -P4 / (ab**5 * s)
        g0, g1 = 1.0 / a**5, 1.0 / b**5
        ww = 0.5 * (w0 * w0 + w1 * w1)
        Fu = 0.5 * c * (3.0 * ww * Dg - Dh)  # (11.38)
        Fw = 0.75 * c * (w0 + w1) * (g0 + g1)
        dDh = Dh * ((a + 2.0 * b) / P2 - 3.0 / b - 1.0 / s)  # ∂/∂b, (11.39)
        dDg = Dg * ((a2 * a + 2.0 * a2 * b + 3.0 * a * b2 + 4.0 * b2 * b) / P4 - 5.0 / b
                    - 1.0 / s)
        dFu_b = 0.5 * c * (3.0 * ww * dDg - dDh) / b  # along y
        dFu_w = 1.5 * c * w1 * Dg  # along e3
        dFw_b = -3.75 * c * (w0 + w1) * g1 / b2
        dFw_w = 0.75 * c * (g0 + g1)
        m = mass[k]
        for i in range(3):
            S = y_n[k, i] + y[k, i]
            force[k, i] -= m * (Fu * S + (Fw if i == 2 else 0.0))
            for j in range(3):
                K = S * (dFu_b * y[k, j] + (dFu_w if j == 2 else 0.0))
                if i == 2:
                    K += dFw_b * y[k, j] + (dFw_w if j == 2 else 0.0)
                if i == j:
                    K += Fu
                stiffness[k, i, j] += m * K
    return j2_potential(y, c, mass)
