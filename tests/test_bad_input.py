"""Malformed model files (docs/model-format.md, docs/cli.md): every one is refused with exit
code 2 and exactly one line ``error: FILE: KEY: message``, never a traceback.

Each case is a small change to BASE, a valid clamped cantilever. Most cases call
``flexsat.cli.main`` in-process (fast); a few run ``python -m flexsat`` in a subprocess to prove
the exit code and the absence of tracebacks end to end. Hypothesis fuzzes the reader
(``loads_model``) with random documents and with mutations of BASE: it must return a model or
raise ModelError, nothing else.
"""

import math
import re
import subprocess
import sys
import warnings

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import flexsat
from flexsat.cli import main
from flexsat.mesh import build_mesh
from flexsat.model import SCHEMA, TOP_LEVEL

BASE = """\
[model]
name = "cantilever"
description = "straight clamped cantilever"

[sections.steel]
EA = 1.0e4
GA1 = 1.0e4
GA2 = 1.0e4
EI1 = 100.0
EI2 = 100.0
GJ = 100.0
rhoA = 1.0

[points]
root = [0.0, 0.0, 0.0]
tip = [10.0, 0.0, 0.0]

[[beams]]
name = "arm"
from = "root"
to = "tip"
section = "steel"
elements = 4

[[joints]]
type = "clamp"
at = "root"

[[loads]]
at = "tip"
force = [0.0, 0.0, 1.0]
history = "ramp"

[histories.ramp]
t = [0.0, 1.0]
value = [0.0, 1.0]

[analysis]
type = "static"
steps = 2
"""

# A second beam on from the tip, for the cases that need two beams.
SECOND_BEAM = """
[[beams]]
name = "arm2"
from = "tip"
to = "far"
section = "steel"
elements = 2
"""


# A rigid body at the tip's side, attached at `attach`.
BODY = """
[[bodies]]
name = "hub"
center = [11.0, 0.0, 0.0]
mass = 5.0
inertia = [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]
attach = {attach}
"""


# A driver turning the tip about e3 by the history "ramp".
DRIVER = """
[[drivers]]
at = "tip"
axis = [0.0, 0.0, 1.0]
angle = "ramp"
"""

# --------------------------------------------------------------------------- transformations
def sub(*pairs):
    """Replace each `old` (which must occur in the text) by `new`, first occurrence only."""
    def apply(text):
        for old, new in zip(pairs[::2], pairs[1::2]):
            assert old in text, f"bad test case: {old!r} is not in the model"
            text = text.replace(old, new, 1)
        return text
    return apply


def append(extra):
    return lambda text: text + extra


def chain(*transforms):
    """Apply the transformations in turn."""
    def apply(text):
        for t in transforms:
            text = t(text)
        return text
    return apply


def two_beams(*pairs):
    """BASE with a point `far` and a second beam tip -> far, then `pairs` substituted."""
    more = sub('tip = [10.0, 0.0, 0.0]\n', 'tip = [10.0, 0.0, 0.0]\nfar = [20.0, 0.0, 0.0]\n')
    return lambda text: sub(*pairs)(more(text) + SECOND_BEAM) if pairs else \
        more(text) + SECOND_BEAM


def free_orbit(extra):
    """BASE as a free, dynamic structure on an orbit whose table ends with `extra`."""
    return chain(sub('type = "static"\nsteps = 2', 'type = "dynamic"\nt_end = 1.0\ndt = 0.1'),
                 sub('[[joints]]\ntype = "clamp"\nat = "root"\n', ''),
                 append("\n[orbit]\nmu = 1.0\nposition = [1.0, 0, 0]\nvelocity = [0, 1.0, 0]\n"
                        + extra))


MODAL = sub('type = "static"\nsteps = 2', 'type = "modal"')


def wheel(*lines):
    """A [[wheels]] entry: axis e3, inertia 0.05, then `lines` (each replacing its key)."""
    keys = {"axis": "axis = [0.0, 0.0, 1.0]", "inertia": "inertia = 0.05"}
    for line in lines:
        keys[line.split(" =")[0]] = line
    return "\n[[wheels]]\n" + "".join(f"{v}\n" for v in keys.values())


def line_of(text, needle):
    return text[:text.index(needle)].count("\n") + 1


SYNTAX_ERROR = sub("EA = 1.0e4", "EA = 1.0e4 2.0")
SYNTAX_LINE = line_of(BASE, "EA = 1.0e4")
BIG = "1" + "0" * 400  # an integer literal that no float can hold

# (id, transformation of BASE or the file's text / bytes, key the message must name,
#  optional further substring of the message)
def formula(text):
    """BASE with its history given as the formula ``text`` (TOML) instead of its table."""
    return sub("t = [0.0, 1.0]\nvalue = [0.0, 1.0]", f"expression = {text}")


CASES = [
    # ---- unknown keys (a typo must never be silently ignored)
    ("unknown-top-level-table", append("\n[extra]\nx = 1\n"), "extra", "unknown"),
    ("unknown-top-level-key", lambda t: "colour = 1\n" + t, "colour", "unknown"),
    ("unknown-model-key", sub('name = "cantilever"', 'name = "c"\ntitle = "x"'),
     "model.title", "unknown"),
    ("unknown-section-key", sub("GJ = 100.0", "GJ = 100.0\nEJ = 5.0"),
     "sections.steel.EJ", "unknown"),
    ("unknown-beam-key", sub("elements = 4", "elemnts = 4"), "beams[1].elemnts", "unknown"),
    ("unknown-second-beam-key", two_beams("elements = 2", "elements = 2\ncolor = 'red'"),
     "beams[2].color", "unknown"),
    ("unknown-joint-key", sub('type = "clamp"', 'kind = "clamp"'), "joints[1].kind", "unknown"),
    ("unknown-load-key", sub("force = [", "forces = ["), "loads[1].forces", "unknown"),
    ("unknown-history-key", sub("value = [", "values = ["), "histories.ramp.values", "unknown"),
    ("unknown-analysis-key", sub("steps = 2", "step = 2"), "analysis.step", "unknown"),
    ("unknown-key-with-newline", sub("GJ = 100.0", 'GJ = 100.0\n"E\\nJ" = 5.0'),
     r"sections.steel.E\nJ", "unknown"),  # the message stays on one line
    # ---- wrong types
    ("string-for-number", sub("EA = 1.0e4", 'EA = "1.0e4"'), "sections.steel.EA", "number"),
    ("boolean-for-number", sub("EI1 = 100.0", "EI1 = true"), "sections.steel.EI1", "number"),
    ("table-for-number", sub("GJ = 100.0", "GJ = {value = 100.0}"), "sections.steel.GJ",
     "number"),
    ("integer-too-big-for-float", sub("EA = 1.0e4", f"EA = {BIG}"), "sections.steel.EA",
     "magnitude"),
    ("integer-of-5000-digits", sub("EA = 1.0e4", "EA = 1" + "0" * 5000), "", "TOML"),
    ("number-too-large", sub("GA1 = 1.0e4", "GA1 = 1.0e60"), "sections.steel.GA1",
     "magnitude"),
    ("coordinate-too-large", sub("tip = [10.0, 0.0, 0.0]", "tip = [1e300, 0.0, 0.0]"),
     "points.tip", "magnitude"),
    ("inertia-too-large", append('\n[[masses]]\nat = "tip"\nmass = 1.0\n'
                                 "inertia = [[1e308, 0, 0], [0, 1e308, 0], [0, 0, 1e308]]\n"),
     "masses[1].inertia", "magnitude"),
    ("vector-of-2", sub("tip = [10.0, 0.0, 0.0]", "tip = [10.0, 0.0]"), "points.tip", "3"),
    ("vector-of-4", sub("force = [0.0, 0.0, 1.0]", "force = [0.0, 0.0, 1.0, 0.0]"),
     "loads[1].force", "3"),
    ("vector-is-string", sub("force = [0.0, 0.0, 1.0]", 'force = "up"'), "loads[1].force", ""),
    ("vector-with-string", sub("force = [0.0, 0.0, 1.0]", 'force = [0.0, "a", 1.0]'),
     "loads[1].force", "string"),
    ("vector-nested", sub("force = [0.0, 0.0, 1.0]", "force = [[0.0], [0.0], [1.0]]"),
     "loads[1].force", ""),
    ("vector-empty", sub("force = [0.0, 0.0, 1.0]", "force = []"), "loads[1].force", ""),
    ("vector-integer-too-big", sub("tip = [10.0, 0.0, 0.0]", f"tip = [{BIG}, 0.0, 0.0]"),
     "points.tip", "magnitude"),
    ("point-is-table", sub("tip = [10.0, 0.0, 0.0]", "tip = {x = 10.0}"), "points.tip", ""),
    ("float-for-elements", sub("elements = 4", "elements = 4.0"), "beams[1].elements",
     "integer"),
    ("string-for-steps", sub("steps = 2", 'steps = "2"'), "analysis.steps", "integer"),
    ("number-for-beam-name", sub('name = "arm"', "name = 5"), "beams[1].name", "string"),
    ("number-for-model-name", sub('name = "cantilever"', "name = 5"), "model.name", "string"),
    ("number-for-section-ref", sub('section = "steel"', "section = 1"), "beams[1].section",
     "string"),
    ("number-for-analysis-type", sub('type = "static"', "type = 1"), "analysis.type", ""),
    ("history-t-scalar", sub("t = [0.0, 1.0]", "t = 1.0"), "histories.ramp.t", ""),
    ("history-t-empty", sub("t = [0.0, 1.0]", "t = []"), "histories.ramp.t", ""),
    ("history-t-2d", sub("t = [0.0, 1.0]", "t = [[0.0, 1.0]]"), "histories.ramp.t", ""),
    ("history-not-a-table",
     sub("[histories.ramp]\nt = [0.0, 1.0]\nvalue = [0.0, 1.0]", "[histories]\nramp = 1.0"),
     "histories.ramp", "table"),
    ("sections-array", sub("[sections.steel]", "[[sections]]"), "sections", "table"),
    ("points-array", sub("[points]", "[[points]]"), "points", "table"),
    ("beams-table", sub("[[beams]]", "[beams]"), "beams", "array"),
    ("model-not-table",
     sub('[model]\nname = "cantilever"\ndescription = "straight clamped cantilever"\n',
         'model = "cantilever"\n'), "model", "table"),
    # ---- dangling references
    ("missing-section", sub('section = "steel"', 'section = "alu"'), "beams[1].section",
     "alu"),
    ("missing-point-beam-from", sub('from = "root"', 'from = "base"'), "beams[1].from", "base"),
    ("missing-point-beam-to", sub('to = "tip"', 'to = "end"'), "beams[1].to", "end"),
    ("missing-point-load-at", sub('at = "tip"', 'at = "end"'), "loads[1].at", "end"),
    ("missing-point-joint-at", sub('at = "root"', 'at = "base"'), "joints[1].at", "base"),
    ("missing-point-mass-at", append('\n[[masses]]\nat = "nowhere"\nmass = 1.0\n'),
     "masses[1].at", "no point or body named 'nowhere'"),
    ("point-of-no-beam-or-body", sub("tip = [10.0, 0.0, 0.0]",
                                     "tip = [10.0, 0.0, 0.0]\nlone = [3.0, 1.0, 0.0]"),
     "points.lone", "no body attaches it"),
    ("missing-history", sub('history = "ramp"', 'history = "burn"'), "loads[1].history",
     "burn"),
    ("missing-load-beam", sub('at = "tip"', 'at = "tip"\nbeam = "nope"'), "loads[1].beam",
     "nope"),
    ("load-beam-not-at-point", two_beams('at = "tip"', 'at = "root"\nbeam = "arm2"'),
     "loads[1].beam", "does not end"),
    # ---- geometry
    ("zero-length-beam-coincident-points", sub("tip = [10.0, 0.0, 0.0]", "tip = [0.0, 0.0, 0.0]"),
     "beams[1]", "zero-length"),
    ("zero-length-beam-from-equals-to", sub('to = "tip"', 'to = "root"'), "beams[1]",
     "zero-length"),
    ("arc-centre-collinear-between", sub("elements = 4", "elements = 4\narc_center = [5.0, 0, 0]"),
     "beams[1].arc_center", "collinear"),
    ("arc-centre-collinear-outside",
     sub("elements = 4", "elements = 4\narc_center = [20.0, 0, 0]"), "beams[1].arc_center",
     "collinear"),
    ("arc-centre-at-end", sub("elements = 4", "elements = 4\narc_center = [0.0, 0, 0]"),
     "beams[1].arc_center", ""),
    ("arc-centre-not-equidistant",
     sub("elements = 4", "elements = 4\narc_center = [1.0, 5.0, 0]"), "beams[1].arc_center",
     "equidistant"),
    ("t1-parallel-to-axis", sub("elements = 4", "elements = 4\nt1 = [2.0, 0.0, 0.0]"),
     "beams[1].t1", "parallel"),
    ("t1-zero", sub("elements = 4", "elements = 4\nt1 = [0.0, 0.0, 0.0]"), "beams[1].t1", ""),
    ("point-used-by-no-beam", sub("[points]", "[points]\nspare = [5.0, 5.0, 0.0]"),
     "points.spare", "no beam"),
    ("two-coincident-points",
     lambda t: sub("tip = [10.0, 0.0, 0.0]",
                   "tip = [10.0, 0.0, 0.0]\ntip2 = [10.0, 0.0, 0.0]\nfar = [20.0, 0.0, 0.0]")(t)
     + SECOND_BEAM.replace('from = "tip"', 'from = "tip2"'), "points.tip2", "coincides"),
    # ---- sections
    ("stiffness-zero-EA", sub("EA = 1.0e4", "EA = 0.0"), "sections.steel.EA", "positive"),
    ("stiffness-negative-EI1", sub("EI1 = 100.0", "EI1 = -1"), "sections.steel.EI1",
     "positive"),
    ("mass-zero-rhoA", sub("rhoA = 1.0", "rhoA = 0"), "sections.steel.rhoA", "positive"),
    ("negative-rhoJ1", sub("rhoA = 1.0", "rhoA = 1.0\nrhoJ1 = -0.5"), "sections.steel.rhoJ1",
     "non-negative"),
    ("section-missing-GA2", sub("GA2 = 1.0e4\n", ""), "sections.steel.GA2", "missing"),
    # ---- NaN and inf (TOML nan, inf)
    ("nan-stiffness", sub("EA = 1.0e4", "EA = nan"), "sections.steel.EA", "finite"),
    ("inf-stiffness", sub("EI2 = 100.0", "EI2 = inf"), "sections.steel.EI2", "finite"),
    ("nan-point", sub("tip = [10.0, 0.0, 0.0]", "tip = [nan, 0.0, 0.0]"), "points.tip",
     "finite"),
    ("inf-force", sub("force = [0.0, 0.0, 1.0]", "force = [0.0, 0.0, -inf]"), "loads[1].force",
     "finite"),
    ("nan-history-value", sub("value = [0.0, 1.0]", "value = [0.0, nan]"),
     "histories.ramp.value", "finite"),
    ("nan-tolerance", sub("steps = 2", "steps = 2\ntolerance = nan"), "analysis.tolerance",
     "finite"),
    ("nan-elements", sub("elements = 4", "elements = nan"), "beams[1].elements", "integer"),
    # ---- model, analysis
    ("missing-model", sub('[model]\nname = "cantilever"\n'
                          'description = "straight clamped cantilever"\n', ""),
     "model", "missing"),
    ("missing-model-name", sub('name = "cantilever"\n', ""), "model.name", "missing"),
    ("missing-analysis", sub('[analysis]\ntype = "static"\nsteps = 2\n', ""), "analysis",
     "missing"),
    ("missing-analysis-type", sub('type = "static"\n', ""), "analysis.type", "missing"),
    ("unknown-analysis-type", sub('type = "static"', 'type = "buckling"'), "analysis.type",
     "buckling"),
    ("dynamic-without-rotary-inertia", sub('type = "static"\nsteps = 2',
                                           'type = "dynamic"\nt_end = 1.0\ndt = 0.1'),
     "sections.steel.rhoJ1", "positive"),
    ("dynamic-without-dt", sub('type = "static"\nsteps = 2', 'type = "dynamic"\nt_end = 1.0'),
     "analysis.dt", "missing"),
    ("dynamic-dt-above-t-end", sub('type = "static"\nsteps = 2',
                                   'type = "dynamic"\nt_end = 1.0\ndt = 2.0'),
     "analysis.dt", "t_end"),
    ("unknown-interpolation", sub("steps = 2", 'steps = 2\ninterpolation = "linear"'),
     "analysis.interpolation", "linear"),
    ("static-key-steps-in-dynamic", sub('type = "static"',
                                        'type = "dynamic"\nt_end = 1.0\ndt = 0.1'),
     "analysis.steps", "static"),
    ("clamp-in-floating-frame", sub('type = "static"\nsteps = 2',
                                    'type = "dynamic"\nt_end = 1.0\ndt = 0.1\n'
                                    'frame = "floating"'), "joints[1].type", "floating"),
    ("orbit-in-static",
     append("\n[orbit]\nmu = 1.0\nposition = [1.0, 0, 0]\nvelocity = [0, 1.0, 0]\n"),
     "orbit", "dynamic"),
    ("kepler-with-loads",
     chain(sub('type = "static"\nsteps = 2', 'type = "dynamic"\nt_end = 1.0\ndt = 0.1'),
           sub('[[joints]]\ntype = "clamp"\nat = "root"\n', ''),
           append("\n[orbit]\nmu = 1.0\nposition = [1.0, 0, 0]\nvelocity = [0, 1.0, 0]\n"
                  'far_field = "kepler"\n')), "orbit.far_field", "load"),
    ("orbit-inertial-frame",
     chain(sub('type = "static"\nsteps = 2', 'type = "dynamic"\nt_end = 1.0\ndt = 0.1\n'
               'frame = "inertial"'),
           append("\n[orbit]\nmu = 1.0\nposition = [1.0, 0, 0]\nvelocity = [0, 1.0, 0]\n")),
     "analysis.frame", "floating"),
    ("j2-without-body-radius", free_orbit("J2 = 1e-3\n"), "orbit.J2", "body_radius"),
    ("body-radius-without-j2", free_orbit("body_radius = 1.0\n"), "orbit.body_radius", "J2"),
    ("j2-with-kepler", free_orbit('J2 = 1e-3\nbody_radius = 0.5\nfar_field = "kepler"\n'),
     "orbit.far_field", "J2"),
    ("j2-not-a-number", free_orbit('J2 = "large"\nbody_radius = 0.5\n'), "orbit.J2", ""),
    ("initial-in-static", append("\n[initial]\nvelocity = [1.0, 0, 0]\n"), "initial",
     "static"),
    ("initial-rotation-in-modal", chain(sub('type = "static"\nsteps = 2', 'type = "modal"'),
                                        append("\n[initial]\nrotation = [0.0, 0.0, 0.3]\n")),
     "initial.rotation", "modal"),
    ("initial-rotation-not-a-vector", chain(
        sub('type = "static"\nsteps = 2', 'type = "dynamic"\nt_end = 1.0\ndt = 0.1'),
        sub('[[joints]]\ntype = "clamp"\nat = "root"\n', ''),
        append("\n[initial]\nrotation = 0.3\n")), "initial.rotation", ""),
    ("gravity-without-acceleration", append("\n[gravity]\n"), "gravity.acceleration",
     "missing"),
    ("gravity-not-a-vector", append("\n[gravity]\nacceleration = -9.81\n"),
     "gravity.acceleration", ""),
    ("gravity-unknown-key", append("\n[gravity]\ng = [0, 0, -9.81]\n"), "gravity.g", ""),
    ("gravity-with-orbit",
     chain(sub('type = "static"\nsteps = 2', 'type = "dynamic"\nt_end = 1.0\ndt = 0.1'),
           sub('[[joints]]\ntype = "clamp"\nat = "root"\n', ''),
           append("\n[orbit]\nmu = 1.0\nposition = [1.0, 0, 0]\nvelocity = [0, 1.0, 0]\n"
                  "\n[gravity]\nacceleration = [0, 0, -9.81]\n")), "gravity.acceleration",
     "orbit"),
    ("gravity-modes-about-reference",
     chain(sub('type = "static"\nsteps = 2', 'type = "modal"'),
           append("\n[gravity]\nacceleration = [0, 0, -9.81]\n")), "gravity.acceleration",
     "about"),
    ("spin-in-dynamic", sub('type = "static"\nsteps = 2',
                            'type = "dynamic"\nt_end = 1.0\ndt = 0.1\nspin = [0, 0, 1.0]'),
     "analysis.spin", "angular_velocity"),
    ("spin-not-a-vector", sub("steps = 2", "steps = 2\nspin = 1.0"), "analysis.spin", ""),
    ("floating-frame-static", sub("steps = 2", 'steps = 2\nframe = "floating"'),
     "analysis.frame", "inertial"),
    ("dynamic-key-dt-in-static", sub("steps = 2", "steps = 2\ndt = 0.1"), "analysis.dt",
     "dynamic"),
    ("dynamic-key-beta-in-static", sub("steps = 2", "steps = 2\nbeta = 0.25"), "analysis.beta",
     "dynamic"),
    ("negative-steps", sub("steps = 2", "steps = -1"), "analysis.steps", "positive"),
    ("zero-steps", sub("steps = 2", "steps = 0"), "analysis.steps", "positive"),
    ("zero-tolerance", sub("steps = 2", "steps = 2\ntolerance = 0.0"), "analysis.tolerance",
     "positive"),
    ("zero-max-iterations", sub("steps = 2", "steps = 2\nmax_iterations = 0"),
     "analysis.max_iterations", "positive"),
    ("zero-output-every", sub("steps = 2", "steps = 2\noutput_every = 0"),
     "analysis.output_every", "positive"),
    # ---- output
    ("zero-block-steps", append("\n[output]\nblock_steps = 0\n"), "output.block_steps",
     "positive"),
    ("fractional-block-steps", append("\n[output]\nblock_steps = 2.5\n"),
     "output.block_steps", "integer"),
    ("negative-flush-seconds", append("\n[output]\nflush_seconds = -1.0\n"),
     "output.flush_seconds", "non-negative"),
    ("string-flush-seconds", append('\n[output]\nflush_seconds = "1"\n'),
     "output.flush_seconds", "number"),
    ("infinite-flush-seconds", append("\n[output]\nflush_seconds = inf\n"),
     "output.flush_seconds", "finite"),
    ("unknown-output-key", append("\n[output]\nblocks = 8\n"), "output.blocks", "unknown"),
    ("output-not-a-table", lambda t: "output = 3\n" + t, "output", "table"),
    # ---- beams
    ("no-beams", sub('[[beams]]\nname = "arm"\nfrom = "root"\nto = "tip"\nsection = "steel"\n'
                     'elements = 4\n', ""), "beams", "no beam"),
    ("zero-elements", sub("elements = 4", "elements = 0"), "beams[1].elements", "positive"),
    ("negative-elements", sub("elements = 4", "elements = -3"), "beams[1].elements",
     "positive"),
    ("too-many-elements", sub("elements = 4", "elements = 2_000_000"), "beams[1].elements",
     "between"),
    ("missing-beam-section", sub('section = "steel"\n', ""), "beams[1].section", "missing"),
    ("duplicate-beam-name", two_beams('name = "arm2"', 'name = "arm"'), "beams[2].name",
     "duplicate"),
    # names become HDF5 groups of the results (/beams/NAME, /points/NAME)
    ("beam-name-with-slash", sub('name = "arm"', 'name = "a/b"'), "beams[1].name", "'/'"),
    ("beam-name-empty", sub('name = "arm"', 'name = ""'), "beams[1].name", "non-empty"),
    ("beam-name-dot", sub('name = "arm"', 'name = "."'), "beams[1].name", "'.'"),
    ("beam-name-with-nul", sub('name = "arm"', 'name = "a\\u0000b"'), "beams[1].name", "NUL"),
    ("point-name-with-slash", sub("[points]", '[points]\n"x/y" = [1.0, 2.0, 3.0]'),
     "points.x/y", "'/'"),
    # ---- joints
    ("unknown-joint-type", sub('type = "clamp"', 'type = "weld"'), "joints[1].type", "weld"),
    ("joint-without-at", sub('type = "clamp"\nat = "root"', 'type = "clamp"'), "joints[1].at",
     "missing"),
    ("conflicting-joints", append('\n[[joints]]\ntype = "pin"\nat = "root"\n'), "joints[2].at",
     "conflicting"),
    ("static-without-supports", sub('type = "clamp"', 'type = "hinge"'), "joints", "clamp"),
    ("static-without-joints", sub('[[joints]]\ntype = "clamp"\nat = "root"\n', ""), "joints",
     "clamp"),
    # ---- loads
    ("load-force-and-distributed",
     sub("force = [0.0, 0.0, 1.0]", "force = [0.0, 0.0, 1.0]\ndistributed_force = [0, 1.0, 0]"),
     "loads[1]", "either"),
    ("load-without-force", sub("force = [0.0, 0.0, 1.0]\n", ""), "loads[1]", "either"),
    ("distributed-without-beam",
     sub('at = "tip"\nforce = [0.0, 0.0, 1.0]', "distributed_force = [0.0, 0.0, 1.0]"),
     "loads[1].beam", "beam"),
    ("distributed-with-at",
     sub('at = "tip"\nforce = [0.0, 0.0, 1.0]',
         'at = "tip"\nbeam = "arm"\ndistributed_force = [0.0, 0.0, 1.0]'),
     "loads[1].at", "distributed"),
    ("point-load-without-at", sub('at = "tip"\nforce', "force"), "loads[1].at", "point"),
    ("unknown-load-frame", sub('history = "ramp"', 'history = "ramp"\nframe = "body"'),
     "loads[1].frame", "body"),
    ("moment-at-hinge-without-beam",
     two_beams('type = "clamp"\nat = "root"',
               'type = "clamp"\nat = "root"\n\n[[joints]]\ntype = "hinge"\nat = "tip"',
               "force = [0.0, 0.0, 1.0]", "moment = [0.0, 0.0, 1.0]"),
     "loads[1].beam", "hinge"),
    # ---- histories
    ("history-not-increasing", sub("t = [0.0, 1.0]", "t = [1.0, 0.0]"), "histories.ramp.t",
     "increasing"),
    ("history-repeated-time", sub("t = [0.0, 1.0]", "t = [0.0, 0.5, 0.5]",
                                  "value = [0.0, 1.0]", "value = [0.0, 1.0, 1.0]"),
     "histories.ramp.t", "increasing"),
    ("history-lengths-differ", sub("value = [0.0, 1.0]", "value = [0.0, 1.0, 2.0]"),
     "histories.ramp.value", "entries"),
    ("history-missing-value", sub("value = [0.0, 1.0]\n", ""), "histories.ramp.value",
     "missing"),
    # ---- masses
    ("mass-zero", append('\n[[masses]]\nat = "tip"\nmass = 0.0\n'), "masses[1].mass",
     "positive"),
    ("mass-negative", append('\n[[masses]]\nat = "tip"\nmass = -1.0\n'), "masses[1].mass",
     "non-negative"),
    ("inertia-not-symmetric",
     append('\n[[masses]]\nat = "tip"\nmass = 1.0\ninertia = [[1, 2, 0], [0, 1, 0], [0, 0, 1]]\n'),
     "masses[1].inertia", "symmetric"),
    ("inertia-indefinite",
     append('\n[[masses]]\nat = "tip"\nmass = 1.0\ninertia = [[1, 0, 0], [0, -1, 0], [0, 0, 1]]\n'),
     "masses[1].inertia", "positive"),
    ("inertia-ragged",
     append('\n[[masses]]\nat = "tip"\nmass = 1.0\ninertia = [[1, 0, 0], [0, 1], [0, 0, 1]]\n'),
     "masses[1].inertia", ""),
    # ---- bodies
    ("body-unknown-point", append(BODY.format(attach='["tip", "nowhere"]')), "bodies[1].attach",
     "no point named 'nowhere'"),
    ("body-no-attach", append(BODY.format(attach="[]")), "bodies[1].attach", "non-empty"),
    ("body-attach-not-names", append(BODY.format(attach="[1, 2]")), "bodies[1].attach",
     "point names"),
    ("body-named-like-a-point", chain(append(BODY.format(attach='["tip"]')),
                                      sub('name = "hub"', 'name = "root"')),
     "bodies[1].name", "already names a point"),
    ("body-duplicate-name", append(BODY.format(attach='["tip"]') + BODY.format(attach='["tip"]')
                                   .replace('"tip"', '"root"')),
     "bodies[2].name", "already exists"),
    ("body-point-on-two-bodies", append(BODY.format(attach='["tip"]') + BODY.format(
        attach='["tip"]').replace('"hub"', '"hub2"')), "bodies[2].attach", "bodies[1]"),
    ("body-point-twice", append(BODY.format(attach='["tip", "tip"]')), "bodies[1].attach",
     "this body"),
    ("body-hinge-at-attachment",
     chain(two_beams(), append('\n[[joints]]\ntype = "hinge"\nat = "tip"\n'
                               + BODY.format(attach='["tip"]'))),
     "bodies[1].attach", "hinge"),
    ("body-zero-mass", append(BODY.format(attach='["tip"]').replace("mass = 5.0", "mass = 0.0")),
     "bodies[1].mass", "positive"),
    ("body-without-inertia", append(BODY.format(attach='["tip"]').replace(
        "inertia = [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]\n", "")), "bodies[1].inertia",
     "missing"),
    ("body-inertia-indefinite", append(BODY.format(attach='["tip"]').replace(
        "[0, 1.0, 0]", "[0, -1.0, 0]")), "bodies[1].inertia", "positive"),
    ("body-load-names-a-beam", chain(append(BODY.format(attach='["tip"]')),
                                     sub('at = "tip"\nforce', 'at = "hub"\nbeam = "arm"\nforce')),
     "loads[1].beam", "is a body"),
    ("body-sensor-names-a-beam", append(BODY.format(attach='["tip"]') + '\n[[sensors]]\n'
                                        'name = "a"\nat = "hub"\nbeam = "arm"\n'
                                        'quantity = "rotation"\n'),
     "sensors[1].beam", "is a body"),
    ("load-at-unknown-point-or-body", sub('at = "tip"\nforce', 'at = "nowhere"\nforce'),
     "loads[1].at", "no point or body named 'nowhere'"),
    # ---- drivers
    ("driver-unknown-point", append(DRIVER.replace('"tip"', '"nowhere"')), "drivers[1].at",
     "no point or body named 'nowhere'"),
    ("driver-at-attached-point", append(BODY.format(attach='["tip"]') + DRIVER),
     "drivers[1].at", "attached to body 'hub'"),
    ("driver-at-clamped-body", append(BODY.format(attach='["root"]')
                                      + DRIVER.replace('"tip"', '"hub"')),
     "drivers[1].at", "held by the clamp"),
    ("driver-axis-without-angle", append(DRIVER.replace('angle = "ramp"\n', '')),
     "drivers[1].angle", "together"),
    ("driver-angle-without-axis", append(DRIVER.replace('axis = [0.0, 0.0, 1.0]\n', '')),
     "drivers[1].axis", "together"),
    ("driver-displacement-without-history",
     append('\n[[drivers]]\nat = "tip"\ndisplacement = [1.0, 0, 0]\n'),
     "drivers[1].displacement_history", "together"),
    ("driver-no-motion", append('\n[[drivers]]\nat = "tip"\n'), "drivers[1]",
     "prescribes no motion"),
    ("driver-zero-axis", append(DRIVER.replace("[0.0, 0.0, 1.0]", "[0.0, 0.0, 0.0]")),
     "drivers[1].axis", "non-zero"),
    ("driver-unknown-history", append(DRIVER.replace('angle = "ramp"', 'angle = "spin"')),
     "drivers[1].angle", "no history named 'spin'"),
    ("driver-at-clamp", append(DRIVER.replace('"tip"', '"root"')), "drivers[1].at",
     "clamp joint"),
    ("driver-twice", append(DRIVER + DRIVER), "drivers[2].at", "already driven"),
    ("driver-duplicate-name",
     chain(two_beams(), append(DRIVER + 'name = "m"\n' + DRIVER.replace('"tip"', '"far"')
                               + 'name = "m"\n')), "drivers[2].name", "already exists"),
    ("drivers-not-at-rest", chain(two_beams(), append(DRIVER + DRIVER.replace('"tip"',
                                                                            '"far"'))),
     "drivers[1].angle", "at rest"),
    ("driver-unknown-key", append(DRIVER + "speed = 1.0\n"), "drivers[1].speed",
     "unknown key"),
    ("driver-floating-frame", chain(sub('type = "static"\nsteps = 2',
                                        'type = "dynamic"\nt_end = 1.0\ndt = 0.1\n'
                                        'frame = "floating"'), append(DRIVER)),
     "analysis.frame", "inertial frame"),
    ("driver-in-orbit", chain(sub('type = "static"\nsteps = 2',
                                  'type = "dynamic"\nt_end = 1.0\ndt = 0.1'),
                              sub('[[joints]]\ntype = "clamp"\nat = "root"\n', ''),
                              append(DRIVER + "\n[orbit]\nmu = 1.0\nposition = [1.0, 0, 0]\n"
                                     "velocity = [0, 1.0, 0]\n")), "orbit", "grounded"),
    ("driver-with-initial-motion", chain(sub('type = "static"\nsteps = 2',
                                             'type = "dynamic"\nt_end = 1.0\ndt = 0.1'),
                                         append(DRIVER + "\n[initial]\nangular_velocity = "
                                                "[0, 0, 1.0]\n")),
     "initial.angular_velocity", "driver's"),
    ("formula-with-table", sub("t = [0.0, 1.0]", "t = [0.0, 1.0]\nexpression = \"t\""),
     "histories.ramp.t", "cannot be given with expression"),
    ("formula-with-interpolation", formula("'t'\ninterpolation = \"cubic\""),
     "histories.ramp.interpolation", "cannot be given with expression"),
    ("formula-not-a-string", formula("1.0"), "histories.ramp.expression", ""),
    ("formula-syntax", formula("'(t + 1'"), "histories.ramp.expression", "not a formula"),
    ("formula-unknown-name", formula("'x * t'"), "histories.ramp.expression", "the name 'x'"),
    ("formula-code", formula("\"__import__('os').system('true')\""),
     "histories.ramp.expression", "not allowed"),
    ("formula-attribute", formula("'t.real'"), "histories.ramp.expression", "not allowed"),
    ("formula-modulo", formula("'t % 2'"), "histories.ramp.expression", "not allowed"),
    ("formula-two-arguments", formula("'sin(t, 2)'"), "histories.ramp.expression",
     "not allowed"),
    ("formula-bare-comparison", formula("'t < 2'"), "histories.ramp.expression",
     "not allowed"),
    ("formula-constant-overflow", formula("'9**9**9**9 * t'"), "histories.ramp.expression",
     "finite"),
    ("formula-division-by-zero", formula("'t / 0'"), "histories.ramp.expression", "finite"),
    ("formula-not-finite", formula("'log(0.5 - t)'"), "histories.ramp.expression",
     "no finite value"),
    ("formula-too-long", formula("'" + "+".join(["t"] * 6000) + "'"),
     "histories.ramp.expression", "longer"),
    ("formula-nested-too-deeply", formula("'" + "(" * 4000 + "t" + ")" * 4000 + "'"),
     "histories.ramp.expression", "nested"),
    ("history-unknown-interpolation", sub("value = [0.0, 1.0]",
                                          'value = [0.0, 1.0]\ninterpolation = "spline"'),
     "histories.ramp.interpolation", "spline"),
    # ---- springs
    ("spring-unknown-point",
     append('\n[[springs]]\nbetween = ["root", "nowhere"]\nstiffness = 1.0\n'),
     "springs[1].between", "no point or body named 'nowhere'"),
    ("spring-body-at-a-point", chain(append(BODY.format(attach='["tip"]')),
                                     sub("center = [11.0, 0.0, 0.0]", "center = [0.0, 0.0, 0.0]"),
                                     append('\n[[springs]]\nbetween = ["root", "hub"]\n'
                                            'stiffness = 1.0\n')),
     "springs[1].between", "'root' and 'hub' coincide"),
    ("spring-body-to-itself", chain(append(BODY.format(attach='["tip"]')),
                                    append('\n[[springs]]\nbetween = ["hub", "hub"]\n'
                                           'stiffness = 1.0\n')),
     "springs[1].between", "itself"),
    ("spring-same-point", append('\n[[springs]]\nbetween = ["tip", "tip"]\nstiffness = 1.0\n'),
     "springs[1].between", "itself"),
    ("spring-one-point", append('\n[[springs]]\nbetween = ["tip"]\nstiffness = 1.0\n'),
     "springs[1].between", "2 point names"),
    ("spring-points-not-names", append('\n[[springs]]\nbetween = [1, 2]\nstiffness = 1.0\n'),
     "springs[1].between", "2 point names"),
    ("spring-negative-stiffness",
     append('\n[[springs]]\nbetween = ["root", "tip"]\nstiffness = -1.0\n'),
     "springs[1].stiffness", "non-negative"),
    ("spring-negative-damping",
     append('\n[[springs]]\nbetween = ["root", "tip"]\nstiffness = 1.0\ndamping = -0.1\n'),
     "springs[1].damping", "non-negative"),
    ("spring-negative-rest-length",
     append('\n[[springs]]\nbetween = ["root", "tip"]\nstiffness = 1.0\nrest_length = -1.0\n'),
     "springs[1].rest_length", "non-negative"),
    ("spring-without-stiffness", append('\n[[springs]]\nbetween = ["root", "tip"]\n'),
     "springs[1].stiffness", "missing"),
    ("spring-unknown-key",
     append('\n[[springs]]\nbetween = ["root", "tip"]\nstiffness = 1.0\nlength = 2.0\n'),
     "springs[1].length", "unknown key"),
    ("spring-duplicate-name",
     append('\n[[springs]]\nbetween = ["root", "tip"]\nstiffness = 1.0\nname = "s"\n'
            '\n[[springs]]\nbetween = ["tip", "root"]\nstiffness = 2.0\nname = "s"\n'),
     "springs[2].name", "already exists"),
    ("spring-coincident-points",
     chain(two_beams('far = [20.0, 0.0, 0.0]', 'far = [0.0, 0.0, 0.0]'),
           append('\n[[springs]]\nbetween = ["root", "far"]\nstiffness = 1.0\n')),
     "points.far", "coincides"),
    ("springs-not-an-array", lambda t: "springs = 3\n" + t, "springs", "array of tables"),
    # ---- reaction wheels (in a modal analysis, which takes them)
    ("wheel-unknown-point", chain(MODAL, append(wheel('at = "nowhere"'))), "wheels[1].at",
     "no point or body named 'nowhere'"),
    ("wheel-beam-at-a-body", chain(MODAL, append(BODY.format(attach='["tip"]')
                                                 + wheel('at = "hub"', 'beam = "arm"'))),
     "wheels[1].beam", "is a body"),
    ("wheel-zero-axis", chain(MODAL, append(wheel('at = "tip"', "axis = [0.0, 0.0, 0.0]"))),
     "wheels[1].axis", "non-zero"),
    ("wheel-zero-inertia", chain(MODAL, append(wheel('at = "tip"', "inertia = 0.0"))),
     "wheels[1].inertia", "positive"),
    ("wheel-negative-inertia", chain(MODAL, append(wheel('at = "tip"', "inertia = -0.05"))),
     "wheels[1].inertia", "positive"),
    ("wheel-without-inertia", chain(MODAL, append('\n[[wheels]]\nat = "tip"\naxis = [0, 0, 1]\n')),
     "wheels[1].inertia", "missing"),
    ("wheel-torque-and-input",
     chain(MODAL, append(wheel('at = "tip"', 'torque = "ramp"', 'input = "cmd"'))),
     "wheels[1].input", "torque"),
    ("wheel-unknown-torque", chain(MODAL, append(wheel('at = "tip"', 'torque = "spin"'))),
     "wheels[1].torque", "no history named 'spin'"),
    ("wheel-beam-elsewhere",
     chain(two_beams(), MODAL, append(wheel('at = "root"', 'beam = "arm2"'))),
     "wheels[1].beam", "does not end at point 'root'"),
    ("wheel-duplicate-name",
     chain(MODAL, append(wheel('at = "tip"', 'name = "w"') + wheel('at = "root"', 'name = "w"'))),
     "wheels[2].name", "already exists"),
    ("wheel-input-of-a-load",
     chain(MODAL, sub('history = "ramp"', 'input = "cmd"'),
           append(wheel('at = "tip"', 'input = "cmd"'))), "wheels[1].input", "another"),
    ("wheel-unknown-key", chain(MODAL, append(wheel('at = "tip"', "rpm = 3000.0"))),
     "wheels[1].rpm", "unknown key"),
    ("wheel-in-static", append(wheel('at = "tip"')), "wheels[1]", "dynamic"),
    ("wheel-in-spinning-frame",
     chain(sub('type = "static"\nsteps = 2', 'type = "modal"\nspin = [0.0, 0.0, 1.0]'),
           append(wheel('at = "tip"'))), "wheels[1]", "spinning frame"),
    ("wheels-not-an-array", lambda t: "wheels = 3\n" + t, "wheels", "array of tables"),
    # ---- the file itself
    ("toml-syntax-error", SYNTAX_ERROR, f"line {SYNTAX_LINE}", "TOML"),
    ("toml-unterminated-string", sub('name = "cantilever"', 'name = "cantilever'), "line 2",
     "TOML"),
    ("toml-duplicate-key", sub("GJ = 100.0", "GJ = 100.0\nGJ = 50.0"), "line", "TOML"),
    ("toml-duplicate-table", append('\n[analysis]\ntype = "static"\n'), "line", "TOML"),
    ("toml-deeply-nested", sub("force = [0.0, 0.0, 1.0]", "force = " + "[" * 5000 + "]" * 5000),
     "", "TOML"),
    ("empty-file", lambda t: "", "model", "missing"),
    ("non-utf8-file", lambda t: t.encode().replace(b"straight", b"str\xffight"), "", "UTF-8"),
]


def _case_params():
    return [pytest.param(t, key, msg, id=cid) for cid, t, key, msg in CASES]


def write_case(tmp_path, transform):
    text = transform(BASE)
    path = tmp_path / "model.toml"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


def check_message(err, out, path, key, msg, model_file=True):
    """stderr is exactly one non-empty line ``error: FILE: KEY: message`` naming the file, the
    key (a TOML path; "line N" for syntax errors, "" for errors of the whole file) and what is
    wrong."""
    assert "Traceback" not in out and "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].strip(), f"expected one line on stderr, got {err!r}"
    line = lines[0]
    assert line.startswith("error: ") and str(path) in line, line
    if model_file:
        head = f"error: {path}: "
        assert line.startswith(head), line
        if key and not key.startswith("line"):
            assert line.startswith(head + key), f"KEY is not {key!r}: {line}"
    assert key in line, f"the message does not name {key!r}: {line}"
    assert msg.lower() in line.lower(), f"the message does not say {msg!r}: {line}"
    return line


def run_main(argv, capsys):
    """flexsat.cli.main in-process: (exit code, stdout, stderr); no warnings allowed (they
    would be extra lines on stderr)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rc = main(argv)
    out, err = capsys.readouterr()
    assert not caught, f"warnings: {[str(w.message) for w in caught]}"
    return rc, out, err


def test_base_model_is_valid(tmp_path, capsys):
    path = write_case(tmp_path, lambda t: t)
    rc, out, err = run_main(["check", str(path)], capsys)
    assert rc == 0, err
    assert err == "" and "cantilever" in out
    for cid, t, _, _ in CASES:  # every case really changes the model
        assert t(BASE) != BASE, cid


def test_case_ids_unique():
    ids = [c[0] for c in CASES]
    assert len(ids) == len(set(ids)) and len(CASES) >= 50


@pytest.mark.parametrize("transform, key, msg", _case_params())
def test_check_refuses(tmp_path, capsys, transform, key, msg):
    path = write_case(tmp_path, transform)
    rc, out, err = run_main(["check", str(path)], capsys)
    check_message(err, out, path, key, msg)
    assert rc == 2
    assert out == ""


RUN_CASES = ["zero-length-beam-from-equals-to", "t1-parallel-to-axis",
             "moment-at-hinge-without-beam", "unknown-analysis-key", "missing-history",
             "static-without-supports", "toml-syntax-error"]


@pytest.mark.parametrize("cid", RUN_CASES)
def test_run_refuses_without_output(tmp_path, capsys, cid):
    _, transform, key, msg = next(c for c in CASES if c[0] == cid)
    path = write_case(tmp_path, transform)
    results = tmp_path / "out.h5"
    rc, out, err = run_main(["run", str(path), "-o", str(results), "--quiet"], capsys)
    check_message(err, out, path, key, msg)
    assert rc == 2
    assert not results.exists(), "bad input must be reported before any output"


L = "1e50"  # the largest magnitude accepted
EXTREME = {
    "points": sub("root = [0.0, 0.0, 0.0]", f"root = [-{L}, -{L}, -{L}]",
                  "tip = [10.0, 0.0, 0.0]", f"tip = [{L}, {L}, {L}]"),
    "t1": sub("elements = 4", f"elements = 4\nt1 = [{L}, {L}, {L}]"),
    "arc": sub("root = [0.0, 0.0, 0.0]", f"root = [-{L}, -{L}, -{L}]",
               "tip = [10.0, 0.0, 0.0]", f"tip = [{L}, {L}, {L}]",
               "elements = 4", f"elements = 4\narc_center = [{L}, -{L}, 0]\nt1 = [{L}, 0, {L}]"),
    "history": sub("t = [0.0, 1.0]", f"t = [-{L}, {L}]", "value = [0.0, 1.0]",
                   f"value = [-{L}, {L}]"),
    "inertia": append(f'\n[[masses]]\nat = "tip"\nmass = {L}\n'
                      f"inertia = [[{L}, -{L}, 0], [-{L}, {L}, 0], [0, 0, {L}]]\n"),
    "tiny": sub("tip = [10.0, 0.0, 0.0]", "tip = [10.0, 1e-300, 0.0]",
                "elements = 4", "elements = 4\nt1 = [1e-300, 1e-300, 1e-300]"),
}


@pytest.mark.parametrize("name", EXTREME)
def test_extreme_valid_values_check_cleanly(tmp_path, capsys, name):
    """Values at the accepted limits: no overflow warnings (extra lines on stderr)."""
    path = write_case(tmp_path, EXTREME[name])
    rc, out, err = run_main(["check", str(path)], capsys)
    assert (rc, err) == (0, "")


def test_missing_file(tmp_path, capsys):
    path = tmp_path / "nope.toml"
    rc, out, err = run_main(["check", str(path)], capsys)
    check_message(err, out, path, "", "cannot read")
    assert rc == 2


def test_directory_instead_of_file(tmp_path, capsys):
    rc, out, err = run_main(["check", str(tmp_path)], capsys)
    check_message(err, out, tmp_path, "", "cannot read")
    assert rc == 2


def test_unwritable_output(tmp_path, capsys):
    path = write_case(tmp_path, lambda t: t)
    results = tmp_path / "no" / "such" / "dir" / "out.h5"
    rc, out, err = run_main(["run", str(path), "-o", str(results), "--quiet"], capsys)
    check_message(err, out, results, "-o", "cannot write", model_file=False)
    assert rc == 2


# --------------------------------------------------------------------------- end to end
SUBPROCESS_CASES = [("check", "toml-syntax-error"), ("check", "unknown-beam-key"),
                    ("check", "non-utf8-file"), ("check", "t1-parallel-to-axis"),
                    ("run", "moment-at-hinge-without-beam"), ("run", "integer-too-big-for-float"),
                    ("check", "toml-deeply-nested"), ("check", None)]


def test_subprocess_end_to_end(tmp_path):
    """`python -m flexsat` in real processes (started together, to keep this fast)."""
    procs = []
    for k, (command, cid) in enumerate(SUBPROCESS_CASES):
        folder = tmp_path / f"case{k}"
        folder.mkdir()
        if cid is None:  # a file that does not exist
            path, key, msg = folder / "missing.toml", "", "cannot read"
        else:
            _, transform, key, msg = next(c for c in CASES if c[0] == cid)
            path = write_case(folder, transform)
        argv = [sys.executable, "-m", "flexsat", command, str(path)]
        if command == "run":
            argv += ["-o", str(folder / "out.h5")]
        procs.append((cid, path, key, msg, folder, subprocess.Popen(
            argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)))
    for cid, path, key, msg, folder, proc in procs:
        out, err = proc.communicate(timeout=120)
        check_message(err, out, path, key, msg)
        assert proc.returncode == 2, (cid, proc.returncode, err)
        assert not (folder / "out.h5").exists()


# --------------------------------------------------------------------------- fuzzing
def _schema_keys():
    keys = set(TOP_LEVEL)
    for table, spec in SCHEMA.items():
        keys.update(table.replace("[]", "").replace(".*", "").split("."))
        keys.update(k for k in spec if k != "*")
    return sorted(keys)


KEYS = _schema_keys() + ["steel", "ramp", "root", "tip", "x", "", "a b", "é", "1", "given",
                        "a/b", ".", "a\nb", "\u2028", "\x00"]
NAMES = ["steel", "ramp", "root", "tip", "arm", "static", "dynamic", "clamp", "hinge", "pin",
         "rigid", "fixed", "follower", "floating", "inertial", "", "x"]

scalars = st.one_of(
    st.booleans(),
    st.integers(min_value=-10, max_value=10),
    st.integers(),
    st.just(int(BIG)),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(NAMES),
    st.text(max_size=8),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.lists(st.floats(-1e3, 1e3), min_size=0, max_size=4),
                            st.dictionaries(st.sampled_from(KEYS), inner, max_size=4)),
    max_leaves=20,
)
documents = st.dictionaries(
    st.sampled_from(KEYS),
    st.one_of(st.dictionaries(st.sampled_from(KEYS), values, max_size=6),
              st.lists(st.dictionaries(st.sampled_from(KEYS), values, max_size=6), max_size=3),
              values),
    max_size=8,
)


def toml_key(k):
    if re.fullmatch(r"[A-Za-z0-9_-]+", k):
        return k
    return toml_string(k)


def toml_string(s):
    out = ['"']
    for ch in s:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ord(ch) < 0x20 or ord(ch) == 0x7F or 0xD800 <= ord(ch) <= 0xDFFF:
            out.append(f"\\u{ord(ch):04X}" if ord(ch) <= 0xFFFF else f"\\U{ord(ch):08X}")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def toml_value(v):
    """A tiny TOML serializer: tables become inline tables."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return toml_string(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{toml_key(k)} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def to_toml(doc):
    """Top-level dicts as [tables], lists of dicts as [[arrays of tables]], the rest inline."""
    head, body = [], []
    for k, v in doc.items():
        if isinstance(v, dict):
            body.append(f"\n[{toml_key(k)}]")
            body += [f"{toml_key(kk)} = {toml_value(vv)}" for kk, vv in v.items()]
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for item in v:
                body.append(f"\n[[{toml_key(k)}]]")
                body += [f"{toml_key(kk)} = {toml_value(vv)}" for kk, vv in item.items()]
        else:
            head.append(f"{toml_key(k)} = {toml_value(v)}")
    return "\n".join(head + body) + "\n"


def assert_model_or_model_error(text):
    """A model or a one-line ModelError; no other exception and no warning (a warning would
    be a second line on stderr)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            model = flexsat.loads_model(text)
        except flexsat.ModelError as exc:
            model = None
            assert str(exc).strip() and "\n" not in str(exc)
    assert not caught, [str(w.message) for w in caught]
    assert model is None or isinstance(model, flexsat.Model)
    return model


def test_serializer_roundtrip():
    import tomllib
    doc = {"a": {"b": [1, 2.5, "x\n\"", True], "c": {"d": float("inf")}},
           "e": [{"f": 1}, {"f": 2}], "g b": "é"}
    assert tomllib.loads(to_toml(doc)) == doc
    assert tomllib.loads(BASE) == tomllib.loads(to_toml(tomllib.loads(BASE)))


@settings(max_examples=300, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(documents)
def test_fuzz_random_documents(doc):
    assert_model_or_model_error(to_toml(doc))


BASE_LINES = BASE.splitlines(keepends=True)
VALUE_LINES = [i for i, line in enumerate(BASE_LINES) if " = " in line]


@settings(max_examples=300, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.one_of(
    st.tuples(st.just("delete"), st.integers(0, len(BASE_LINES) - 1)),
    st.tuples(st.just("replace"), st.sampled_from(VALUE_LINES), values),
    st.tuples(st.just("duplicate"), st.integers(0, len(BASE_LINES) - 1)),
), min_size=1, max_size=4))
def test_fuzz_mutated_base(mutations):
    lines = list(BASE_LINES)
    for m in mutations:
        i = m[1] % len(lines)
        if m[0] == "delete":
            del lines[i]
        elif m[0] == "duplicate":
            lines.insert(i, lines[i])
        elif " = " in lines[i]:
            key = lines[i].split(" = ", 1)[0]
            lines[i] = f"{key} = {toml_value(m[2])}\n"
    model = assert_model_or_model_error("".join(lines))
    if model is not None and sum(b.elements for b in model.beams) <= 1000:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            build_mesh(model)  # a checked model always meshes (as `flexsat check` does)
        assert not caught, [str(w.message) for w in caught]


@settings(max_examples=300, deadline=None, database=None)
@given(st.text(alphabet=st.sampled_from(list("[]{}=\",.#'\n 0123456789aeflnstru_-+:")),
               max_size=60), st.integers(0, len(BASE)))
def test_fuzz_inserted_junk(junk, where):
    """Raw junk spliced into the text: syntax errors must stay ModelErrors."""
    assert_model_or_model_error(BASE[:where] + junk + BASE[where:])
