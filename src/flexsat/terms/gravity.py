"""Gravity of a central body on the near field, at the inertia points (theory §11)."""

import numpy as np

from ..gravity import EXACT, FULL, TAYLOR2, gravity_forces


class CentralGravity:
    """Tidal gravity in the floating frame (taylor2 or exact), or the full point law in the
    inertial frame, with its symmetric load stiffness N_I N_J K_g."""

    name = "gravity"

    def __init__(self, mesh, model, integrator):
        self.mesh = mesh
        orbit = model.orbit
        self.law = None if orbit is None else FULL if model.analysis.frame == "inertial" else \
            {"taylor2": TAYLOR2, "exact": EXACT}[orbit["gravity"]]
        self.mu = orbit["mu"] if orbit else 0.0
        ip = mesh.inertia
        self.mass = ip.weight * ip.rhoA
        self.dofs = mesh.dofs_t(ip.slot_t)  # (n, 2, 3)
        self.force = np.empty((len(ip), 3))
        self.stiffness = np.empty((len(ip), 3, 3))
        self.potential = 0.0

    @property
    def active(self):
        return self.law is not None

    def pattern(self):
        shape = (len(self.mesh.inertia), 2, 2, 3, 3)
        return (np.broadcast_to(self.dofs[:, :, None, :, None], shape),
                np.broadcast_to(self.dofs[:, None, :, None, :], shape))

    def add(self, state, t, r, values):
        """Residual −Σ N_I f_g and load stiffness N_I N_J K_g (theory (11.2))."""
        ip = self.mesh.inertia
        x = np.einsum("pi,pij->pj", ip.N, state.d[ip.slot_t])
        self.potential = gravity_forces(x, state.Z, self.mu, self.mass, self.law, self.force,
                                        self.stiffness)
        r -= np.bincount(self.dofs.ravel(), (ip.N[:, :, None] * self.force[:, None, :]).ravel(),
                         minlength=self.mesh.n_dofs)
        blocks = ip.N[:, :, None, None, None] * ip.N[:, None, :, None, None] * \
            self.stiffness[:, None, None]
        values[...] = blocks.ravel()
        return 0.0
