"""The linearized structure about a state of a dynamic run (``flexsat linearize --results
RUN.h5 --time T``, theory §16.8): the run's state at T, replayed from its latest checkpoint
before T, and the modes and linear model about it in the frame that turns with it.

The frame's origin is the centre of mass and its rate the structure's mean angular velocity
Ω = I⁻¹ H (theory (16.20)); its centrifugal and Coriolis terms are those of ``[analysis]
spin`` (theory §16.7). A supported structure keeps the frame of its supports (Ω = 0).
"""

from dataclasses import replace
from typing import NamedTuple

import numpy as np

from .assembly import Equations
from .errors import ModelError
from .modal import modes_about
from .results.checkpoint import read_checkpoint
from .results.continuation import ResumeError, continuation
from .results.hdf5 import get_attrs, open_results
from .rotations import quats_to_matrices
from .simulation import Simulation
from .statespace import linearize


class OperatingPoint(NamedTuple):
    model: object  # the model in the frame of the state: spin = Ω, no central body
    equations: Equations  # its static equations
    state: object  # the run's State at `time`, its positions relative to the centre of mass
    time: float  # the grid time of the state (the nearest to the one asked)
    replayed_from: float  # the time of the checkpoint it was stepped on from
    centre: np.ndarray  # (3,) the centre of mass in the run's frame
    spin: np.ndarray  # (3,) Ω of the frame (rad/s)


def replay(model, results, time):
    """A Simulation of the dynamic `model` at the grid step nearest `time`: from the latest
    checkpoint in the results file `results` at or before it, stepped on to it; the run is
    deterministic, so the state is the run's. Raises ModelError for a file or time that does
    not fit."""
    if model.analysis.type != "dynamic":
        raise ModelError("--results", "the state of a dynamic run: this model's analysis is "
                                      f"'{model.analysis.type}'")
    try:
        with open_results(results) as f:
            try:  # the run's model, or that model with a longer t_end
                continuation(get_attrs(f).get("model", ""), model)
            except ResumeError as exc:
                raise ModelError("--results", f"{results}: {exc}") from None
            times = f["time"][()] if "time" in f else np.zeros(0)
            sim = Simulation(model)
            grid = sim.grid
            target = int(np.argmin(np.abs(grid - time)))
            reach = min(times[-1], grid[-1]) if len(times) else -np.inf
            if not grid[0] <= time <= reach + 0.5 * model.analysis.dt:
                end = f"runs from t = {grid[0]:g} to {reach:g}" if len(times) else \
                    "holds no step"
                raise ModelError("--time", f"{time:g} is not in the run in {results}: it {end}")
            found = read_checkpoint(f, int(np.searchsorted(times, grid[target], side="right")))
    except (OSError, RuntimeError, KeyError, ValueError) as exc:
        raise ModelError("--results", f"cannot read {results}: {exc}") from None
    if found is not None:
        saved, t_saved, _ = found
        sim.state.load(saved)
        sim.k = int(np.argmin(np.abs(sim.grid - t_saved)))
    start = sim.time
    while sim.k < target:
        sim.step()
    return sim, start


def mean_rotation(sim):
    """(centre of mass c, Ω = I⁻¹ H) of the run's structure (theory (16.20)): H its angular
    momentum about c relative to c's motion, I its inertia tensor about c (the inertia
    points' masses and rotary inertia)."""
    s, ip = sim.state, sim.mesh.inertia
    zero = np.zeros(3)
    linear, angular, _ = sim.equations["inertia"].measure(s, zero, zero, s.v)
    m = ip.weight * ip.rhoA
    x = ip.N[:, 0, None] * s.d[ip.slot_t[:, 0]] + ip.N[:, 1, None] * s.d[ip.slot_t[:, 1]]
    total = m.sum()
    c = m @ x / total
    H = angular - np.cross(c, linear)  # Σ m r × ṙ about c, plus the rotary inertia's
    r = x - c
    Lam = quats_to_matrices(s.qI)
    I = np.einsum("p,pij->ij", ip.weight, Lam @ ip.J @ Lam.transpose(0, 2, 1)) + \
        (m * (r * r).sum(axis=1)).sum() * np.eye(3) - np.einsum("p,pi,pj->ij", m, r, r)
    return c, np.linalg.lstsq(I, H, rcond=1e-12)[0]


def operating_point(model, results, time):
    """The state of the run of `model` in `results` at `time` and the model of its frame."""
    sim, start = replay(model, results, time)
    state = sim.state.copy()
    supported = any(j.type in ("clamp", "pin") for j in model.joints)
    if supported:
        c, spin = np.zeros(3), np.zeros(3)
    else:
        c, spin = mean_rotation(sim)
        state.d -= c
    a = replace(model.analysis, spin=spin if np.any(spin) else None)
    frame = replace(model, analysis=a, orbit=None)
    return OperatingPoint(frame, Equations(sim.mesh, frame), state, sim.time, start, c, spin)


def modes_at(model, results, time, count=12):
    """The `count` lowest modes (flexsat.modal.Modes) about the state of the run in `results`
    at `time`, in the frame that turns with it."""
    point = operating_point(model, results, time)
    return modes_about(point.model, point.equations, point.state, point.time, count)


def linear_model_at(model, results, time, modes=None):
    """The linear model (flexsat.statespace.LinearModel) about the state of the run in
    `results` at `time`, in the frame that turns with it; with `modes`, truncated."""
    point = operating_point(model, results, time)
    linear = linearize(point.model, point.state, point.equations, point.time, modes)
    return linear._replace(spin=point.spin), point
