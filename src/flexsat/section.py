"""Cross-section law (THEORY §2.2–2.3): elastic moduli C and section inertia J."""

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

    @property
    def C(self):
        """C = diag(GA1, GA2, EA, EI1, EI2, GJ), eq. 2.5."""
        return np.array([self.GA1, self.GA2, self.EA, self.EI1, self.EI2, self.GJ], dtype=float)

    @property
    def J(self):
        """Diagonal of the material section inertia J per unit length, eq. 2.6."""
        j3 = self.rhoJ1 + self.rhoJ2 if self.rhoJ3 is None else self.rhoJ3
        return np.array([self.rhoJ1, self.rhoJ2, j3], dtype=float)
