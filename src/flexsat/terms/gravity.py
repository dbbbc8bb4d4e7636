"""Gravity of a central body on the near field, at the inertia points (theory §11)."""

from collections import namedtuple

import numpy as np

from ..gravity import (EXACT, FULL, TAYLOR2, gravity_forces, j2_forces, midpoint_gravity_forces,
                       midpoint_j2_forces)
from ..jit import kernel
from .kernel import Term, register

GravityParams = namedtuple("GravityParams", [
    "law", "mu", "j2", "mass", "N", "slot_t",  # the law, μ J2 R² and the inertia points
    "x", "force", "stiffness", "potential", "part"])  # scratch and outputs
MidpointGravityParams = namedtuple("MidpointGravityParams", [
    "mu", "j2", "mass", "N", "slot_t", "coefficients",  # μ J2 R², the points; the step h
    "y_n", "y", "force", "stiffness", "potential", "part"])  # scratch and outputs


@kernel
def point_positions(N, slot_t, d, origin, x):
    """x_p = origin + Σ_I N_I(p) d_I at every inertia point."""
    for k in range(x.shape[0]):
        for i in range(3):
            x[k, i] = origin[i] + N[k, 0] * d[slot_t[k, 0], i] + N[k, 1] * d[slot_t[k, 1], i]


@kernel
def scatter_point_forces(N, slot_t, force, stiffness, r, part, values):
    """Residual −Σ N_I f at the inertia points into r and the load stiffness N_I N_J K into
    values as blocks (n, 2, 2, 3, 3) (theory (11.2)); part: scratch of r's size."""
    part[:] = 0.0
    for k in range(force.shape[0]):
        for a in range(2):
            dof = 3 * slot_t[k, a]
            for i in range(3):
                part[dof + i] += N[k, a] * force[k, i]
            for b in range(2):
                base = ((k * 2 + a) * 2 + b) * 9
                w = N[k, a] * N[k, b]
                for i in range(3):
                    for j in range(3):
                        values[base + 3 * i + j] = w * stiffness[k, i, j]
    for i in range(r.size):
        r[i] -= part[i]


@kernel
def gravity_kernel(p, s, r, values):
    """The chosen law at the inertia points x_p relative to the frame origin Z."""
    point_positions(p.N, p.slot_t, s.d, np.zeros(3), p.x)
    p.potential[0] = gravity_forces(p.x, s.Z, p.mu, p.mass, p.law, p.force, p.stiffness)
    if p.j2 != 0.0:
        p.potential[0] += j2_forces(p.x, s.Z, p.j2, p.mass, p.law, p.force, p.stiffness)
    scatter_point_forces(p.N, p.slot_t, p.force, p.stiffness, r, p.part, values)
    return 0.0


@kernel
def midpoint_gravity_kernel(p, s, r, values):
    """The point law's discrete gradient between the absolute positions y_n = Z_n + x_n and
    y = Z + x of the step, Z_n = Z − h V (theory (11.13)), and J2's (11.36); the point law and
    J2 at y while no step is under way (initial accelerations)."""
    h = p.coefficients[0]
    point_positions(p.N, p.slot_t, s.d, s.Z, p.y)
    if h == 0.0:
        p.potential[0] = gravity_forces(p.y, np.zeros(3), p.mu, p.mass, FULL, p.force,
                                        p.stiffness)
        if p.j2 != 0.0:
            p.potential[0] += j2_forces(p.y, np.zeros(3), p.j2, p.mass, FULL, p.force,
                                        p.stiffness)
    else:
        point_positions(p.N, p.slot_t, s.d_n, s.Z - h * s.V, p.y_n)
        p.potential[0] = midpoint_gravity_forces(p.y_n, p.y, p.mu, p.mass, p.force,
                                                 p.stiffness)
        if p.j2 != 0.0:
            p.potential[0] += midpoint_j2_forces(p.y_n, p.y, p.j2, p.mass, p.force,
                                                 p.stiffness)
    scatter_point_forces(p.N, p.slot_t, p.force, p.stiffness, r, p.part, values)
    return 0.0


register(GravityParams, gravity_kernel)
register(MidpointGravityParams, midpoint_gravity_kernel)


class CentralGravity(Term):
    """Tidal gravity in the floating frame (taylor2 or exact), or the full point law in the
    inertial frame, with its symmetric load stiffness N_I N_J K_g; with the energy–momentum
    scheme the point law's discrete gradient at the absolute positions, in either frame; J2's
    beside each."""

    name = "gravity"

    def __init__(self, mesh, model, integrator):
        self.mesh = mesh
        orbit = model.orbit
        midpoint = getattr(integrator, "midpoint", False)
        self.law = None if orbit is None else FULL if model.analysis.frame == "inertial" or \
            midpoint else {"taylor2": TAYLOR2, "exact": EXACT}[orbit["gravity"]]
        ip = mesh.inertia
        n = len(ip)
        self.dofs = mesh.dofs_t(ip.slot_t)  # (n, 2, 3)
        j2 = orbit["mu"] * orbit["J2"] * orbit["body_radius"] ** 2 \
            if orbit and orbit.get("J2") else 0.0
        points = (orbit["mu"] if orbit else 0.0, j2, ip.weight * ip.rhoA, ip.N, ip.slot_t)
        outputs = (np.zeros((n, 3)), np.zeros((n, 3, 3)), np.zeros(1), np.zeros(mesh.n_dofs))
        if midpoint:
            self.kernel = midpoint_gravity_kernel
            self.params = MidpointGravityParams(*points, integrator.coefficients,
                                                np.zeros((n, 3)), np.zeros((n, 3)), *outputs)
        else:
            self.kernel = gravity_kernel
            self.params = GravityParams(-1 if self.law is None else self.law, *points,
                                        np.zeros((n, 3)), *outputs)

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
