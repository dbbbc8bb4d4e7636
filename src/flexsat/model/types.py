"""The typed model: what a model file describes, as dataclasses (no dicts for the structure)."""

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.interpolate import CubicSpline

from .checks import check_model
from .expression import compile_expression

@dataclass
class Beam:
    name: str
    start: str
    end: str
    section: str
    elements: int
    t1: np.ndarray | None = None
    arc_center: np.ndarray | None = None


@dataclass
class Joint:
    at: str
    type: str = "rigid"
    axis: np.ndarray | None = None


@dataclass
class Mass:
    at: str
    mass: float = 0.0
    inertia: np.ndarray | None = None


@dataclass
class Body:
    """A rigid body (theory §13.5): mass and inertia about its centre, and the points attached
    to it rigidly."""

    name: str
    center: np.ndarray
    mass: float
    inertia: np.ndarray
    attach: list


@dataclass
class Load:
    at: str | None = None
    beam: str | None = None
    force: np.ndarray | None = None
    moment: np.ndarray | None = None
    distributed_force: np.ndarray | None = None
    distributed_moment: np.ndarray | None = None
    frame: str = "fixed"
    history: object = None  # a history's name; in Python also a control law f(t, sensors)
    input: str | None = None

    @property
    def distributed(self):
        return self.distributed_force is not None or self.distributed_moment is not None


@dataclass
class Sensor:
    """A measured quantity at a point: an output of the results and of a linearization."""

    name: str
    at: str
    quantity: str
    beam: str | None = None


@dataclass
class Spring:
    """A translational spring-damper between two points (theory §16.9)."""

    between: list  # [A, B], point names
    stiffness: float
    damping: float = 0.0
    rest_length: float | None = None  # None: the reference distance
    name: str | None = None  # None: spring1, spring2, ... (set by check_model)


@dataclass
class Driver:
    """Prescribed motion of a point (theory §13.6): position X + displacement h(t), rotation
    exp[angle(t) axis^] from the reference."""

    at: str
    axis: np.ndarray | None = None
    angle: str | None = None  # a history name
    displacement: np.ndarray | None = None
    displacement_history: str | None = None
    name: str | None = None  # None: driver1, driver2, ... (set by check_model)


@dataclass
class Wheel:
    """A reaction wheel (gyrostat) at a point, spinning about an axis that turns with its
    carrier (theory §16.10)."""

    at: str
    axis: np.ndarray  # in the reference configuration
    inertia: float  # I_w about the spin axis (the carrier's inertia holds the rest)
    speed: float = 0.0  # initial spin rate relative to the carrier
    torque: object = None  # the motor torque's history name; in Python also f(t, sensors)
    input: str | None = None
    beam: str | None = None  # at a hinge: the beam whose end carries the wheel
    name: str | None = None  # None: wheel1, wheel2, ... (set by check_model)


@dataclass
class History:
    """A history: a table (t, value), piecewise linear or the not-a-knot cubic spline through
    it, value[0] before t[0] and value[-1] after t[-1]; or a formula of t (``expression``,
    model/expression.py) with exact derivatives."""

    t: np.ndarray | None = None
    value: np.ndarray | None = None
    interpolation: str = "linear"
    expression: str | None = None

    @property
    def form(self):
        """Which of SCHEMA's forms of a history this is: "expression" or "table"."""
        return "table" if self.expression is None else "expression"

    def __call__(self, t):
        if self.expression is not None:
            return self._formula[0](t)
        if self.interpolation == "linear" or not self.t[0] < t < self.t[-1]:
            return float(np.interp(t, self.t, self.value))
        return float(self._spline(t))

    def rate(self, t, order=1):
        """The derivative of that order at t: a formula's exactly; a table's from the right
        (a linear history: the slope of the segment that starts at or before t), 0 outside
        (t[0], t[-1])."""
        if self.expression is not None:
            return self._formula[order](t)
        if not self.t[0] <= t < self.t[-1]:
            return 0.0
        if self.interpolation == "cubic":
            return float(self._spline(t, order))
        if order > 1:
            return 0.0
        k = int(np.searchsorted(self.t, t, side="right")) - 1
        return float((self.value[k + 1] - self.value[k]) / (self.t[k + 1] - self.t[k]))

    def compile(self, where="expression"):
        """Parse the formula (ModelError at ``where`` if it is not one); check_model calls it."""
        self.__dict__["_formula"] = compile_expression(self.expression, where)

    @cached_property
    def _formula(self):
        return compile_expression(self.expression, "expression")

    @cached_property
    def _spline(self):
        return CubicSpline(self.t, self.value, bc_type="not-a-knot")

    def __getstate__(self):  # the compiled formula and spline are rebuilt, not pickled
        return {k: v for k, v in self.__dict__.items() if k not in ("_formula", "_spline")}


@dataclass
class Analysis:
    type: str
    frame: str | None = None
    t_end: float | None = None
    dt: float | None = None
    integrator: str = "energy-decaying"
    beta: float = 0.25
    gamma: float = 0.5
    rho_inf: float = 0.9
    initial_accelerations: str = "consistent"
    tolerance: float = 1.0e-8
    max_iterations: int = 25
    steps: int = 10
    interpolation: str | None = None  # None: the analysis' default (check_model sets it)
    output_every: int = 1
    modes: int = 12
    about: str = "reference"
    spin: np.ndarray | None = None  # static and modal: the frame's constant angular velocity
    given: frozenset = frozenset()  # keys the file set explicitly (to refuse unused ones)

    @property
    def objective(self):
        """Rotations of the element points from the current nodal triads alone (on the
        geodesic between them), as with the "objective" and "director" interpolations."""
        return self.interpolation != "incremental"


@dataclass
class Output:
    """When the results writer writes the steps it holds in memory (the `[output]` table)."""

    block_steps: int = 256
    flush_seconds: float = 1.0


@dataclass
class Model:
    """A complete problem. Build it in Python or read it with :func:`load_model`; call
    :meth:`check` (done by the reader) before using it."""

    name: str
    sections: dict
    points: dict
    beams: list
    analysis: Analysis
    description: str = ""
    joints: list = field(default_factory=list)
    masses: list = field(default_factory=list)
    bodies: list = field(default_factory=list)
    loads: list = field(default_factory=list)
    histories: dict = field(default_factory=dict)
    sensors: list = field(default_factory=list)
    springs: list = field(default_factory=list)
    drivers: list = field(default_factory=list)
    wheels: list = field(default_factory=list)
    initial: dict | None = None
    orbit: dict | None = None
    gravity: dict | None = None  # [gravity]: {"acceleration": g}, a uniform field
    output: Output = field(default_factory=Output)
    source: str | None = None  # the model file's text, stored in results
    file: str | None = None

    def check(self):
        """Cross-references and physical plausibility; raises ModelError."""
        check_model(self)
        return self

    def input_of(self, load):
        """The program input that sets `load`'s amplitude (or a wheel's motor torque): its
        `input`; for a control law (a callable history or torque) without one, ``loadK`` with K
        its place in `loads` (a wheel's: its name); else None."""
        if isinstance(load, Wheel):
            return load.input if load.input is not None or not callable(load.torque) else \
                load.name
        if load.input is not None or not callable(load.history):
            return load.input
        return f"load{next(k for k, ld in enumerate(self.loads, 1) if ld is load)}"

    def control_laws(self):
        """{input name: f(t, sensors) -> amplitude} of the loads and wheels driven by a control
        law."""
        return {self.input_of(ld): ld.history for ld in self.loads if callable(ld.history)} | \
            {self.input_of(w): w.torque for w in self.wheels if callable(w.torque)}
