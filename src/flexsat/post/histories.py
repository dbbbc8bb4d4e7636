"""Time histories of a results file: energy, momentum, and the Newton solver's iterations and
residuals of every written step (against the load factor in a static analysis)."""

from matplotlib.figure import Figure

from .data import dataset, is_static, steps, time_label
from .figure import AXIS_NAMES, COLORS, finish_time_axis, title


def energy(results):
    """Kinetic, strain, potential and total energy against time (load factor)."""
    parts = {k: dataset(results, f"energy/{k}", "energy")
             for k in ("kinetic", "strain", "potential")}
    n = steps(results, *parts.values())
    t = results.time[:n]
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot()
    for (name, values), color in zip(parts.items(), COLORS):
        ax.plot(t, values[:n], label=name, color=color, lw=1.4)
    total = sum(v[:n] for v in parts.values())
    ax.plot(t, total, label="total", color="black", lw=1.8, ls="--")
    ax.set_ylabel("energy")
    ax.set_title(title(results, "energy"))
    fig.legend(loc="outside right upper", frameon=False)
    finish_time_axis(ax, results)
    return fig


def momentum(results):
    """Components of the linear and of the angular momentum (about the origin), two panels."""
    linear = dataset(results, "momentum/linear", "momentum")
    angular = dataset(results, "momentum/angular", "momentum")
    n = steps(results, linear, angular)
    t = results.time[:n]
    fig = Figure(figsize=(8, 6), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    for ax, values, name in ((top, linear, "linear momentum"),
                             (bottom, angular, "angular momentum\n(about the origin)")):
        for i, color, ls in zip(range(3), COLORS, ("-", "--", "-.")):
            ax.plot(t, values[:n, i], color=color, lw=1.4, ls=ls, label=AXIS_NAMES[i])
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    bottom.set_xlabel(time_label(results))
    fig.legend(*top.get_legend_handles_labels(), loc="outside right upper", frameon=False,
               title="component")
    fig.suptitle(title(results, "momentum" + (" (static analysis)" if is_static(results)
                                               else "")))
    return fig


def iterations(results):
    """Newton iterations and final residual of every written step (residual on a log scale)."""
    its = dataset(results, "solver/iterations", "iterations")
    res = dataset(results, "solver/residual", "iterations")
    n = steps(results, its, res)
    t, its, res = results.time[:n], its[:n], res[:n].astype(float)
    fig = Figure(figsize=(8, 5.5), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    marker = "o" if n <= 200 else None
    top.plot(t, its, color="tab:blue", lw=1.0, marker=marker, ms=3)
    top.set_ylabel("Newton iterations")
    top.set_ylim(bottom=0)
    top.yaxis.get_major_locator().set_params(integer=True)
    top.grid(True, alpha=0.3)
    positive = res > 0
    bottom.semilogy(t[positive], res[positive], color="tab:red", lw=1.0, marker=marker, ms=3)
    if not positive.any():
        bottom.text(0.5, 0.5, "all residuals are zero", transform=bottom.transAxes,
                    ha="center", va="center")
    bottom.set_ylabel("final residual")
    finish_time_axis(bottom, results)
    fig.suptitle(title(results, "Newton solver per written step"))
    return fig
