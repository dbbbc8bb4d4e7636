"""Every tangent equals central differences of its residual (theory §6, §8.5, §11.3).

Perturbations are additive on translations and multiplicative on rotations,
exp[ε ê_k] Λ at the nodes and at every quadrature point, with the incremental curvature update
of §4.5 — exactly the Newton update. States are random and strongly deformed.
"""

import numpy as np
import pytest

from helpers import fd_tangent, randomize, rel_err, section, system, tangent

FRAME = (
    section("s1", EA=2e3, GA=7e2, EI=30.0, GJ=20.0)
    + section("s2", EA=5e2, GA=3e2, EI=8.0, GJ=12.0).replace("GA2 = 300.0", "GA2 = 450.0")
    .replace("EI2 = 8.0", "EI2 = 5.0")
    + """
[model]
name = "frame"

[points]
A = [0.0, 0.0, 0.0]
B = [4.0, 0.0, 0.0]
C = [4.0, 3.0, 1.0]
D = [6.0, 5.0, 1.0]

[[beams]]
name = "ab"
from = "A"
to = "B"
section = "s1"
elements = 3
t1 = [0.0, 1.0, 1.0]

[[beams]]
name = "bc"
from = "B"
to = "C"
section = "s2"
elements = 3

[[beams]]
name = "cd"
from = "C"
to = "D"
section = "s2"
elements = 4
arc_center = [6.0, 3.0, 1.0]

[[joints]]
type = "clamp"
at = "A"

[[joints]]
type = "hinge"
at = "C"

[analysis]
type = "static"
"""
)

LOADS = {
    "point follower force": '[[loads]]\nat = "D"\nforce = [3.0, -2.0, 5.0]\nframe = "follower"\n',
    "point follower moment": '[[loads]]\nat = "D"\nmoment = [4.0, 1.0, -3.0]\n'
                             'frame = "follower"\n',
    "hinge follower moment": '[[loads]]\nat = "C"\nbeam = "bc"\nmoment = [1.0, 2.0, -2.0]\n'
                             'frame = "follower"\n',
    "distributed follower force": '[[loads]]\nbeam = "cd"\ndistributed_force = [1.0, 2.0, -1.5]'
                                  '\nframe = "follower"\n',
    "distributed follower moment": '[[loads]]\nbeam = "bc"\ndistributed_moment = [2.0, -1.0, '
                                   '0.5]\nframe = "follower"\n',
}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_element_stiffness_matches_finite_differences(seed):
    """S + G (A.3, A.4) against differences of the internal force (A.1a)."""
    sys = system(FRAME)
    randomize(sys, np.random.default_rng(seed))
    K, K_fd = tangent(sys, 1.0), fd_tangent(sys, 1.0)
    assert rel_err(K, K_fd) < 1e-6
    # the random state is far from the reference: a real test of the geometric terms
    assert np.abs(sys.equations["elastic"].stress).max() > 10.0


@pytest.mark.parametrize("name", LOADS)
def test_follower_load_stiffness_matches_finite_differences(name):
    """L^f (A.5) and its moment analogue, isolated as (loaded − unloaded) on one state."""
    loaded, bare = system(FRAME + LOADS[name]), system(FRAME)
    rng = np.random.default_rng(7)
    randomize(loaded, rng)
    bare.restore(loaded.snapshot())

    def load_residual():
        return loaded.assemble(1.0)[0] - bare.assemble(1.0)[0]

    K_fd = fd_tangent(loaded, 1.0, residual=load_residual, also=(bare,))
    K = tangent(loaded, 1.0) - tangent(bare, 1.0)
    assert np.linalg.norm(K) > 1.0  # the load stiffness is really there
    assert rel_err(K, K_fd) < 1e-6


def test_full_tangent_with_all_loads():
    sys = system(FRAME + "".join(LOADS.values()))
    randomize(sys, np.random.default_rng(11))
    assert rel_err(tangent(sys, 1.0), fd_tangent(sys, 1.0)) < 1e-6


def test_fixed_loads_have_no_stiffness():
    fixed = "".join(v.replace('frame = "follower"', 'frame = "fixed"') for v in LOADS.values())
    loaded, bare = system(FRAME + fixed), system(FRAME)
    randomize(loaded, np.random.default_rng(3))
    bare.restore(loaded.snapshot())
    assert np.array_equal(tangent(loaded, 1.0), tangent(bare, 1.0))
