"""Solution procedures: the discrete system, Newton's method, and the static load stepping.

:class:`System` holds the configuration (nodes, stiffness and Gauss points) and assembles the
residual P and tangent K = S + G + L^f (THEORY §4.13, eqs. 4.4a,b) at a given load time.
:func:`simulate` runs the analysis of a model and writes every output step to the results.
"""

from dataclasses import dataclass, field

import numpy as np

from .assembly import Assembler, SingularTangent
from .element import element_forces, update_configuration
from .loads import build_loads, distributed_follower, point_follower
from .mesh import GAUSS_XI, build_mesh
from .results import ResultsWriter
from .rotations import quat_mul

ROUNDOFF_INCREMENT = 1.0e-12  # relative: a Newton increment this small is at round-off
ROUNDOFF_RESIDUAL = 1.0e-13  # relative to the force scale: a residual at round-off


class SolverError(RuntimeError):
    """A step failed to converge; carries the residual history."""

    def __init__(self, message, history, time=None):
        self.history, self.time = history, time
        super().__init__(message)

    def describe(self):
        return (f"step at time {self.time:g} failed: {self}; residual history "
                + ", ".join(f"{h:.3e}" for h in self.history))


@dataclass
class NewtonResult:
    iterations: int
    residual: float
    history: list = field(default_factory=list)


class System:
    """Configuration and assembled equations of a meshed model (Simo–Vu-Quoc update, R1)."""

    def __init__(self, model, mesh=None):
        self.model = model
        self.mesh = mesh = mesh or build_mesh(model)
        self.loads = build_loads(model, mesh, static=model.analysis.type == "static")
        ne = mesh.n_elements
        # configuration: translation slots, rotation slots (rotation from the reference),
        # stiffness points (Λ_P, K_P) and Gauss points (Λ_G)
        self.d = mesh.X.copy()
        self.qR = np.tile([0.0, 0.0, 0.0, 1.0], (mesh.n_rot, 1))
        self.qP = mesh.q0_mid.copy()
        self.KP = mesh.kappa0.copy()
        self.qG = mesh.q0_gauss.copy()
        # work arrays
        self.res_e = np.zeros((ne, 12))
        self.tan_e = np.zeros((ne, 12, 12))
        self.strain = np.zeros((ne, 6))
        self.stress = np.zeros((ne, 6))
        ls = self.loads
        self.res_pf = np.zeros((len(ls.pf_r), 6))
        self.tan_pf = np.zeros((len(ls.pf_r), 2, 3, 3))
        self.res_df = np.zeros((len(ls.df_elem), 12))
        self.tan_df = np.zeros((len(ls.df_elem), 2, 2, 2, 3, 3))
        self._build_pattern()
        self.energy = 0.0

    def _build_pattern(self):
        m, ls = self.mesh, self.loads
        self.edofs = m.element_dofs()
        pf_u, pf_th = m.dofs_t(ls.pf_t), m.dofs_r(ls.pf_r)  # (npf, 3)
        self.pf_dofs = np.concatenate([pf_u, pf_th], axis=1)
        df_dofs = self.edofs[ls.df_elem].reshape(-1, 2, 2, 3)  # [k, node, u|θ, i]
        rows = [np.broadcast_to(self.edofs[:, :, None], (m.n_elements, 12, 12)),
                np.broadcast_to(np.stack([pf_u, pf_th], 1)[:, :, :, None], (len(pf_u), 2, 3, 3)),
                np.broadcast_to(df_dofs.transpose(0, 2, 1, 3)[:, :, :, None, :, None],
                                (len(df_dofs), 2, 2, 2, 3, 3))]
        cols = [np.broadcast_to(self.edofs[:, None, :], (m.n_elements, 12, 12)),
                np.broadcast_to(pf_th[:, None, None, :], (len(pf_u), 2, 3, 3)),
                np.broadcast_to(df_dofs[:, None, None, :, 1, None, :],
                                (len(df_dofs), 2, 2, 2, 3, 3))]
        self.assembler = Assembler(m.n_dofs, m.fixed,
                                   np.concatenate([r.ravel() for r in rows]),
                                   np.concatenate([c.ravel() for c in cols]))

    # -- equations
    def assemble(self, t):
        """Residual P (all DOFs), tangent values (pattern order) and the force scale."""
        m, ls = self.mesh, self.loads
        energy = element_forces(self.d, self.qP, self.KP, m.conn_t, m.length, m.gamma0,
                                m.kappa0, m.C, self.res_e, self.tan_e, self.strain, self.stress)
        self.energy = float(energy.sum())
        n = m.n_dofs
        r_int = np.bincount(self.edofs.ravel(), self.res_e.ravel(), minlength=n)
        f_ext = ls.fixed_vector(t)
        r = r_int - f_ext
        scale = ls.factors(t)
        if len(ls.pf_r):
            point_follower(self.qR, ls.pf_r, ls.pf_q0, ls.pf_FM, scale[ls.pf_load],
                           self.res_pf, self.tan_pf)
            r += np.bincount(self.pf_dofs.ravel(), self.res_pf.ravel(), minlength=n)
        if len(ls.df_elem):
            distributed_follower(self.qG, ls.df_elem, m.length, ls.df_FM, scale[ls.df_load],
                                 self.res_df, self.tan_df)
            r += np.bincount(self.edofs[ls.df_elem].ravel(), self.res_df.ravel(), minlength=n)
        values = np.concatenate([self.tan_e.ravel(), self.tan_pf.ravel(), self.tan_df.ravel()])
        force_scale = max(np.linalg.norm(r_int), np.linalg.norm(f_ext), np.linalg.norm(r))
        return r, values, force_scale

    STATE = ("d", "qR", "qP", "KP", "qG")

    def snapshot(self):
        """A copy of the configuration (to restore after a trial)."""
        return {k: getattr(self, k).copy() for k in self.STATE}

    def restore(self, snap):
        for k in self.STATE:
            getattr(self, k)[...] = snap[k]

    def update(self, delta):
        """Apply a full-length increment (THEORY §4.5) to the configuration."""
        update_configuration(delta, self.mesh.n_trans, self.d, self.qR, self.qP, self.KP,
                             self.qG, self.mesh.conn_r, self.mesh.length, GAUSS_XI)

    # -- solution
    def newton(self, t, tol, max_iterations):
        """Newton's method at load time t; converged when ‖P‖ ≤ tol ‖P⁽⁰⁾‖, or when the
        residual is at round-off, or the increment is at round-off and ‖P‖ stopped falling."""
        free = self.assembler.free
        history = []
        position_scale = max(1.0, float(np.abs(self.mesh.X).max()))
        step = np.inf
        for it in range(max_iterations + 1):
            r, values, force_scale = self.assemble(t)
            norm = float(np.linalg.norm(r[free]))
            history.append(norm)
            if not np.isfinite(norm):
                raise SolverError("the residual is not finite (NaN or Inf)", history)
            if norm <= max(tol * history[0], ROUNDOFF_RESIDUAL * force_scale):
                return NewtonResult(it, norm, history)
            if it and step <= ROUNDOFF_INCREMENT * position_scale and norm >= 0.5 * history[-2]:
                return NewtonResult(it, norm, history)
            if it == max_iterations:
                break
            try:
                dx = self.assembler.solve(values, -r[free])
            except SingularTangent:
                raise SolverError("the tangent matrix is singular (is the structure free to "
                                  "move? a static analysis needs supports)", history) from None
            delta = np.zeros(self.mesh.n_dofs)
            delta[free] = dx
            step = float(np.linalg.norm(dx))
            self.update(delta)
        raise SolverError(f"Newton did not converge in {max_iterations} iterations", history)

    # -- output
    def node_quaternions(self, beam):
        nodes = self.mesh.beams[beam]
        return np.array([quat_mul(self.qR[r], q0) for r, q0 in zip(nodes.slot_r, nodes.q0)])

    def record(self, t, newton):
        """One output step in the results layout (MODEL_FORMAT §3)."""
        m = self.mesh
        zero3 = np.zeros(3)
        out = {"time": t, "frame/position": zero3, "frame/velocity": zero3,
               "energy/kinetic": 0.0, "energy/strain": self.energy, "energy/potential": 0.0,
               "momentum/linear": zero3, "momentum/angular": zero3,
               "solver/iterations": newton.iterations, "solver/residual": newton.residual}
        for name, nodes in m.beams.items():
            x = self.d[nodes.slot_t]
            out[f"beams/{name}/position"] = x
            out[f"beams/{name}/relative_position"] = x
            out[f"beams/{name}/rotation"] = self.node_quaternions(name)
            out[f"beams/{name}/velocity"] = np.zeros_like(x)
            out[f"beams/{name}/angular_velocity"] = np.zeros_like(x)
            out[f"beams/{name}/strain"] = self.strain[nodes.elements]
            out[f"beams/{name}/stress"] = self.stress[nodes.elements]
        for name, slot in m.points.items():
            out[f"points/{name}/position"] = self.d[slot]
            out[f"points/{name}/relative_position"] = self.d[slot]
        return out


def solve_static(system, on_step=None):
    """Load stepping: the load factor λ runs 0 → 1 in `steps` increments, Newton at each.
    Yields (λ, NewtonResult) after each converged step, the reference state first."""
    a = system.model.analysis
    r, _, _ = system.assemble(0.0)
    yield 0.0, NewtonResult(0, float(np.linalg.norm(r[system.assembler.free])))
    for k in range(1, a.steps + 1):
        lam = k / a.steps
        try:
            result = system.newton(lam, a.tolerance, a.max_iterations)
        except SolverError as exc:
            exc.time = lam
            raise
        yield lam, result


def simulate(model, output=None, progress=None):
    """Run the model's analysis; write results to `output` (HDF5) if given.

    Returns the :class:`System` in its final state. Raises SolverError when a step fails
    (the results file then holds every earlier step, status "failed")."""
    system = System(model)
    a = model.analysis
    writer = ResultsWriter(output, model, system.mesh) if output is not None else None
    try:
        for k, (lam, res) in enumerate(solve_static(system)):
            if writer and (k % a.output_every == 0 or k == a.steps):
                writer.append(system.record(lam, res))
            if progress:
                progress(k, a.steps, lam, res)
    except SolverError as exc:
        if writer:
            writer.close("failed", exc.describe())
        raise
    except BaseException:
        if writer:
            writer.close("failed", "interrupted")
        raise
    if writer:
        writer.close("complete", "")
    return system
