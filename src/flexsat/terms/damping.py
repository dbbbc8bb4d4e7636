"""Stiffness-proportional material damping (theory §15): the resultants gain c C ε̇, with c
the section's ``damping`` and ε̇ the rate of the material strains at the stiffness point.

Material strains do not change under a superposed rigid motion, so rigid motion is never
damped; a mode of frequency ω gets the damping ratio ζ = c ω / 2. The strain rate is the
integrator's own closed form on the strains (the one it uses for velocities), so its tangent is
c_vel c C on the element's B-matrices plus the geometric terms of the damping resultants —
the elastic kernel with other resultants and another material stiffness.
"""

import numpy as np
from numba import njit

from ..elements.rod2 import midpoint_strains, resultant_forces


class MaterialDamping:
    """Damping forces c L_e B^T Λ C ε̇ of every damped element and their tangent."""

    name = "damping"

    def __init__(self, mesh, model, integrator):
        self.mesh, self.integrator = mesh, integrator
        self.coefficient = mesh.damping  # (ne,) c of each element's section
        self.edofs = mesh.element_dofs()
        ne = mesh.n_elements
        self.strain = np.zeros((ne, 6))
        self.res = np.zeros((ne, 12))
        self.tan = np.zeros((ne, 12, 12))
        self.operators = {"damping": self.damping_values}

    @property
    def active(self):
        return self.integrator is not None and bool(np.any(self.coefficient > 0))

    def pattern(self):
        ne = self.mesh.n_elements
        return (np.broadcast_to(self.edofs[:, :, None], (ne, 12, 12)),
                np.broadcast_to(self.edofs[:, None, :], (ne, 12, 12)))

    def _forces(self, state, rate, c_vel):
        m = self.mesh
        damping_forces(state.d, state.qP, state.KP, m.conn_t, m.length, m.gamma0, m.kappa0,
                       m.C, self.coefficient, rate, c_vel, self.res, self.tan, self.strain)

    def strain_rate(self, state):
        """(scheme variable, rate) of the material strains of the trial configuration."""
        m = self.mesh
        strains(state.d, state.qP, state.KP, m.conn_t, m.length, m.gamma0, m.kappa0,
                self.strain)
        return self.integrator.rates(self.strain, state.strain_n, state.strain_rate,
                                     state.strain_a)

    def add(self, state, t, r, values):
        ig = self.integrator
        if ig.h is None:  # no step under way: the initial state moves rigidly, undamped
            values[...] = 0.0
            return 0.0
        _, rate = self.strain_rate(state)
        self._forces(state, rate, ig.c_vel)
        forces = np.bincount(self.edofs.ravel(), self.res.ravel(), minlength=self.mesh.n_dofs)
        r += forces
        values[...] = self.tan.ravel()
        return float(np.linalg.norm(forces))

    def damping_values(self, state, t):
        """The damping operator D = ∂(damping forces)/∂(velocity) about `state` at rest."""
        self._forces(state, np.zeros_like(self.strain), 1.0)
        return self.tan.ravel().copy()

    def commit(self, state):
        """Store the converged strains, their rate and scheme variable as those of t_n."""
        a, rate = self.strain_rate(state)
        state.strain_n[...], state.strain_rate[...], state.strain_a[...] = self.strain, rate, a


@njit(cache=True)
def strains(d, qP, KP, conn_t, length, gamma0, kappa0, out):
    """Material strains of every element at its stiffness point, into out (ne, 6)."""
    Lam = np.empty((3, 3))
    dphi = np.empty(3)
    for e in range(length.shape[0]):
        midpoint_strains(e, d, qP, KP, conn_t, length, gamma0, kappa0, Lam, dphi, out[e])


@njit(cache=True)
def damping_forces(d, qP, KP, conn_t, length, gamma0, kappa0, C, c, rate, c_vel, res, tan,
                   strain):
    """Forces of the damping resultants c C ε̇ and their tangent: material stiffness c_vel c C
    (through ε̇ = c_vel (ε − ε_n) + ...) plus the geometric terms of the resultants."""
    Lam = np.empty((3, 3))
    dphi = np.empty(3)
    work = np.empty((8, 3, 3))
    S = np.empty(6)
    Cm = np.empty(6)
    for e in range(length.shape[0]):
        midpoint_strains(e, d, qP, KP, conn_t, length, gamma0, kappa0, Lam, dphi, strain[e])
        for k in range(6):
            S[k] = c[e] * C[e, k] * rate[e, k]
            Cm[k] = c_vel * c[e] * C[e, k]
        resultant_forces(length[e], Lam, dphi, S, Cm, res[e], tan[e], work)
