"""Stateful systems (fuzzylite's ``lock-previous``) over sequences of rows:
``fj.evaluate_sequence`` against pyfuzzylite processing the rows in order and against
a Python loop of ``fj.evaluate`` carrying the previous outputs; the ``any`` hedge;
.fll round trips; refusals."""

from __future__ import annotations

from dataclasses import replace

import fuzzylite as fl
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
from fuzzyjax.io import FormatError, fis, fll, save_c

# Terms with gaps: around u = 3.5 and above 8 no rule on y fires.
TEXT = """\
Engine: locked
InputVariable: u
  enabled: true
  range: 0.000 10.000
  term: low Triangle 0 1.5 3
  term: mid Triangle 4 5.5 8
OutputVariable: y
  enabled: true
  range: -1.000 1.000
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  default: nan
  lock-previous: true
  term: a Constant 0.8
  term: b Linear -0.2 0.9
OutputVariable: z
  enabled: true
  range: -1.000 1.000
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  default: nan
  lock-previous: false
  term: twice Function 0.5 * y + 0.01 * u
OutputVariable: w
  enabled: true
  range: 0.000 1.000
  aggregation: Maximum
  defuzzifier: Centroid 100
  default: nan
  lock-previous: true
  term: one Triangle 0 0.3 0.6
RuleBlock:
  enabled: true
  conjunction: none
  disjunction: none
  implication: Minimum
  activation: General
  rule: if u is low then y is a
  rule: if u is mid then y is b
  rule: if u is any then z is twice
  rule: if u is mid then w is one
"""


@pytest.fixture(scope="module", autouse=True)
def x64():
    with jax.enable_x64(True):
        yield


def sugeno_text():
    """TEXT without its Mamdani output (fuzzyjax keeps one kind per system)."""
    head, rest = TEXT.split("OutputVariable: w")
    return (
        head
        + "RuleBlock:"
        + rest.split("RuleBlock:")[1].replace("  rule: if u is mid then w is one\n", "")
    )


X = np.concatenate([np.linspace(0.0, 10.0, 41), [3.5, 9.0, 1.0, 9.5]])[:, None]


def pyfuzzylite(text, x):
    engine = fl.FllImporter().from_string(text)
    out = []
    for row in x:
        engine.input_variables[0].value = float(row[0])
        engine.process()
        out.append([v.value for v in engine.output_variables])
    return np.array(out)


def test_agrees_with_pyfuzzylite_processing_the_rows_in_order():
    text = sugeno_text()
    system, params = fll.loads(text)
    assert system.lock_previous == (True, False)
    ours = np.asarray(fj.evaluate_sequence(system, params, X))
    theirs = pyfuzzylite(text, X)
    fired = ~np.isnan(theirs)
    np.testing.assert_allclose(ours[fired], theirs[fired], atol=1e-12)
    assert not fired[0, 0] and ours[0, 0] == 0.0  # x = 0: no value yet, default
    # a gap after values: the last value kept (x = 3.5 after x = 3.25, 9 after 8)
    kept = (X[:, 0] > 3) & (X[:, 0] < 4) | (X[:, 0] >= 8)
    assert fired[kept, 0].all()


def loop(system, params, x, initial=None):
    """A Python loop: ``evaluate`` without the locks, then each row's locked
    outputs set to the previous valid value where none of their rules fired."""
    free = replace(system, lock_previous=None)
    strengths = np.asarray(fj.firing_strengths(free, params, x))
    tables = system.tables
    previous = [None if initial is None else v for v in (initial or [None] * 2)]
    rows = []
    for r in range(len(x)):
        y = np.asarray(fj.evaluate(free, params, x[r : r + 1]))[0].copy()
        for o, lock in enumerate(system.lock_previous):
            fired = (strengths[r][tables.consequent[:, o] >= 0] > 0).any()
            if lock and not fired and previous[o] is not None:
                y[o] = previous[o]
                if o == 0:  # z reads y: recompute it with the kept value
                    y[1] = 0.5 * y[0] + 0.01 * x[r, 0]
            if fired or lock and previous[o] is not None:
                previous[o] = y[o]
        rows.append(y)
    return np.array(rows)


@pytest.mark.parametrize("initial", [None, (0.3, 0.0)])
def test_scan_equals_a_python_loop(initial):
    system, params = fll.loads(sugeno_text())
    ours = np.asarray(fj.evaluate_sequence(system, params, X, initial=initial))
    np.testing.assert_allclose(ours, loop(system, params, X, initial), atol=1e-12)
    if initial is not None:
        assert ours[0, 0] == 0.3  # x = 0: nothing fires, the initial value kept


def test_evaluate_refuses_a_stateful_system_and_the_sequence_of_a_plain_one():
    system, params = fll.loads(sugeno_text())
    with pytest.raises(ValueError, match="fuzzyjax.evaluate_sequence"):
        fj.evaluate(system, params, X)
    plain = replace(system, lock_previous=(False, False))
    assert plain.lock_previous is None and not plain.is_stateful
    np.testing.assert_array_equal(
        np.asarray(fj.evaluate_sequence(plain, params, X)),
        np.asarray(fj.evaluate(plain, params, X)),
    )
    with pytest.raises(ValueError, match="lock_previous: 1 values for 2 outputs"):
        replace(system, lock_previous=(True,))


def test_gradients_through_the_sequence_are_finite():
    system, params = fll.loads(sugeno_text())
    x = np.concatenate([X, [[np.nan], [np.inf]]])

    def loss(p):
        return jnp.sum(jnp.arctan(fj.evaluate_sequence(system, p, x)))

    leaves = jax.tree_util.tree_leaves(jax.grad(loss)(params))
    assert all(np.isfinite(np.asarray(g)).all() for g in leaves)
    assert np.isfinite(np.asarray(fj.evaluate_sequence(system, params, x))).all()


def test_any_hedge_always_holds():
    system, params = fll.loads(sugeno_text())
    assert system.rules[2].hedges == ((("any",)),)
    strengths = np.asarray(fj.firing_strengths(system, params, X))
    np.testing.assert_array_equal(strengths[:, 2], 1.0)
    with pytest.raises(FormatError, match="hedge 'any' .* in a consequent"):
        fll.loads(sugeno_text().replace("then z is twice", "then z is any twice"))


def test_fll_round_trip_keeps_lock_previous():
    text = sugeno_text()
    system, params = fll.loads(text)
    written = fll.dumps(system, params)
    assert "lock-previous: true" in written
    assert fll.loads(written)[0] == system
    ours = np.asarray(fj.evaluate_sequence(system, params, X))
    theirs = pyfuzzylite(written, X)
    np.testing.assert_allclose(ours, theirs, atol=1e-12)  # (defaults written)


def test_refused_where_there_is_no_state(tmp_path):
    system, params = fll.loads(sugeno_text())
    with pytest.raises(ValueError, match=".fis systems have no state"):
        fis.dumps(replace(system, defuzzifier="weighted_average"), params)
    with pytest.raises(ValueError, match="lock_previous"):
        save_c(system, params, tmp_path)
    with pytest.raises(FormatError, match="Mamdani and Takagi-Sugeno outputs"):
        fll.loads(TEXT)
