"""Figures of the beam satellite (seed example 5.3, Figures 5.3b-d) from flexsat runs.

Runs ``examples/satellite-libration.toml`` (two lower orbits, t_end = 11660 s) with dt = 10 s and
with dt = 25 s, tries the seed's dt = 100 s, runs ``examples/orbit-transfer.toml`` (t_end =
32000 s), and writes into this directory:

    satellite-libration_libration.png  Fig. 5.3b  λ(t) of flexsat at dt = 10 and 25 s against the
                                                  rigid-rod libration equation 5.4, and their
                                                  differences from it
    orbit-transfer_orbit.png           Fig. 5.3c  the Hohmann transfer path, the beam magnified,
                                                  and the osculating radius and eccentricity
    orbit-transfer_libration.png       Fig. 5.3d  the complete history of λ on the transfer run

The seed's step dt = 100 s does not run with the placeholder section data of the examples (the
seed gives none): Newton diverges along the nearly massless spin mode about the beam axis
(rhoJ3 = 0.02; with rhoJ3 = 20 that step runs). Figure 5.3b says so, with the time of the failed
step; this script checks on every run that the step still fails.

The models are changed in Python (``model.analysis.dt``, ``output_every``) and simulated into a
temporary directory. Usage: ``python docs/figures/make_satellite.py`` (about 10 s).
"""

import tempfile
import time
from importlib.resources import files
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from flexsat import Results, SolverError, load_model, simulate
from flexsat.post import plot

HERE = Path(__file__).resolve().parent
EXAMPLES = files("flexsat") / "examples"
DPI = 100
WRITTEN = 50.0  # seconds between written steps, whatever the time step
STEPS = (10.0, 25.0)  # the time steps of Figure 5.3b
SEED_STEP = 100.0  # the seed's time step, which the placeholder section data do not allow
COLORS = {10.0: "tab:blue", 25.0: "tab:orange"}


def run(name, tmp, dt=None):
    """Simulate the example ``name`` (with time step ``dt``) into ``tmp``; the results path,
    or the SolverError of a run that failed."""
    model = load_model(EXAMPLES / f"{name}.toml")
    if dt is not None:
        model.analysis.dt = dt
        model.analysis.output_every = max(1, round(WRITTEN / dt))
    out = Path(tmp) / f"{name}-dt{model.analysis.dt:g}.h5"
    start = time.perf_counter()
    try:
        simulate(model, output=out)
    except SolverError as exc:
        print(f"{name} dt = {model.analysis.dt:g}: failed, {exc.describe()[:120]}...")
        return exc
    print(f"{name} dt = {model.analysis.dt:g}: {out.name} ({time.perf_counter() - start:.1f} s)")
    return out


def save(fig, name):
    path = HERE / f"{name}.png"
    plot.save(fig, path, dpi=DPI)
    print(f"  {path.relative_to(HERE.parent.parent)}  {path.stat().st_size / 1024:.0f} kB")


def figure_5_3b(runs, failure):
    """λ(t) of the runs {dt: results} against equation 5.4 (from the first run's initial state),
    and each run's difference from it."""
    fig = Figure(figsize=(9.0, 6.8), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(2.2, 1.0))
    first = runs[min(runs)]
    t_end = first.time[-1]
    dense = np.linspace(0.0, t_end, 3000)
    _, ode = plot.libration_reference(first, dense)
    for dt, results in runs.items():
        t, lam = plot.libration_series(results)
        deg = plot.fold_degrees(np.degrees(lam))
        top.plot(*plot.break_wraps(t, deg), color=COLORS[dt], lw=2.6 if dt == min(runs) else 1.3,
                 label=f"flexsat, dt = {dt:g} s")
        _, ref = plot.libration_reference(first, t)
        bottom.plot(t, plot.fold_degrees(np.degrees(lam - ref)), color=COLORS[dt], lw=1.3,
                    label=f"dt = {dt:g} s")
        print(f"  dt = {dt:g}: max |λ - eq. 5.4| = "
              f"{np.abs(plot.fold_degrees(np.degrees(lam - ref))).max():.3f} deg")
    top.plot(*plot.break_wraps(dense, plot.fold_degrees(np.degrees(ode))), color="black",
             lw=1.0, ls=(0, (5, 3)), label="rigid rod, eq. 5.4")
    top.set_ylim(-92, 92)
    top.set_yticks(np.arange(-90, 91, 30))
    top.set_ylabel(plot.LIBRATION_LABEL)
    top.grid(True, alpha=0.3)
    top.legend(loc="upper right", fontsize="small", framealpha=0.95)
    plot.period_axis(top, first, "orbits")
    bottom.axhline(0.0, color="0.5", lw=0.6)
    bottom.set_ylabel("flexsat − eq. 5.4\n(deg)")
    bottom.set_xlabel("time (s)")
    bottom.grid(True, alpha=0.3)
    bottom.legend(loc="lower left", fontsize="small", framealpha=0.95)
    note = (f"The seed's step dt = {SEED_STEP:g} s does not run with the placeholder section "
            "data of the examples:\nNewton diverges along the nearly massless spin mode about "
            "the beam axis (rhoJ3 = 0.02)")
    if failure is not None and failure.time is not None:
        note += f", at t = {failure.time:g} s."
    else:  # the check below stops the script first; kept for a reader of the code
        note += "."
    fig.text(0.01, 0.005, note, fontsize="small", ha="left", va="bottom", color="0.25")
    fig.get_layout_engine().set(h_pad=0.1, rect=(0, 0.05, 1, 0.95))
    fig.suptitle("satellite-libration: libration λ on the lower circular orbit (r = 7000 km), "
                 "generalized-α, ρ∞ = 0.9", fontsize="medium")
    return fig


def burns(model):
    """(time, name) of each load history's peak: the burns of the transfer."""
    return [(float(h.t[np.argmax(h.value)]), name) for name, h in model.histories.items()]


def main():
    with tempfile.TemporaryDirectory() as tmp:
        lower = {dt: run("satellite-libration", tmp, dt) for dt in STEPS}
        failed = run("satellite-libration", tmp, SEED_STEP)
        if not isinstance(failed, SolverError):
            raise SystemExit(f"dt = {SEED_STEP:g} ran: the note of Figure 5.3b is out of date")
        transfer = run("orbit-transfer", tmp)
        opened = {dt: Results(path) for dt, path in lower.items()}
        try:
            save(figure_5_3b(opened, failed), "satellite-libration_libration")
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
