"""Direct solution of the Newton system K x = r on the free DOFs.

The pattern of K is fixed by the mesh, so everything that depends on it only is done once: the
unique entries, a reverse Cuthill–McKee (RCM) renumbering of the DOFs (on the structure of
K + Kᵀ) that brings the entries close to the diagonal, and, for each pattern entry, its place in
the storage of the chosen method. K is non-symmetric and may hold Lagrange multiplier rows with
a zero diagonal (revolute joints: a saddle point), so both methods pivot by rows.

- ``"band"``: LU with partial pivoting in band storage (the Numba kernels below, usable from
  other compiled code). Its cost grows as n kl², with kl the half-bandwidth after RCM, with
  almost no overhead besides: it wins wherever the mesh is a line or a ring of beams, or a
  chain of revolute joints.
- ``"superlu"``: SuperLU (COLAMD column order, as the assembler used it), for patterns that RCM
  cannot make narrow, such as many appendages meeting at one hub: the band there holds all
  the appendages side by side, and fills far more than a sparse LU.
"""

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee
from scipy.sparse.linalg import splu

from .jit import kernel

# The band is chosen while its work per column, kl (kl + ku) multiply-adds, stays below this.
# Measured against SuperLU (benchmarks/linear_solvers.py, factor + solve, two runs): 3.7-7.2x
# faster at 242 (straight beams, kl = 11), 2.1-5.9x at 800-1152 (rings, revolute chains),
# 2.7-2.8x at 1682 (4 appendages on a hub), 0.85-1.0x at 8450 (8), 0.2-0.4x at 37538 (16).
BAND_WORK_PER_COLUMN = 4000


class SingularTangent(RuntimeError):
    """The tangent could not be factorized (a mechanism, or a lost step)."""


@kernel
def scatter_band(values, position, ab):
    """Zero the band storage ab and add each pattern value at its flat index (values at
    repeated (row, column) entries are summed)."""
    flat = ab.reshape(ab.size)
    flat[:] = 0.0
    for k in range(values.size):
        flat[position[k]] += values[k]


@kernel
def band_factor(ab, kl, ku, ipiv):
    """LU factorization with partial pivoting of a band matrix, in place (LAPACK dgbtf2).

    Storage: ab has shape (n, 2 kl + ku + 1) and row j holds column j of A, ab[j, kl + ku + i
    − j] = A[i, j]; the first kl entries of each row are room for the fill of U (zero them).
    This is LAPACK's band layout transposed: ``ab.T`` is dgbtrf's AB, byte for byte. On exit
    ab holds U (upper kl + ku diagonals) and the multipliers of L below the diagonal; ipiv[j]
    is the row swapped with row j. Returns 0, or j + 1 for the first exactly zero pivot
    (the factorization stops there). Allocates one scratch vector of kl + 1 doubles."""
    n, w = ab.shape
    a = ab.reshape(ab.size)  # flat: column c of A starts at c (w − 1) + kv
    kv = kl + ku
    column = np.empty(kl + 1)  # the multipliers of step j, apart from the band they update
    last = 0  # the last column reached by U so far
    for j in range(n):
        km = min(kl, n - 1 - j)
        d = j * w + kv  # A[j, j]
        p, big = 0, abs(a[d])
        for i in range(1, km + 1):
            if abs(a[d + i]) > big:
                p, big = i, abs(a[d + i])
        ipiv[j] = j + p
        if big == 0.0:
            return j + 1
        last = max(last, min(j + ku + p, n - 1))
        if p != 0:  # swap rows j and j + p in columns j .. last
            for q in range(d, d + (last - j) * (w - 1) + 1, w - 1):  # A[j, c], c ≥ j
                a[q], a[q + p] = a[q + p], a[q]
        inv = 1.0 / a[d]
        for i in range(1, km + 1):
            a[d + i] *= inv
            column[i] = a[d + i]
        for c in range(1, last - j + 1):  # A[j, j + c]
            q = d + c * (w - 1)
            u = a[q]
            if u != 0.0:  # RCM bands are sparse inside: skip the empty columns of U
                for i in range(1, km + 1):
                    a[q + i] -= column[i] * u
    return 0


@kernel
def band_solve(ab, kl, ku, ipiv, b):
    """Solve A x = b in place (b becomes x) with the factors of :func:`band_factor`."""
    n, w = ab.shape
    a = ab.reshape(ab.size)
    kv = kl + ku
    for j in range(n):  # L y = P b, applying the swaps as they were made
        p = ipiv[j]
        b[j], b[p] = b[p], b[j]
        bj = b[j]
        d = j * w + kv
        for i in range(1, min(kl, n - 1 - j) + 1):
            b[j + i] -= a[d + i] * bj
    for j in range(n - 1, -1, -1):  # U x = y, by columns
        d = j * w + kv
        b[j] /= a[d]
        bj = b[j]
        for i in range(max(0, j - kv), j):
            b[i] -= a[d - j + i] * bj


class LinearSolver:
    """Factorization and solve of an n × n matrix of fixed pattern.

    rows, cols: the (row, column) of every value that :meth:`factor` and :meth:`matrix` will be
    given, in that order; entries may repeat (their values are summed). method: ``"band"`` or
    ``"superlu"``; by default chosen from the bandwidth after RCM (module docstring).

    For compiled callers of the band kernels: perm (new → old DOF), kl, ku, position (flat
    index into ab of each value), ab and ipiv; K x = r is ``b = r[perm]``, :func:`scatter_band`,
    :func:`band_factor`, :func:`band_solve` on b, ``x[perm] = b``."""

    def __init__(self, n, rows, cols, method=None):
        rows, cols = np.asarray(rows, np.int64), np.asarray(cols, np.int64)
        self.n = n
        key = cols * n + rows  # column-major: CSC order
        uniq, self.csc_position = np.unique(key, return_inverse=True)
        self.indices = (uniq % n).astype(np.int32)
        self.indptr = np.searchsorted(uniq // n, np.arange(n + 1)).astype(np.int32)
        structure = sp.csr_matrix((np.ones(len(uniq)), self.indices, self.indptr), (n, n))
        self.perm = reverse_cuthill_mckee((structure + structure.T).tocsr(),
                                          symmetric_mode=True).astype(np.int64)
        inverse = np.empty(n, np.int64)
        inverse[self.perm] = np.arange(n)
        pr, pc = inverse[rows], inverse[cols]
        self.kl = int(max(0, (pr - pc).max(initial=0)))
        self.ku = int(max(0, (pc - pr).max(initial=0)))
        work = self.kl * (self.kl + self.ku)
        self.method = method or ("band" if work <= BAND_WORK_PER_COLUMN else "superlu")
        if self.method == "band":
            width = 2 * self.kl + self.ku + 1
            self.position = pc * width + (self.kl + self.ku) + pr - pc
            self.ab = np.zeros((n, width))
            self.ipiv = np.zeros(n, np.int64)
        elif self.method != "superlu":
            raise ValueError(f"unknown method {self.method!r}")
        self.lu = None

    def matrix(self, values):
        """The matrix as CSC, in the original numbering."""
        data = np.bincount(self.csc_position, weights=values, minlength=len(self.indices))
        return sp.csc_matrix((data, self.indices, self.indptr), shape=(self.n, self.n))

    def factor(self, values):
        """Factorize the matrix of these pattern values; raises SingularTangent."""
        values = np.ascontiguousarray(values, dtype=np.float64)
        if self.method == "band":
            scatter_band(values, self.position, self.ab)
            info = band_factor(self.ab, self.kl, self.ku, self.ipiv)
            if info:
                raise SingularTangent(f"zero pivot at free DOF {self.perm[info - 1]}")
        else:
            try:
                self.lu = splu(self.matrix(values))
            except RuntimeError as exc:  # SuperLU: "Factor is exactly singular"
                raise SingularTangent(str(exc)) from None

    def solve(self, rhs):
        """x with K x = rhs for the last factorized K (rhs: (n,))."""
        if self.method == "superlu":
            return self.lu.solve(rhs)
        b = np.asarray(rhs, dtype=np.float64)[self.perm]
        band_solve(self.ab, self.kl, self.ku, self.ipiv, b)
        x = np.empty_like(b)
        x[self.perm] = b
        return x
