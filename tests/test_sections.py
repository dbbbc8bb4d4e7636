"""Sections given by material and shape (docs/model-format.md, "Sections from material and
shape"; flexsat.section): closed forms of each shape, the t1/t2 convention, the equivalence with
a stiffness section (bend45), and the refusal of bad section input (exit 2, one line naming the
key)."""

import math
import subprocess
import sys

import numpy as np
import pytest
from helpers import EXAMPLES, cantilever

from flexsat import Results, loads_model, simulate
from flexsat.cli import main
from flexsat.section import Geometry, Section, circle, rectangle, tube

E, NU, RHO = 2.0e3, 0.3, 7.8
G = E / (2 * (1 + NU))


def material(shape, extra="", name="s", head=f"E = {E}\nnu = {NU}\nrho = {RHO}"):
    return f"\n[sections.{name}]\n{head}\nshape = {shape}\n{extra}\n"


def read(sec_text):
    return loads_model(cantilever(sec=sec_text, tip="force = [0.0, 0.0, 1.0]")).sections["s"]


def expected(A, I1, I2, J, k1, k2, E=E, G=G, rho=RHO):
    """C = diag(GA1, GA2, EA, EI1, EI2, GJ) and the rotary inertia diagonal."""
    return (np.array([k1 * G * A, k2 * G * A, E * A, E * I1, E * I2, G * J]),
            np.array([rho * I1, rho * I2, rho * (I1 + I2)]), rho * A)


def assert_section(sec, C, Jd, rhoA):
    np.testing.assert_allclose(sec.C, C, rtol=1e-14, atol=0)
    np.testing.assert_allclose(sec.J, Jd, rtol=1e-14, atol=0)
    assert sec.rhoA == pytest.approx(rhoA, rel=1e-14)


# --------------------------------------------------------------------------- closed forms
@pytest.mark.parametrize("b, h", [(0.3, 0.1), (0.1, 0.3), (0.2, 0.2)])
def test_rectangle(b, h):
    sec = read(material(f'{{type = "rectangle", width = {b}, height = {h}}}'))
    a_, b_ = max(b, h), min(b, h)  # Roark: a >= b
    J = a_ * b_**3 * (1 / 3 - 0.21 * (b_ / a_) * (1 - b_**4 / (12 * a_**4)))
    k = 10 * (1 + NU) / (12 + 11 * NU)  # Cowper 1966
    assert_section(sec, *expected(b * h, b * h**3 / 12, h * b**3 / 12, J, k, k))


def test_circle():
    d = 0.25
    sec = read(material(f'{{type = "circle", diameter = {d}}}'))
    I = math.pi * d**4 / 64
    k = 6 * (1 + NU) / (7 + 6 * NU)
    assert_section(sec, *expected(math.pi * d**2 / 4, I, I, math.pi * d**4 / 32, k, k))


def test_tube():
    D, d = 0.3, 0.24
    sec = read(material(f'{{type = "tube", outer_diameter = {D}, inner_diameter = {d}}}'))
    I = math.pi * (D**4 - d**4) / 64
    m2 = (d / D)**2
    k = 6 * (1 + NU) * (1 + m2)**2 / ((7 + 6 * NU) * (1 + m2)**2 + (20 + 12 * NU) * m2)
    assert_section(sec, *expected(math.pi * (D**2 - d**2) / 4, I, I, math.pi * (D**4 - d**4) / 32,
                                  k, k))


def test_shear_factor_limits():
    """Cowper's factors: 5/6 and 6/7 at nu = 0; a tube without a hole is the circle; a thin
    tube tends to 2(1 + nu)/(4 + 3 nu), about 1/2."""
    assert rectangle(1, 2).shear_factor(0.0) == pytest.approx(5 / 6, rel=1e-15)
    assert circle(1).shear_factor(0.0) == pytest.approx(6 / 7, rel=1e-15)
    assert tube(1, 0).shear_factor(0.3) == pytest.approx(circle(1).shear_factor(0.3), rel=1e-15)
    assert tube(1, 0.999999).shear_factor(0.3) == pytest.approx(2.6 / 4.9, rel=1e-9)
    assert Geometry(A=1, I1=1, I2=1, J=1).shear_factor(0.3) is None


def test_saint_venant_torsion_constant():
    """Roark's approximation against the exact series, within 0.2 %."""
    n = np.arange(1, 2001, 2)
    for ratio in (1.0, 1.5, 2.0, 5.0, 20.0):
        exact = ratio / 3 * (1 - 192 / np.pi**5 / ratio * np.sum(np.tanh(n * np.pi * ratio / 2)
                                                                   / n**5))
        assert rectangle(ratio, 1.0).J == pytest.approx(exact, rel=2e-3)
        assert rectangle(1.0, ratio).J == rectangle(ratio, 1.0).J


def test_G_or_nu_explicit_properties_and_overrides():
    shape = '{type = "rectangle", width = 0.3, height = 0.1}'
    by_nu = read(material(shape))
    by_G = read(material(shape, head=f"E = {E}\nG = {G!r}\nrho = {RHO}"))
    np.testing.assert_allclose(by_G.C, by_nu.C, rtol=1e-15)
    geo = rectangle(0.3, 0.1)
    explicit = read(f"\n[sections.s]\nE = {E}\nnu = {NU}\nrho = {RHO}\nA = {geo.A!r}\n"
                    f"I1 = {geo.I1!r}\nI2 = {geo.I2!r}\nJ = {geo.J!r}\nshear_factor = [0.7, 0.6]\n")
    assert_section(explicit, *expected(geo.A, geo.I1, geo.I2, geo.J, 0.7, 0.6))
    # J replaces the shape's torsion constant; one factor serves both directions
    over = read(material(shape, "J = 0.002\nshear_factor = 0.75"))
    assert_section(over, *expected(geo.A, geo.I1, geo.I2, 0.002, 0.75, 0.75))
    # a shape table as a TOML sub-table rather than an inline table
    sub = read(f"\n[sections.s]\nE = {E}\nnu = {NU}\nrho = {RHO}\n[sections.s.shape]\n"
               'type = "rectangle"\nwidth = 0.3\nheight = 0.1\n')
    assert sub == by_nu
    # the Python API: the same Section from the same material and geometry
    assert Section.from_material(E, RHO, geo, nu=NU) == by_nu


def test_width_is_along_t1():
    """A thin strip, wide along t1: a tip load along t2 bends it about t1 (EI1 = E b h³/12,
    soft), one along t1 about t2 (EI2 = E h b³/12, stiff). Beam along e1: t1 = e3, t2 = -e2.
    Tip deflection F L³/(3 EI) + F L/(k G A), to the linear order of a small load."""
    b, h, L, F = 0.2, 0.02, 2.0, 1e-6
    sec = material(f'{{type = "rectangle", width = {b}, height = {h}}}')
    k = 10 * (1 + NU) / (12 + 11 * NU)
    for force, axis, I in (([0.0, -F, 0.0], 1, b * h**3 / 12), ([0.0, 0.0, F], 2, h * b**3 / 12)):
        model = loads_model(cantilever(length=L, elements=16, sec=sec, steps=1,
                                       tip=f"force = {force}", tolerance=1e-10))
        sim = simulate(model)
        tip = sim.state.d[sim.mesh.points["tip"]] - model.points["tip"]
        expect = F * L**3 / (3 * E * I) + F * L / (k * G * b * h)
        assert abs(tip[axis]) == pytest.approx(expect, rel=2e-3), (axis, tip)


# --------------------------------------------------------------------------- bend45
SQUARE = """[sections.square]
E = 1.0e7
nu = 0.0
rho = 1.0
shape = {type = "rectangle", width = 1.0, height = 1.0}
shear_factor = 0.8333333333333334
J = 0.1666666666666667  # bend45's GJ = G (I1 + I2), the polar moment (Saint-Venant: 0.1408)

"""


def test_bend45_material_equals_stiffness(tmp_path):
    text = (EXAMPLES / "bend45.toml").read_text(encoding="utf-8")
    start = text.index("[sections.square]")
    end = text.index("# Arc of radius")
    by_material = text[:start] + SQUARE + text[end:]
    a, b = loads_model(text), loads_model(by_material)
    np.testing.assert_allclose(b.sections["square"].C, a.sections["square"].C, rtol=1e-15)
    np.testing.assert_allclose(b.sections["square"].J, a.sections["square"].J, rtol=1e-15)
    simulate(a, output=tmp_path / "stiffness.h5")
    simulate(b, output=tmp_path / "material.h5")
    with Results(tmp_path / "stiffness.h5") as ra, Results(tmp_path / "material.h5") as rb:
        np.testing.assert_array_equal(ra.time, rb.time)
        for name in ("position", "quaternion", "stress"):  # the same to round-off
            ref = getattr(ra.beam("bend"), name)
            np.testing.assert_allclose(getattr(rb.beam("bend"), name), ref, rtol=0,
                                       atol=1e-10 * np.abs(ref).max())
        # and the published tip deflection at load 600 (Bathe & Bolourchi): (15.9, 47.2, 53.4)
        np.testing.assert_allclose(rb.point("tip").position[-1], [15.9, 47.2, 53.4], atol=0.1)


# --------------------------------------------------------------------------- bad input
RECT = '{type = "rectangle", width = 0.3, height = 0.1}'
NO_SHAPE = f"\n[sections.s]\nE = {E}\nnu = {NU}\nrho = {RHO}\nA = 1.0\nI1 = 1.0\nI2 = 1.0\n"
TUBE_1 = '{type = "tube", outer_diameter = 1.0, inner_diameter = 1.0}'
TUBE_NEG = '{type = "tube", outer_diameter = 1.0, inner_diameter = -0.1}'
BAD = [
    ("mixed-EA-and-E", material(RECT, "EA = 1.0"), "sections.s.EA", "cannot be given with E"),
    ("mixed-E-after-GJ", "\n[sections.s]\nGJ = 1.0\nE = 1.0\n", "sections.s.E",
     "cannot be given with GJ"),
    ("no-G-no-nu", material(RECT, head=f"E = {E}\nrho = {RHO}"), "sections.s.G", "missing"),
    ("G-and-nu", material(RECT, "G = 5.0"), "sections.s.nu", "not both"),
    ("nu-too-large", material(RECT, head=f"E = {E}\nnu = 0.6\nrho = {RHO}"), "sections.s.nu",
     "Poisson"),
    ("nu-minus-one", material(RECT, head=f"E = {E}\nnu = -1\nrho = {RHO}"), "sections.s.nu",
     "Poisson"),
    ("no-E", material(RECT, head=f"nu = {NU}\nrho = {RHO}"), "sections.s.E", "missing"),
    ("no-rho", material(RECT, head=f"E = {E}\nnu = {NU}"), "sections.s.rho", "missing"),
    ("negative-E", material(RECT, head=f"E = -1.0\nnu = {NU}\nrho = {RHO}"), "sections.s.E",
     "positive"),
    ("no-shape-no-area", f"\n[sections.s]\nE = {E}\nnu = {NU}\nrho = {RHO}\n",
     "sections.s.shape", "missing"),
    ("no-shape-missing-J", NO_SHAPE + "shear_factor = 0.8\n", "sections.s.J", "missing"),
    ("no-shape-no-shear-factor", NO_SHAPE + "J = 1.0\n", "sections.s.shear_factor", "missing"),
    ("shape-and-A", material(RECT, "A = 1.0"), "sections.s.A", "cannot be given with shape"),
    ("shape-not-a-table", material('"rectangle"'), "sections.s.shape", "table"),
    ("shape-missing-type", material("{width = 0.3, height = 0.1}"), "sections.s.shape.type",
     "missing"),
    ("shape-unknown-type", material('{type = "hexagon", width = 1.0}'), "sections.s.shape.type",
     "rectangle"),
    ("shape-unknown-key", material('{type = "circle", diameter = 1.0, radius = 0.5}'),
     "sections.s.shape.radius", "unknown"),
    ("shape-key-of-other-type", material('{type = "circle", width = 1.0}'),
     "sections.s.shape.width", "not a key of a circle"),
    ("rectangle-missing-height", material('{type = "rectangle", width = 0.3}'),
     "sections.s.shape.height", "missing"),
    ("rectangle-zero-width", material('{type = "rectangle", width = 0.0, height = 0.1}'),
     "sections.s.shape.width", "positive"),
    ("rectangle-string-width", material('{type = "rectangle", width = "0.3", height = 0.1}'),
     "sections.s.shape.width", "number"),
    ("tube-inner-not-smaller", material(TUBE_1), "sections.s.shape.inner_diameter", "smaller"),
    ("tube-negative-inner", material(TUBE_NEG), "sections.s.shape.inner_diameter",
     "non-negative"),
    ("shear-factor-inverse", material(RECT, "shear_factor = 1.2"), "sections.s.shear_factor",
     "(0, 1]"),
    ("shear-factor-three", material(RECT, "shear_factor = [0.8, 0.8, 0.8]"),
     "sections.s.shear_factor", "2 numbers"),
    ("shear-factor-string", material(RECT, 'shear_factor = "5/6"'), "sections.s.shear_factor",
     "number"),
    ("no-default-shear-factor-for-G", material(RECT, head=f"E = {E}\nG = 10.0\nrho = {RHO}"),
     "sections.s.shear_factor", "Poisson"),
    ("derived-overflow", material('{type = "circle", diameter = 1e30}',
                                  head=f"E = 1e40\nnu = {NU}\nrho = {RHO}"), "sections.s",
     "derived EA"),
    ("derived-underflow", material('{type = "circle", diameter = 1e-200}'), "sections.s",
     "derived EA"),
    ("stiffness-section-still-needs-GA2",
     "\n[sections.s]\nEA = 1.0\nGA1 = 1.0\nEI1 = 1.0\nEI2 = 1.0\nGJ = 1.0\nrhoA = 1.0\n",
     "sections.s.GA2", "missing"),
]


def write(tmp_path, sec_text):
    path = tmp_path / "model.toml"
    path.write_text(cantilever(sec=sec_text, tip="force = [0.0, 0.0, 1.0]"), encoding="utf-8")
    return path


@pytest.mark.parametrize("sec_text, key, msg", [c[1:] for c in BAD], ids=[c[0] for c in BAD])
def test_bad_section_exits_2(tmp_path, capsys, sec_text, key, msg):
    path = write(tmp_path, sec_text)
    assert main(["check", str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"error: {path}: {key}:"), lines[0]
    assert msg.lower() in lines[0].lower(), lines[0]


def test_bad_section_end_to_end(tmp_path):
    """python -m flexsat: exit code 2, one line, no traceback."""
    path = write(tmp_path, material('{type = "circle", width = 1.0}'))
    proc = subprocess.run([sys.executable, "-m", "flexsat", "run", str(path), "-o",
                           str(tmp_path / "out.h5")], capture_output=True, text=True,
                          timeout=120, check=False)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert "sections.s.shape.width" in proc.stderr
    assert not (tmp_path / "out.h5").exists()
