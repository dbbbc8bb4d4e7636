"""Adding element- or point-wise vectors into the global residual (compiled)."""

from ..jit import kernel


@kernel
def scatter_add(r, dofs, values):
    """r[dofs] += values for flat index and value arrays of equal size (repeated DOFs add)."""
    for k in range(dofs.size):
        r[dofs.flat[k]] += values.flat[k]
