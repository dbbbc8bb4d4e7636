"""The summary of a results file that ``flexsat info`` prints."""

import tomllib

import numpy as np

from ..errors import printable
from ..results.settings import setting


def describe(file, path):
    """What a results file (an open h5py.File, also one without a written step) holds, as lines
    of text: model, analysis, status, steps, beams, points, datasets, solver statistics."""
    attrs = file.attrs

    def raw(v):
        return v.decode(errors="replace") if isinstance(v, bytes) else str(v)

    def text(v):  # an attribute or a name in the file, printable whatever it holds
        return printable(raw(v))

    try:
        model = tomllib.loads(raw(attrs.get("model", ""))).get("model", {})
    except tomllib.TOMLDecodeError:
        model = {}
    name, description = (setting(file, "", key) for key in ("name", "description"))
    if name is None:  # a file of an earlier version, without /settings: the model text
        name, description = model.get("name"), model.get("description")
    lines = [f"file       {path}"]
    lines.append("model      " + (text(name) if name else "(unknown: the file keeps no model "
                                   "name)") + (f" — {text(description)}" if description else ""))
    analysis = text(attrs.get("analysis", "unknown"))
    lines.append(f"analysis   {analysis}")
    message = text(attrs.get("message", ""))
    lines.append(f"status     {text(attrs.get('status', 'unknown'))}"
                 + (f": {message}" if message else ""))
    t = file["time"][()] if "time" in file else np.empty(0)
    label = "time" if analysis == "dynamic" else "load factor"
    lines.append(f"steps      {len(t)} written" + (f", {label} {t[0]:.6g} to {t[-1]:.6g}"
                                                    if len(t) else ""))
    beams = list(file["beams"]) if "beams" in file else []
    parts = []
    for b in beams:
        group = file["beams"][b]
        k = len(group["reference"]) if "reference" in group else None
        parts.append(f"{text(b)} ({k} nodes, {k - 1} elements)" if k else text(b))
    lines.append(f"beams      {len(beams)}" + (f": {', '.join(parts)}" if parts else ""))
    points = list(file["points"]) if "points" in file else []
    lines.append(f"points     {len(points)}" + (f": {text(', '.join(points))}" if points else ""))
    bodies = list(file["bodies"]) if "bodies" in file else []
    if bodies:
        lines.append(f"bodies     {len(bodies)}: {text(', '.join(bodies))}")
    datasets = [f"/{text(key)}" for key in file if not hasattr(file[key], "keys")]  # at the root
    for key in file:
        group = file[key]
        if not hasattr(group, "keys") or not len(group):
            continue
        children = list(group)
        if all(hasattr(group[c], "keys") for c in children):  # /beams/NAME, /points/NAME
            names = sorted({d for c in children for d in group[c]})
            datasets.append(f"/{text(key)}/NAME: {text(', '.join(names))}")
        else:
            datasets.append(f"/{text(key)}: {text(', '.join(children))}")
    lines.append("datasets   " + ("\n           ".join(datasets) if datasets else "none"))
    solver = file.get("solver", {})
    stats = []
    if "iterations" in solver and len(solver["iterations"]):
        its = solver["iterations"][()]
        stats.append(f"Newton iterations {int(its.sum())} in all, mean {its.mean():.3g} per "
                     f"written step, max {int(its.max())}")
    if "residual" in solver and len(solver["residual"]):
        res = solver["residual"][()].astype(float)
        if np.any(np.isfinite(res)):
            worst = int(np.nanargmax(res))
            at = f" (at {label} {t[worst]:.6g})" if worst < len(t) else ""
            stats.append(f"max final residual {res[worst]:.3e}{at}")
    lines.append("solver     " + ("\n           ".join(stats) if stats else "no statistics"))
    if "modes/omega" in file:
        f = file["modes/frequency"][()] if "modes/frequency" in file else np.empty(0)
        zero = int(attrs.get("rigid_body_modes", 0))
        elastic = f[zero:]
        lines.append(f"modes      {len(f)} about the {text(attrs.get('about', 'unknown'))}: "
                     f"{zero} zero, {int(attrs.get('unstable_modes', 0))} unstable"
                     + (f"; lowest elastic {elastic[0]:.6g} Hz" if elastic.size else ""))
    if "repositionings" in attrs and text(attrs.get("status", "")) != "running":  # set at the end
        lines.append(f"repositionings  {int(attrs['repositionings'])} (re-centrings of the "
                     "floating frame)")
    return lines
