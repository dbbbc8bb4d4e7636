"""The spin-up figure (examples/spin-up.toml, Kane, Ryan & Banerjee 1987): the tip's
transverse deflection in the hub's rotating frame against time, from a flexsat run.

Runs the example as shipped and writes into this directory:

    spin-up_tip.png   the tip deflection normal to the beam in the plane of rotation, and
                      its radial stretch, in the hub frame turned by the driver's angle

and prints the numbers of the gallery page. Usage: ``python docs/figures/make_spin_up.py``
(about 10 s).
"""

import tempfile
from importlib.resources import files
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from flexsat import Results, simulate

HERE = Path(__file__).resolve().parent
NAME = "spin-up"
DPI = 100


def hub_angle(t):
    """Kane et al.'s profile: (6/15)[t²/2 + (15/2π)²(cos(2πt/15) − 1)] to 15 s, then 6t − 45."""
    t = np.asarray(t, float)
    return np.where(t <= 15.0, 0.4 * (t ** 2 / 2 + (15 / (2 * np.pi)) ** 2 *
                                      (np.cos(2 * np.pi * t / 15) - 1)), 6.0 * t - 45.0)


def tip_in_hub_frame(path):
    """(t, radial stretch, transverse deflection) of the tip in the frame of the hub."""
    with Results(path) as r:
        t = r.time
        tip = r.beam("beam").position[:, -1]
        phi = r.driver("hub").angle
    c, s = np.cos(phi), np.sin(phi)
    return t, c * tip[:, 0] + s * tip[:, 1] - 10.0, -s * tip[:, 0] + c * tip[:, 1]


def main():
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / f"{NAME}.h5"
        simulate(files("flexsat") / "examples" / f"{NAME}.toml", output=out)
        t, radial, transverse = tip_in_hub_frame(out)
    k = int(np.argmin(transverse))
    after = t > 15.0
    print(f"peak transverse deflection {transverse[k]:.4f} m at t = {t[k]:.2f} s; after the "
          f"spin-up it oscillates between {transverse[after].min():.4f} and "
          f"{transverse[after].max():.4f} m; radial stretch at 6 rad/s "
          f"{radial[after].mean():.3e} m (mean after 15 s)")
    fig = Figure(figsize=(7.0, 4.2), dpi=DPI)
    ax = fig.add_subplot(111)
    ax.plot(t, transverse, color="C0", label="tip deflection normal to the beam")
    ax.axvline(15.0, color="0.6", lw=0.8, ls="--")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("deflection in the hub frame (m)")
    ax.set_title("spin-up: Ω rises from 0 to 6 rad/s in 15 s, then held")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(HERE / f"{NAME}_tip.png")


if __name__ == "__main__":
    main()
