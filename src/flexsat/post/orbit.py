"""Orbit post-processing: libration angle and osculating orbit of the far field (THEORY §7.3)."""

import numpy as np


def libration_angle(results, beam=None):
    """λ(t): the signed angle about e3 from the local vertical Z/|Z| to the beam's axis (the
    chord from its first to its last node), in radians."""
    beam = beam or results.beams[0]
    x = results.beam(beam).position
    axis = x[:, -1] - x[:, 0]
    Z = results.file["frame/position"][()]
    p = Z / np.linalg.norm(Z, axis=1)[:, None]
    return np.arctan2(np.cross(p, axis)[:, 2], np.einsum("ti,ti->t", p, axis))


def osculating_elements(Z, V, mu):
    """Radius, semi-major axis and eccentricity of the two-body orbit through (Z, Ż)."""
    Z, V = np.atleast_2d(Z), np.atleast_2d(V)
    r = np.linalg.norm(Z, axis=1)
    energy = 0.5 * np.einsum("ti,ti->t", V, V) - mu / r
    h = np.cross(Z, V)
    e = np.cross(V, h) / mu - Z / r[:, None]
    return {"radius": r, "semi_major_axis": -mu / (2 * energy),
            "eccentricity": np.linalg.norm(e, axis=1)}
