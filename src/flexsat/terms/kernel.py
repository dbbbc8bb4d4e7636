"""The compiled side of the terms (theory §16): a term's data as a named tuple of plain arrays,
its kernel, and :func:`add_term`, through which compiled drivers add every term.

A kernel has the signature ``kernel(params, s, r, values) -> force scale``: params the term's
own named tuple, s the State's arrays (:meth:`flexsat.state.State.arrays`), r the residual (all
DOFs) and values the term's slice of the tangent values. :func:`register` binds a kernel to its
params type; :func:`add_term` then resolves, at compile time, to the kernel of the params it is
given, so that one compiled loop over a tuple of params adds every term of a model with no
Python between them (``assembly.assemble_terms``).
"""

from numba.core import types
from numba.extending import overload

from ..jit import kernel


def add_term(params, s, r, values):
    """Add the term of `params` into r and values (compiled code only); its force scale."""
    raise NotImplementedError("add_term runs inside compiled code")


def register(params_type, kernel):
    """Make `kernel` the one that :func:`add_term` calls for params of `params_type`."""

    @overload(add_term)
    def _add_term(params, s, r, values):
        if isinstance(params, types.BaseNamedTuple) and params.instance_class is params_type:
            return lambda params, s, r, values: kernel(params, s, r, values)


class Term:
    """What every term shares: ``add`` runs its kernel alone (named operators, tests);
    ``prepare(state, t)`` sets what stays fixed in a Newton solve at load time t (histories,
    the step's closed forms), once per solve."""

    active = True

    def prepare(self, state, t):
        """Nothing is fixed per solve by default."""

    def add(self, state, t, r, values):
        """Add this term's residual into r and its tangent values; its force scale."""
        self.prepare(state, t)
        return self.kernel(self.params, state.arrays(), r, values)


@kernel
def add_scaled(r, part):
    """r += part; the Euclidean norm of part (a term's force scale)."""
    total = 0.0
    for i in range(r.size):
        r[i] += part[i]
        total += part[i] * part[i]
    return total ** 0.5
