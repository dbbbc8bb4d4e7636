"""Orbit post-processing of a satellite run: the libration angle of a beam against the local
vertical, the rigid-body pitch equation of the whole structure for comparison (theory §18), and
the osculating orbit of the far field (Z, Ż)."""

import numpy as np

from ..results.settings import setting
from .data import beam_names, dataset, fail, orbit_mu, steps


def libration_angle(Z, chord):
    """λ: the signed angle about e3 from the local vertical Z/|Z| to ``chord``, in radians;
    ``Z`` and ``chord`` (..., 3)."""
    Z, chord = np.asarray(Z, dtype=float), np.asarray(chord, dtype=float)
    p = Z / np.linalg.norm(Z, axis=-1, keepdims=True)
    return np.arctan2(np.cross(p, chord)[..., 2], np.einsum("...i,...i->...", p, chord))


def fold_degrees(angle):
    """An angle in degrees folded into (−90°, 90°]: the beam is symmetric, so λ and λ ± 180°
    are the same attitude."""
    return 90.0 - np.mod(90.0 - np.asarray(angle, dtype=float), 180.0)


def libration_series(results, beam=None):
    """(t, λ) of every written step: λ, in radians, the :func:`libration_angle` of the beam's
    chord (first to last node; default beam: the file's first); needs a run with an [orbit]."""
    orbit_mu(results, "libration")
    beam = beam or beam_names(results, "libration")[0]
    x = dataset(results, f"beams/{beam}/position", "libration")
    Z = dataset(results, "frame/position", "libration")
    n = steps(results, x, Z)
    return results.time[:n], libration_angle(Z[:n], x[:n, -1] - x[:n, 0])


def pitch_inertia(results, beam, kind="--reference"):
    """(σ, φ0) of the rigid pitch equation (18.4): σ = (B − A)/C from the inertia of the whole
    reference structure about its centre of mass (/settings; for files without them, from the
    model text), A about the principal axis in the orbit plane nearest the beam's chord, B
    about the other, C about e3; φ0 the chord's angle from that axis (18.5). The orbit normal
    e3 must be a principal axis."""
    inertia = setting(results.file, "", "inertia")
    if inertia is None:
        inertia = _text_inertia(results, kind)
    inertia = np.asarray(inertia, dtype=float)
    if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)) or inertia[2, 2] <= 0:
        fail(results, kind, "the file's inertia about the centre of mass is not usable")
    if np.abs(inertia[2, :2]).max() > 1e-9 * np.trace(inertia):
        fail(results, kind, "the pitch reference needs the orbit normal e3 to be a principal "
             f"axis of the structure's inertia (I13, I23 = {inertia[2, 0]:.6g}, "
             f"{inertia[2, 1]:.6g})")
    values, axes = np.linalg.eigh(inertia[:2, :2])
    reference = dataset(results, f"beams/{beam}/reference", kind)
    chord = reference[-1, :2] - reference[0, :2]
    offsets = [float(fold_degrees(np.degrees(np.arctan2(chord[1], chord[0])
                                             - np.arctan2(a[1], a[0])))) for a in axes.T]
    k = int(np.argmin(np.abs(offsets)))  # the in-plane principal axis nearest the chord
    sigma = (values[1 - k] - values[k]) / inertia[2, 2]
    return float(sigma), float(np.radians(offsets[k]))


def _text_inertia(results, kind):
    """The reference inertia about the centre of mass from the model text a file of an earlier
    version keeps (the mesh built again)."""
    from ..mesh import build_mesh
    from ..model import loads_model
    from ..properties import mass_properties

    text = str(results.attrs.get("model", ""))
    if not text:
        fail(results, kind, "the file keeps neither /settings nor a model text, which the "
             "structure's inertia comes from")
    return mass_properties(build_mesh(loads_model(text))).inertia


def libration_reference(results, t=None, beam=None):
    """λ(t) in radians of the rigid-body pitch equation (18.4) in the chord's angle,

        λ̈ = −(3μ σ / (2|Z|³)) sin 2(λ − φ0),

    σ and φ0 of the whole structure's reference inertia (:func:`pitch_inertia`; a bare rod:
    σ = 1, φ0 = 0, the seed's (18.1)), with |Z(t)| interpolated (cubic spline) from the
    file's far field, integrated by ``solve_ivp`` (rtol 1e-10) from the file's λ(0) and
    λ̇(0) = ω(0) − |Ż(0)|/|Z(0)|, where ω(0) is the beam chord's own initial turn rate about e3
    (zero for a beam at rest in the inertial frame). ``t``: where to evaluate it (default: the
    written times)."""
    from scipy.integrate import solve_ivp
    from scipy.interpolate import CubicSpline

    mu = orbit_mu(results, "libration")
    beam = beam or beam_names(results, "libration")[0]
    times, lam = libration_series(results, beam)
    Z = dataset(results, "frame/position", "libration")[: len(times)]
    V = dataset(results, "frame/velocity", "libration")[0]
    x = dataset(results, f"beams/{beam}/position", "libration")[0]
    v = dataset(results, f"beams/{beam}/velocity", "libration")[0]
    if len(times) < 2:
        fail(results, "libration", "the reference needs at least two written steps")
    sigma, offset = pitch_inertia(results, beam)
    chord, chord_rate = x[-1] - x[0], v[-1] - v[0]
    turn = float(np.cross(chord, chord_rate)[2] / (chord @ chord))
    y0 = [float(lam[0]), turn - float(np.linalg.norm(V) / np.linalg.norm(Z[0]))]
    radius = CubicSpline(times, np.linalg.norm(Z, axis=1))
    gain = 1.5 * mu * sigma

    def rhs(s, y):
        return [y[1], -gain / float(radius(s)) ** 3 * np.sin(2.0 * (y[0] - offset))]

    t = times if t is None else np.asarray(t, dtype=float)
    sol = solve_ivp(rhs, (times[0], times[-1]), y0, rtol=1e-10, atol=1e-12, dense_output=True)
    if not sol.success:
        fail(results, "--reference", f"the libration equation did not integrate: {sol.message}")
    return t, sol.sol(t)[0]


def osculating_elements(Z, V, mu):
    """Radius, semi-major axis and eccentricity of the two-body orbit through (Z, Ż)."""
    Z, V = np.atleast_2d(Z), np.atleast_2d(V)
    r = np.linalg.norm(Z, axis=1)
    energy = 0.5 * np.einsum("ti,ti->t", V, V) - mu / r
    h = np.cross(Z, V)
    e = np.cross(V, h) / mu - Z / r[:, None]
    return {"radius": r, "semi_major_axis": -mu / (2 * energy),
            "eccentricity": np.linalg.norm(e, axis=1)}


def initial_period(results, kind="libration"):
    """The period of the osculating orbit of the file's first step (None if not elliptic)."""
    mu = orbit_mu(results, kind)
    Z0 = dataset(results, "frame/position", kind)[0]
    V0 = dataset(results, "frame/velocity", kind)[0]
    a = osculating_elements(Z0, V0, mu)["semi_major_axis"][0]
    return 2.0 * np.pi * np.sqrt(a**3 / mu) if a > 0 else None
