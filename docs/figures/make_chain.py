"""Figures of the flying closed-loop chain (seed example 5.1, Figures 5.1b-e) from a flexsat run.

Runs ``examples/closed-loop-chain.toml`` (t_end = 15) and writes into this directory:

    closed-loop-chain_sequence.png   Fig. 5.1b  the whole sequence of motion, every 1.2 s
    closed-loop-chain_t4.8.png       Fig. 5.1c  the deformed loop at t = 4.8
    closed-loop-chain_t9.6.png       Fig. 5.1d  ... at t = 9.6
    closed-loop-chain_t14.4.png      Fig. 5.1e  ... at t = 14.4
    closed-loop-chain_energy.png     kinetic, strain and total energy

Usage: ``python docs/figures/make_chain.py`` (about 5 s).
"""

import tempfile
from importlib.resources import files
from pathlib import Path

from flexsat import Results, load_model, simulate
from flexsat.post import plot

HERE = Path(__file__).resolve().parent
NAME = "closed-loop-chain"


def main():
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / f"{NAME}.h5"
        simulate(load_model(files("flexsat") / "examples" / f"{NAME}.toml"), output=out)
        with Results(out) as r:
            sequence = ",".join(f"{1.2 * k:g}" for k in range(13))
            figures = {"sequence": plot.snapshots(r, times=sequence),
                       "energy": plot.energy(r)}
            for t in ("4.8", "9.6", "14.4"):
                figures[f"t{t}"] = plot.snapshots(r, times=t)
            for name, fig in figures.items():
                path = HERE / f"{NAME}_{name}.png"
                plot.save(fig, path)
                print(path)


if __name__ == "__main__":
    main()
