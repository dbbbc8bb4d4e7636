"""Figures of the flying flexible beam (seed example 5.2, Figures 5.2b-f) from flexsat runs.

Runs ``examples/flying-beam-3d.toml`` to t_end = 15 twice, in the inertial frame and in the
floating frame (the models are written to a temporary directory with [analysis] frame changed),
and writes into this directory:

    flying-beam-3d_snapshots_e1e2_inertial.png   Fig. 5.2c  projection on (e1, e2)
    flying-beam-3d_snapshots_e2e3_inertial.png   Fig. 5.2d  projection on (e2, e3)
    flying-beam-3d_snapshots_3d_inertial.png     Fig. 5.2e  perspective, trace of the upper end B
    flying-beam-3d_snapshots_e1e2_floating.png   the same three as seen from the floating frame
    flying-beam-3d_snapshots_e2e3_floating.png   (Fig. 5.2f: the observer moves with the centre
    flying-beam-3d_snapshots_3d_floating.png      of mass and keeps the inertial directions)
    flying-beam-3d_energy.png                    kinetic, strain and total energy
    flying-beam-3d_momentum.png                  linear and angular momentum

Usage: ``python docs/figures/make_flying_beam.py`` (about 10 s).
"""

import re
import sys
import tempfile
import time
from importlib.resources import files
from pathlib import Path

import numpy as np

from flexsat import Results, load_model, simulate
from flexsat.post import plot

HERE = Path(__file__).resolve().parent
TIMES = "0,2,3.8,5,7,9,10,11,12.5"  # the times of the seed's Figure 5.2c
T_END = 15.0
DPI = 100
NAME = "flying-beam-3d"


def model_text(frame):
    """The example's text with [analysis] frame and t_end set."""
    text = (files("flexsat") / "examples" / f"{NAME}.toml").read_text()
    head, sep, analysis = text.partition("[analysis]")
    if not sep:
        sys.exit(f"{NAME}.toml has no [analysis] table")
    for key, value in (("frame", f'"{frame}"'), ("t_end", repr(T_END))):
        analysis, n = re.subn(rf"(?m)^{key}\s*=.*$", f"{key} = {value}", analysis)
        if n == 0:
            analysis = f"\n{key} = {value}" + analysis
    return head + sep + analysis


def run(frame, tmp):
    path = Path(tmp) / f"{NAME}-{frame}.toml"
    path.write_text(model_text(frame))
    out = path.with_suffix(".h5")
    start = time.perf_counter()
    simulate(load_model(path), output=out)
    print(f"{frame:9s} run: {out.name} ({time.perf_counter() - start:.1f} s)")
    return out


def save(fig, name):
    path = HERE / f"{NAME}_{name}.png"
    plot.save(fig, path, dpi=DPI)
    print(f"  {path.relative_to(HERE.parent.parent)}  {path.stat().st_size / 1024:.0f} kB")


def main():
    with tempfile.TemporaryDirectory() as tmp:
        runs = {frame: run(frame, tmp) for frame in ("inertial", "floating")}
        with Results(runs["inertial"]) as inertial, Results(runs["floating"]) as floating:
            # the two frames solve the same motion: their inertial positions must agree
            diff = max(float(np.max(np.abs(inertial.beam(b).position
                                           - floating.beam(b).position)))
                       for b in inertial.beams)
            print(f"max |position(inertial run) - position(floating run)| = {diff:.2e}")
            for observer, results in (("inertial", inertial), ("floating", floating)):
                for plane, tag in (("12", "e1e2"), ("23", "e2e3"), ("3d", "3d")):
                    trace = "B" if plane == "3d" else None
                    fig = plot.snapshots(results, times=TIMES, plane=plane, observer=observer,
                                         trace=trace)
                    save(fig, f"snapshots_{tag}_{observer}")
            save(plot.energy(inertial), "energy")
            save(plot.momentum(inertial), "momentum")


if __name__ == "__main__":
    main()
