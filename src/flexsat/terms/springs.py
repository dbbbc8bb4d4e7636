"""Translational spring–dampers between two points or bodies' centres (theory §16.9): the
tension T = k (ℓ − ℓ0) + c ℓ̇ along the line e = (x_B − x_A)/ℓ, with its exact tangent.

The rate ℓ̇ = e·(v_B − v_A) takes the velocities of the integrator's closed form of the trial
configuration (v = c_vel (d − d_n) + v⁰, affine in the trial positions), so its tangent is
exact in the step under way; with no step under way (statics, the initial accelerations) the
spring is elastic only — the initial motion of a model is rigid, so ℓ̇ = 0 there. With the
energy–momentum schemes the force is the discrete gradient of the step (theory (16.26)): its
work over the step is exactly the change of ½k(ℓ − ℓ0)², and its damping part dissipates
c ((ℓ_{n+1} − ℓ_n)/h)² h. Named operator "damping": c e⊗e between the two points.
"""

from collections import namedtuple

import numpy as np

from ..jit import kernel
from .kernel import Term, add_scaled, register

SpringParams = namedtuple("SpringParams", [
    "slots", "k", "c", "rest",  # the springs: translation slots (n, 2), k, c, ℓ0
    "rate_step",  # [c_vel, on]: v = c_vel (d − d_n) + v⁰ in the step under way (on = 1)
    "v0",  # (n, 2, 3) v⁰ of the two ends: the closed form's velocity at d = d_n
    "tangent", "part"])  # scratch: (3, 3), residual
MidpointSpringParams = namedtuple("MidpointSpringParams", [
    "slots", "k", "c", "rest", "coefficients",  # the springs; the scheme's step h
    "tangent", "part"])  # scratch


@kernel
def _separation(d, a, b, out):
    """out = d_b − d_a; its length."""
    for i in range(3):
        out[i] = d[b, i] - d[a, i]
    return np.sqrt(out @ out)


@kernel
def _scatter_pair(i, a, b, force, G, part, values):
    """+force at b, −force at a into part; the blocks ±G of spring i (pattern (n, 2, 2, 3, 3):
    G at (a, a) and (b, b), −G at (a, b) and (b, a))."""
    for k in range(3):
        part[3 * b + k] += force[k]
        part[3 * a + k] -= force[k]
    for p in range(2):
        for q in range(2):
            base = ((i * 2 + p) * 2 + q) * 9
            sign = 1.0 if p == q else -1.0
            for k in range(3):
                for m in range(3):
                    values[base + 3 * k + m] = sign * G[k, m]


@kernel
def _point_law(k, rest, d, a, b, delta, e, G):
    """The elastic tension k (ℓ − ℓ0) of the separation d_b − d_a (into delta, its direction
    into e) and its tangent k(1 − ℓ0/ℓ)(1 − e⊗e) + k e⊗e into G (theory (16.23)); ℓ."""
    length = _separation(d, a, b, delta)
    for m in range(3):
        e[m] = delta[m] / length
    stretch = k * (1.0 - rest / length)
    for m in range(3):
        for n in range(3):
            G[m, n] = (k - stretch) * e[m] * e[n] + (stretch if m == n else 0.0)
    return length


@kernel
def spring_kernel(p, s, r, values):
    """T e at B, −T e at A (theory (16.22)); the tangent (theory (16.23), (16.24))."""
    delta, e, u, g = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    G = p.tangent
    c_vel, on = p.rate_step[0], p.rate_step[1]
    p.part[:] = 0.0
    for i in range(p.k.shape[0]):
        a, b, c = p.slots[i, 0], p.slots[i, 1], p.c[i]
        length = _point_law(p.k[i], p.rest[i], s.d, a, b, delta, e, G)
        tension = p.k[i] * (length - p.rest[i])
        if on != 0.0 and c != 0.0:
            for m in range(3):  # u = v_B − v_A of the closed form
                u[m] = c_vel * (s.d[b, m] - s.d_n[b, m] - s.d[a, m] + s.d_n[a, m]) + \
                    p.v0[i, 1, m] - p.v0[i, 0, m]
            rate = e @ u
            tension += c * rate
            for m in range(3):  # ∂ℓ̇/∂Δ = (u − ℓ̇ e)/ℓ + c_vel e
                g[m] = (u[m] - rate * e[m]) / length + c_vel * e[m]
            for m in range(3):
                for n in range(3):
                    G[m, n] += c * (e[m] * g[n] + rate / length * (
                        (1.0 if m == n else 0.0) - e[m] * e[n]))
        _scatter_pair(i, a, b, tension * e, G, p.part, values)
    return add_scaled(r, p.part)


@kernel
def midpoint_spring_kernel(p, s, r, values):
    """The discrete gradient of the step (theory (16.26), (16.28)): φ Δ̄ at B, −φ Δ̄ at A with
    Δ̄ the midpoint separation; the elastic point law while no step is under way."""
    h = p.coefficients[0]
    delta, delta_n, mid, e, force = np.empty(3), np.empty(3), np.empty(3), np.empty(3), \
        np.empty(3)
    G = p.tangent
    p.part[:] = 0.0
    for i in range(p.k.shape[0]):
        a, b, k, c = p.slots[i, 0], p.slots[i, 1], p.k[i], p.c[i]
        length = _point_law(k, p.rest[i], s.d, a, b, delta, e, G)
        if h == 0.0:
            _scatter_pair(i, a, b, k * (length - p.rest[i]) * e, G, p.part, values)
            continue
        length_n = _separation(s.d_n, a, b, delta_n)
        mean = 0.5 * (length + length_n)
        phi = k * (mean - p.rest[i]) / mean + c * (length - length_n) / (h * mean)
        dphi = 0.5 * k * p.rest[i] / mean ** 2 + c / (h * mean) - \
            0.5 * c * (length - length_n) / (h * mean ** 2)
        for m in range(3):
            mid[m] = 0.5 * (delta[m] + delta_n[m])
            force[m] = phi * mid[m]
        for m in range(3):
            for n in range(3):
                G[m, n] = dphi * mid[m] * e[n] + (0.5 * phi if m == n else 0.0)
        _scatter_pair(i, a, b, force, G, p.part, values)
    return add_scaled(r, p.part)


register(SpringParams, spring_kernel)
register(MidpointSpringParams, midpoint_spring_kernel)


class Springs(Term):
    """The model's ``[[springs]]``: forces and tangent (pattern: the blocks (n, 2, 2, 3, 3)
    between the two points of each), their energy, tension and length for the results."""

    name = "springs"

    def __init__(self, mesh, model, integrator):
        self.mesh, self.integrator = mesh, integrator
        springs = model.springs
        n = len(springs)
        self.names = [sp.name for sp in springs]
        # a point's translation slot, or a body's centre (held to its points, theory §13.5)
        self.slots = np.array([[mesh.point_of(p)[0] for p in sp.between] for sp in springs],
                              int).reshape(n, 2)
        self.k = np.array([sp.stiffness for sp in springs], float)
        self.c = np.array([sp.damping for sp in springs], float)
        reference = np.linalg.norm(mesh.X[self.slots[:, 1]] - mesh.X[self.slots[:, 0]], axis=1)
        self.rest = np.array([ref if sp.rest_length is None else sp.rest_length
                              for sp, ref in zip(springs, reference)], float)
        self.dofs = mesh.dofs_t(self.slots)  # (n, 2, 3)
        scratch = (np.zeros((3, 3)), np.zeros(mesh.n_dofs))
        if getattr(integrator, "midpoint", False):
            self.kernel = midpoint_spring_kernel
            self.params = MidpointSpringParams(self.slots, self.k, self.c, self.rest,
                                               integrator.coefficients, *scratch)
        else:
            self.kernel = spring_kernel
            self.params = SpringParams(self.slots, self.k, self.c, self.rest, np.zeros(2),
                                       np.zeros((n, 2, 3)), *scratch)
        self.operators = {"damping": self.damping_values}

    @property
    def active(self):
        return len(self.k) > 0

    def pattern(self):
        shape = (len(self.k), 2, 2, 3, 3)
        return (np.broadcast_to(self.dofs[:, :, None, :, None], shape),
                np.broadcast_to(self.dofs[:, None, :, None, :], shape))

    def prepare(self, state, t):
        """The closed form's velocity v⁰ of the two ends at d = d_n, and c_vel = ∂v/∂d."""
        ig, p = self.integrator, self.params
        if getattr(ig, "midpoint", False):
            return
        if ig is None or ig.h is None:
            p.rate_step[1] = 0.0
            return
        v0 = ig.rates(state.d_n, state.d_n, state.v, state.a)[1]
        p.v0[...] = v0[self.slots]
        p.rate_step[:] = ig.c_vel, 1.0

    def damping_values(self, state, t):
        """The damping operator D = ∂(forces)/∂(velocity): the blocks ±c e⊗e (theory (16.25))."""
        delta = state.d[self.slots[:, 1]] - state.d[self.slots[:, 0]]
        e = delta / np.linalg.norm(delta, axis=1)[:, None]
        block = self.c[:, None, None] * e[:, :, None] * e[:, None, :]
        sign = np.array([[1.0, -1.0], [-1.0, 1.0]])
        return (sign[None, :, :, None, None] * block[:, None, None]).ravel()

    def lengths_and_tensions(self, state, v):
        """(ℓ, T) of every spring at `state` with the nodal velocities v (zero in statics)."""
        delta = state.d[self.slots[:, 1]] - state.d[self.slots[:, 0]]
        length = np.linalg.norm(delta, axis=1)
        rate = np.einsum("ni,ni->n", delta, v[self.slots[:, 1]] - v[self.slots[:, 0]]) / length
        return length, self.k * (length - self.rest) + self.c * rate

    def energy(self, state):
        """Σ ½ k (ℓ − ℓ0)² (theory (16.21))."""
        length, _ = self.lengths_and_tensions(state, np.zeros_like(state.d))
        return float(0.5 * self.k @ (length - self.rest) ** 2)
