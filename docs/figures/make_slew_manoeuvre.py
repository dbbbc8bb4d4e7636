"""The slew-manoeuvre figure (examples/slew-manoeuvre.toml): the hub's attitude against the
rigid craft's and the boom tip's deflection from the hub's line during and after an open-loop
bang-bang slew.

Runs the example as shipped and writes into this directory:

    slew-manoeuvre_slew.png   the hub angle about e3 (from /bodies/hub/rotation) with the
                              rigid craft's, and the deflection of boom1's tip normal to the
                              hub's e1 axis
    slew-manoeuvre_snapshots.png  the craft (``flexsat plot snapshots``: the booms, the hub's
                              centre and its spokes to the booms' roots) at t = 0, 10, ..., 40 s

and prints the numbers of the gallery page. Usage:
``python docs/figures/make_slew_manoeuvre.py`` (about 10 s).
"""

import tempfile
from importlib.resources import files
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from flexsat import Results, load_model, simulate
from flexsat.post import plot
from flexsat.mesh import build_mesh
from flexsat.properties import mass_properties

HERE = Path(__file__).resolve().parent
NAME = "slew-manoeuvre"
DPI = 100


def slew(path):
    """(t, hub angle about e3, tip deflection normal to the hub's e1 axis, H_z)."""
    with Results(path) as r:
        t, hub = r.time, r.body("hub")
        e1 = hub.rotation.apply([1.0, 0.0, 0.0])
        tip = r.beam("boom1").position[:, -1] - hub.position
        H = r.momentum["angular"][:, 2]
    angle = np.unwrap(np.arctan2(e1[:, 1], e1[:, 0]))
    return t, angle, -np.sin(angle) * tip[:, 0] + np.cos(angle) * tip[:, 1], H


def rigid_angle(model, t):
    """The rigid craft's angle ∫∫ M/I_z, the torque history integrated exactly."""
    inertia = mass_properties(build_mesh(model)).inertia[2, 2]
    history, scale = model.histories["slew"], model.loads[0].moment[2]
    fine = np.linspace(0.0, t[-1], 200001)
    torque = scale * np.interp(fine, history.t, history.value)  # the piecewise-linear history
    rate = np.concatenate([[0.0], np.cumsum(np.diff(fine) * 0.5 * (torque[1:] + torque[:-1]))])
    rate /= inertia
    angle = np.concatenate([[0.0], np.cumsum(np.diff(fine) * 0.5 * (rate[1:] + rate[:-1]))])
    return np.interp(t, fine, angle)


def main():
    model = load_model(files("flexsat") / "examples" / f"{NAME}.toml")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / f"{NAME}.h5"
        simulate(model, output=out)
        t, angle, tip, H = slew(out)
        with Results(out) as r:
            plot.save(plot.snapshots(r, times="0,10,20,30,40"), HERE / f"{NAME}_snapshots.png",
                      dpi=DPI)
    rigid = rigid_angle(model, t)
    after = t > 20.0
    print(f"hub angle at the end {np.degrees(angle[-1]):.3f}° (rigid craft "
          f"{np.degrees(rigid[-1]):.3f}°); tip deflection up to {np.abs(tip).max() * 1e3:.1f} mm "
          f"during the slew, {np.abs(tip[after]).max() * 1e3:.1f} mm left after it; H_z after "
          f"the slew within {np.abs(H[after]).max():.1e} N m s of zero")
    fig = Figure(figsize=(7.0, 5.2), dpi=DPI)
    top, bottom = fig.add_subplot(211), fig.add_subplot(212, sharex=None)
    top.plot(t, np.degrees(angle), color="C0", label="hub (/bodies/hub/rotation)")
    top.plot(t, np.degrees(rigid), color="C1", ls="--", label="rigid craft")
    top.set_ylabel("slew angle (°)")
    top.legend(loc="lower right")
    top.grid(alpha=0.3)
    bottom.plot(t, 1e3 * tip, color="C2")
    bottom.set_xlabel("time (s)")
    bottom.set_ylabel("boom tip from the hub's line (mm)")
    bottom.grid(alpha=0.3)
    for ax in (top, bottom):
        for switch in (10.0, 20.0):
            ax.axvline(switch, color="0.6", lw=0.8, ls="--")
    top.set_title("slew-manoeuvre: +10 N m for 10 s, −10 N m for 10 s, then coasting")
    fig.tight_layout()
    fig.savefig(HERE / f"{NAME}_slew.png")


if __name__ == "__main__":
    main()
