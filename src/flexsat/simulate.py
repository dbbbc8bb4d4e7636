"""Solution procedures: the discrete system, Newton's method, load and time stepping.

:class:`System` holds the configuration (nodes, stiffness and inertia points) and assembles the
residual P and tangent K = M + S + G + L^f (THEORY §4.13, eqs. 4.4a,b) at a given time.
:func:`solve_static` steps the load factor, :func:`solve_dynamic` steps time with the Newmark
algorithm of Box 2 and the far field of §4.1; :func:`simulate` runs a model's analysis and
writes every output step to the results.
"""

from dataclasses import dataclass, field

import numpy as np

from .assembly import Assembler, SingularTangent
from .element import element_forces, update_configuration
from .farfield import FloatingFrame, InertialFrame
from .gravity import EXACT, FULL, TAYLOR2, gravity_forces
from . import joints
from .integrators import Integrator, generalized_alpha
from .loads import build_loads, distributed_follower, point_follower
from .mesh import build_mesh
from .results import ResultsWriter
from .rotations import expm, quat_conj, quat_log, quat_mul, quat_to_matrix, quats_to_matrices

ROUNDOFF_INCREMENT = 1.0e-12  # relative: a Newton increment this small is at round-off
ROUNDOFF_RESIDUAL = 1.0e-13  # relative to the force scale: a residual at round-off
MAX_STEP_ROTATION = 0.5 * np.pi  # |Θ| per step at most (THEORY §4.4: the log needs |Θ| < π)


class SolverError(RuntimeError):
    """A step failed to converge; carries the residual history."""

    def __init__(self, message, history, time=None):
        self.history, self.time, self.cuts = history, time, 0
        super().__init__(message)

    def describe(self):
        cut = f" (after halving the step {self.cuts} times)" if self.cuts else ""
        return (f"step at time {self.time:g} failed{cut}: {self}; residual history "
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
        # stiffness points (Λ_P, K_P) and inertia points (Λ_I; Gauss points and masses)
        self.d = mesh.X.copy()
        self.qR = np.tile([0.0, 0.0, 0.0, 1.0], (mesh.n_rot, 1))
        self.qP = mesh.q0_mid.copy()
        self.KP = mesh.kappa0.copy()
        self.qI = mesh.inertia.q0.copy()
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
        a = model.analysis
        self.integrator = None
        if a.type == "dynamic":
            if a.integrator == "newmark":
                self.integrator = Integrator(self, a.beta, a.gamma)
            else:
                alpha_m, alpha_f, beta, gamma = generalized_alpha(a.rho_inf)
                self.integrator = Integrator(self, beta, gamma, alpha_m, alpha_f)
        self.frame = InertialFrame()
        orbit = model.orbit
        self.gravity_law = None if orbit is None else FULL if a.frame == "inertial" else \
            {"taylor2": TAYLOR2, "exact": EXACT}[orbit["gravity"]]
        self._build_pattern()
        self.energy = self.potential = 0.0
        self.repositionings = 0
        self.free_flying = a.type == "dynamic" and not mesh.fixed.any()
        self.step = 0.0  # the current (sub-)step size after a cut-back; 0: the grid step
        # Lagrange multipliers of the revolute joints, and the scale of their rows
        self.lam = np.zeros(2 * len(mesh.revolutes.slot_a))
        self.joint_scale = float(np.median(mesh.C[:, 3:].max(axis=1) / mesh.length))
        self.constraint = np.zeros((len(mesh.revolutes.slot_a), 2))
        self.rotation_history = []
        # the round-off floor of the residual: the strains of stiff elements lose ε of the
        # chord, and their resultants ε C; the residual cannot be trusted below that
        self.residual_floor = 8 * np.finfo(float).eps * np.sqrt(np.sum(
            (mesh.C.max(axis=1) * (1.0 + mesh.length)) ** 2))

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
        self.n_static_values = sum(r.size for r in rows)
        if self.integrator is not None:
            inertia_rows, inertia_cols = Integrator.pattern(m)
            self.n_inertia_values = sum(r.size for r in inertia_rows)
            rows += inertia_rows
            cols += inertia_cols
            if self.gravity_law is not None:  # translational blocks of the inertia points
                rows.append(inertia_rows[0])
                cols.append(inertia_cols[0])
        if len(m.revolutes.slot_a):  # last: the initial-acceleration solve keeps them
            joint_rows, joint_cols = joints.pattern(m)
            rows += joint_rows
            cols += joint_cols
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
            distributed_follower(self.qI, ls.df_elem, m.length, ls.df_FM, scale[ls.df_load],
                                 self.res_df, self.tan_df)
            r += np.bincount(self.edofs[ls.df_elem].ravel(), self.res_df.ravel(), minlength=n)
        values = [self.tan_e.ravel(), self.tan_pf.ravel(), self.tan_df.ravel()]
        force_scale = max(np.linalg.norm(r_int), np.linalg.norm(f_ext), np.linalg.norm(r))
        if self.integrator is not None:
            if self.integrator.h is None:  # no step under way (initial accelerations)
                values.append(np.zeros(self.n_inertia_values))
            else:
                r_inertia, v_inertia = self.integrator.inertia(self)
                r += r_inertia
                values.append(v_inertia)
                force_scale = max(force_scale, np.linalg.norm(r_inertia))
        if self.gravity_law is not None:
            r_g, v_g = self.gravity()
            r += r_g
            values.append(v_g)
        if len(m.revolutes.slot_a):
            r_j, self.constraint, v_j = joints.constraint_terms(m, self.qR, self.lam,
                                                                self.joint_scale)
            r += r_j
            values += v_j
        return r, np.concatenate(values), force_scale

    def gravity(self):
        """Residual −Σ N_I f_g and load stiffness N_I N_J K_g of gravity at the inertia points
        (tidal form in the floating frame, THEORY §3.5, §4.6)."""
        m = self.mesh
        ip = m.inertia
        x = np.einsum("pi,pij->pj", ip.N, self.d[ip.slot_t])
        f, K = np.empty((len(ip), 3)), np.empty((len(ip), 3, 3))
        self.potential = gravity_forces(x, self.frame.Z, self.model.orbit["mu"],
                                        ip.weight * ip.rhoA, self.gravity_law, f, K)
        r = -np.bincount(m.dofs_t(ip.slot_t).ravel(), (ip.N[:, :, None] * f[:, None, :]).ravel(),
                         minlength=m.n_dofs)
        blocks = ip.N[:, :, None, None, None] * ip.N[:, None, :, None, None] * K[:, None, None]
        return r, blocks.ravel()

    def external_resultant(self, t):
        """Resultant of the applied forces at t in the current configuration (seed eq. 3.6a:
        fixed forces, and follower forces with the rotations of this configuration)."""
        m, ls = self.mesh, self.loads
        F = ls.fixed_vector(t)[:3 * m.n_trans].reshape(-1, 3).sum(axis=0)
        scale = ls.factors(t)
        if len(ls.pf_r):
            point_follower(self.qR, ls.pf_r, ls.pf_q0, ls.pf_FM, scale[ls.pf_load],
                           self.res_pf, self.tan_pf)
            F -= self.res_pf[:, :3].sum(axis=0)
        if len(ls.df_elem):
            distributed_follower(self.qI, ls.df_elem, m.length, ls.df_FM, scale[ls.df_load],
                                 self.res_df, self.tan_df)
            F -= self.res_df[:, [0, 1, 2, 6, 7, 8]].reshape(-1, 2, 3).sum(axis=(0, 1))
        return F

    STATE = ("d", "qR", "qP", "KP", "qI", "lam")

    def snapshot(self):
        """A copy of the configuration (to restore after a trial)."""
        return {k: getattr(self, k).copy() for k in self.STATE}

    def restore(self, snap):
        for k, value in snap.items():
            getattr(self, k)[...] = value

    def rigid_predictor(self, t, iterations=3):
        """Start the step of a free-flying structure from the state at t_n moved rigidly, then
        refine that rigid motion by Newton on the six rigid modes (residual and tangent
        projected on them). The first guess turns every rotation by the mean increment of the
        rotation slots extrapolated from the last two steps (hw̄ + h²(½−β)ᾱ at the start) and
        moves the centre of mass by its Newmark displacement.

        Positions are turned exactly about the centre of mass, so a finite rotation per step
        costs no strain; Newton then corrects only the deformation. (The additive update of a
        finite rotation stretches a stiff structure by O(θ²), and the ensuing corrections feed
        the nearly massless spin about a beam's axis: Newton diverges for the seed's satellite
        at h = 50–100 s without this.)"""
        m, ig = self.mesh, self.integrator
        h, b = ig.h, ig.beta
        mass = m.lumped_mass()
        if len(self.rotation_history) == 2:
            theta = 2 * self.rotation_history[-1] - self.rotation_history[-2]
        else:
            R = quats_to_matrices(ig.qR)
            w = np.einsum("rij,rj->ri", R, ig.WR).mean(axis=0)
            alpha = np.einsum("rij,rj->ri", R, ig.aR).mean(axis=0)
            theta = h * w + h * h * (0.5 - b) * alpha
        shift = mass @ (h * ig.v + h * h * (0.5 - b) * ig.a) / mass.sum()
        self.move_rigidly(shift, theta)
        free = self.assembler.free
        for _ in range(iterations):
            r, values, _ = self.assemble(t)
            x = self.d - mass @ self.d / mass.sum()
            modes = np.zeros((m.n_dofs, 6))  # rigid modes: (Δc, θ̄) ↦ (Δc + θ̄ × x, θ̄)
            for k in range(3):
                modes[np.arange(k, 3 * m.n_trans, 3), k] = 1.0
                modes[3 * m.n_trans + np.arange(k, 3 * m.n_rot, 3), 3 + k] = 1.0
                modes[:3 * m.n_trans, 3 + k] = np.cross(np.eye(3)[k], x).ravel()
            modes = modes[free]
            K = self.assembler.matrix(values)
            y = np.linalg.solve(modes.T @ (K @ modes), -modes.T @ r[free])
            self.move_rigidly(y[:3], y[3:])

    def move_rigidly(self, shift, theta):
        """Translate by `shift` and turn by exp[θ^] about the centre of mass: every rotation
        by the uniform increment θ (K_P unchanged), every position exactly."""
        m = self.mesh
        mass = m.lumped_mass()
        centre = mass @ self.d / mass.sum()
        delta = np.zeros(m.n_dofs)
        delta[3 * m.n_trans:m.lambda_offset] = np.tile(theta, m.n_rot)
        self.update(delta)
        self.d[...] = centre + shift + (self.d - centre) @ expm(theta).T

    def record_rotation(self, q_before):
        """Mean spatial rotation increment of the slots over the step just taken."""
        inc = np.array([quat_log(quat_mul(q, quat_conj(p))) for q, p in zip(self.qR, q_before)])
        self.rotation_history = (self.rotation_history + [inc.mean(axis=0)])[-2:]

    def update(self, delta):
        """Apply a full-length increment (THEORY §4.5) to the configuration."""
        m = self.mesh
        update_configuration(delta, m.n_trans, self.d, self.qR, self.qP, self.KP, self.qI,
                             m.conn_r, m.length, m.inertia.slot_r, m.inertia.N)
        self.lam += delta[m.lambda_offset:]

    # -- solution
    def newton(self, t, tol, max_iterations):
        """Newton's method at load time t; converged when ‖P‖ ≤ tol ‖P⁽⁰⁾‖, or when the
        residual is at round-off, or the increment is at round-off and ‖P‖ stopped falling."""
        free = self.assembler.free
        history = []
        position_scale = max(1.0, float(np.abs(self.d).max()))
        step = np.inf
        for it in range(max_iterations + 1):
            r, values, force_scale = self.assemble(t)
            norm = float(np.linalg.norm(r[free]))
            history.append(norm)
            if not np.isfinite(norm):
                bad = free[np.flatnonzero(~np.isfinite(r[free]))[0]]
                raise SolverError("the residual is not finite (NaN or Inf) at "
                                  f"{self.mesh.describe_dof(bad)}", history)
            if norm <= max(tol * history[0], ROUNDOFF_RESIDUAL * force_scale,
                           self.residual_floor):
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
            worst = free[np.argmax(np.abs(r[free]))]
            delta = np.zeros(self.mesh.n_dofs)
            delta[free] = dx
            step = float(np.linalg.norm(dx))
            self.update(delta)
            if self.integrator is not None and self.integrator.largest_rotation > \
                    MAX_STEP_ROTATION:
                raise SolverError(f"a rotation of {self.integrator.largest_rotation:.3g} rad in "
                                  "one step (at most π/2 can be integrated): reduce dt",
                                  history)
        raise SolverError(f"Newton did not converge in {max_iterations} iterations; largest "
                          f"residual at {self.mesh.describe_dof(worst)}", history)

    # -- output
    def node_quaternions(self, beam):
        nodes = self.mesh.beams[beam]
        return np.array([quat_mul(self.qR[r], q0) for r, q0 in zip(nodes.slot_r, nodes.q0)])

    def record(self, t, newton):
        """One output step in the results layout (MODEL_FORMAT §3)."""
        m, ig = self.mesh, self.integrator
        ip = m.inertia
        Z, V = self.frame.Z, self.frame.V
        zero = np.zeros_like(self.d)
        v = zero if ig is None else ig.v
        w = zero[:m.n_rot] if ig is None else np.einsum(
            "rij,rj->ri", quats_to_matrices(self.qR), ig.WR)  # spatial w at the rotation slots
        out = {"time": t, "frame/position": Z, "frame/velocity": V,
               "energy/strain": self.energy, "energy/potential": self.potential,
               "solver/iterations": newton.iterations, "solver/residual": newton.residual}
        # kinetic energy and momenta by the inertia quadrature (THEORY §2.5)
        mass = ip.weight * ip.rhoA
        x = Z + np.einsum("pi,pij->pj", ip.N, self.d[ip.slot_t])
        xdot = V + np.einsum("pi,pij->pj", ip.N, v[ip.slot_t])
        WI = np.zeros((len(ip), 3)) if ig is None else ig.WI
        JW = np.einsum("pij,pj->pi", ip.J, WI)
        out["energy/kinetic"] = 0.5 * float(mass @ np.einsum("pi,pi->p", xdot, xdot)
                                            + ip.weight @ np.einsum("pi,pi->p", WI, JW))
        out["momentum/linear"] = mass @ xdot
        out["momentum/angular"] = mass @ np.cross(x, xdot) + ip.weight @ np.einsum(
            "pij,pj->pi", quats_to_matrices(self.qI), JW)
        for name, nodes in m.beams.items():
            d = self.d[nodes.slot_t]
            out[f"beams/{name}/position"] = Z + d
            out[f"beams/{name}/relative_position"] = d
            out[f"beams/{name}/rotation"] = self.node_quaternions(name)
            out[f"beams/{name}/velocity"] = V + v[nodes.slot_t]
            out[f"beams/{name}/angular_velocity"] = w[nodes.slot_r]
            out[f"beams/{name}/strain"] = self.strain[nodes.elements]
            out[f"beams/{name}/stress"] = self.stress[nodes.elements]
        for name, slot in m.points.items():
            out[f"points/{name}/position"] = Z + self.d[slot]
            out[f"points/{name}/relative_position"] = self.d[slot]
        return out


def solve_static(system, start=None):
    """Load stepping: the load factor λ runs 0 → 1 in `steps` increments, Newton at each, a
    failed increment halved (at most MAX_CUTS times) and grown back after easy ones. Yields
    (λ, NewtonResult) at every grid value, the reference state first (unless resuming from
    grid index `start` with the state already restored)."""
    a = system.model.analysis
    grid = time_grid(a)
    if start is None:
        start = 0
        r, _, _ = system.assemble(0.0)
        yield 0.0, NewtonResult(0, float(np.linalg.norm(r[system.assembler.free])))

    def advance(lam0, h):
        return system.newton(lam0 + h, a.tolerance, a.max_iterations)

    for t0, t1 in zip(grid[start:-1], grid[start + 1:]):
        yield t1, _interval(system, t0, t1, advance)


def _interval(system, t0, t1, advance):
    """Advance from grid time t0 to t1 in sub-steps: halve a step whose Newton fails, grow it
    back (×2, up to the grid step) after an easy one. Returns the interval's NewtonResult
    (iterations summed over the sub-steps)."""
    full = t1 - t0
    h = min(system.step, full) if system.step else full
    t, cuts, iterations = t0, 0, 0
    while t < t1 - 1e-12 * full:
        step = min(h, t1 - t)
        state = capture(system)
        try:
            result = advance(t, step)
        except SolverError as exc:
            restore_state(system, state)
            cuts += 1
            if cuts > MAX_CUTS:
                exc.time, exc.cuts = t + step, MAX_CUTS
                raise
            h = 0.5 * step
            continue
        t += step
        iterations += result.iterations
        if result.iterations <= EASY_ITERATIONS and h < full:
            h = min(2.0 * h, full)
        system.step = h
    return NewtonResult(iterations, result.residual, result.history)


EASY_ITERATIONS = 4  # a sub-step converged in this many Newton iterations lets the step grow


def time_grid(analysis):
    """Output times of the analysis: load factors k/steps, or t_k = k dt ending at t_end."""
    if analysis.type == "static":
        return np.arange(analysis.steps + 1) / analysis.steps
    n = max(1, int(np.ceil(analysis.t_end / analysis.dt - 1e-9)))
    return np.append(np.arange(n) * analysis.dt, analysis.t_end)


def make_frame(system, Z, V):
    """The far field of the analysis: a floating frame at Z, Ż = V (about the central body of
    [orbit], if any), or the inertial frame."""
    model, ip = system.model, system.mesh.inertia
    orbit = model.orbit
    mu = orbit["mu"] if orbit else 0.0
    if model.analysis.frame == "floating":
        return FloatingFrame(Z, V, float(ip.weight @ ip.rhoA), mu,
                             orbit["far_field"] if orbit else "rk4")
    return InertialFrame(mu)


def set_initial_conditions(system):
    """Initial velocities (rigid motion about the centre of mass), the floating frame, and the
    initial accelerations: consistent, M⁰ [a; α] = −P(a = 0, A = 0) (THEORY §4.14), or zero.

    With [orbit] the centre of mass is placed at Z(0) with velocity Ż(0); in the floating frame
    the near field starts as the reference configuration about its centre of mass."""
    model, m, ig = system.model, system.mesh, system.integrator
    ip = m.inertia
    initial, orbit = model.initial or {}, model.orbit
    w0 = np.asarray(initial.get("angular_velocity", np.zeros(3)), float)
    v0 = np.asarray(orbit["velocity"] if orbit else initial.get("velocity", np.zeros(3)), float)
    mass = ip.weight * ip.rhoA
    x_ip = np.einsum("pi,pij->pj", ip.N, system.d[ip.slot_t])
    centre = mass @ x_ip / mass.sum()
    Z0 = np.asarray(orbit["position"], float) if orbit else centre
    ig.v[...] = np.cross(w0, system.d - centre)
    system.frame = make_frame(system, Z0, v0)
    if model.analysis.frame == "floating":
        system.d -= centre
    else:  # the whole motion in the near field (with an orbit: absolute positions ~ |Z|)
        system.d += Z0 - centre
        ig.v += v0
    ig.d[...] = system.d
    for p in range(len(ip)):
        ig.WI[p] = quat_to_matrix(system.qI[p]).T @ w0
    ig.WR[...] = w0  # the slots' rotations from the reference are the identity at t = 0
    if model.analysis.initial_accelerations == "zero":
        return
    ig.frame_acceleration = system.frame.acceleration(0.0, system.external_resultant)
    r, _, _ = system.assemble(0.0)
    r += np.bincount(m.dofs_t(np.arange(m.n_trans)).ravel(),
                     np.outer(m.lumped_mass(), ig.frame_acceleration).ravel(),
                     minlength=m.n_dofs)
    r += ig.gyroscopic(system)
    values = np.zeros(system.assembler.keep.size)
    mass_values = ig.mass_values(system)
    values[system.n_static_values:system.n_static_values + mass_values.size] = mass_values
    if len(m.revolutes.slot_a):  # accelerations compatible with the joints: B [a; α] = 0
        _, _, (hess, coupling, transposed) = joints.constraint_terms(m, system.qR, system.lam,
                                                                     system.joint_scale)
        values[values.size - coupling.size - transposed.size:] = np.concatenate(
            [coupling, transposed])
    free = system.assembler.free
    try:
        x = np.zeros(m.n_dofs)
        x[free] = system.assembler.solve(values, -r[free])
    except SingularTangent:
        raise SolverError("the mass matrix is singular: every section needs positive rotary "
                          "inertia (rhoJ1, rhoJ2, rhoJ3)", [float(np.linalg.norm(r[free]))],
                          time=0.0) from None
    ig.set_initial_accelerations(system, x[:3 * m.n_trans].reshape(-1, 3),
                                 x[3 * m.n_trans:m.lambda_offset].reshape(-1, 3))
    system.lam[...] = x[m.lambda_offset:]


REPOSITION_TOLERANCE = 1e-3  # of the structure's size: |r| beyond this re-centres the frame
MAX_CUTS = 8  # a step may be halved this many times (to 1/256) before the run fails
INTEGRATOR_STATE = ("d", "v", "a", "acc", "qI", "WI", "aI", "AI", "qR", "WR", "aR", "AR")


def capture(system):
    """The full state: configuration, multipliers, integrator state at t_n, far field, step
    size and predictor history — enough to continue the run exactly (cut-back, resume)."""
    state = {f"system/{k}": v for k, v in system.snapshot().items() if v.size}
    ig = system.integrator
    if ig is not None:
        state.update({f"integrator/{k}": getattr(ig, k).copy() for k in INTEGRATOR_STATE
                      if getattr(ig, k).size})
        state["frame/Z"], state["frame/V"] = system.frame.Z.copy(), system.frame.V.copy()
        history = np.zeros((2, 3))
        for k, rotation in enumerate(system.rotation_history):
            history[k] = rotation
        state["predictor/rotations"] = history
        state["predictor/count"] = len(system.rotation_history)
    state["step"] = system.step or 0.0  # 0: the grid step
    state["repositionings"] = system.repositionings
    return state


def restore_state(system, state):
    system.restore({k.split("/")[1]: v for k, v in state.items() if k.startswith("system/")})
    ig = system.integrator
    if ig is not None:
        for k in INTEGRATOR_STATE:
            if f"integrator/{k}" in state:
                getattr(ig, k)[...] = state[f"integrator/{k}"]
        system.frame.Z = np.array(state["frame/Z"], float)
        system.frame.V = np.array(state["frame/V"], float)
        count = int(state["predictor/count"])
        system.rotation_history = list(np.array(state["predictor/rotations"])[:count])
    system.step = float(state["step"])
    system.repositionings = int(state["repositionings"])


def centre_offset(system):
    """r and ṙ: centre of mass of the near field relative to the frame origin (eqs. 4.5a,b)."""
    m, ig = system.mesh, system.integrator
    mass = m.lumped_mass()
    return mass @ system.d / mass.sum(), mass @ ig.v / mass.sum()


def reposition(system):
    """Re-centre the floating frame on the centre of mass (seed §4.3, THEORY §5): Z += r,
    Ż += ṙ; the near field shifts by −r, −ṙ; its acceleration by −[g(Z + r) − g(Z)], so that
    every inertial position, velocity and acceleration is unchanged. Rotations unchanged."""
    ig, frame = system.integrator, system.frame
    r, rdot = centre_offset(system)
    g_old = frame.gravity(frame.Z)
    frame.reposition(r, rdot)
    system.d -= r
    ig.d -= r
    ig.v -= rdot
    shift = frame.gravity(frame.Z) - g_old
    ig.a -= shift  # the scheme variable and the true acceleration alike
    ig.acc -= shift


def solve_dynamic(system, start=None):
    """Time stepping (THEORY §4.13): far field by RK4 with the rotations frozen at t_n, then
    Newton on the discretized near field at t_{n+1}; a failed step is halved (at most MAX_CUTS
    times) and grown back after easy ones, outputs stay on the grid. Yields (t, NewtonResult)
    at every grid time, t = 0 first (unless resuming from grid index `start`, state restored)."""
    a = system.model.analysis
    ig = system.integrator
    grid = time_grid(a)
    if start is None:
        start = 0
        set_initial_conditions(system)
        r, _, _ = system.assemble(0.0)
        yield 0.0, NewtonResult(0, float(np.linalg.norm(r[system.assembler.free])))
    orbit = system.model.orbit
    auto = orbit is not None and orbit["reposition"] == "auto" and a.frame == "floating"
    size = np.ptp(system.mesh.X, axis=0).max()

    def advance(t0, h):
        ig.h = h
        ig.frame_acceleration = system.frame.step(t0, h, system.external_resultant)
        q_before = system.qR.copy()
        if system.free_flying:
            system.rigid_predictor(t0 + h)
        result = system.newton(t0 + h, a.tolerance, a.max_iterations)
        ig.commit(system)
        system.record_rotation(q_before)
        if auto and np.linalg.norm(centre_offset(system)[0]) > REPOSITION_TOLERANCE * size:
            reposition(system)
            system.repositionings += 1
        return result

    for t0, t1 in zip(grid[start:-1], grid[start + 1:]):
        yield t1, _interval(system, t0, t1, advance)


def simulate(model, output=None, progress=None, resume=False):
    """Run the model's analysis; write results to `output` (HDF5) if given. With `resume`,
    continue the run in `output` from its last complete step (same model text required).

    Returns the :class:`System` in its final state. Raises SolverError when a step fails
    (the results file then holds every earlier step, status "failed")."""
    system = System(model)
    a = model.analysis
    grid = time_grid(a)
    n = len(grid) - 1
    solve = solve_static if a.type == "static" else solve_dynamic
    if resume:
        writer = ResultsWriter(output, model, system.mesh, resume=True)
        state, t_last = writer.checkpoint()
        if system.integrator is not None:
            system.frame = make_frame(system, state["frame/Z"], state["frame/V"])
        restore_state(system, state)
        first = int(np.argmin(np.abs(grid - t_last)))
        steps = enumerate(solve(system, start=first), first + 1)
    else:
        writer = ResultsWriter(output, model, system.mesh) if output is not None else None
        steps = enumerate(solve(system))
    try:
        for k, (t, res) in steps:
            if writer and (k % a.output_every == 0 or k == n):
                writer.append(system.record(t, res), capture(system))
            if progress:
                progress(k, n, t, res)
    except SolverError as exc:
        if writer:
            writer.close("failed", exc.describe(), repositionings=system.repositionings)
        raise
    except BaseException:
        if writer:
            writer.close("failed", "interrupted")
        raise
    if writer:
        writer.close("complete", "", repositionings=system.repositionings)
    return system
