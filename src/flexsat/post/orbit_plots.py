"""Plots of a satellite run (a run with an [orbit]): the libration angle λ(t), optionally
against the rigid-body pitch equation, and the orbit of the far field with the beam drawn
along it."""

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure
from matplotlib.patches import Circle
from matplotlib.ticker import FuncFormatter

from .data import beam_names, dataset, nearest_steps, orbit_mu, steps, time_label
from .figure import AXIS_NAMES, finish_time_axis, title
from .orbit import (fold_degrees, initial_period, libration_reference, libration_series,
                    osculating_elements)

DEFAULT_ORBIT_BEAMS = 12  # instants at which the orbit plot draws the (magnified) beam
EARTH_RADIUS = 6.371e6  # the central body's disc in the orbit plot
LIBRATION_LABEL = "λ (deg), folded into (−90°, 90°]\n(λ and λ ± 180° are the same attitude)"


def break_wraps(t, folded, jump=90.0):
    """(t, values) with a NaN inserted where a folded angle jumps by more than ``jump`` degrees
    between samples, so that a line is not drawn across the axes at a wrap."""
    t, folded = np.asarray(t, dtype=float), np.asarray(folded, dtype=float)
    cut = np.flatnonzero(np.abs(np.diff(folded)) > jump) + 1
    return np.insert(t, cut, np.nan), np.insert(folded, cut, np.nan)


def period_axis(ax, results, label="orbital periods of the initial orbit"):
    """A second time axis on top of ``ax``, in periods of the file's initial orbit."""
    period = initial_period(results)
    if period:
        top = ax.secondary_xaxis("top", functions=(lambda s: s / period, lambda o: o * period))
        top.set_xlabel(label, fontsize="small")
        top.tick_params(labelsize="small")


def _angle_axis(ax, values):
    """Degrees on a fixed (−90, 90) scale with ticks every 30° when the angle ranges wide."""
    finite = values[np.isfinite(values)]
    if len(finite) and np.ptp(finite) > 60.0:
        ax.set_ylim(-92.0, 92.0)
        ax.set_yticks(np.arange(-90, 91, 30))


def libration(results, reference=False):
    """λ(t) in degrees, folded into (−90°, 90°], of the file's first beam (a run with an
    [orbit]). ``reference``: also the rigid-body pitch equation (theory (18.4)) from the
    file's initial state, and in a second panel flexsat's difference from it."""
    beam = beam_names(results, "libration")[0]
    t, lam = libration_series(results, beam)
    deg = fold_degrees(np.degrees(lam))
    many = len(results.beams) > 1
    if reference:
        fig = Figure(figsize=(8.5, 6.2), layout="constrained")
        top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(2.3, 1.0))
    else:
        fig = Figure(figsize=(8.5, 4.6), layout="constrained")
        top, bottom = fig.add_subplot(), None
    top.plot(*break_wraps(t, deg), color="tab:blue", lw=1.6,
             label="flexsat" + (f" (beam {beam})" if many else ""))
    if reference:
        dense = np.linspace(t[0], t[-1], max(2000, 4 * len(t)))
        _, ref = libration_reference(results, dense, beam)
        top.plot(*break_wraps(dense, fold_degrees(np.degrees(ref))), color="black", lw=1.0,
                 ls=(0, (5, 3)), label="rigid body, eq. 18.4")
        _, ref_t = libration_reference(results, t, beam)
        diff = fold_degrees(np.degrees(lam - ref_t))
        bottom.plot(t, diff, color="tab:red", lw=1.2)
        bottom.axhline(0.0, color="0.5", lw=0.6)
        bottom.set_ylabel("flexsat − eq. 18.4\n(deg)")
        bottom.grid(True, alpha=0.3)
        top.legend(loc="upper right", fontsize="small", framealpha=0.9)
    _angle_axis(top, deg)
    top.set_ylabel(LIBRATION_LABEL)
    top.grid(True, alpha=0.3)
    finish_time_axis(bottom if reference else top, results)
    period_axis(top, results)
    fig.suptitle(title(results, "libration angle λ, from the local vertical to the beam's "
                        "chord"), fontsize="medium")
    return fig


def _nice(value):
    """The largest of 1, 2, 5 × 10^k not above ``value`` (at least 1)."""
    if value <= 1.0:
        return 1.0
    k = np.floor(np.log10(value))
    for m in (5.0, 2.0, 1.0):
        if m * 10 ** k <= value:
            return m * 10 ** k
    return 10 ** k


def _scaled_axis(axis, name, size):
    """Tick labels in units of 10^p (p from ``size``) and the scale in the axis label: an
    offset or multiplier text would collide with the title."""
    power = int(np.floor(np.log10(size))) if size >= 1e3 else 0
    if power:
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v / 10 ** power:g}"))
    axis.set_label_text(name + (f" (×1e{power})" if power else ""))


def orbit(results, times=None):
    """The far-field path Z(t) in the (e1, e2) plane, equal scale, the central body at the
    origin and the beams (magnified) at the written steps nearest to ``times`` (default: 12
    evenly spaced); and the osculating radius, semi-major axis and eccentricity against time."""
    mu = orbit_mu(results, "orbit")
    Z = dataset(results, "frame/position", "orbit")
    V = dataset(results, "frame/velocity", "orbit")
    beams = {name: dataset(results, f"beams/{name}/position", "orbit") for name in results.beams}
    n = steps(results, Z, V, *beams.values())
    t, Z, V = results.time[:n], Z[:n], V[:n]
    drawn = nearest_steps(results, times, n, count=DEFAULT_ORBIT_BEAMS)
    elements = osculating_elements(Z, V, mu)

    fig = Figure(figsize=(12.0, 6.4), layout="constrained")
    grid = fig.add_gridspec(1, 2, width_ratios=(1.0, 1.1))
    ax, hist = fig.add_subplot(grid[0]), fig.add_subplot(grid[1])

    # the path, the central body and the beams
    r = elements["radius"]
    span = float(max(np.ptp(Z[:, 0]), np.ptp(Z[:, 1]), 2.0 * r.max())) or 1.0
    if EARTH_RADIUS < r.min():
        ax.add_patch(Circle((0.0, 0.0), EARTH_RADIUS, facecolor="#cfe0f0", edgecolor="#6a8caf",
                            lw=0.8, zorder=0, label="central body (r = 6371 km)"))
    else:  # the path passes within the disc: the disc would hide it
        ax.plot(0.0, 0.0, "+", color="0.3", ms=10, mew=1.5, label="central body")
    ax.plot(Z[:, 0], Z[:, 1], color="tab:blue", lw=1.3, label="far field Z(t)", zorder=2)
    ax.plot(*Z[0, :2], "o", color="tab:blue", ms=5, mfc="white", zorder=4,
            label=f"{time_label(results)} {t[0]:.6g}")
    ax.plot(*Z[-1, :2], "o", color="tab:blue", ms=5, zorder=4,
            label=f"{time_label(results)} {t[-1]:.6g}")
    if beams:
        length = max(float(np.max(np.linalg.norm(b[:n, -1] - b[:n, 0], axis=1)))
                     for b in beams.values()) or 1.0
        scale = _nice(0.07 * span / length)
        cmap = colormaps["Reds"]
        shades = np.linspace(0.45, 1.0, len(drawn)) if len(drawn) > 1 else [1.0]
        for k, shade in zip(drawn, shades):
            for b in beams.values():
                xy = Z[k, :2] + scale * (b[k, :, :2] - Z[k, :2])
                ax.plot(*xy.T, color=cmap(shade), lw=2.4, solid_capstyle="round", zorder=3)
        ax.plot([], [], color=cmap(0.8), lw=2.4, label=f"beam magnified ×{scale:g}, at "
                f"{len(drawn)} times\n(light → dark with time)")
    _scaled_axis(ax.xaxis, AXIS_NAMES[0], span)
    _scaled_axis(ax.yaxis, AXIS_NAMES[1], span)
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.06)
    ax.grid(True, alpha=0.25)
    ax.set_title("path of the centre of mass Z, projection on (e1, e2)", fontsize="medium")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.11), ncols=2, fontsize="small",
              frameon=False)

    # osculating elements
    a = np.where(elements["semi_major_axis"] > 0, elements["semi_major_axis"], np.nan)
    hist.plot(t, r, color="tab:blue", lw=1.4, label="radius |Z|")
    hist.plot(t, a, color="tab:blue", lw=1.2, ls="--", label="semi-major axis a")
    hist.grid(True, alpha=0.3)
    _scaled_axis(hist.yaxis, "radius, semi-major axis", float(np.nanmax(np.r_[r, a])))
    low, high = float(np.nanmin(np.r_[r, a])), float(np.nanmax(np.r_[r, a]))
    if high - low < 0.02 * high:  # a (nearly) circular orbit: not its round-off on full scale
        hist.set_ylim(0.5 * (low + high) - 0.01 * high, 0.5 * (low + high) + 0.01 * high)
    ecc = hist.twinx()
    ecc.plot(t, elements["eccentricity"], color="tab:red", lw=1.2, label="eccentricity e")
    ecc.set_ylabel("eccentricity", color="tab:red")
    ecc.tick_params(axis="y", colors="tab:red")
    top = max(0.05, 1.15 * float(np.nanmax(elements["eccentricity"])))
    ecc.set_ylim(-0.03 * top, top)
    handles = hist.get_legend_handles_labels()[0] + ecc.get_legend_handles_labels()[0]
    hist.legend(handles, [h.get_label() for h in handles], loc="upper center",
                bbox_to_anchor=(0.5, -0.11), ncols=3, fontsize="small", frameon=False)
    hist.set_title("osculating orbit of (Z, Ż)", fontsize="medium")
    finish_time_axis(hist, results)
    fig.suptitle(title(results, "orbit"), fontsize="medium")
    return fig
