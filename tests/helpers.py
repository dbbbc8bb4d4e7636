"""Shared tools of the verification tests."""

import time
from importlib.resources import files

import h5py
import numpy as np

from flexsat import Simulation, load_model, loads_model
from flexsat.assembly import Equations
from flexsat.integrators import make_integrator
from flexsat.mesh import build_mesh
from flexsat.state import State


EXAMPLES = files("flexsat") / "examples"  # the examples as shipped in the package


# --------------------------------------------------------------------------- results files
def flying_beam(t_end=15.0, dt=0.1, **output):
    """The flying beam of seed example 5.2 (a dynamic run: an integrator state to checkpoint)
    with `t_end`, `dt` and the [output] settings `output` (block_steps, flush_seconds)."""
    text = (EXAMPLES / "flying-beam-3d.toml").read_text()
    text = text.replace("t_end = 15.0", f"t_end = {t_end}").replace("dt = 0.1", f"dt = {dt}")
    if output:
        text += "\n[output]\n" + "".join(f"{key} = {value}\n" for key, value in output.items())
    return text


# run a model file (argv 1) into a results file (argv 2), SIGKILLed after grid step argv 3,
# once the block handed to the writer thread is on disk (argv 4 "written") or at once
KILLED_RUN = """
import os, signal, sys
from flexsat import Simulation, load_model

def kill(sim, result):
    if sim.k == int(sys.argv[3]):
        if sys.argv[4] == "written":  # the block handed to the writer thread is on disk
            sim.writer.wait()
        os.kill(os.getpid(), signal.SIGKILL)

Simulation(load_model(sys.argv[1]), output=sys.argv[2], hooks=[kill]).run()
"""


def stored_series(path):
    """{path: array} of every time series of a results file except the checkpoint, and the
    checkpoint found."""
    from flexsat.results import open_results
    from flexsat.results.checkpoint import read_checkpoint

    out = {}
    with open_results(path) as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()])
                     if isinstance(obj, h5py.Dataset) and obj.maxshape[:1] == (None,)
                     and not name.startswith("checkpoint/") else None)
        return out, read_checkpoint(f)


def stored_datasets(path):
    """{path: array} of every dataset of a results file except the checkpoint, and its
    status."""
    from flexsat.results import open_results
    from flexsat.results.hdf5 import get_attrs

    out = {}
    with open_results(path) as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()])
                     if isinstance(obj, h5py.Dataset) and not name.startswith("checkpoint")
                     else None)
        status = get_attrs(f)["status"]
    return out, status


def same_series(a, b, steps=None):
    """Time series `a` equal to `b` ({path: array}), or to its first `steps` steps."""
    assert a.keys() == b.keys()
    for key in a:
        ref = b[key] if steps is None else b[key][:steps]
        assert a[key].shape == ref.shape, key
        assert np.array_equal(a[key], ref), key


def started(path, inode, proc):
    """Wait until `path` is a new file (not inode `inode`): the run, past its start-up (which
    a loaded machine makes long), has begun to write; or until the process ended."""
    while proc.poll() is None and not (path.exists() and path.stat().st_ino != inode):
        time.sleep(0.01)


def one_line_error(capsys, *words):
    """The command's stderr: one line "error: ...", no traceback, holding each of `words`."""
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    for w in words:
        assert w in err, err
    return err


def bad_results_files(tmp_path):
    """Files that are no results file: missing, a directory, text, HDF5 of another program."""
    text = tmp_path / "text.h5"
    text.write_text("not hdf5\n")
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = np.zeros(3)
    return {"missing": tmp_path / "missing.h5", "directory": tmp_path, "text": text,
            "foreign": foreign}


def section(name="s", EA=1e4, GA=1e4, EI=1e2, GJ=1e2, rhoA=1.0, rhoJ=0.01):
    return f"""
[sections.{name}]
EA = {EA}
GA1 = {GA}
GA2 = {GA}
EI1 = {EI}
EI2 = {EI}
GJ = {GJ}
rhoA = {rhoA}
rhoJ1 = {rhoJ}
rhoJ2 = {rhoJ}
"""


def cantilever(length=10.0, elements=8, tip="", sec=None, axis=(1.0, 0.0, 0.0), t1=None,
               steps=10, tolerance=1e-12, extra=""):
    """A clamped straight cantilever from the origin along `axis`, with a tip load."""
    end = length * np.asarray(axis, float) / np.linalg.norm(axis)
    t1_line = f"t1 = {list(map(float, t1))}" if t1 is not None else ""
    return f"""
[model]
name = "cantilever"
{sec or section()}
[points]
root = [0.0, 0.0, 0.0]
tip = {list(map(float, end))}

[[beams]]
name = "beam"
from = "root"
to = "tip"
section = "s"
elements = {elements}
{t1_line}

[[joints]]
type = "clamp"
at = "root"

[[loads]]
at = "tip"
{tip}
{extra}
[analysis]
type = "static"
steps = {steps}
tolerance = {tolerance}
max_iterations = 40
"""


class Probe:
    """The pieces of a run, not stepped: mesh, integrator, equations and a State at the
    reference, for tests that evaluate residuals and tangents at chosen states."""

    def __init__(self, model):
        self.model = model
        self.mesh = build_mesh(model)
        self.integrator = make_integrator(model.analysis)
        self.equations = Equations(self.mesh, model, self.integrator)
        self.state = State.reference(self.mesh)
        self.free = self.equations.free

    def assemble(self, t):
        return self.equations.assemble(self.state, t)

    def update(self, delta):
        self.equations.update(self.state, delta)

    def snapshot(self):
        return self.state.configuration()

    def restore(self, saved):
        self.state.restore_configuration(saved)

    def matrix(self, values):
        return self.equations.matrix(values)


def without_keys(text, keys):
    """A model text without the lines that set any of `keys` (to set them otherwise)."""
    return "\n".join(ln for ln in text.splitlines() if ln.split("=")[0].strip() not in keys)


def system(text):
    return Probe(loads_model(text))


def randomize(sys, rng, translation=0.3, rotation=0.5, times=3):
    """Drive the configuration to a random deformed state through the Newton update."""
    for _ in range(times):
        delta = np.zeros(sys.mesh.n_dofs)
        nt = sys.mesh.n_trans
        delta[:3 * nt] = translation * rng.normal(size=3 * nt)
        delta[3 * nt:sys.mesh.lambda_offset] = rotation * rng.normal(size=3 * sys.mesh.n_rot)
        delta[sys.mesh.fixed] = 0.0
        sys.update(delta)


def random_step(sys, rng):
    """A random trial state with a random integrator state at t_n (nodes, inertia points, the
    damping's strains) and a step h = 0.1 under way: where a dynamic tangent is checked."""
    from flexsat.rotations import quat_exp, quat_mul

    randomize(sys, rng)
    s = sys.state
    sys.integrator.h = 0.1
    s.d_n[...] = s.d + 0.05 * rng.normal(size=s.d.shape)
    s.v[...], s.a[...] = rng.normal(size=s.d.shape), rng.normal(size=s.d.shape)
    for p in range(len(s.qI_n)):
        s.qI_n[p] = quat_mul(quat_exp(0.3 * rng.normal(size=3)), s.qI[p])
    s.WI[...], s.aI[...] = rng.normal(size=s.WI.shape), rng.normal(size=s.aI.shape)
    s.AI[...] = rng.normal(size=s.AI.shape)
    for x in (s.strain_n, s.strain_rate, s.strain_a):
        x[...] = 0.01 * rng.normal(size=x.shape)
    s.frame_acceleration[...] = [0.3, -0.1, 0.2]


def random_state(sys, rng):
    """A random configuration (statics) or a random step under way (with an integrator)."""
    if sys.integrator is None:
        randomize(sys, rng)
    else:
        random_step(sys, rng)


def fd_tangent(sys, t, residual=None, eps=1e-6, also=()):
    """Central differences of the residual on the free DOFs, with additive translation and
    multiplicative (spatial) rotation perturbations, through the configuration update.
    Systems in `also` (same mesh) are perturbed identically, for residuals that combine them."""
    residual = residual or (lambda: sys.assemble(t)[0])
    systems = (sys, *also)
    free = sys.free
    base = [s.snapshot() for s in systems]
    K = np.zeros((len(free), len(free)))
    for j, dof in enumerate(free):
        cols = []
        for sign in (1.0, -1.0):
            delta = np.zeros(sys.mesh.n_dofs)
            delta[dof] = sign * eps
            for s, b in zip(systems, base):
                s.update(delta)
            cols.append(residual()[free])
            for s, b in zip(systems, base):
                s.restore(b)
        K[:, j] = (cols[0] - cols[1]) / (2 * eps)
    return K


def term_tangents(sys, name, t=1.0, eps=1e-6):
    """The tangent of one term alone and central differences of its residual alone."""
    term, part = sys.equations[name], sys.equations.slices[name]

    def residual():
        r = np.zeros(sys.mesh.n_dofs)
        term.add(sys.state, t, r, np.empty(part.stop - part.start))
        return r
    values = np.zeros(sys.equations.n_values)
    term.add(sys.state, t, np.zeros(sys.mesh.n_dofs), values[part])
    return sys.matrix(values).toarray(), fd_tangent(sys, t, residual=residual, eps=eps)


def newton_step_residuals(sim, scales=(1e-3, 1e-4, 1e-5), seed=5):
    """Perturb a converged static solution by s times a fixed random direction and take one
    Newton step: the residual norm after it, for each s (s² for an exact tangent)."""
    eq, state = sim.equations, sim.state
    solution = state.configuration()
    direction = np.random.default_rng(seed).normal(size=sim.mesh.n_dofs)
    direction[sim.mesh.fixed] = 0.0
    free = eq.free
    after = []
    for s in scales:
        state.restore_configuration(solution)
        eq.update(state, s * direction)
        r, values, _ = eq.assemble(state, 1.0)
        delta = np.zeros(sim.mesh.n_dofs)
        delta[free] = eq.solve(values, -r[free])
        eq.update(state, delta)
        after.append(np.linalg.norm(eq.assemble(state, 1.0)[0][free]))
    return np.array(after)


def tangent(sys, t):
    _, values, _ = sys.assemble(t)
    return sys.matrix(values).toarray()


def rel_err(A, B):
    return np.linalg.norm(A - B) / np.linalg.norm(B)


def example(name, **analysis):
    """A shipped example, with [analysis] keys overridden."""
    model = load_model(EXAMPLES / f"{name}.toml")
    for key, value in analysis.items():
        setattr(model.analysis, key, value)
    return model


def history(model):
    """(times, output records, final Simulation) of a run."""
    times, records = [], []

    def keep(sim, result):
        times.append(sim.time)
        records.append(sim.record(sim.time, result))

    sim = Simulation(model, hooks=[keep]).run()
    return np.array(times), records, sim


def series(records, key):
    return np.array([r[key] for r in records])


def stiffness_and_mass(sys, t):
    """Dense tangent stiffness (no inertia: no step under way) and mass operator M⁰ of a
    dynamic system on its free DOFs, for eigenvalue checks."""
    _, values, _ = sys.assemble(t)
    mass = sys.equations.operator(sys.state, t, "mass")
    return sys.matrix(values).toarray(), mass.toarray()


def dynamic(dt, t_end, integrator="newmark", tolerance=1e-12):
    """The [analysis] lines of a dynamic run with this scheme and Newton tolerance."""
    return (f'type = "dynamic"\nt_end = {t_end}\ndt = {dt}\nintegrator = "{integrator}"\n'
            f"tolerance = {tolerance}\n")
