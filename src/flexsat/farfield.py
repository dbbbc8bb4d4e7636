"""The far field Z(t): origin of the rotationally fixed floating frame (THEORY §3.1, §4.1–4.2).

Without a central body, Z̈ = F(t)/M_tot (seed eq. 5.1): the floating frame follows the centre
of mass. Z is integrated by classical RK4 with the rotations frozen at t_n (seed §4.1); the near
field then takes Z̈_{n+1} = f_n(Z_{n+1}, t_{n+1}) as its frame acceleration (option B, §4.2).
"""

import numpy as np


def rk4_step(Z, V, t, h, accel):
    """One classical RK4 step of Z̈ = accel(Z, t) (THEORY §4.2)."""
    k1, l1 = V, accel(Z, t)
    k2 = V + 0.5 * h * l1
    l2 = accel(Z + 0.5 * h * k1, t + 0.5 * h)
    k3 = V + 0.5 * h * l2
    l3 = accel(Z + 0.5 * h * k2, t + 0.5 * h)
    k4 = V + h * l3
    l4 = accel(Z + h * k3, t + h)
    return Z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), V + h / 6 * (l1 + 2 * l2 + 2 * l3 + l4)


class FloatingFrame:
    """Z, Ż of a floating frame that follows the centre of mass of a free structure."""

    def __init__(self, Z, V, total_mass):
        self.Z, self.V = np.array(Z, float), np.array(V, float)
        self.total_mass = total_mass

    def step(self, t, h, resultant):
        """Advance over [t, t + h]; `resultant(t)` is the applied force resultant with the
        rotations frozen at t. Returns Z̈ at t + h."""

        def accel(_Z, s):
            return resultant(s) / self.total_mass

        self.Z, self.V = rk4_step(self.Z, self.V, t, h, accel)
        return accel(self.Z, t + h)


class InertialFrame:
    """Z ≡ 0: the near field is the whole motion."""

    Z = V = np.zeros(3)

    def step(self, t, h, resultant):
        return np.zeros(3)
