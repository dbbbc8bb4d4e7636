"""Figures of the beam satellite (seed example 5.3, Figures 5.3b-d) from flexsat runs.

Runs ``examples/satellite-libration.toml`` (two lower orbits, t_end = 11660 s, dt = 10 s) and
``examples/satellite-libration-dt100.toml`` (the same with the seed's dt = 100 s), runs
``examples/orbit-transfer.toml`` (t_end = 32000 s), and writes into this directory:

    satellite-libration_libration.png  Fig. 5.3b  λ(t) of flexsat at dt = 10 and 100 s against
                                                  the rigid-rod libration equation 5.4, and their
                                                  differences from it
    orbit-transfer_orbit.png           Fig. 5.3c  the Hohmann transfer path, the beam magnified,
                                                  and the osculating radius and eccentricity
    orbit-transfer_libration.png       Fig. 5.3d  the complete history of λ on the transfer run

The examples are simulated as they are into a temporary directory. Usage:
``python docs/figures/make_satellite.py`` (about 10 s).
"""

import tempfile
import time
from importlib.resources import files
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from flexsat import Results, load_model, simulate
from flexsat.post import orbit, orbit_plots, plot

HERE = Path(__file__).resolve().parent
EXAMPLES = files("flexsat") / "examples"
DPI = 100
LOWER = {10.0: "satellite-libration", 100.0: "satellite-libration-dt100"}  # Figure 5.3b
COLORS = {10.0: "tab:blue", 100.0: "tab:orange"}


def run(name, tmp):
    """Simulate the example ``name`` into ``tmp``; (the results path, the model)."""
    model = load_model(EXAMPLES / f"{name}.toml")
    out = Path(tmp) / f"{name}.h5"
    start = time.perf_counter()
    simulate(model, output=out)
    print(f"{name} dt = {model.analysis.dt:g}: {out.name} ({time.perf_counter() - start:.1f} s)")
    return out, model


def save(fig, name):
    path = HERE / f"{name}.png"
    plot.save(fig, path, dpi=DPI)
    print(f"  {path.relative_to(HERE.parent.parent)}  {path.stat().st_size / 1024:.0f} kB")


def figure_5_3b(runs, rho_inf):
    """λ(t) of the runs {dt: results} against equation 5.4 (from the finest run's initial
    state), and each run's difference from it."""
    fig = Figure(figsize=(9.0, 6.8), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(2.2, 1.0))
    first = runs[min(runs)]
    t_end = first.time[-1]
    dense = np.linspace(0.0, t_end, 3000)
    _, ode = orbit.libration_reference(first, dense)
    for dt, results in runs.items():
        t, lam = orbit.libration_series(results)
        deg = orbit.fold_degrees(np.degrees(lam))
        top.plot(*orbit_plots.break_wraps(t, deg), color=COLORS[dt],
                 lw=2.6 if dt == min(runs) else 1.3, label=f"flexsat, dt = {dt:g} s")
        _, ref = orbit.libration_reference(first, t)
        error = orbit.fold_degrees(np.degrees(lam - ref))
        worst = np.abs(error).max()
        bottom.plot(t, error, color=COLORS[dt], lw=1.3,
                    label=f"dt = {dt:g} s, max |difference| = {worst:.2g}°")
        print(f"  dt = {dt:g}: max |λ - eq. 5.4| = {worst:.3f} deg")
    top.plot(*orbit_plots.break_wraps(dense, orbit.fold_degrees(np.degrees(ode))), color="black",
             lw=1.0, ls=(0, (5, 3)), label="rigid rod, eq. 5.4")
    top.set_ylim(-92, 92)
    top.set_yticks(np.arange(-90, 91, 30))
    top.set_ylabel(orbit_plots.LIBRATION_LABEL)
    top.grid(True, alpha=0.3)
    top.legend(loc="upper left", fontsize="small", framealpha=0.95)
    orbit_plots.period_axis(top, first, "orbits")
    bottom.axhline(0.0, color="0.5", lw=0.6)
    bottom.set_ylabel("flexsat − eq. 5.4\n(deg)")
    bottom.set_xlabel("time (s)")
    bottom.grid(True, alpha=0.3)
    bottom.legend(loc="upper left", fontsize="small", framealpha=0.95)
    fig.get_layout_engine().set(h_pad=0.1)
    fig.suptitle("satellite-libration: libration λ on the lower circular orbit (r = 7000 km), "
                 f"generalized-α, ρ∞ = {rho_inf:g}", fontsize="medium")
    return fig


def burns(model):
    """(time, name) of each load history's peak: the burns of the transfer."""
    return [(float(h.t[np.argmax(h.value)]), name) for name, h in model.histories.items()]


def main():
    with tempfile.TemporaryDirectory() as tmp:
        lower = {dt: run(name, tmp) for dt, name in LOWER.items()}
        for dt, (_, model) in lower.items():
            if model.analysis.dt != dt:
                raise SystemExit(f"{LOWER[dt]}: dt = {model.analysis.dt:g}, not {dt:g}")
        rho_inf = {model.analysis.rho_inf for _, model in lower.values()}
        if len(rho_inf) != 1:
            raise SystemExit(f"Figure 5.3b: the runs differ in rho_inf ({sorted(rho_inf)})")
        transfer, _ = run("orbit-transfer", tmp)
        opened = {dt: Results(path) for dt, (path, _) in lower.items()}
        try:
            save(figure_5_3b(opened, rho_inf.pop()), "satellite-libration_libration")
        finally:
            for results in opened.values():
                results.close()
        with Results(transfer) as results:
            save(plot.orbit(results), "orbit-transfer_orbit")
            fig = plot.libration(results)
            ax = fig.axes[0]
            labels = {"burn1": "burn 1", "burn2": "burn 2\n+ couple"}
            for t, name in burns(load_model(EXAMPLES / "orbit-transfer.toml")):
                ax.axvline(t, color="0.4", lw=0.8, ls=":")
                ax.annotate(labels.get(name, name), (t, 1.0), xycoords=("data", "axes fraction"),
                            xytext=(3, -3), textcoords="offset points", ha="left", va="top",
                            fontsize="small", color="0.3")
            save(fig, "orbit-transfer_libration")


if __name__ == "__main__":
    main()
