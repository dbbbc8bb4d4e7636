"""Elastic term: the rods' internal forces and tangent stiffness S + G (theory (5.8), §6)."""

import numpy as np

from ..elements.rod2 import element_forces
from .scatter import scatter_add


class Elastic:
    """Internal force of every element and its tangent S + G, by the element's kernel."""

    name = "elastic"

    def __init__(self, mesh, model, integrator):
        self.mesh = mesh
        self.edofs = mesh.element_dofs()
        ne = mesh.n_elements
        self.res = np.zeros((ne, 12))
        self.strain = np.zeros((ne, 6))  # (Γ − Γ0, K − K0) at the stiffness points
        self.stress = np.zeros((ne, 6))  # material resultants (N, M)
        self.energy = 0.0

    @property
    def active(self):
        return True

    def pattern(self):
        ne = self.mesh.n_elements
        return (np.broadcast_to(self.edofs[:, :, None], (ne, 12, 12)),
                np.broadcast_to(self.edofs[:, None, :], (ne, 12, 12)))

    def add(self, state, t, r, values):
        m = self.mesh
        energy = element_forces(state.d, state.qP, state.KP, m.conn_t, m.length, m.gamma0,
                                m.kappa0, m.C, self.res, values.reshape(-1, 12, 12),
                                self.strain, self.stress)
        self.energy = float(energy.sum())
        internal = np.zeros_like(r)
        scatter_add(internal, self.edofs, self.res)
        r += internal
        return float(np.linalg.norm(internal))
