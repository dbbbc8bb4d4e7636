"""Newton's method on the manifold with round-off-aware stopping rules (theory §14.1, §14.3)."""

from dataclasses import dataclass, field

import numpy as np

from ..assembly import SingularTangent
from ..errors import SolverError

ROUNDOFF_INCREMENT = 1.0e-12  # relative: a Newton increment this small is at round-off
ROUNDOFF_RESIDUAL = 1.0e-13  # relative to the force scale: a residual at round-off
MAX_STEP_ROTATION = 0.5 * np.pi  # |Θ| per step at most (the logarithm needs |Θ| < π)


@dataclass
class NewtonResult:
    iterations: int
    residual: float
    history: list = field(default_factory=list)


def newton(equations, state, t, tol, max_iterations, integrator=None):
    """Newton's method at load time t; converged when ‖P‖ ≤ tol ‖P⁽⁰⁾‖, or when the residual
    is at round-off, or the increment is at round-off and ‖P‖ stopped falling."""
    free, mesh = equations.free, equations.mesh
    history = []
    position_scale = max(1.0, float(np.abs(state.d).max()))
    step = np.inf
    for it in range(max_iterations + 1):
        r, values, force_scale = equations.assemble(state, t)
        norm = float(np.linalg.norm(r[free]))
        history.append(norm)
        if not np.isfinite(norm):
            bad = free[np.flatnonzero(~np.isfinite(r[free]))[0]]
            raise SolverError("the residual is not finite (NaN or Inf) at "
                              f"{mesh.describe_dof(bad)}", history)
        if norm <= max(tol * history[0], ROUNDOFF_RESIDUAL * force_scale,
                       equations.residual_floor):
            return NewtonResult(it, norm, history)
        if it and step <= ROUNDOFF_INCREMENT * position_scale and norm >= 0.5 * history[-2]:
            return NewtonResult(it, norm, history)
        if it == max_iterations:
            break
        try:
            dx = equations.solve(values, -r[free])
        except SingularTangent:
            raise SolverError("the tangent matrix is singular (is the structure free to "
                              "move? a static analysis needs supports)", history) from None
        worst = free[np.argmax(np.abs(r[free]))]
        delta = np.zeros(mesh.n_dofs)
        delta[free] = dx
        step = float(np.linalg.norm(dx))
        equations.update(state, delta)
        if integrator is not None and integrator.largest_rotation > MAX_STEP_ROTATION:
            raise SolverError(f"a rotation of {integrator.largest_rotation:.3g} rad in one step "
                              "(at most π/2 can be integrated): reduce dt", history)
    raise SolverError(f"Newton did not converge in {max_iterations} iterations; largest "
                      f"residual at {mesh.describe_dof(worst)}", history)
