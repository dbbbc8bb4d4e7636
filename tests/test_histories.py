"""Histories given as formulas of t (model/expression.py): the value, rate and acceleration
are the formula's own to round-off, a switch takes the branch whose condition holds, a load
scaled by a formula is the load scaled by the same table, and a model with formulas survives
pickling (what a sweep sends to its workers)."""

import pickle

import numpy as np

from flexsat import loads_model
from flexsat.model import History

from helpers import history, series
from test_bad_input import BASE


def test_rates_are_the_formulas_derivatives():
    """h = sin(2t) e^(−t/3) + t³: value, rate and acceleration at 50 times in [0, 5] against
    the closed forms (measured largest difference 1.4e-14, relative to values up to 125)."""
    h = History(expression="sin(2*t)*exp(-t/3) + t**3")
    t = np.linspace(0.0, 5.0, 50)
    s, c, d = np.sin(2 * t), np.cos(2 * t), np.exp(-t / 3)
    exact = [s * d + t ** 3, (2 * c - s / 3) * d + 3 * t ** 2,
             (-4 * s - 4 * c / 3 + s / 9) * d + 6 * t]
    got = [[h(x) for x in t], [h.rate(x) for x in t], [h.rate(x, 2) for x in t]]
    error = max(np.abs(np.array(g) - e).max() for g, e in zip(got, exact))
    print(error)
    assert error < 1e-12


def test_a_switch_takes_the_branch_whose_condition_holds():
    """'t**2 if t < 1 else 2*t - 1': continuous with a continuous rate at t = 1, its
    acceleration 2 before and 0 from t = 1 on; chained comparisons and `or` select as in
    Python."""
    h = History(expression="t**2 if t < 1 else 2*t - 1")
    assert [h(0.5), h(1.0), h(3.0)] == [0.25, 1.0, 5.0]
    assert [h.rate(0.5), h.rate(1.0), h.rate(3.0)] == [1.0, 2.0, 2.0]
    assert [h.rate(0.999, 2), h.rate(1.0, 2)] == [2.0, 0.0]
    g = History(expression="1 if 0 <= t < 1 or t >= 3 else 0")
    assert [g(x) for x in (-1.0, 0.0, 0.5, 1.0, 2.9, 3.0)] == [0, 1, 1, 0, 0, 1]


def test_a_formula_scales_a_load_as_the_same_table_does():
    """The clamped cantilever of the bad-input cases, its tip load scaled by the formula
    '3*t' and by the table 0 → 3 over the load factor's [0, 1]: every step's configuration
    equal to round-off (measured bitwise equal)."""
    table = BASE.replace("value = [0.0, 1.0]", "value = [0.0, 3.0]")
    formula = BASE.replace("t = [0.0, 1.0]\nvalue = [0.0, 1.0]", 'expression = "3*t"')
    runs = [series(history(loads_model(text))[1], "beams/arm/position")
            for text in (table, formula)]
    print(np.abs(runs[0] - runs[1]).max())
    assert np.abs(runs[1][-1] - runs[1][0]).max() > 1e-3  # the load did bend the beam
    assert np.abs(runs[0] - runs[1]).max() < 1e-14


def test_a_model_with_a_formula_pickles():
    """A sweep's workers get models by pickling: the compiled formula is rebuilt there."""
    model = loads_model(BASE.replace("t = [0.0, 1.0]\nvalue = [0.0, 1.0]",
                                     'expression = "sqrt(t) + cos(pi*t)"'))
    copy = pickle.loads(pickle.dumps(model))
    for t in (0.0, 0.3, 1.0):
        assert copy.histories["ramp"](t) == model.histories["ramp"](t)
        assert copy.histories["ramp"].rate(t + 0.1, 2) == model.histories["ramp"].rate(t + 0.1, 2)
