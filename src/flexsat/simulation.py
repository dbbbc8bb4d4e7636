"""A run, step by step: :class:`Simulation` (``.step()``, ``.time``, ``.t_end``, ``.close()``)
and :func:`simulate`, which runs it to the end.

A Simulation builds the mesh, the integrator, the equations (the model's terms) and the State,
takes the initial step, and then advances one grid step per ``step()``, writing every output
step to the results file; a failed step leaves status "failed" and every earlier step intact.
"""

from dataclasses import replace
from pathlib import Path

import numpy as np

from .assembly import Equations
from .drivers import Drivers
from .errors import SolverError
from .integrators import make_integrator
from .modal import modes_about, write_modes
from .mesh import build_mesh
from .model import Model, load_model
from .model.checks import check_values
from .results import ResultsWriter, open_results
from .results.continuation import continuation
from .results.hdf5 import get_attrs
from .results.integrity import scan
from .sensors import build_sensors, readings
from .measures import momenta_and_kinetic_energy, node_triads, spatial_angular_velocities
from .solvers.dynamic import DynamicSolver
from .solvers.static import StaticSolver
from .solvers.stepping import interval, output_steps, time_grid
from .state import State


class Simulation:
    """One analysis of a model; `model` is a :class:`flexsat.Model` (its values and sizes
    checked here by the reader's rules: ModelError) or a path to a model file.
    With `output`, results are written there (HDF5); with `resume`, the run in `output`
    continues from its last checkpoint (same model text required). Each of `hooks` is called
    as ``hook(simulation, newton_result)`` after every grid step (the initial state too): a
    per-step plugin (progress display, monitoring, control). The control laws of the model's
    loads and wheels (callable histories or torques f(t, sensors)) set their inputs at the
    start of every grid step from the sensors then, held over the step (a zero-order hold)."""

    def __init__(self, model, output=None, resume=False, hooks=()):
        if isinstance(model, Model):  # perhaps changed after reading: its values again
            check_values(model)
        self.model = model if isinstance(model, Model) else load_model(Path(model))
        a = self.model.analysis
        self.mesh = build_mesh(self.model)
        self.integrator = make_integrator(a)
        self.modes = None  # a modal analysis': flexsat.modal.Modes, once run
        # a modal analysis is of the structure in free flight: without the central body
        physics = replace(self.model, orbit=None) if a.type == "modal" else self.model
        self.equations = Equations(self.mesh, physics, self.integrator)
        self.state = State.reference(self.mesh)
        self.saved = self.state.copy()  # the start of a sub-step, for cut-back
        self._sensors = build_sensors(self.model, self.mesh)
        if a.type == "dynamic":
            self.solver = DynamicSolver(self.equations, self.state, self.integrator, self.model)
        else:
            self.solver = StaticSolver(self.equations, self.state, a, Drivers(physics, self.mesh),
                                       hold=a.type == "modal" and a.about == "reference")
        self.grid = time_grid(a)
        self.hooks = list(hooks)
        self.writer = None
        self.written = output_steps(a)
        if output is not None:
            self.writer = ResultsWriter(output, self.model, self.mesh, resume=resume,
                                        due=self.grid[self.written])
        found = self.writer.checkpoint() if resume else None
        if found is not None:  # continue from the checkpoint, a step of the output grid
            saved, t_last = found
            self.state.load(saved)
            self.k = int(np.argmin(np.abs(self.grid - t_last)))
            return
        self.k = 0
        self._guard(lambda: self._output(self.solver.start(self._control)))

    @property
    def time(self):
        """Time (static: load factor) of the current state."""
        return float(self.grid[self.k])

    @property
    def t_end(self):
        return float(self.grid[-1])

    @property
    def done(self):
        return self.k == len(self.grid) - 1

    @property
    def inputs(self):
        """{name: value} of the program inputs of the model's loads and wheels (``input =
        "NAME"``)."""
        return {name: value for owner in self._input_owners()
                for name, value in owner.inputs.items()}

    def _input_owners(self):
        """The load set and the wheels, whichever the model has: what holds inputs."""
        eq = self.equations
        return ([eq["loads"].set] if "loads" in eq else []) + \
            ([eq["wheels"]] if "wheels" in eq else [])

    def set_input(self, name, value):
        """Set program input `name` (the amplitude of the loads with ``input = name``, or the
        motor torque of such a wheel), held over the following steps."""
        owner = next((o for o in self._input_owners() if name in o.inputs), None)
        if owner is None:
            raise KeyError(f"no load takes input {name!r}, nor a wheel (inputs: "
                           f"{', '.join(self.inputs) or 'none'})")
        owner.set_input(name, value)

    @property
    def sensors(self):
        """{name: current value} of the model's ``[[sensors]]``."""
        return readings(self._sensors, self.state, self.integrator is not None)

    def step(self):
        """Advance one grid step (with cut-back inside); returns its NewtonResult."""
        if self.done:
            raise RuntimeError(f"the run is at its end (t_end = {self.t_end:g}): no step left")
        return self._guard(self._advance)

    def _control(self, t):
        """Each control law's input from the sensors at t, held over the next step."""
        for name, law in self.model.control_laws().items():
            self.set_input(name, law(t, self.sensors))

    def _advance(self):
        t0, t1 = self.grid[self.k], self.grid[self.k + 1]
        self._control(t0)
        result = interval(self.state, t0, t1, self.solver.advance, self.saved)
        self.k += 1
        self._output(result)
        return result

    def run(self):
        """Step to the end (a modal analysis: then its modes) and close the results (status
        "complete")."""
        while not self.done:
            self.step()
        if self.model.analysis.type == "modal":
            self.modes = self._guard(self._modal)
        self.close()
        return self

    def _modal(self):
        a = self.model.analysis
        return modes_about(replace(self.model, orbit=None), self.equations, self.state,
                           self.time, a.modes)

    @property
    def about(self):
        """What state a modal analysis' modes are about, in words."""
        a = self.model.analysis
        spin = "" if a.spin is None else \
            f" in the frame spinning at [{', '.join(f'{w:g}' for w in a.spin)}] rad/s"
        return a.about + spin + (" (free flight: the central body's gravity left out)"
                                 if self.model.orbit is not None else "")

    def close(self, status="complete", message=""):
        if self.writer is not None:
            modes = self.modes if status == "complete" else None
            build = None if modes is None else \
                lambda f: write_modes(f, self.mesh, modes, self.about,
                                      self.model.analysis.spin)
            self.writer.close(status, message, build=build,
                              repositionings=self.state.repositionings)
            self.writer = None

    def _guard(self, action):
        """Run a step (solver, output, hooks); on failure leave status "failed" in the results,
        on an interruption (Ctrl-C, SIGTERM in the command line) "interrupted", with every step
        written before."""
        try:
            return action()
        except SolverError as exc:
            if exc.time is None:
                exc.time = self.time
            self.close("failed", exc.describe())
            raise
        except KeyboardInterrupt:
            self.close("interrupted", f"interrupted at t = {self.time:.6g}")
            raise
        except OSError as exc:  # the results cannot be written (disk full): the run stops
            self.close("failed", f"results not written after t = {self.time:.6g}: "
                       f"{exc.strerror or exc}")
            raise
        except BaseException as exc:
            self.close("failed", f"{type(exc).__name__} at t = {self.time:.6g}: {exc}")
            raise

    def _output(self, result):
        if self.writer is not None and self.written[self.k]:
            self.writer.append(self.record(self.time, result), self.state.to_dict(copy=False))
        for hook in self.hooks:
            hook(self, result)

    # -- output
    def node_quaternions(self, beam):
        nodes = self.mesh.beams[beam]
        return node_triads(self.state.qR, nodes.slot_r, nodes.q0)

    def record(self, t, newton):
        """One output step in the results layout (docs/results.md)."""
        m, s, eq = self.mesh, self.state, self.equations
        ip = m.inertia
        Z, V = s.Z.copy(), s.V.copy()  # the State's arrays change in place: a record copies
        dynamic = self.integrator is not None
        v = s.v if dynamic else np.zeros_like(s.d)
        w = spatial_angular_velocities(s.qR, s.WR)
        elastic = eq["elastic"]
        if dynamic:
            linear, angular, kinetic = eq["inertia"].measure(s, Z, V, v)
        else:
            linear, angular, kinetic = momenta_and_kinetic_energy(
                Z, V, s.d, v, s.qI, s.WI, ip.slot_t, ip.N, ip.weight, ip.rhoA, ip.J)
        out = {"time": t, "frame/position": Z, "frame/velocity": V,
               "energy/strain": elastic.energy + (eq["springs"].energy(s) if "springs" in eq
                                                  else 0.0),
               "energy/potential": sum(term.potential for term in eq.terms.values()
                                       if hasattr(term, "potential")),
               "energy/kinetic": kinetic, "momentum/linear": linear,
               "momentum/angular": angular,
               "solver/iterations": newton.iterations, "solver/residual": newton.residual}
        for name, nodes in m.beams.items():
            d = s.d[nodes.slot_t]
            out[f"beams/{name}/position"] = Z + d
            out[f"beams/{name}/relative_position"] = d
            out[f"beams/{name}/rotation"] = node_triads(s.qR, nodes.slot_r, nodes.q0)
            out[f"beams/{name}/velocity"] = V + v[nodes.slot_t]
            out[f"beams/{name}/angular_velocity"] = w[nodes.slot_r]
            out[f"beams/{name}/strain"] = elastic.strain[nodes.elements]
            out[f"beams/{name}/stress"] = elastic.stress[nodes.elements]
        for name, slot in m.points.items():
            out[f"points/{name}/position"] = Z + s.d[slot]
            out[f"points/{name}/relative_position"] = s.d[slot].copy()
        b = m.bodies
        for name, slot_t, slot_r in zip(b.names, b.slot_t, b.slot_r):
            out[f"bodies/{name}/position"] = Z + s.d[slot_t]
            out[f"bodies/{name}/rotation"] = s.qR[slot_r].copy()  # from the reference
            out[f"bodies/{name}/velocity"] = V + v[slot_t]
            out[f"bodies/{name}/angular_velocity"] = w[slot_r]
        if "wheels" in eq:
            wheels = eq["wheels"]
            out["energy/kinetic"] += wheels.kinetic_energy(s)
            out["momentum/angular"] = angular + wheels.angular_momentum(s)
            for name, speed, eta in zip(wheels.names, wheels.speeds(s), s.wheel_momentum):
                out[f"wheels/{name}/speed"], out[f"wheels/{name}/momentum"] = speed, eta
        if "springs" in eq:
            springs = eq["springs"]
            for name, length, tension in zip(springs.names, *springs.lengths_and_tensions(s, v)):
                out[f"springs/{name}/length"], out[f"springs/{name}/force"] = length, tension
        if self.model.drivers:
            out |= self.solver.drivers.record(t, self.solver.reactions)
        out |= {f"sensors/{name}": value for name, value in self.sensors.items()}
        out |= {f"inputs/{name}": value for name, value in self.inputs.items()}
        return out


def simulate(model, output=None, progress=None, resume=False):
    """Run the model's analysis; write results to `output` (HDF5) if given. With `resume`,
    continue the run in `output` from its last complete step (same model text required).

    `progress(k, n, t, result)` is called after every grid step k of n. Returns the
    :class:`Simulation` in its final state. Raises SolverError when a step fails (the results
    file then holds every earlier step, status "failed")."""
    hooks = [] if progress is None else [
        lambda sim, result: progress(sim.k, len(sim.grid) - 1, sim.time, result)]
    return Simulation(model, output=output, resume=resume, hooks=hooks).run()


def is_complete(path, model):
    """Whether the results file `path` holds the complete run of this model (its text, or one
    that differs only in comments and layout), every step consistent; unreadable, damaged, of
    another model or to be extended: not complete (resuming says why)."""
    due = time_grid(model.analysis)[output_steps(model.analysis)]
    try:
        with open_results(path) as f:
            attrs = get_attrs(f)
            if attrs.get("status") != "complete" or \
                    continuation(attrs.get("model", ""), model) != "same":
                return False
            return scan(f, due).steps == len(due)
    except (OSError, RuntimeError, KeyError, ValueError):  # h5py's errors of damaged metadata
        return False  # (ResumeError is a ValueError)
