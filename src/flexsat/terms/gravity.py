"""Gravity of a central body on the near field, at the inertia points (theory §11)."""

from collections import namedtuple

import numpy as np

from ..jit import kernel
from ..gravity import EXACT, FULL, TAYLOR2, gravity_forces
from .kernel import Term, register

GravityParams = namedtuple("GravityParams", [
    "law", "mu", "mass", "N", "slot_t",  # the law and the inertia points
    "x", "force", "stiffness", "potential", "part"])  # scratch and outputs


@kernel
def gravity_kernel(p, s, r, values):
    """Residual −Σ N_I f_g at the inertia points and the load stiffness N_I N_J K_g
    (theory (11.2)), into values as blocks (n, 2, 2, 3, 3)."""
    n = p.mass.shape[0]
    for k in range(n):
        for i in range(3):
            p.x[k, i] = p.N[k, 0] * s.d[p.slot_t[k, 0], i] + p.N[k, 1] * s.d[p.slot_t[k, 1], i]
    p.potential[0] = gravity_forces(p.x, s.Z, p.mu, p.mass, p.law, p.force, p.stiffness)
    p.part[:] = 0.0
    for k in range(n):
        for a in range(2):
            dof = 3 * p.slot_t[k, a]
            for i in range(3):
                p.part[dof + i] += p.N[k, a] * p.force[k, i]
            for b in range(2):
                base = ((k * 2 + a) * 2 + b) * 9
                w = p.N[k, a] * p.N[k, b]
                for i in range(3):
                    for j in range(3):
                        values[base + 3 * i + j] = w * p.stiffness[k, i, j]
    for i in range(r.size):
        r[i] -= p.part[i]
    return 0.0


register(GravityParams, gravity_kernel)


class CentralGravity(Term):
    """Tidal gravity in the floating frame (taylor2 or exact), or the full point law in the
    inertial frame, with its symmetric load stiffness N_I N_J K_g."""

    name = "gravity"
    kernel = staticmethod(gravity_kernel)

    def __init__(self, mesh, model, integrator):
        self.mesh = mesh
        orbit = model.orbit
        self.law = None if orbit is None else FULL if model.analysis.frame == "inertial" else \
            {"taylor2": TAYLOR2, "exact": EXACT}[orbit["gravity"]]
        ip = mesh.inertia
        n = len(ip)
        self.dofs = mesh.dofs_t(ip.slot_t)  # (n, 2, 3)
        self.params = GravityParams(
            -1 if self.law is None else self.law, orbit["mu"] if orbit else 0.0,
            ip.weight * ip.rhoA, ip.N, ip.slot_t, np.zeros((n, 3)), np.zeros((n, 3)),
            np.zeros((n, 3, 3)), np.zeros(1), np.zeros(mesh.n_dofs))
        self.mu, self.mass = self.params.mu, self.params.mass
        self.force, self.stiffness = self.params.force, self.params.stiffness

    @property
    def active(self):
        return self.law is not None

    @property
    def potential(self):
        return float(self.params.potential[0])

    def pattern(self):
        shape = (len(self.mesh.inertia), 2, 2, 3, 3)
        return (np.broadcast_to(self.dofs[:, :, None, :, None], shape),
                np.broadcast_to(self.dofs[:, None, :, None, :], shape))
