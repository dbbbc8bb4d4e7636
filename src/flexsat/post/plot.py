"""Plots of a results file (``flexsat plot``): one function per kind, :func:`plot` to draw a
kind by name and :func:`save` to write a figure.

Each kind takes a :class:`flexsat.Results` and the options of its kind and returns a
:class:`matplotlib.figure.Figure`, made without pyplot (nothing opens a window or touches the
global matplotlib backend). Kinds: ``energy``, ``momentum``, ``iterations`` (time histories),
``trajectory``, ``snapshots`` (shapes in space), for a run with an ``[orbit]``: ``libration``
and ``orbit``, and for a modal analysis ``modes`` (its table and first elastic mode shapes).
In a static analysis the "time" of a results file is the load factor, and the axes say so.

Bad requests (a kind the file has no data for, a time outside the run, an unknown plane) raise
:class:`flexsat.errors.ModelError`, which the command line reports as one line with exit code 2.
"""

from pathlib import Path

from ..errors import ModelError
from .data import fail
from .histories import energy, iterations, momentum
from .modes import modes
from .orbit_plots import libration, orbit
from .shapes import snapshots, trajectory

FORMATS = (".png", ".svg", ".pdf")

KINDS = {
    "energy": energy,
    "momentum": momentum,
    "trajectory": trajectory,
    "snapshots": snapshots,
    "iterations": iterations,
    "libration": libration,
    "orbit": orbit,
    "modes": modes,
}

# the options each kind accepts (the command line passes only those given)
OPTIONS = {
    "energy": (),
    "momentum": (),
    "trajectory": ("plane", "observer", "points"),
    "snapshots": ("times", "plane", "observer", "trace", "magnify", "relative_to"),
    "iterations": (),
    "libration": ("reference",),
    "orbit": ("times",),
    "modes": ("plane", "modes"),
}


def _flag(option):
    """The command-line flag of an option: ``relative_to`` -> ``--relative-to``."""
    return "--" + option.replace("_", "-")


def plot(results, kind, **options):
    """The figure of ``kind`` for ``results``; options the kind does not take are an error."""
    if kind not in KINDS:
        fail(results, "KIND", f"unknown plot kind {kind!r}; choose one of {', '.join(KINDS)}")
    for key, value in options.items():
        if value is not None and key not in OPTIONS[kind]:
            fail(results, _flag(key), f"is not an option of the {kind} plot"
                 + (f" (it takes {', '.join(_flag(o) for o in OPTIONS[kind])})"
                    if OPTIONS[kind] else ""))
    return KINDS[kind](results, **{k: v for k, v in options.items() if v is not None})


def save(fig, path, dpi=100):
    """Write ``fig`` to ``path``; the format follows the suffix (.png, .svg, .pdf)."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise ModelError("-o", f"{path}: unknown figure format {suffix or '(no suffix)'!r}; "
                         f"use {', '.join(FORMATS)}")
    try:
        kwargs = {"pil_kwargs": {"optimize": True}} if suffix == ".png" else {}
        fig.savefig(path, dpi=dpi, **kwargs)
    except OSError as exc:
        raise ModelError("-o", f"cannot write the figure {path}: {exc}") from None
