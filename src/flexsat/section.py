"""Cross-section law (theory §3.3, §3.4): elastic moduli C and section inertia J.

A section is given either by its stiffnesses (:class:`Section` directly) or by a material and a
shape (:meth:`Section.from_material` with a :class:`Geometry` from :func:`rectangle`,
:func:`circle`, :func:`tube`, or explicit area properties).

Conventions: section axis 1 is t1, axis 2 is t2, t3 is the beam axis. A rectangle's ``width``
runs along t1 and its ``height`` along t2, so I1 = width·height³/12 is the second moment about t1
(bending stiffness EI1 about t1) and I2 = height·width³/12 the one about t2. Rotary inertia per
unit length: rhoJ1 = rho·I1, rhoJ2 = rho·I2, rhoJ3 = rho·(I1 + I2) (the polar moment, not the
torsion constant). The torsion constant J gives GJ: the polar moment π d⁴/32 of a circle,
π (D⁴ − d⁴)/32 of a tube, and Saint-Venant's approximation for a rectangle of sides a ≥ b,
J = a b³ [1/3 − 0.21 (b/a)(1 − b⁴/(12 a⁴))] (Roark's Formulas for Stress and Strain, table 10.7,
within 0.2 % of the exact series solution). Default shear factors are Cowper's (G. R. Cowper, "The
shear coefficient in Timoshenko's beam theory", J. Appl. Mech. 33 (1966) 335–340), which depend
on Poisson's ratio ν:

- rectangle: k = 10(1 + ν)/(12 + 11ν)  (5/6 at ν = 0, 0.850 at ν = 0.3), both directions;
- circle:    k = 6(1 + ν)/(7 + 6ν)      (6/7 at ν = 0, 0.886 at ν = 0.3);
- tube, m = d/D: k = 6(1 + ν)(1 + m²)² / [(7 + 6ν)(1 + m²)² + (20 + 12ν) m²]
  (the circle at m = 0; 2(1 + ν)/(4 + 3ν) ≈ 0.53 for a thin wall, m → 1).
"""

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Section:
    """Stiffnesses and inertia of a cross section in its principal frame (t1, t2 in the section,
    t3 along the axis). ``rhoJ3`` defaults to the polar value rhoJ1 + rhoJ2."""

    EA: float
    GA1: float
    GA2: float
    EI1: float
    EI2: float
    GJ: float
    rhoA: float
    rhoJ1: float = 0.0
    rhoJ2: float = 0.0
    rhoJ3: float | None = None
    damping: float = 0.0  # stiffness-proportional material damping c (time)

    @property
    def C(self):
        """C = diag(GA1, GA2, EA, EI1, EI2, GJ), theory (3.8)."""
        return np.array([self.GA1, self.GA2, self.EA, self.EI1, self.EI2, self.GJ], dtype=float)

    @property
    def J(self):
        """Diagonal of the material section inertia J per unit length, theory (3.11)."""
        j3 = self.rhoJ1 + self.rhoJ2 if self.rhoJ3 is None else self.rhoJ3
        return np.array([self.rhoJ1, self.rhoJ2, j3], dtype=float)

    @classmethod
    def from_material(cls, E, rho, geometry, G=None, nu=None, shear_factor=None):
        """The section of an isotropic material (Young's modulus E, shear modulus G or Poisson's
        ratio nu with G = E/(2(1 + nu)), density rho) and a :class:`Geometry`.

        ``shear_factor``: one factor k for both directions or a pair (k1, k2), GA_i = k_i G A;
        default the shape's Cowper factor (a Geometry without a shape has none: give it). Raises
        ValueError for a missing or contradictory input; the model reader checks its input
        first and names the key instead."""
        if (G is None) == (nu is None):
            raise ValueError("give exactly one of G and nu")
        if G is None:
            G = E / (2.0 * (1.0 + nu))
        if shear_factor is None:
            k = geometry.shear_factor(poisson(E, G) if nu is None else nu)
            if k is None:
                raise ValueError("a geometry without a shape has no default shear factor")
            shear_factor = k
        k1, k2 = map(float, np.broadcast_to(np.asarray(shear_factor, dtype=float), (2,)))
        A, I1, I2, J = geometry.A, geometry.I1, geometry.I2, geometry.J
        return cls(EA=E * A, GA1=k1 * G * A, GA2=k2 * G * A, EI1=E * I1, EI2=E * I2, GJ=G * J,
                   rhoA=rho * A, rhoJ1=rho * I1, rhoJ2=rho * I2, rhoJ3=rho * (I1 + I2))


def poisson(E, G):
    """Poisson's ratio E/(2G) − 1 of an isotropic material."""
    return E / (2.0 * G) - 1.0


@dataclass(frozen=True)
class Geometry:
    """Area properties of a section: area A, second moments I1 (about t1), I2 (about t2) and the
    torsion constant J. ``shape`` ("rectangle", "circle", "tube", or None for explicit values)
    and ``ratio`` (a tube's d/D) select the default shear factor."""

    A: float
    I1: float
    I2: float
    J: float
    shape: str | None = None
    ratio: float = 0.0

    def shear_factor(self, nu):
        """Cowper's (1966) shear factor at Poisson's ratio nu; None without a shape."""
        if self.shape == "rectangle":
            return 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu)
        if self.shape in ("circle", "tube"):
            m2 = self.ratio**2
            return 6.0 * (1.0 + nu) * (1.0 + m2)**2 / \
                ((7.0 + 6.0 * nu) * (1.0 + m2)**2 + (20.0 + 12.0 * nu) * m2)
        return None

    def replace(self, **values):
        """A copy with some properties replaced (e.g. another torsion constant J)."""
        return Geometry(**{**self.__dict__, **values})


def rectangle(width, height):
    """A solid rectangle, ``width`` along t1 and ``height`` along t2."""
    a, b = max(width, height), min(width, height)
    r = b / a  # in (0, 1]: no overflow or underflow of b⁴/a⁴
    J = a * b**3 * (1.0 / 3.0 - 0.21 * r * (1.0 - r**4 / 12.0))
    return Geometry(A=width * height, I1=width * height**3 / 12.0,
                    I2=height * width**3 / 12.0, J=J, shape="rectangle")


def circle(diameter):
    """A solid circle: J is the polar moment π d⁴/32."""
    i = math.pi * diameter**4 / 64.0
    return Geometry(A=math.pi * diameter**2 / 4.0, I1=i, I2=i, J=2.0 * i, shape="circle")


def tube(outer_diameter, inner_diameter):
    """A circular tube (0 ≤ inner < outer): J is the polar moment π (D⁴ − d⁴)/32."""
    D, d = outer_diameter, inner_diameter
    i = math.pi * (D - d) * (D + d) * (D**2 + d**2) / 64.0  # no cancellation for a thin wall
    return Geometry(A=math.pi * (D - d) * (D + d) / 4.0, I1=i, I2=i, J=2.0 * i, shape="tube",
                    ratio=d / D)


SHAPES = {"rectangle": rectangle, "circle": circle, "tube": tube}
