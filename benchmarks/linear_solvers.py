"""Benchmark: direct solvers for the Newton system K x = r on real flexsat tangents.

Run as ``python benchmarks/linear_solvers.py`` (``--quick``: the small matrices only).

Each matrix is the free-free tangent of a dynamic model (step h = 0.01, inertia included) at a
randomly perturbed configuration, given as pattern values with repeated entries, exactly what
the Newton loop hands to the solver. Every method starts from those values, so "factor" includes
building its own storage (CSC, CSR or band), as :class:`flexsat.assembly.Assembler` does today.

  a  SuperLU on the CSC of today's numbering (translations, rotations, multipliers), COLAMD
  b1 SuperLU after RCM, natural column order (the band is kept by the ordering)
  b2 SuperLU after RCM, COLAMD
  c  LAPACK dgbtrf/dgbtrs after RCM
  d  flexsat.linear Numba band LU after RCM (LinearSolver(method="band"))
  e  MKL PARDISO through pypardiso, if installed (one thread; analysis once, then the
     numerical factorization and solve phases per call)

UMFPACK is not in the list: scikit-umfpack 0.4.2 builds against Debian 12's SuiteSparse 5.12
only with a hand-written pkg-config file, and then wraps none of the solver functions.

Times are medians of process CPU time (the machine may be shared: CPU time leaves out the
time spent descheduled) over rounds that run every method in turn; ratios are against (a) in
the same invocation (> 1: faster than today).
"""

import os

os.environ.setdefault("MKL_NUM_THREADS", "1")  # the others run on one core

import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from importlib.resources import files  # noqa: E402

import numpy as np  # noqa: E402
import scipy.sparse as sp  # noqa: E402
from scipy.linalg import lapack  # noqa: E402
from scipy.sparse.linalg import splu  # noqa: E402

import flexsat  # noqa: E402
from flexsat.linear import BAND_WORK_PER_COLUMN, LinearSolver, scatter_band  # noqa: E402
from flexsat import Simulation  # noqa: E402

try:
    import pypardiso
except ImportError:
    pypardiso = None

BUDGET_S = 0.3  # CPU seconds of timed repetitions per (matrix, method)
MIN_REPS = 5

SECTION = """
[sections.s]
EA = 1.0e4
GA1 = 1.0e4
GA2 = 1.0e4
EI1 = 1.0e2
EI2 = 2.0e2
GJ = 1.0e2
rhoA = 1.0
rhoJ1 = 0.01
rhoJ2 = 0.02
rhoJ3 = 0.03
"""
DYNAMIC = '\n[analysis]\ntype = "dynamic"\nt_end = 1.0\ndt = 0.01\n'


def beam(n):
    """A straight free-flying beam of n elements."""
    return (f'[model]\nname = "beam{n}"\n{SECTION}\n[points]\nA = [0.0, 0.0, 0.0]\n'
            f'B = [10.0, 0.0, 0.0]\n[[beams]]\nname = "b"\nfrom = "A"\nto = "B"\n'
            f'section = "s"\nelements = {n}\n' + DYNAMIC)


def hub(arms, elements):
    """`arms` beams of `elements` elements from one hub point (rigid joint), directions spread
    over the sphere, with a rigid body at the hub."""
    k = np.arange(arms) + 0.5
    z = 1 - 2 * k / arms
    phi = np.pi * (1 + 5 ** 0.5) * k
    ends = 5.0 * np.stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi),
                           z], 1)
    text = f'[model]\nname = "hub{arms}"\n{SECTION}\n[points]\nH = [0.0, 0.0, 0.0]\n'
    text += "".join(f"T{i} = {list(map(float, e))}\n" for i, e in enumerate(ends))
    text += "".join(f'[[beams]]\nname = "arm{i}"\nfrom = "H"\nto = "T{i}"\nsection = "s"\n'
                    f'elements = {elements}\n' for i in range(arms))
    text += '[[masses]]\nat = "H"\nmass = 10.0\ninertia = [[5.0, 0, 0], [0, 5.0, 0], [0, 0, 8.0]]\n'
    return text + DYNAMIC


def chain(links, elements, closed=False, joint="revolute"):
    """`links` beams of `elements` elements end to end around a polygon (or along a zigzag),
    joined by revolute joints (random axes) or hinges; free-flying."""
    rng = np.random.default_rng(1)
    count = links if closed else links + 1
    if closed:
        angle = 2 * np.pi * np.arange(count) / count
        pts = 10.0 * np.stack([np.cos(angle), np.sin(angle), 0 * angle], 1)
    else:
        i = np.arange(count)
        pts = np.stack([5.0 * i, 1.5 * (i % 2), 0.0 * i], 1)
    text = f'[model]\nname = "chain{links}"\n{SECTION}\n[points]\n'
    text += "".join(f"P{i} = {list(map(float, p))}\n" for i, p in enumerate(pts))
    text += "".join(f'[[beams]]\nname = "l{i}"\nfrom = "P{i}"\nto = "P{(i + 1) % count}"\n'
                    f'section = "s"\nelements = {elements}\n' for i in range(links))
    for i in range(count) if closed else range(1, count - 1):
        axis = f"axis = {list(map(float, rng.normal(size=3)))}\n" if joint == "revolute" else ""
        text += f'[[joints]]\ntype = "{joint}"\nat = "P{i}"\n{axis}'
    return text + DYNAMIC


def tangent(model):
    """(n, rows, cols, values) of the free-free tangent at a perturbed trial state."""
    system = Simulation(model)  # at t = 0, after the initial conditions
    eq, state = system.equations, system.state
    rng = np.random.default_rng(0)
    m = system.mesh
    delta = np.zeros(m.n_dofs)
    delta[:3 * m.n_trans] = 1e-3 * m.length.min() * rng.normal(size=3 * m.n_trans)
    delta[3 * m.n_trans:m.lambda_offset] = 0.1 * rng.normal(size=3 * m.n_rot)
    delta[m.fixed] = 0.0
    eq.update(state, delta)
    state.lam[...] = 0.1 * rng.normal(size=state.lam.shape)
    system.integrator.h = 0.01
    _, values, _ = eq.assemble(state, 0.0)
    a = eq.assembler
    n = len(a.free)
    column = np.repeat(np.arange(n), np.diff(a.indptr))
    return n, a.indices[a.position], column[a.position], values[a.keep]


def timed(table):
    """Median CPU seconds of factor + solve and of solve alone, per method, over interleaved
    rounds (so that every method sees the same machine load) within the time budget."""
    for factor, solve in table.values():  # warm-up
        factor()
        solve()
    times = {key: ([], []) for key in table}
    while True:
        for key, (factor, solve) in table.items():
            t0 = time.process_time()
            factor()
            solve()
            t1 = time.process_time()
            solve()
            t2 = time.process_time()
            times[key][0].append(t1 - t0)
            times[key][1].append(t2 - t1)
        spent = sum(sum(both[0]) + sum(both[1]) for both in times.values())
        if len(times[key][0]) >= MIN_REPS and spent >= BUDGET_S * len(table):
            break
    return {key: (statistics.median(f), statistics.median(s)) for key, (f, s) in times.items()}


def compressed(n, rows, cols, perm=None):
    """CSC (or, with rows and cols swapped, CSR) positions of the entries, optionally after a
    symmetric permutation; returns (position, indices, indptr)."""
    rows, cols = rows.astype(np.int64), cols.astype(np.int64)
    if perm is not None:
        inverse = np.empty(n, np.int64)
        inverse[perm] = np.arange(n)
        rows, cols = inverse[rows], inverse[cols]
    uniq, position = np.unique(cols * n + rows, return_inverse=True)
    return position, (uniq % n).astype(np.int32), \
        np.searchsorted(uniq // n, np.arange(n + 1)).astype(np.int32)


def methods(n, rows, cols, values, rhs):
    """Per method: (factor, solve) closures; solve returns x in the original numbering."""
    out = {}
    state = {}
    pos, ind, ptr = compressed(n, rows, cols)

    def csc(position, indices, indptr):
        data = np.bincount(position, weights=values, minlength=len(indices))
        return sp.csc_matrix((data, indices, indptr), shape=(n, n))

    out["a"] = (lambda: state.__setitem__("a", splu(csc(pos, ind, ptr))),
                lambda: state["a"].solve(rhs))
    band = LinearSolver(n, rows, cols, method="band")
    perm = band.perm
    ppos, pind, pptr = compressed(n, rows, cols, perm)

    def permuted_solve(lu):
        x = np.empty(n)
        x[perm] = lu.solve(rhs[perm])
        return x

    for key, order in (("b1", "NATURAL"), ("b2", "COLAMD")):
        out[key] = (lambda k=key, o=order: state.__setitem__(
                        k, splu(csc(ppos, pind, pptr), permc_spec=o)),
                    lambda k=key: permuted_solve(state[k]))
    kl, ku = band.kl, band.ku
    ab = np.zeros_like(band.ab)

    def lapack_factor():
        scatter_band(values, band.position, ab)
        lu, ipiv, info = lapack.dgbtrf(ab.T, kl, ku, overwrite_ab=1)
        assert info == 0
        state["c"] = lu, ipiv

    def lapack_solve():
        lu, ipiv = state["c"]
        y, info = lapack.dgbtrs(lu, kl, ku, rhs[perm], ipiv)
        x = np.empty(n)
        x[perm] = y
        return x

    out["c"] = (lapack_factor, lapack_solve)
    out["d"] = (lambda: band.factor(values), lambda: band.solve(rhs))
    if pypardiso is not None:
        rpos, rind, rptr = compressed(n, cols, rows)  # CSR: the CSC of the transpose
        solver = pypardiso.PyPardisoSolver()

        def csr():
            data = np.bincount(rpos, weights=values, minlength=len(rind))
            return sp.csr_matrix((data, rind, rptr), shape=(n, n))

        # pypardiso's factorize() repeats the analysis at every call: its phases directly
        solver.set_phase(11)  # ordering and symbolic analysis, once per pattern
        solver._call_pardiso(csr(), np.zeros((n, 1)))

        def pardiso_factor():
            state["e"] = csr()
            solver.set_phase(22)
            solver._call_pardiso(state["e"], np.zeros((n, 1)))

        def pardiso_solve():
            solver.set_phase(33)
            return solver._call_pardiso(state["e"], rhs.reshape(-1, 1)).ravel()

        out["e"] = (pardiso_factor, pardiso_solve)
    return out, band


def bandwidth(rows, cols):
    return int((rows - cols).max()), int((cols - rows).max())


def cases(quick):
    example = flexsat.load_model(files("flexsat") / "examples" / "closed-loop-chain.toml")
    out = [(f"free beam, {n} el.", flexsat.loads_model(beam(n)))
           for n in ((10, 100, 1000) if quick else (10, 100, 1000, 10000))]
    out.append(("closed-loop-chain example (16 el.)", example))
    out.append(("closed loop, 4 hinged links x 250 el.", flexsat.loads_model(
        chain(4, 250, closed=True, joint="hinge"))))
    out.append(("revolute chain, 2 links x 4 el.", flexsat.loads_model(chain(2, 4))))
    out.append(("revolute chain, 16 links x 25 el.", flexsat.loads_model(chain(16, 25))))
    out.append(("revolute loop, 8 links x 50 el.", flexsat.loads_model(
        chain(8, 50, closed=True))))
    if not quick:
        out.append(("closed loop, 4 hinged links x 2500 el.", flexsat.loads_model(
            chain(4, 2500, closed=True, joint="hinge"))))
    for arms in ((4, 32) if quick else (4, 8, 16, 32)):
        out.append((f"hub, {arms} arms x 20 el.", flexsat.loads_model(hub(arms, 20))))
    return out


def main():
    quick = "--quick" in sys.argv
    print(f"Python {sys.version.split()[0]}, NumPy {np.__version__}, SciPy "
          f"{__import__('scipy').__version__}, Numba {__import__('numba').__version__}, "
          f"pypardiso {'yes' if pypardiso else 'not installed'}; {os.cpu_count()} CPUs; "
          f"auto: the method LinearSolver picks (band while kl (kl + ku) <= "
          f"{BAND_WORK_PER_COLUMN})\n")
    rows_out = []
    for name, model in cases(quick):
        n, rows, cols, values = tangent(model)
        rhs = np.random.default_rng(2).normal(size=n)
        K = sp.csc_matrix((values, (rows, cols)), shape=(n, n))
        table, band = methods(n, rows, cols, values, rhs)
        res = timed(table)
        for key, (factor, solve) in table.items():
            factor()
            x = solve()
            res[key] += (np.abs(K @ x - rhs).max() / (abs(K).sum(axis=1).max() * np.abs(x).max()
                                                      + np.abs(rhs).max()),)
        lu = splu(K.tocsc())  # the fill of today's factors
        auto = LinearSolver(n, rows, cols).method
        rows_out.append((name, n, K.nnz, bandwidth(rows, cols), (band.kl, band.ku),
                         lu.L.nnz + lu.U.nnz, auto, res))
        print(f"done: {name}", file=sys.stderr, flush=True)
    keys = list(rows_out[0][-1])
    print("## Factor + solve: median time of (a), ratio (a) / (method): > 1 is faster than "
          "today\n")
    print("| matrix | n | nnz | kl, ku today | kl, ku after RCM | kl (kl + ku) | "
          "nnz(L+U) SuperLU | (a) [µs] | " + " | ".join(keys[1:]) + " | auto |")
    print("|---" * (9 + len(keys)) + "|")
    for name, n, nnz, bw0, bw, lunnz, auto, res in rows_out:
        base = res["a"][0]
        print(f"| {name} | {n} | {nnz} | {bw0[0]}, {bw0[1]} | {bw[0]}, {bw[1]} | "
              f"{bw[0] * (bw[0] + bw[1])} | {lunnz} | "
              f"{base * 1e6:,.0f} | "
              + " | ".join(f"{base / res[k][0]:.2f}" for k in keys[1:]) + f" | {auto} |")
    print("\n## Solve alone (factors reused, as in a modified Newton): ratio against (a)\n")
    print("| matrix | (a) [µs] | " + " | ".join(keys[1:]) + " |")
    print("|---" * (1 + len(keys)) + "|")
    for name, n, nnz, bw0, bw, lunnz, auto, res in rows_out:
        base = res["a"][1]
        print(f"| {name} | {base * 1e6:,.1f} | "
              + " | ".join(f"{base / res[k][1]:.2f}" for k in keys[1:]) + " |")
    print("\n## Backward error ‖Kx − r‖∞ / (‖K‖∞‖x‖∞ + ‖r‖∞), worst over the matrices\n")
    worst = {k: max(r[-1][k][2] for r in rows_out) for k in keys}
    print(" | ".join(f"{k}: {e:.1e}" for k, e in worst.items()))


if __name__ == "__main__":
    main()
