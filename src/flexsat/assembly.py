"""Global sparse assembly and the linear solve of the Newton system (THEORY §4.13).

The sparsity pattern is fixed by the mesh: it is built once from every block's (row, column)
indices, with the held DOFs removed, and each assembly is a single ``bincount`` of the block
values into the CSC data array. The tangent is non-symmetric; it is factorized by SuperLU.
"""

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu


class SingularTangent(RuntimeError):
    """The tangent could not be factorized (a mechanism, or a lost step)."""


class Assembler:
    def __init__(self, n_dofs, fixed, rows, cols):
        """rows, cols: flat global indices of every tangent entry, in the order of the values
        passed to :meth:`matrix`."""
        self.free = np.flatnonzero(~fixed)
        nf = len(self.free)
        index = np.full(n_dofs, -1, dtype=np.int64)
        index[self.free] = np.arange(nf)
        fr, fc = index[rows], index[cols]
        self.keep = (fr >= 0) & (fc >= 0)
        key = fc[self.keep] * nf + fr[self.keep]  # column-major: CSC order
        uniq, self.position = np.unique(key, return_inverse=True)
        self.indices = (uniq % nf).astype(np.int32)
        self.indptr = np.searchsorted(uniq // nf, np.arange(nf + 1)).astype(np.int32)
        self.shape = (nf, nf)

    def matrix(self, values):
        """The free-free tangent as a CSC matrix."""
        data = np.bincount(self.position, weights=values[self.keep],
                           minlength=len(self.indices))
        return sp.csc_matrix((data, self.indices, self.indptr), shape=self.shape)

    def solve(self, values, rhs):
        """Solve K x = rhs on the free DOFs."""
        try:
            return splu(self.matrix(values)).solve(rhs)
        except RuntimeError as exc:  # SuperLU: "Factor is exactly singular"
            raise SingularTangent(str(exc)) from None
