"""A design sweep on Dask: the slew manoeuvre (slew-manoeuvre.toml, beside this script) for
booms of 50 mm aluminium tube with walls of 1, 2, 4 and 7 mm, each case a flexsat run on a
worker of a local Dask cluster, and the time-step check of the result.

    python sweep-boom-thickness.py [DIR [FIGURE.png]]   (default: sweep-boom-thickness/,
                                                         sweep-boom-thickness.png)

The same sweep from the command line is sweeps/sweep-boom-thickness.toml beside this script
(`flexsat sweep sweeps/sweep-boom-thickness.toml --converge`). A thicker wall adds bending
stiffness and mass nearly in proportion (the booms' first frequency even falls a little, as
I/A = (D² + d²)/16 does), but it adds inertia: the craft slews less far under the same
±10 N m, and the tips keep what the bang-bang torque leaves in them, which depends on how the
10 s half-periods of the torque fall against the booms' period. The figure shows the slew
angle and the residual tip vibration against the wall, each also at dt/2: the vibration moves
by up to 9 % when dt is halved, the angle by less than 1e-3 (docs/gallery/slew-manoeuvre.md).
"""
import sys
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure  # no pyplot: drawn by Agg, no window or display

import flexsat

MODEL = Path(__file__).resolve().parent / "slew-manoeuvre.toml"
OUTER = 0.05  # m, the tubes' outer diameter
WALLS_MM = [1.0, 2.0, 4.0, 7.0]
PARAMETERS = {"sections.tube.shape.inner_diameter": [OUTER - 2e-3 * w for w in WALLS_MM]}


def slew_deg(results):
    """The hub's final angle about e3 (degrees)."""
    e1 = results.body("hub").rotation[-1].apply([1.0, 0.0, 0.0])
    return float(np.degrees(np.arctan2(e1[1], e1[0])))


def residual_tip_mm(results):
    """The largest deflection of boom 1's tip normal to the hub's e1 axis once the torque is
    off (t ≥ 20 s), in mm: the vibration the manoeuvre leaves."""
    hub = results.body("hub")
    e1 = hub.rotation.apply([1.0, 0.0, 0.0])
    tip = results.beam("boom1").position[:, -1] - hub.position
    normal = -e1[:, 1] * tip[:, 0] + e1[:, 0] * tip[:, 1]
    return float(1e3 * np.abs(normal[results.time >= 20.0]).max())


METRICS = {"slew_deg": slew_deg, "residual_tip_mm": residual_tip_mm}


def main(out="sweep-boom-thickness", figure="sweep-boom-thickness.png", workers=2):
    from distributed import Client

    with flexsat.sweeps.local_cluster(workers) as cluster, Client(cluster) as client:
        frame = flexsat.sweep(MODEL, PARAMETERS, client=client, output=out, metrics=METRICS)
        check = flexsat.sweeps.convergence(MODEL, PARAMETERS, METRICS, output=out,
                                           client=client)
    frame.insert(0, "wall_mm", WALLS_MM)
    print(frame[["wall_mm", "status", "wall_s", "slew_deg", "residual_tip_mm"]]
          .to_string(index=False))
    print(check[["metric", "value", "value_dt2", "relative_change"]].to_string(index=False))
    draw(frame, check, figure)
    return frame, check


def draw(frame, check, path):
    fig = Figure(figsize=(8.0, 3.6), dpi=100)
    for k, (name, label) in enumerate([("slew_deg", "slew angle (°)"),
                                       ("residual_tip_mm", "residual tip vibration (mm)")]):
        ax = fig.add_subplot(1, 2, k + 1)
        fine = check[check["metric"] == name]["value_dt2"].to_numpy()
        ax.plot(frame["wall_mm"], frame[name], "o-", color="C0", label="dt = 0.02 s")
        ax.plot(frame["wall_mm"], fine, "x--", color="C1", label="dt = 0.01 s")
        ax.set_xlabel("boom wall (mm)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle("slew manoeuvre over the booms' wall thickness (flexsat sweep on Dask)")
    fig.tight_layout()
    fig.savefig(path)


if __name__ == "__main__":
    main(*sys.argv[1:3])
