"""The Python API (docs/results.md): a model built from the dataclasses of flexsat.model, the
same model read from TOML, simulate, and the Results reader (rotations as scipy Rotation,
momentum, beam and point names)."""

import h5py
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import flexsat
from flexsat import Results, load_model, simulate
from flexsat.model import Analysis, Beam, History, Joint, Load, Model
from flexsat.results import FORMAT
from flexsat.rotations import quats_to_matrices
from flexsat.section import Section, circle

E, NU, RHO, D = 1.0e5, 0.3, 1000.0, 0.1
F, T_END, DT = 4.0, 1.0, 0.05  # a hat pulse 0 -> 0.25 -> 0.5 of F along e2: impulse F/4

TOML = f"""
[model]
name = "api"
description = "two hinged rods, pushed sideways at one end"

[sections.rod]
E = {E}
nu = {NU}
rho = {RHO}
shape = {{type = "circle", diameter = {D}}}

[points]
A = [0.0, 0.0, 0.0]
M = [1.0, 0.0, 0.0]
B = [2.0, 0.0, 0.0]

[[beams]]
name = "AM"
from = "A"
to = "M"
section = "rod"
elements = 3

[[beams]]
name = "MB"
from = "M"
to = "B"
section = "rod"
elements = 3

[[joints]]
type = "hinge"
at = "M"

[[loads]]
at = "A"
force = [0.0, {F}, 0.0]
history = "hat"

[histories.hat]
t = [0.0, 0.25, 0.5]
value = [0.0, 1.0, 0.0]

[analysis]
type = "dynamic"
t_end = {T_END}
dt = {DT}
tolerance = 1e-10
"""


def python_model():
    rod = Section.from_material(E, RHO, circle(D), nu=NU)
    return Model(
        name="api", description="two hinged rods, pushed sideways at one end",
        sections={"rod": rod},
        points={"A": np.array([0.0, 0.0, 0.0]), "M": np.array([1.0, 0.0, 0.0]),
                "B": np.array([2.0, 0.0, 0.0])},
        beams=[Beam(name="AM", start="A", end="M", section="rod", elements=3),
               Beam(name="MB", start="M", end="B", section="rod", elements=3)],
        joints=[Joint(at="M", type="hinge")],
        loads=[Load(at="A", force=np.array([0.0, F, 0.0]), history="hat")],
        histories={"hat": History(t=np.array([0.0, 0.25, 0.5]), value=np.array([0.0, 1.0, 0.0]))},
        analysis=Analysis(type="dynamic", t_end=T_END, dt=DT, tolerance=1e-10),
    ).check()


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("api")
    (folder / "api.toml").write_text(TOML, encoding="utf-8")
    simulate(python_model(), output=folder / "python.h5")
    simulate(load_model(folder / "api.toml"), output=folder / "toml.h5")
    return folder / "python.h5", folder / "toml.h5"


def test_python_model_equals_toml_model(runs):
    assert load_model.__module__.startswith("flexsat.model") and flexsat.load_model is load_model
    model = flexsat.loads_model(TOML)
    built = python_model()
    assert model.sections == built.sections and model.analysis.type == built.analysis.type
    with Results(runs[0]) as a, Results(runs[1]) as b:
        np.testing.assert_array_equal(a.time, b.time)
        assert a.attrs["status"] == b.attrs["status"] == "complete"
        assert a.attrs["model"] == "" and b.attrs["model"] == TOML  # the text is kept
        for beam in ("AM", "MB"):
            for name in ("position", "quaternion", "velocity", "stress"):
                np.testing.assert_allclose(getattr(a.beam(beam), name),
                                           getattr(b.beam(beam), name), rtol=1e-12, atol=1e-14)


def test_results_reader(runs):
    with Results(runs[0]) as r:
        nt = len(r.time)
        assert nt == round(T_END / DT) + 1 and r.time[-1] == pytest.approx(T_END)
        assert r.beams == ["AM", "MB"] and r.points == ["A", "B", "M"]
        beam = r.beam("AM")
        assert beam.position.shape == (nt, 4, 3) and beam.reference.shape == (4, 3)
        q = beam.quaternion
        assert q.shape == (nt, 4, 4)
        rot = beam.rotation
        assert isinstance(rot, Rotation)
        matrices = rot.as_matrix()
        if rot.as_quat().ndim == 3:  # scipy >= 1.17: N-d stacks
            assert matrices.shape == (nt, 4, 3, 3)
        else:
            matrices = matrices.reshape(nt, 4, 3, 3)
        np.testing.assert_allclose(matrices, quats_to_matrices(q.reshape(-1, 4)).reshape(
            nt, 4, 3, 3), atol=1e-14)
        # at t = 0 the reference triad of a beam along e1: t1 = e3, t2 = -e2, t3 = e1
        np.testing.assert_allclose(matrices[0, 0], [[0, 0, 1], [0, -1, 0], [1, 0, 0]],
                                   atol=1e-15)
        # momentum and energy as dicts of time series; after the pulse p = F/4 e2, conserved
        assert set(r.momentum) == {"linear", "angular"} and set(r.energy) == {
            "kinetic", "potential", "strain"}
        p = r.momentum["linear"]
        assert p.shape == (nt, 3)
        after = r.time >= 0.5 - 1e-12
        np.testing.assert_allclose(p[after], np.tile([0.0, F / 4, 0.0], (after.sum(), 1)),
                                   atol=1e-9)
        assert r.energy["kinetic"][0] == 0.0 and r.energy["kinetic"][-1] > 0.0
        assert r.point("B").position.shape == (nt, 3)
        with pytest.raises(AttributeError, match="no dataset 'rotation'"):
            _ = r.point("B").rotation
        assert "quaternion" in dir(beam) and "rotation" in repr(beam)


def test_rotation_without_nd_support(runs, monkeypatch):
    """Before scipy 1.17 a Rotation holds a 1-d stack: the (nt, k) stack is flattened, step
    after step (index i·k + j)."""
    original = Rotation.from_quat

    def one_d_only(quat, *args, **kwargs):
        if np.ndim(quat) > 2:
            raise ValueError("Expected `quat` to have shape (4,) or (N, 4)")
        return original(quat, *args, **kwargs)

    monkeypatch.setattr(Rotation, "from_quat", one_d_only)
    with Results(runs[0]) as r:
        q = r.beam("MB").quaternion
        rot = r.beam("MB").rotation
        assert len(rot) == q.shape[0] * q.shape[1]
        i, j = 7, 2
        np.testing.assert_allclose(rot[i * q.shape[1] + j].as_quat(), q[i, j], atol=1e-15)


def test_reader_clips_to_the_written_steps(tmp_path):
    """During a run /time is appended last: a time series may hold one step more, which the
    reader leaves out; fixed datasets (the reference) are read whole."""
    path = tmp_path / "partial.h5"
    with h5py.File(path, "w") as f:
        f.attrs["format"] = FORMAT
        f.create_dataset("time", data=[0.0, 0.1], maxshape=(None,))
        f.create_dataset("beams/b/position", data=np.zeros((3, 2, 3)), maxshape=(None, 2, 3))
        f.create_dataset("beams/b/reference", data=np.ones((2, 3)))
        f.create_dataset("momentum/linear", data=np.zeros((3, 3)), maxshape=(None, 3))
    with Results(path) as r:
        assert r.beam("b").position.shape == (2, 2, 3)
        assert r.beam("b").reference.shape == (2, 3)
        assert r.momentum["linear"].shape == (2, 3) and r.energy == {} and r.points == []
