"""The direct solver of the Newton system: band LU with partial pivoting after RCM, and SuperLU,
against scipy's spsolve on random, saddle-point and real flexsat tangents."""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.linalg import lapack
from scipy.sparse.linalg import spsolve

from flexsat import loads_model
from flexsat.linear import LinearSolver, SingularTangent, band_factor, scatter_band

from helpers import Probe, example, randomize, section

METHODS = ("band", "superlu")


def banded(rng, n, kl, ku):
    """(rows, cols) of a full band, shuffled, every entry given twice or three times."""
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    inside = (i - j <= kl) & (j - i <= ku)
    rows, cols = i[inside], j[inside]
    copies = rng.integers(2, 4, size=rows.size)
    rows, cols = np.repeat(rows, copies), np.repeat(cols, copies)
    order = rng.permutation(rows.size)
    return rows[order], cols[order]


def kkt(rng, n, m):
    """A non-symmetric banded block coupled to m multiplier rows with a zero diagonal, each
    multiplier tied to the DOFs of one random node (numbered last, as flexsat numbers them)."""
    rows, cols = banded(rng, n, 11, 11)
    for k in range(m):
        dofs = 6 * rng.integers(n // 6) + np.arange(6)
        rows = np.concatenate([rows, np.full(6, n + k), dofs])
        cols = np.concatenate([cols, dofs, np.full(6, n + k)])
    return n + m, rows, cols


def check(n, rows, cols, values, method=None, tol=1e-12):
    """Solve with LinearSolver and compare with spsolve; returns the solver."""
    solver = LinearSolver(n, rows, cols, method=method)
    K = sp.csc_matrix((values, (rows, cols)), shape=(n, n))
    rhs = np.random.default_rng(1).normal(size=n)
    solver.factor(values)
    x = solver.solve(rhs)
    reference = spsolve(K, rhs)
    assert np.linalg.norm(K @ x - rhs) <= tol * np.linalg.norm(rhs)
    assert np.linalg.norm(x - reference) <= 1e3 * tol * np.linalg.norm(reference)
    return solver


def pattern_values(dense, rows, cols):
    """Values of a dense matrix on a pattern with repeated entries, shared out among them."""
    count = np.zeros(dense.shape)
    np.add.at(count, (rows, cols), 1.0)
    return dense[rows, cols] / count[rows, cols]


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("n, kl, ku", [(1, 0, 0), (40, 3, 3), (200, 7, 2), (300, 1, 12)])
def test_random_band(method, n, kl, ku):
    """A well-conditioned random band matrix (dominant diagonal) with the rows of each pair
    swapped: its diagonal holds off-diagonal entries, so the band LU has to pivot."""
    rng = np.random.default_rng(n + kl)
    i, j = np.arange(n)[:, None], np.arange(n)
    dense = np.where((i - j < kl) & (j - i < ku), rng.normal(size=(n, n)), 0.0)
    dense += 3.0 * np.sqrt(kl + ku + 1) * np.diag(rng.choice([-1.0, 1.0], size=n))
    dense = dense[np.minimum(np.arange(n) ^ 1, n - 1)]
    rows, cols = banded(rng, n, kl, ku)
    solver = check(n, rows, cols, pattern_values(dense, rows, cols), method)
    if method == "band" and n > 1:
        assert np.any(solver.ipiv != np.arange(n))


@pytest.mark.parametrize("method", METHODS)
def test_saddle_point(method):
    rng = np.random.default_rng(3)
    n, rows, cols = kkt(rng, 120, 8)
    values = rng.normal(size=rows.size) + 20.0 * (rows == cols)
    check(n, rows, cols, values, method)


def test_band_factor_is_lapack_dgbtrf():
    """The documented storage: ab.T is LAPACK's band array, and the factors and pivots match."""
    rng = np.random.default_rng(4)
    n, kl, ku = 50, 4, 3
    rows, cols = banded(rng, n, kl, ku)
    values = rng.normal(size=rows.size)
    ab = np.zeros((n, 2 * kl + ku + 1))
    scatter_band(values, cols * ab.shape[1] + kl + ku + rows - cols, ab)
    lu, ipiv_lapack, info = lapack.dgbtrf(ab.T.copy(), kl, ku)
    ipiv = np.zeros(n, np.int64)
    assert band_factor(ab, kl, ku, ipiv) == 0 == info
    assert np.array_equal(ipiv, ipiv_lapack)
    assert np.allclose(ab.T, lu, rtol=1e-12, atol=1e-12 * np.abs(lu).max())


@pytest.mark.parametrize("method", METHODS)
def test_repeated_entries_are_summed(method):
    rng = np.random.default_rng(5)
    n, rows, cols = kkt(rng, 60, 3)
    values = rng.normal(size=rows.size) + 10.0 * (rows == cols)
    solver = LinearSolver(n, rows, cols, method=method)
    dense = np.zeros((n, n))
    np.add.at(dense, (rows, cols), values)
    assert np.array_equal(solver.matrix(values).toarray(), dense)
    # the same matrix given once per entry
    once = LinearSolver(n, *np.nonzero(dense), method=method)
    rhs = rng.normal(size=n)
    solver.factor(values)
    once.factor(dense[np.nonzero(dense)])
    assert np.allclose(solver.solve(rhs), once.solve(rhs), rtol=1e-12, atol=0.0)
    assert np.allclose(dense @ solver.solve(rhs), rhs, rtol=0.0, atol=1e-12 * np.abs(rhs).max())


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("axis", [0, 1])
def test_singular_raises(method, axis):
    """A row (a column) with only zero values: no pivot can be found for it."""
    rng = np.random.default_rng(6)
    n = 30
    rows, cols = banded(rng, n, 2, 2)
    values = rng.normal(size=rows.size) + 5.0 * (rows == cols)
    values[(rows, cols)[axis] == 17] = 0.0
    solver = LinearSolver(n, rows, cols, method=method)
    with pytest.raises(SingularTangent):
        solver.factor(values)


# ----------------------------------------------------------------------------- flexsat tangents
def free_tangent(system, rng, h=0.01):
    """(n, rows, cols, values) of the free-free tangent at a random trial state of a step h:
    the pattern as the assembler stores it, entries repeated."""
    randomize(system, rng, translation=0.05, rotation=0.2)
    system.state.lam[...] = rng.normal(size=system.state.lam.shape)
    system.integrator.h = h
    _, values, _ = system.assemble(0.3)
    a = system.equations.assembler
    n = len(a.free)
    column = np.repeat(np.arange(n), np.diff(a.indptr))
    return n, a.indices[a.position], column[a.position], values[a.keep]


DYNAMIC = '\n[analysis]\ntype = "dynamic"\nt_end = 1.0\ndt = 0.01\n'


def straight_beam(elements):
    return section() + f"""
[model]
name = "beam"
[points]
A = [0.0, 0.0, 0.0]
B = [10.0, 0.0, 0.0]
[[beams]]
name = "b"
from = "A"
to = "B"
section = "s"
elements = {elements}
""" + DYNAMIC


def hub(arms, elements):
    """`arms` appendages from one point (rigid joint), spread over the sphere."""
    k = np.arange(arms) + 0.5
    z = 1 - 2 * k / arms
    phi = np.pi * (1 + 5 ** 0.5) * k
    ends = 5.0 * np.stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi),
                           z], 1)
    text = section() + '[model]\nname = "hub"\n[points]\nH = [0.0, 0.0, 0.0]\n'
    text += "".join(f"T{i} = {list(map(float, e))}\n" for i, e in enumerate(ends))
    text += "".join(f'[[beams]]\nname = "a{i}"\nfrom = "H"\nto = "T{i}"\nsection = "s"\n'
                    f"elements = {elements}\n" for i in range(arms))
    return text + DYNAMIC


def revolute_chain(links, elements):
    """`links` beams end to end, joined by revolute joints about random axes."""
    rng = np.random.default_rng(7)
    text = section().replace("rhoJ2 = 0.01", "rhoJ2 = 0.01\nrhoJ3 = 0.02")
    text += '[model]\nname = "chain"\n[points]\n'
    text += "".join(f"P{i} = [{5.0 * i}, {1.5 * (i % 2)}, 0.0]\n" for i in range(links + 1))
    text += "".join(f'[[beams]]\nname = "l{i}"\nfrom = "P{i}"\nto = "P{i + 1}"\nsection = "s"\n'
                    f"elements = {elements}\n" for i in range(links))
    text += "".join(f'[[joints]]\ntype = "revolute"\nat = "P{i}"\n'
                    f"axis = {list(map(float, rng.normal(size=3)))}\n"
                    for i in range(1, links))
    return text + DYNAMIC


MODELS = {
    "straight beam": lambda: loads_model(straight_beam(200)),
    "closed loop": lambda: example("closed-loop-chain"),
    "hub": lambda: loads_model(hub(32, 4)),
    "revolute": lambda: loads_model(revolute_chain(5, 6)),
}


@pytest.mark.parametrize("method", METHODS + (None,))
@pytest.mark.parametrize("name", MODELS)
def test_flexsat_tangent(name, method):
    system = Probe(MODELS[name]())
    check(*free_tangent(system, np.random.default_rng(8)), method=method)


def test_rule_bands_lines_and_rings_not_hubs():
    """RCM keeps a beam, a ring of beams and a chain of revolute joints narrow; 32 appendages
    meeting at one point are too wide for a band."""
    rng = np.random.default_rng(9)
    for name in ("straight beam", "closed loop", "revolute"):
        n, rows, cols, _ = free_tangent(Probe(MODELS[name]()), rng)
        assert LinearSolver(n, rows, cols).method == "band", name
    n, rows, cols, _ = free_tangent(Probe(loads_model(hub(32, 20))), rng)
    assert LinearSolver(n, rows, cols).method == "superlu"


@pytest.mark.parametrize("method", METHODS)
def test_lost_constraint_raises(method):
    """Revolute joints whose constraint gradients vanish leave zero multiplier rows and
    columns: the tangent is singular."""
    system = Probe(MODELS["revolute"]())
    n, rows, cols, values = free_tangent(system, np.random.default_rng(10))
    multiplier = system.mesh.lambda_offset - system.mesh.fixed.sum()
    values = np.where((rows >= multiplier) | (cols >= multiplier), 0.0, values)
    solver = LinearSolver(n, rows, cols, method=method)
    with pytest.raises(SingularTangent):
        solver.factor(values)
