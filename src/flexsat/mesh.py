"""Model → nodes, 2-node elements, reference triads and the DOF map (theory §2.6, §5, §13.1,
§13.5, §13.6).

Every beam node points to a *translation slot* (3 DOFs) and a *rotation slot* (3 DOFs). Beam
ends that meet at a point share both slots (rigid joint) unless a hinge gives each end its own
rotation slot. Global DOFs: translation slot s owns 3s..3s+2, rotation slot r owns
3·n_trans + 3r..3r+2. Everything is a flat NumPy array (structure of arrays).
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import rotations as rot
from .elements import rod2
from .errors import ModelError

GAUSS_XI, GAUSS_W = rod2.INERTIA_RULE  # the element's inertia quadrature on [0, 1]


@dataclass
class BeamNodes:
    """The nodes of one beam, from → to."""

    name: str
    slot_t: np.ndarray  # (k,) translation slot of each node
    slot_r: np.ndarray  # (k,) rotation slot of each node
    q0: np.ndarray  # (k, 4) reference triad Λ0 of each node (quaternion xyzw)
    elements: np.ndarray  # (k-1,) indices of its elements


@dataclass
class InertiaPoints:
    """Points that carry mass and a rotation (theory §5.2): the inertia quadrature points of
    every element (element e owns points g·e … g·e + g − 1, g = len(GAUSS_XI)) followed by the
    concentrated masses."""

    slot_t: np.ndarray  # (n, 2) translation slots interpolated at the point
    slot_r: np.ndarray  # (n, 2) rotation slots interpolated at the point
    N: np.ndarray  # (n, 2) shape-function values
    weight: np.ndarray  # (n,) quadrature weight times element length; 1 for a mass
    rhoA: np.ndarray  # (n,) mass per unit length; the mass for a concentrated mass
    J: np.ndarray  # (n, 3, 3) material rotary inertia (per unit length)
    q0: np.ndarray  # (n, 4) reference rotation

    def __len__(self):
        return len(self.weight)


@dataclass
class Revolutes:
    """Revolute joints: two beam ends with their own rotation slots a, b, whose relative
    rotation is held to the joint axis e by g_i = (R_a e)·(R_b p_i) = 0, p_1, p_2 ⊥ e."""

    slot_a: np.ndarray  # (n,)
    slot_b: np.ndarray  # (n,)
    axis: np.ndarray  # (n, 3) unit axis e in the reference configuration
    normals: np.ndarray  # (n, 2, 3) p_1, p_2


@dataclass
class Bodies:
    """Rigid bodies (theory §13.5): body b owns the translation slot slot_t[b] at its centre
    and the rotation slot slot_r[b]; attachment k holds the point's slots (point_t[k],
    point_r[k]) to body body[k] at the reference offset X_P − X_C (six multipliers each)."""

    names: list
    slot_t: np.ndarray  # (nb,)
    slot_r: np.ndarray  # (nb,)
    body: np.ndarray  # (na,) the body of each attachment
    point_t: np.ndarray  # (na,)
    point_r: np.ndarray  # (na,)
    offset: np.ndarray  # (na, 3) X_P − X_C

    def index(self, name):
        return self.names.index(name)


@dataclass
class Wheels:
    """Reaction wheels (theory §16.10): each turns with the rotation slot of its carrier (a
    point's beam end or a body)."""

    slot_r: np.ndarray  # (n,) the carrier's rotation slot
    axis: np.ndarray  # (n, 3) unit spin axis a0 in the reference configuration
    inertia: np.ndarray  # (n,) I_w about the axis
    speed: np.ndarray  # (n,) initial spin rate relative to the carrier

    def __len__(self):
        return len(self.inertia)


def _carrier(w, point_rot, bodies):
    """The rotation slot that carries wheel w: a body's, or a point's beam end (named at a
    hinge; default the first)."""
    if w.at in bodies.names:
        return int(bodies.slot_r[bodies.index(w.at)])
    return point_rot[w.at][w.beam] if w.beam else next(iter(point_rot[w.at].values()))


def _wheels(wheels, point_rot, bodies):
    return Wheels(
        slot_r=np.array([_carrier(w, point_rot, bodies) for w in wheels], int),
        axis=np.array([_unit(w.axis) for w in wheels], float).reshape(-1, 3),
        inertia=np.array([w.inertia for w in wheels], float),
        speed=np.array([w.speed for w in wheels], float))


@dataclass
class Mesh:
    X: np.ndarray  # (n_trans, 3) reference positions of the translation slots
    n_rot: int
    beams: dict  # name -> BeamNodes
    points: dict  # point name -> translation slot
    point_rot: dict  # point name -> {beam name (None: no beam end there): rotation slot}
    # elements
    conn_t: np.ndarray  # (ne, 2) translation slots
    conn_r: np.ndarray  # (ne, 2) rotation slots
    length: np.ndarray  # (ne,) element length Le (chord)
    q0_mid: np.ndarray  # (ne, 4) reference triad at the stiffness point (midpoint)
    q0_ends: np.ndarray  # (ne, 2, 4) reference triads Λ0 of the element's two nodes
    gamma0: np.ndarray  # (ne, 3) reference strains Γ0 of the discrete reference state
    kappa0: np.ndarray  # (ne, 3) reference curvature K0
    C: np.ndarray  # (ne, 6) diag(GA1, GA2, EA, EI1, EI2, GJ)
    rhoA: np.ndarray  # (ne,)
    J: np.ndarray  # (ne, 3) diagonal of the section inertia
    damping: np.ndarray  # (ne,) stiffness-proportional damping coefficient of the section
    fixed: np.ndarray  # (n_dofs,) bool: DOF held by a clamp or pin
    inertia: InertiaPoints
    revolutes: "Revolutes"
    bodies: Bodies
    wheels: Wheels

    @property
    def n_trans(self):
        return len(self.X)

    @property
    def n_dofs(self):
        """Translations, rotations, then the Lagrange multipliers: two per revolute joint, six
        per body attachment."""
        return self.lambda_offset + self.n_lambda

    @property
    def n_lambda(self):
        return 2 * len(self.revolutes.slot_a) + 6 * len(self.bodies.body)

    @property
    def lambda_offset(self):
        return 3 * (self.n_trans + self.n_rot)

    @property
    def n_elements(self):
        return len(self.length)

    def dofs_t(self, slot):
        return 3 * np.asarray(slot)[..., None] + np.arange(3)

    def dofs_r(self, slot):
        return 3 * (self.n_trans + np.asarray(slot))[..., None] + np.arange(3)

    def describe_dof(self, dof):
        """'beam NAME node k (translation e2)' for a global DOF, for messages."""
        dof = int(dof)
        if dof >= self.lambda_offset:
            k = dof - self.lambda_offset - 2 * len(self.revolutes.slot_a)
            if k < 0:
                return f"revolute joint {(dof - self.lambda_offset) // 2 + 1} (multiplier)"
            return f"body {self.bodies.names[self.bodies.body[k // 6]]!r} attachment " \
                f"{k // 6 + 1} (multiplier)"
        rotation = dof >= 3 * self.n_trans
        slot = (dof - 3 * self.n_trans) // 3 if rotation else dof // 3
        for name, nodes in self.beams.items():
            found = np.flatnonzero((nodes.slot_r if rotation else nodes.slot_t) == slot)
            if found.size:
                return (f"beam {name!r} node {found[0]} "
                        f"({'rotation' if rotation else 'translation'} e{dof % 3 + 1})")
        b = self.bodies
        found = np.flatnonzero((b.slot_r if rotation else b.slot_t) == slot)
        if found.size:
            return (f"body {b.names[found[0]]!r} "
                    f"({'rotation' if rotation else 'translation'} e{dof % 3 + 1})")
        for name, rots in self.point_rot.items():  # a body's point that no beam end occupies
            if None in rots and slot == (rots[None] if rotation else self.points[name]):
                return f"point {name!r} ({'rotation' if rotation else 'translation'} " \
                    f"e{dof % 3 + 1})"
        return f"DOF {dof}"

    def point_of(self, name, beam=None):
        """(translation slot, rotation slot, reference triad) of a point's beam end (`beam`:
        the beam named at a hinge; default the first at the point), or of a body's centre
        (its rotation, the identity triad): where a load acts and a sensor reads."""
        if name in self.bodies.names:
            k = self.bodies.index(name)
            return int(self.bodies.slot_t[k]), int(self.bodies.slot_r[k]), \
                np.array([0.0, 0.0, 0.0, 1.0])
        slot_t, rots = self.points[name], self.point_rot[name]
        beam = beam or next(iter(rots))  # a moment at a hinge names its beam (model check)
        if beam is None:  # a body's point that no beam end occupies: it turns with the body
            return slot_t, rots[None], np.array([0.0, 0.0, 0.0, 1.0])
        nodes = self.beams[beam]
        return slot_t, rots[beam], nodes.q0[0] if nodes.slot_t[0] == slot_t else nodes.q0[-1]

    def driven_slots(self, name):
        """(translation slot, rotation slots (k,)) that a driver at point or body `name`
        holds: a point's every beam end (a hinge's too), a body's own rotation."""
        if name in self.bodies.names:
            k = self.bodies.index(name)
            return int(self.bodies.slot_t[k]), self.bodies.slot_r[[k]].astype(int)
        return self.points[name], np.array(sorted(set(self.point_rot[name].values())), int)

    def element_dofs(self):
        """(ne, 12) global DOFs in element order (u1, θ1, u2, θ2)."""
        t, r = self.dofs_t(self.conn_t), self.dofs_r(self.conn_r)
        return np.concatenate([t[:, 0], r[:, 0], t[:, 1], r[:, 1]], axis=1)

    @cached_property
    def lumped_mass(self):
        """m_I = ∫ A_ρ N_I dS per translation slot (row sums of the consistent mass),
        concentrated masses included."""
        ip = self.inertia
        return np.bincount(ip.slot_t.ravel(), ((ip.weight * ip.rhoA)[:, None] * ip.N).ravel(),
                           minlength=self.n_trans)


def _unit(v):
    return v / np.linalg.norm(v)


def _triad(t3, t1_hint, where):
    q = rot.reference_triad(t3, t1_hint)
    if q is None:
        raise ModelError(f"{where}.t1", "is parallel to the beam axis")
    return q


def _beam_geometry(beam, a, c, where):
    """Node positions and reference triads (k, 3), (k, 4) of one beam."""
    n = beam.elements
    s = np.linspace(0.0, 1.0, n + 1)
    if beam.arc_center is None:
        X = a + s[:, None] * (c - a)
        q = _triad(_unit(c - a), beam.t1, where)
        return X, np.tile(q, (n + 1, 1))
    # circular arc about the centre; the start triad is carried along the arc
    ra, rc = a - beam.arc_center, c - beam.arc_center
    normal = _unit(np.cross(ra, rc))
    angle = np.arctan2(np.linalg.norm(np.cross(ra, rc)), np.dot(ra, rc))
    q_start = _triad(_unit(np.cross(normal, ra)), beam.t1, where)
    X = np.empty((n + 1, 3))
    q = np.empty((n + 1, 4))
    for k, sk in enumerate(s):
        R = rot.expm(sk * angle * normal)
        X[k] = beam.arc_center + R @ ra
        q[k] = rot.quat_mul(rot.quat_exp(sk * angle * normal), q_start)
    X[-1] = c  # exactly on the given end point
    return X, q


def _revolutes(joints, point_rot):
    slots = [list(point_rot[j.at].values()) for j in joints]
    axes = [_unit(j.axis) for j in joints]
    normals = []
    for e in axes:
        p = _unit(np.cross(e, [1.0, 0, 0] if abs(e[0]) < 0.9 else [0, 1.0, 0]))
        normals.append([p, np.cross(e, p)])
    return Revolutes(slot_a=np.array([s[0] for s in slots], int),
                     slot_b=np.array([s[1] for s in slots], int),
                     axis=np.array(axes).reshape(-1, 3),
                     normals=np.array(normals).reshape(-1, 2, 3))


def build_mesh(model):
    """Nodes, elements, reference state and DOF map of a checked model."""
    joints = {j.at: j.type for j in model.joints}
    X, point_slot, point_rot = [], {}, {}
    n_rot = 0
    beams = {}
    conn_t, conn_r, qn = [], [], []
    sec = []

    def end_slots(pname, bname):
        nonlocal n_rot
        if pname not in point_slot:
            point_slot[pname] = len(X)
            X.append(model.points[pname])
            point_rot[pname] = {}
        kind = joints.get(pname, "rigid")
        rots = point_rot[pname]
        if kind in ("hinge", "pin", "revolute") or not rots:  # a pin: a hinge to the ground
            rots[bname] = n_rot
            n_rot += 1
        else:
            rots[bname] = next(iter(rots.values()))
        return point_slot[pname], rots[bname]

    for i, b in enumerate(model.beams, 1):
        Xb, qb = _beam_geometry(b, model.points[b.start], model.points[b.end], f"beams[{i}]")
        k = b.elements + 1
        st, sr = np.empty(k, int), np.empty(k, int)
        st[0], sr[0] = end_slots(b.start, b.name)
        for j in range(1, k - 1):
            st[j], sr[j] = len(X), n_rot
            X.append(Xb[j])
            n_rot += 1
        st[-1], sr[-1] = end_slots(b.end, b.name)
        first = len(conn_t)
        conn_t += [(st[j], st[j + 1]) for j in range(k - 1)]
        conn_r += [(sr[j], sr[j + 1]) for j in range(k - 1)]
        qn += [(qb[j], qb[j + 1]) for j in range(k - 1)]
        sec += [model.sections[b.section]] * (k - 1)
        beams[b.name] = BeamNodes(b.name, st, sr, qb, np.arange(first, first + k - 1))

    # a body's point that no beam end occupies: slots of its own, held to the body (§13.5)
    for p in (p for b in model.bodies for p in b.attach if p not in point_slot):
        point_slot[p], point_rot[p] = len(X), {None: n_rot}
        X.append(model.points[p])
        n_rot += 1
    # every body: a translation slot at its centre and a rotation slot of its own
    body_t = np.arange(len(X), len(X) + len(model.bodies))
    body_r = np.arange(n_rot, n_rot + len(model.bodies))
    X += [b.center for b in model.bodies]
    n_rot += len(model.bodies)
    attached = [(i, p) for i, b in enumerate(model.bodies) for p in b.attach]
    bodies = Bodies(
        names=[b.name for b in model.bodies], slot_t=body_t, slot_r=body_r,
        body=np.array([i for i, _ in attached], int),
        point_t=np.array([point_slot[p] for _, p in attached], int),
        point_r=np.array([next(iter(point_rot[p].values())) for _, p in attached], int),
        offset=np.array([model.points[p] - model.bodies[i].center
                         for i, p in attached]).reshape(-1, 3))
    X = np.array(X, dtype=float)
    conn_t, conn_r, qn = np.array(conn_t), np.array(conn_r), np.array(qn)
    ne = len(conn_t)
    dx = X[conn_t[:, 1]] - X[conn_t[:, 0]]
    length = np.linalg.norm(dx, axis=1)
    q0_mid, q0_gauss = np.empty((ne, 4)), np.empty((ne, len(GAUSS_XI), 4))
    gamma0, kappa0 = np.empty((ne, 3)), np.empty((ne, 3))
    for e in range(ne):
        # geodesic interpolation of the nodal reference triads: Λ0(ξ) = Λ0_1 exp[ξ φ0]
        phi = rot.quat_log(rot.quat_mul(rot.quat_conj(qn[e, 0]), qn[e, 1]))
        q0_mid[e] = rot.quat_mul(qn[e, 0], rot.quat_exp(0.5 * phi))
        for g in range(len(GAUSS_XI)):
            q0_gauss[e, g] = rot.quat_mul(qn[e, 0], rot.quat_exp(GAUSS_XI[g] * phi))
        kappa0[e] = phi / length[e]
        gamma0[e] = rot.quat_to_matrix(q0_mid[e]).T @ dx[e] / length[e] - np.array([0, 0, 1.0])
    revolute_joints = [j for j in model.joints if j.type == "revolute"]
    rhoA, J = np.array([s.rhoA for s in sec]), np.array([s.J for s in sec])
    # the concentrated inertia points: the masses at their points, the bodies at their centres
    # (a mass at a body: at the body's centre, turning with it)
    masses = model.masses + model.bodies
    names = [b.name for b in model.bodies]
    at = [(body_t[names.index(ms.at)], body_r[names.index(ms.at)]) if ms.at in names else
          (point_slot[ms.at], next(iter(point_rot[ms.at].values()))) for ms in model.masses]
    mass_t = np.array([s for s, _ in at] + list(body_t), int)
    mass_r = np.array([r for _, r in at] + list(body_r), int)
    mass_J = np.array([np.zeros((3, 3)) if ms.inertia is None else ms.inertia
                       for ms in masses]).reshape(-1, 3, 3)
    ng = len(GAUSS_XI)
    inertia = InertiaPoints(
        slot_t=np.concatenate([np.repeat(conn_t, ng, axis=0), np.stack([mass_t] * 2, 1)]),
        slot_r=np.concatenate([np.repeat(conn_r, ng, axis=0), np.stack([mass_r] * 2, 1)]),
        N=np.concatenate([np.tile(np.stack([1 - GAUSS_XI, GAUSS_XI], 1), (ne, 1)),
                          np.tile([1.0, 0.0], (len(masses), 1))]),
        weight=np.concatenate([np.outer(length, GAUSS_W).ravel(), np.ones(len(masses))]),
        rhoA=np.concatenate([np.repeat(rhoA, ng), [ms.mass for ms in masses]]),
        J=np.concatenate([np.repeat(np.array([np.diag(j) for j in J]), ng, axis=0), mass_J]),
        q0=np.concatenate([q0_gauss.reshape(-1, 4), np.tile([0.0, 0.0, 0.0, 1.0],
                                                            (len(masses), 1))]),
    )
    mesh = Mesh(
        X=X, n_rot=n_rot, beams=beams, points=point_slot, point_rot=point_rot,
        conn_t=conn_t, conn_r=conn_r, length=length, q0_mid=q0_mid, q0_ends=qn, gamma0=gamma0,
        kappa0=kappa0, C=np.array([s.C for s in sec]), rhoA=rhoA, J=J,
        damping=np.array([s.damping for s in sec], float),
        fixed=np.zeros(3 * (len(X) + n_rot) + 2 * len(revolute_joints) + 6 * len(attached),
                       bool),
        inertia=inertia, revolutes=_revolutes(revolute_joints, point_rot), bodies=bodies,
        wheels=_wheels(model.wheels, point_rot, bodies),
    )
    for pname, kind in joints.items():
        if kind in ("clamp", "pin"):
            mesh.fixed[mesh.dofs_t(point_slot[pname])] = True
        if kind == "clamp":
            for r in set(point_rot[pname].values()):
                mesh.fixed[mesh.dofs_r(r)] = True
    for dr in model.drivers:  # held like a clamp, moved by the driver (drivers.py)
        slot_t, slot_r = mesh.driven_slots(dr.at)
        mesh.fixed[mesh.dofs_t(slot_t)] = True
        mesh.fixed[mesh.dofs_r(slot_r).ravel()] = True
    return mesh
