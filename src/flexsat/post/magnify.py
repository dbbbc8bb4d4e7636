"""Magnified views (``--magnify F``, ``--relative-to BODY``): the deflection from a rigid motion of
the structure drawn F times larger, so that millimetres of boom bending show beside a slew of
tens of degrees (theory §16.11).

The rigid motion is the mass-weighted least-squares fit of the whole structure at each step: its
centre of mass and the rotation of the polar decomposition of the mass-weighted correlation
(16.36)-(16.38), or, with ``relative_to``, the recorded motion of a named rigid body, the view
then riding in that body's frame (16.40). The fit's masses are the mesh's lumped nodal masses
(beams, ``[[masses]]``, the bodies' masses at their centres) and the bodies' inertia, from the
model text that the results file keeps.
"""

from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import ModelError
from ..mesh import build_mesh
from ..model import loads_model
from .bodies import attachments, body_series, spring_points
from .data import dataset, fail, model_table


@dataclass
class RigidMotion:
    """x_rig(X) = c + R (X − X̄) at every step: c (n, 3), R (n, 3, 3), X̄ (3,); ``factor`` F;
    ``body`` the body whose frame the view rides in (None: the fit, in the view's axes)."""

    centre: np.ndarray
    rotation: np.ndarray
    origin: np.ndarray
    factor: float
    body: str | None

    def _at(self, k, x):
        if k is None:
            k = slice(0, len(x))
        return self.centre[k], self.rotation[k]

    def deflection(self, X, x, k=None):
        """The true deflection of points with reference ``X`` (p, 3) at positions ``x``
        ((n, p, 3), or (p, 3) at step ``k``) from the rigid motion: x − x_rig (16.39), or in
        the body's frame u = Rᵀ(x − c) + X̄ − X (16.40)."""
        c, R = self._at(k, x)
        x = np.asarray(x, float)
        if self.body is None:
            rigid = c[..., None, :] + np.einsum("...ij,pj->...pi", R, X - self.origin)
            return x - rigid
        return np.einsum("...ji,...pj->...pi", R, x - c[..., None, :]) + (self.origin - X)

    def draw(self, X, x, k=None):
        """Where the view draws those points: x_rig + F (x − x_rig) = x + (F − 1)(x − x_rig)
        (16.39), or X + F u in the body's frame (16.40)."""
        u = self.deflection(X, x, k)
        if self.body is None:
            return np.asarray(x, float) + (self.factor - 1.0) * u
        return X + self.factor * u

    def text(self):
        """How the view is magnified, for a title ("" for a body's frame at F = 1)."""
        scale = f"deflection × {self.factor:g}"
        if self.body is None:
            return f"{scale} from the structure's rigid fit"
        return f"{scale} from the motion of body {self.body}" if self.factor != 1.0 else ""


def rigid_fit(m, X, x, bodies=()):
    """The mass-weighted least-squares rigid motion of points of masses ``m`` (s,), reference
    ``X`` (s, 3), positions ``x`` (n, s, 3): c = Σ m x / M, X̄ = Σ m X / M (16.37) and R the
    rotation of the polar decomposition of H (16.38); ``bodies``: (R_b (n, 3, 3), E_b (3, 3))
    of each rigid body, adding its spread of mass E_b = ½ tr(J_b) 1 − J_b turned by R_b."""
    M = float(m.sum())
    c, Xbar = np.einsum("s,ksi->ki", m, x) / M, m @ X / M
    H = np.einsum("s,ksi,sj->kij", m, x - c[:, None, :], X - Xbar)  # (16.38)
    for R_b, E_b in bodies:
        H += R_b @ E_b
    U, _, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(U @ Vt))
    d[d == 0] = 1.0
    D = np.zeros((len(H), 3, 3))
    D[:, 0, 0] = D[:, 1, 1] = 1.0
    D[:, 2, 2] = d
    return c, U @ D @ Vt, Xbar


def _factor(results, magnify):
    """F from ``--magnify``: a finite positive number."""
    try:
        F = float(magnify)
    except (TypeError, ValueError):
        fail(results, "--magnify", f"{magnify!r} is not a number")
    if not np.isfinite(F) or F <= 0.0:
        fail(results, "--magnify", f"{magnify!r} is not a positive factor (F > 0; 1 draws the "
             "true shape)")
    return F


def _mesh(results, option):
    """The mesh of the model text that the file keeps (its masses and reference)."""
    text = str(results.attrs.get("model", ""))
    if not text.strip():
        fail(results, option, "the file keeps no model text, which the magnified view needs "
             "(the structure's masses and reference)")
    try:
        return build_mesh(loads_model(text, file=str(results.file.filename)))
    except ModelError as exc:
        fail(results, option, f"the model text the file keeps does not load ({exc})")


def _centres(results, field, kind):
    """{body: (its centre as ``field`` shows it (n, 3), its rotation matrices (n, 3, 3))}."""
    return {b.name: (b.centre, Rotation.from_quat(b.rotation).as_matrix() if len(b.rotation)
                     else np.empty((0, 3, 3))) for b in body_series(results, field, kind)}


def _structure_fit(results, field, kind, F):
    """The rigid fit of the whole structure (16.36)-(16.38) at the steps every beam and body
    holds."""
    mesh = _mesh(results, "--magnify")
    if sorted(mesh.beams) != sorted(results.beams) or list(mesh.bodies.names) != list(
            results.bodies):
        fail(results, "--magnify", "the file's beams or bodies differ from those of the model "
             "text it keeps")
    beams = {name: dataset(results, f"beams/{name}/{field}", kind) for name in results.beams}
    centres = list(_centres(results, field, kind).values())
    n = min([len(results.time)] + [len(b) for b in beams.values()]
            + [len(c) for c, _ in centres])
    x = np.zeros((n, len(mesh.X), 3))
    for name, b in beams.items():
        if b.shape[1] != len(mesh.beams[name].slot_t):
            fail(results, "--magnify", f"beam {name!r} has other nodes than in the model text")
        x[:, mesh.beams[name].slot_t] = b[:n]
    spread, inertia = [], mesh.inertia.J[len(mesh.inertia) - len(centres):]  # the bodies' J_C
    for slot, (c, R), J in zip(mesh.bodies.slot_t, centres, inertia):
        x[:, slot] = c[:n]
        spread.append((R[:n], 0.5 * np.trace(J) * np.eye(3) - J))  # ∫ r0 r0ᵀ dm (16.38)
    c, R, Xbar = rigid_fit(mesh.lumped_mass, mesh.X, x, spread)
    return RigidMotion(c, R, Xbar, F, None)


def _model_bodies(results):
    return model_table(results).get("bodies", [])


def _body_motion(results, field, kind, name, F):
    """Body ``name``'s recorded motion, x_C + R_C (X − X_C) (13.10)."""
    if name not in results.bodies:
        fail(results, "--relative-to", f"no body {name!r} in the file"
             + (f" (it has {', '.join(results.bodies)})" if results.bodies else
                " (it has no [[bodies]])"))
    if field != "position":
        fail(results, "--relative-to", "the view rides in the body's frame, so --observer "
             "floating does not apply")
    entry = next((b for b in _model_bodies(results) if str(b.get("name")) == name), None)
    if entry is None or "center" not in entry:
        fail(results, "--relative-to", f"the file keeps no model text with body {name!r}'s "
             "centre, which the view in its frame needs")
    c, R = _centres(results, field, kind)[name]
    return RigidMotion(c, R, np.asarray(entry["center"], float), F, name)


def rigid_motion(results, field, kind, magnify=None, relative_to=None):
    """The view's :class:`RigidMotion` (None: neither option, the true shape)."""
    if magnify is None and relative_to is None:
        return None
    F = 1.0 if magnify is None else _factor(results, magnify)
    if relative_to is not None:
        return _body_motion(results, field, kind, str(relative_to).strip(), F)
    return _structure_fit(results, field, kind, F)


def point_references(results):
    """{point name: reference position} of the model text's points."""
    return {str(k): np.asarray(v, float) for k, v in model_table(results).get("points",
                                                                              {}).items()}


def magnified(motion, results, beams, bodies, springs, traces=None):
    """The beams ((n, k, 3) each, in the file's order), bodies, springs (:mod:`.bodies`) and
    traces ({point: (n, 3)}) as the view ``motion`` draws them."""
    if motion is None:
        return beams, bodies, springs, traces or {}
    n = len(motion.centre)
    refs = point_references(results)
    centres = {str(b["name"]): np.asarray(b["center"], float) for b in _model_bodies(results)}
    reach = attachments(results)
    out_beams = [motion.draw(results.beam(name).reference, b[:n])
                 for name, b in zip(results.beams, beams)]
    out_bodies = []
    for b in bodies:
        X_C = centres[b.name]
        X_P = X_C + reach.get(b.name, ([], np.empty((0, 3))))[1]
        X_A = X_C + np.linalg.norm(b.axes[0, 0] - b.centre[0]) * np.eye(3)  # the axes' ends
        out_bodies.append(replace(b, centre=motion.draw(X_C[None], b.centre[:n, None])[:, 0],
                                  ends=motion.draw(X_P, b.ends[:n]), rotation=b.rotation[:n],
                                  axes=motion.draw(X_A, b.axes[:n])))
    joined = spring_points(results)
    out_springs = [replace(s, ends=motion.draw(np.array([refs[p] for p in joined[s.name]]),
                                               s.ends[:n]), force=s.force[:n],
                           length=s.length[:n]) for s in springs]
    out_traces = {p: motion.draw(refs[p][None], x[:n, None])[:, 0]
                  for p, x in (traces or {}).items()}
    return out_beams, out_bodies, out_springs, out_traces
