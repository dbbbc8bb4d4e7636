"""Revolute joints (Lagrange multipliers): one relative rotation about the axis."""

import numpy as np

from flexsat import Simulation, loads_model
from flexsat.rotations import quat_to_matrix

from helpers import fd_tangent, randomize, rel_err, section, system, tangent

AXIS = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])


def flail(analysis, loads, axis=AXIS, supports=""):
    return section(rhoJ=0.5).replace("rhoJ2 = 0.5", "rhoJ2 = 0.5\nrhoJ3 = 1.0") + f"""
[model]
name = "flail"
[points]
A = [0.0, 0.0, 0.0]
H = [4.0, 1.0, 0.5]
B = [7.0, 4.0, -1.0]
[[beams]]
name = "a"
from = "A"
to = "H"
section = "s"
elements = 4
[[beams]]
name = "b"
from = "H"
to = "B"
section = "s"
elements = 4
[[joints]]
type = "revolute"
at = "H"
axis = {list(map(float, axis))}
{supports}
{loads}
[analysis]
{analysis}
"""


DYNAMIC = 'type = "dynamic"\nt_end = 3.0\ndt = 0.05\ntolerance = 1e-11'
LOADS = """
[[loads]]
at = "A"
force = [0.0, 30.0, 10.0]
moment = [20.0, -10.0, 40.0]
history = "hat"
[histories.hat]
t = [0.0, 0.5, 1.0]
value = [0.0, 1.0, 0.0]
"""


def ends(run):
    """Rotations from the reference of the two ends at the joint (`run`: a Simulation or a
    Probe)."""
    beams, qR = run.mesh.beams, run.state.qR
    return quat_to_matrix(qR[beams["a"].slot_r[-1]]), quat_to_matrix(qR[beams["b"].slot_r[0]])


def test_revolute_tangent_matches_finite_differences():
    probe = system(flail(DYNAMIC, LOADS))
    rng = np.random.default_rng(6)
    randomize(probe, rng)
    probe.state.lam[...] = rng.normal(size=probe.state.lam.shape)
    probe.integrator.h = 0.05
    K, K_fd = tangent(probe, 0.3), fd_tangent(probe, 0.3)
    assert rel_err(K, K_fd) < 1e-6


def test_relative_rotation_stays_about_the_axis():
    """3D motion under a force and moment: the joint axis stays common to both ends to the
    Newton tolerance while the relative rotation about it is large."""
    worst, turn = 0.0, 0.0

    def watch(sim, result):
        nonlocal worst, turn
        Ra, Rb = ends(sim)
        worst = max(worst, np.linalg.norm(Ra @ AXIS - Rb @ AXIS))
        relative = Ra.T @ Rb
        turn = max(turn, np.arccos(np.clip((np.trace(relative) - 1) / 2, -1, 1)))

    Simulation(loads_model(flail(DYNAMIC, LOADS)), hooks=[watch]).run()
    assert worst < 1e-10
    assert turn > 0.3


def line(joint, loads, analysis, supports=""):
    """A beam A–H–B along e1, clamped at A (and `supports`), joined at H by `joint`."""
    axis = "axis = [1.0, 0.0, 0.0]" if joint == "revolute" else ""
    return section(rhoJ=0.5).replace("rhoJ2 = 0.5", "rhoJ2 = 0.5\nrhoJ3 = 1.0") + f"""
[model]
name = "line"
[points]
A = [0.0, 0.0, 0.0]
H = [5.0, 0.0, 0.0]
B = [10.0, 0.0, 0.0]
[[beams]]
name = "a"
from = "A"
to = "H"
section = "s"
elements = 4
[[beams]]
name = "b"
from = "H"
to = "B"
section = "s"
elements = 4
[[joints]]
type = "{joint}"
at = "H"
{axis}
[[joints]]
type = "clamp"
at = "A"
{supports}
{loads}
[analysis]
{analysis}
"""


def test_a_torsion_free_revolute_carries_bending_like_a_rigid_joint():
    """Both ends clamped, axis along the beam: bending moments and shear pass the joint, so
    under loads at it that twist nothing the revolute and a rigid joint give one solution."""
    loads = ('[[loads]]\nat = "H"\nbeam = "b"\nforce = [0.0, 1e-2, 2e-2]\n'
             'moment = [0.0, 3e-2, -1e-2]')
    static = 'type = "static"\nsteps = 1\ntolerance = 1e-12'
    clamp_b = '[[joints]]\ntype = "clamp"\nat = "B"'
    results = []
    for joint in ("revolute", "rigid"):
        sim = Simulation(loads_model(line(joint, loads, static, clamp_b))).run()
        results.append(sim.state.d.copy())
    assert np.abs(results[0] - results[1]).max() < 1e-12
    assert np.abs(results[0] - system(line("rigid", loads, static, clamp_b)).state.d
                  ).max() > 1e-6  # and the loads do deform it


def test_a_torque_about_the_axis_turns_the_outer_beam_alone():
    """Dynamics: a torque about the axis at B spins beam b about e1; beam a does not twist."""
    loads = ('[[loads]]\nat = "B"\nmoment = [5.0, 0.0, 0.0]\nhistory = "hat"\n'
             '[histories.hat]\nt = [0.0, 0.5, 1.0]\nvalue = [0.0, 1.0, 0.0]')
    Ra, Rb = ends(Simulation(loads_model(line("revolute", loads, DYNAMIC))).run())
    spin = np.arctan2(Rb[2, 1], Rb[1, 1])  # rotation of b's end about e1
    assert abs(spin) > 0.5
    assert np.abs(Ra - np.eye(3)).max() < 1e-9
