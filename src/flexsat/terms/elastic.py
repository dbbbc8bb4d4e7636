"""Elastic term: the rods' internal forces and tangent stiffness S + G (theory (5.8), §6)."""

from collections import namedtuple

import numpy as np

from ..jit import kernel
from ..elements.rod2 import element_forces
from .kernel import Term, add_scaled, register
from .scatter import scatter_add

ElasticParams = namedtuple("ElasticParams", [
    "edofs", "conn_t", "length", "gamma0", "kappa0", "C",  # the mesh
    "res", "strain", "stress", "energy", "internal"])  # outputs and scratch


@kernel
def elastic_kernel(p, s, r, values):
    """Internal force of every element into r, its tangent S + G into values."""
    ne = p.length.shape[0]
    energy = element_forces(s.d, s.qP, s.KP, p.conn_t, p.length, p.gamma0, p.kappa0, p.C, p.res,
                            values.reshape((ne, 12, 12)), p.strain, p.stress)
    p.energy[0] = energy.sum()
    p.internal[:] = 0.0
    scatter_add(p.internal, p.edofs, p.res)
    return add_scaled(r, p.internal)


register(ElasticParams, elastic_kernel)


class Elastic(Term):
    """Internal force of every element and its tangent S + G, by the element's kernel; after
    each evaluation the strains (Γ − Γ0, K − K0), the material resultants (N, M) and the strain
    energy of the configuration."""

    name = "elastic"
    kernel = staticmethod(elastic_kernel)

    def __init__(self, mesh, model, integrator):
        self.mesh = mesh
        ne = mesh.n_elements
        self.edofs = mesh.element_dofs()
        self.params = ElasticParams(
            self.edofs, mesh.conn_t, mesh.length, mesh.gamma0, mesh.kappa0, mesh.C,
            np.zeros((ne, 12)), np.zeros((ne, 6)), np.zeros((ne, 6)), np.zeros(1),
            np.zeros(mesh.n_dofs))
        self.strain, self.stress = self.params.strain, self.params.stress

    @property
    def energy(self):
        return float(self.params.energy[0])

    def pattern(self):
        ne = self.mesh.n_elements
        return (np.broadcast_to(self.edofs[:, :, None], (ne, 12, 12)),
                np.broadcast_to(self.edofs[:, None, :], (ne, 12, 12)))
