"""The model file's keys: ``SCHEMA`` declares every key the reader accepts, with its type,
default and meaning (the reader, the checks and the generated reference all use it), and the
limits that keep a hostile file from exhausting memory."""

from dataclasses import dataclass

MAX_FILE_BYTES = 16 * 2**20  # a model file's size: a hostile path must not exhaust memory
MAX_ELEMENTS = 1_000_000  # a hostile file must not exhaust memory
MAX_LIST = 100_000
MAX_STEPS = 10_000_000  # load or time steps of one analysis
MAX_ITERATIONS = 1000
MAX_MAGNITUDE = 1.0e50  # nor overflow the arithmetic (norms of cross products) of the checks
"""The largest magnitude of a number in a model file: larger ones are refused."""


@dataclass(frozen=True)
class Key:
    """One accepted key: its type, whether it is required, its default and what it means."""

    type: str  # str, float, int, vec3, mat3, floats, choice, factor (a number or 2), table,
    # names2 (a list of 2 names), names (a non-empty list of names)
    doc: str
    required: bool = False  # within its form, if it has one
    default: object = None
    choices: tuple = ()
    positive: bool = False  # > 0
    nonnegative: bool = False  # >= 0
    form: str = ""  # the alternative the key belongs to: a section's "stiffness" or "material"
    # form, a shape's type; keys of two forms do not mix. "": a key of every form
    callable: bool = False  # a model built in Python may give a Python callable instead


_STIFF = "must be positive"
_S, _M = "stiffness", "material"  # the two forms of a section
SCHEMA = {
    "model": {
        "name": Key("str", "Name of the model (free text).", required=True),
        "description": Key("str", "One-line description.", default=""),
    },
    # a section by its stiffnesses (form "stiffness") or by material and shape ("material")
    "sections.*": {
        "EA": Key("float", "Axial stiffness.", required=True, positive=True, form=_S),
        "GA1": Key("float", "Shear stiffness along t1 (shear correction included).",
                   required=True, positive=True, form=_S),
        "GA2": Key("float", "Shear stiffness along t2.", required=True, positive=True, form=_S),
        "EI1": Key("float", "Bending stiffness about t1.", required=True, positive=True,
                   form=_S),
        "EI2": Key("float", "Bending stiffness about t2.", required=True, positive=True,
                   form=_S),
        "GJ": Key("float", "Torsional stiffness.", required=True, positive=True, form=_S),
        "rhoA": Key("float", "Mass per unit length.", required=True, positive=True, form=_S),
        "rhoJ1": Key("float", "Mass moment of inertia per unit length about t1.",
                     default=0.0, nonnegative=True, form=_S),
        "rhoJ2": Key("float", "Mass moment of inertia per unit length about t2.",
                     default=0.0, nonnegative=True, form=_S),
        "rhoJ3": Key("float", "Mass moment of inertia per unit length about t3 "
                     "(default rhoJ1 + rhoJ2).", nonnegative=True, form=_S),
        "E": Key("float", "Young's modulus: EA = E A, EI1 = E I1, EI2 = E I2.", required=True,
                 positive=True, form=_M),
        "G": Key("float", "Shear modulus: GA_i = k_i G A, GJ = G J (give G or nu).",
                 positive=True, form=_M),
        "nu": Key("float", "Poisson's ratio, -1 < nu <= 0.5: G = E/(2(1 + nu)) (give G or nu).",
                  form=_M),
        "rho": Key("float", "Density: rhoA = rho A, rhoJ1 = rho I1, rhoJ2 = rho I2, rhoJ3 = "
                   "rho (I1 + I2).", required=True, positive=True, form=_M),
        "shape": Key("table", "The shape, an inline table: {type = \"rectangle\", width = b, "
                     "height = h}, {type = \"circle\", diameter = d} or {type = \"tube\", "
                     "outer_diameter = D, inner_diameter = d} (give shape, or A, I1, I2 and J).",
                     form=_M),
        "A": Key("float", "Area (a section without a shape).", positive=True, form=_M),
        "I1": Key("float", "Second moment of area about t1 (a section without a shape).",
                  positive=True, form=_M),
        "I2": Key("float", "Second moment of area about t2 (a section without a shape).",
                  positive=True, form=_M),
        "J": Key("float", "Torsion constant, GJ = G J (a section without a shape; with a shape "
                 "it replaces the shape's value).", positive=True, form=_M),
        "damping": Key("float", "Stiffness-proportional material damping c (time): the "
                       "resultants gain c C (strain rate); a mode of frequency omega is damped "
                       "with ratio c omega / 2; rigid motion is never damped. Dynamic analyses.",
                       default=0.0, nonnegative=True),
        "shear_factor": Key("factor", "Shear factor k, GA_i = k_i G A: one number for both "
                            "directions or [k1, k2], each in (0, 1] (default with a shape: "
                            "Cowper's (1966) factor at the material's Poisson's ratio).",
                            form=_M),
    },
    "sections.*.shape": {
        "type": Key("choice", "Shape type.", required=True,
                    choices=("rectangle", "circle", "tube")),
        "width": Key("float", "Rectangle: side along t1 (I2 = height width^3/12).",
                     required=True, positive=True, form="rectangle"),
        "height": Key("float", "Rectangle: side along t2 (I1 = width height^3/12).",
                      required=True, positive=True, form="rectangle"),
        "diameter": Key("float", "Circle: diameter.", required=True, positive=True,
                        form="circle"),
        "outer_diameter": Key("float", "Tube: outer diameter.", required=True, positive=True,
                              form="tube"),
        "inner_diameter": Key("float", "Tube: inner diameter, smaller than the outer one "
                              "(0: a solid circle).", required=True, nonnegative=True,
                              form="tube"),
    },
    "points": {"*": Key("vec3", "Named point of the reference configuration.")},
    "beams[]": {
        "name": Key("str", "Unique beam name.", required=True),
        "from": Key("str", "Start point.", required=True),
        "to": Key("str", "End point.", required=True),
        "section": Key("str", "Section name.", required=True),
        "elements": Key("int", "Number of 2-node elements.", required=True, positive=True),
        "t1": Key("vec3", "Direction of section axis t1 in the reference state (projected "
                  "normal to the axis; default: global e3, or e1 for a beam along e3)."),
        "arc_center": Key("vec3", "Centre of the circular arc from `from` to `to` (shorter "
                          "arc); the beam is then initially curved."),
    },
    "joints[]": {
        "type": Key("choice", "Joint type: rigid (all 6 DOFs shared), hinge (shared "
                    "translation, each beam end its own rotation), clamp (fixed in space, no "
                    "rotation), pin (fixed position; a hinge to the ground: each beam end "
                    "rotates freely), revolute (two beam ends, shared translation, relative "
                    "rotation about `axis` only).", default="rigid",
                    choices=("rigid", "hinge", "clamp", "pin", "revolute")),
        "at": Key("str", "Point of the joint.", required=True),
        "axis": Key("vec3", "Revolute joint: the axis of the relative rotation, in the "
                    "reference configuration."),
    },
    "masses[]": {
        "at": Key("str", "Point carrying the mass, or a body (the mass and inertia are added to "
                  "the body's, at its centre).", required=True),
        "mass": Key("float", "Concentrated mass.", default=0.0, nonnegative=True),
        "inertia": Key("mat3", "Rotary inertia about the point (a body's centre), reference "
                       "frame."),
    },
    "bodies[]": {
        "name": Key("str", "Unique body name (/bodies/NAME in the results; a load or sensor "
                    "`at` the name acts at or reads the body's centre).", required=True),
        "center": Key("vec3", "Centre of mass in the reference configuration.", required=True),
        "mass": Key("float", "Mass of the rigid body.", required=True, positive=True),
        "inertia": Key("mat3", "Inertia tensor about the centre, global axes (reference "
                       "configuration).", required=True),
        "attach": Key("names", "Points rigidly attached to the body (beam ends there move with "
                      "it; they need not coincide with the centre, nor be beam ends: a point "
                      "that no beam end occupies is a point of the body, for a spring, mass, "
                      "load, sensor or wheel).", required=True),
    },
    "loads[]": {
        "at": Key("str", "Point of a point load, or a body (the load acts at its centre)."),
        "beam": Key("str", "Beam of a distributed load, or the beam end that takes a point "
                    "load (a moment at a hinge; the triad of a follower load)."),
        "force": Key("vec3", "Point force."),
        "moment": Key("vec3", "Point moment."),
        "distributed_force": Key("vec3", "Force per unit reference length along the beam."),
        "distributed_moment": Key("vec3", "Moment per unit reference length along the beam."),
        "frame": Key("choice", "Components: inertial (fixed) or along the current section "
                     "axes t1, t2, t3 (follower).", default="fixed",
                     choices=("fixed", "follower")),
        "history": Key("str", "Name of the load's history (default: 1 for all t; in a static "
                       "analysis the ramp equal to the load factor). In a model built in "
                       "Python, also a control law f(t, sensors) -> amplitude: evaluated at "
                       "the start of each step and held over it.", callable=True),
        "input": Key("str", "Name of a program input that sets the load's amplitude instead of "
                     "a history: Simulation.set_input(NAME, value) from Python (0 until set, "
                     "held over each step); an input of `flexsat linearize` (B). With a "
                     "control law as history: the name of its /inputs dataset."),
    },
    "sensors[]": {
        "name": Key("str", "Unique sensor name (/sensors/NAME in the results; an output of "
                    "`flexsat linearize`).", required=True),
        "at": Key("str", "Point measured, or a body (its centre and rotation).",
                  required=True),
        "quantity": Key("choice", "What is measured: position, relative_position (to the "
                        "floating frame), velocity, rotation (the section triad's quaternion "
                        "x, y, z, w; linearized: the rotation vector), angular_velocity "
                        "(spatial).", required=True,
                        choices=("position", "relative_position", "velocity", "rotation",
                                 "angular_velocity")),
        "beam": Key("str", "Rotation and angular velocity at a hinge or pin: the beam whose end "
                    "is measured (default: the first beam ending at the point)."),
    },
    "springs[]": {
        "between": Key("names2", "The two points A, B joined by the spring-damper, [\"A\", "
                       "\"B\"]: its tension T = stiffness (l - rest_length) + damping dl/dt acts "
                       "along the line from A to B, l = |x_B - x_A| (positive: pulling them "
                       "together). Either may name a body: the spring acts at its centre.",
                       required=True),
        "stiffness": Key("float", "Spring constant k (force per length).", required=True,
                         nonnegative=True),
        "damping": Key("float", "Dashpot constant c (force per speed of elongation); dynamic "
                       "analyses (a modal analysis and `flexsat linearize` take it in D).",
                       default=0.0, nonnegative=True),
        "rest_length": Key("float", "Unstretched length l0 (default: the reference distance "
                           "of the two points or centres).", nonnegative=True),
        "name": Key("str", "Name in the results, /springs/NAME (default spring1, spring2, ... "
                    "in file order)."),
    },
    "wheels[]": {
        "at": Key("str", "Point whose rotation carries the wheel (its axis turns with it).",
                  required=True),
        "beam": Key("str", "At a hinge or pin: the beam whose end carries the wheel (default: "
                    "the first beam ending at the point)."),
        "axis": Key("vec3", "Spin axis in the reference configuration (any length but zero).",
                    required=True),
        "inertia": Key("float", "Moment of inertia I_w of the rotor about its spin axis; the "
                       "carrier's inertia (masses, sections) holds the rotor's mass and "
                       "transverse inertia but not I_w.", required=True, positive=True),
        "speed": Key("float", "Initial spin rate of the rotor relative to the carrier (rad/s).",
                     default=0.0),
        "torque": Key("str", "Name of the history of the motor torque on the rotor about the "
                      "axis (the carrier takes its reaction; default: no torque). In a model "
                      "built in Python, also a control law f(t, sensors) -> torque: evaluated "
                      "at the start of each step and held over it.", callable=True),
        "input": Key("str", "Name of a program input that sets the motor torque instead of a "
                     "history: Simulation.set_input(NAME, value) (0 until set, held over each "
                     "step); not an input of `flexsat linearize`. With a control law as torque: "
                     "the name of its /inputs dataset."),
        "name": Key("str", "Name in the results, /wheels/NAME (default wheel1, wheel2, ... in "
                    "file order)."),
    },
    # a history by a table (form "table") or by a formula of t (form "expression")
    "histories.*": {
        "t": Key("floats", "Increasing times (load factors in a static analysis).",
                 required=True, form="table"),
        "value": Key("floats", "Values at those times.", required=True, form="table"),
        "interpolation": Key("choice", "Between the times: 'linear' (piecewise linear) or "
                             "'cubic' (the not-a-knot cubic spline: a smooth rate and "
                             "acceleration, exact for a cubic); value[0] before t[0], value[-1] "
                             "after t[-1] either way.", default="linear",
                             choices=("linear", "cubic"), form="table"),
        "expression": Key("str", "Instead of t and value: the history as a formula of the "
                          "time t (the load factor in a static analysis), in Python's "
                          "notation: numbers, t, pi, e, + - * / **, sin cos tan asin acos atan "
                          "sinh cosh tanh exp log sqrt, and 'a if condition else b' with "
                          "comparisons joined by and/or; e.g. '0.5*t**2 if t < 2 else "
                          "2*t - 2'. Its rates are exact (what drivers prescribe).",
                          required=True, form="expression"),
    },
    "drivers[]": {
        "at": Key("str", "The driven point: its position and every beam end's rotation there "
                  "follow the prescribed motion (all 6 DOFs held; the point is grounded).",
                  required=True),
        "axis": Key("vec3", "Inertial axis of the prescribed rotation angle(t) (with angle)."),
        "angle": Key("str", "History of the rotation angle (rad) about axis, from the "
                     "reference; without axis and angle the rotation stays the reference."),
        "displacement": Key("vec3", "Prescribed translation: the point is at X + displacement "
                            "h(t), h = displacement_history (with it)."),
        "displacement_history": Key("str", "History h(t) that scales displacement."),
        "name": Key("str", "Name in the results, /drivers/NAME (default driver1, driver2, ... "
                    "in file order)."),
    },
    "initial": {
        "velocity": Key("vec3", "Uniform initial velocity.", default=(0.0, 0.0, 0.0)),
        "angular_velocity": Key("vec3", "Initial angular velocity about the centre of mass.",
                                default=(0.0, 0.0, 0.0)),
        "rotation": Key("vec3", "Rotation vector (rad) that turns the whole reference "
                        "configuration rigidly about its centre of mass before the run "
                        "(dynamic analyses; loads fixed in space are not turned).",
                        default=(0.0, 0.0, 0.0)),
    },
    "orbit": {
        "mu": Key("float", "Gravitational parameter of the central body.", required=True,
                  positive=True),
        "position": Key("vec3", "Z(0), centre-of-mass position.", required=True),
        "velocity": Key("vec3", "dZ/dt(0).", required=True),
        "gravity": Key("choice", "Gravity model.", default="exact",
                       choices=("taylor2", "exact")),
        "far_field": Key("choice", "Far-field integrator.", default="rk4",
                         choices=("rk4", "kepler")),
        "reposition": Key("choice", "Repositioning of the floating frame.", default="auto",
                          choices=("auto", "never")),
        "J2": Key("float", "Zonal term J2 of the central body, pole along e3 (needs "
                  "body_radius; not with far_field = 'kepler')."),
        "body_radius": Key("float", "Equatorial radius of the central body (with J2).",
                           positive=True),
    },
    "gravity": {
        "acceleration": Key("vec3", "A uniform gravity field g (m/s^2) on all mass (sections "
                            "and concentrated masses), potential -m g.x; ramped with the load "
                            "factor in a static analysis; not with [orbit].", required=True),
    },
    "analysis": {
        "type": Key("choice", "Analysis type: 'static' (load steps), 'dynamic' (time steps) or "
                    "'modal' (the lowest modes about the reference or a static equilibrium).",
                    required=True, choices=("static", "dynamic", "modal")),
        "frame": Key("choice", "Reference frame (default inertial; floating with [orbit]).",
                     choices=("inertial", "floating")),
        "t_end": Key("float", "Final time (dynamic).", positive=True),
        "dt": Key("float", "Time step (dynamic).", positive=True),
        "integrator": Key("choice", "Time integrator: the seed's Newmark on SO(3) (theory §8.1), "
                          "its Lie-group generalized-alpha extension (second order, damps the "
                          "unresolved high frequencies), 'energy-momentum' (the midpoint "
                          "rule with Cayley increments: conserves the energy and both momenta "
                          "of an unloaded model at any step; with interpolation = "
                          "'director') or 'energy-decaying' (the default: the same with a "
                          "dissipative stress: momenta conserved, energy never grows, "
                          "unresolved frequencies damped to rho_inf).",
                          default="energy-decaying",
                          choices=("newmark", "generalized-alpha", "energy-momentum",
                                   "energy-decaying")),
        "beta": Key("float", "Newmark beta.", default=0.25, positive=True),
        "gamma": Key("float", "Newmark gamma.", default=0.5, positive=True),
        "rho_inf": Key("float", "Generalized-alpha and energy-decaying: spectral radius at "
                       "infinite frequency, "
                       "0 (most dissipative) to 1 (no dissipation: Newmark's trapezoidal "
                       "rule).", default=0.9, nonnegative=True),
        "initial_accelerations": Key("choice", "Initial accelerations.",
                                     default="consistent", choices=("consistent", "zero")),
        "tolerance": Key("float", "Newton tolerance relative to the first residual of a step.",
                         default=1.0e-8, positive=True),
        "max_iterations": Key("int", "Newton iterations per step at most.", default=25,
                              positive=True),
        "steps": Key("int", "Load steps (static; modal about = 'static').", default=10,
                     positive=True),
        "interpolation": Key("choice", "Rotation field of the elements: 'incremental' (the "
                             "seed's update: the stiffness point stores its rotation and "
                             "curvature, updated from interpolated increments; path dependent) "
                             "or 'objective' (strains from the current nodal rotations only, by "
                             "geodesic interpolation of their relative rotation: frame "
                             "indifferent and path independent; statics and dynamics) or "
                             "'director' (strains bilinear in the nodal directors, interpolated "
                             "linearly: frame indifferent and path independent, and the "
                             "interpolation of the energy-momentum schemes). Default: "
                             "'director' with integrator = 'energy-momentum' or "
                             "'energy-decaying' (they need it), 'objective' otherwise.",
                             choices=("incremental", "objective", "director")),
        "modes": Key("int", "Modal: how many of the lowest modes, zero (rigid-body) modes "
                     "included.", default=12, positive=True),
        "about": Key("choice", "Modal: the modes about the reference configuration, or about the "
                     "static equilibrium under the loads (solved first in `steps` load steps, "
                     "with `tolerance` and `max_iterations`), with its geometric and load "
                     "stiffness.", default="reference", choices=("reference", "static")),
        "spin": Key("vec3", "Static and modal: the constant angular velocity (rad/s) of the "
                    "frame the analysis is solved in, about an axis through the origin: the "
                    "steady state and the modes of a spinning structure, with centrifugal "
                    "stiffening and the Coriolis (gyroscopic) terms."),
        "output_every": Key("int", "Write every n-th step (the last is always written).",
                            default=1, positive=True),
    },
    "output": {
        "block_steps": Key("int", "Output steps held in memory at most, then written to the "
                           "results file together (compressed), with the solver checkpoint of "
                           "the last of them.", default=256, positive=True),
        "flush_seconds": Key("float", "Wall time after the last write at which the steps held "
                             "are written anyway (0: every step); a killed run loses at most "
                             "the steps of this long.", default=1.0, nonnegative=True),
    },
}
"""{table: {key: Key}} of every key that the reader accepts, in the order of docs/reference.md
(generated from it); a table of named tables (``sections.*``) has the key ``*``, an array of
tables (``[[beams]]``) the suffix ``[]``."""
TOP_LEVEL = {"model", "sections", "points", "beams", "joints", "masses", "bodies", "loads",
             "histories", "sensors", "springs", "drivers", "wheels", "initial", "orbit", "gravity",
             "analysis", "output"}
"""The top-level tables of a model file."""
