"""fuzzylite's Function terms in systems: as membership functions of ``x`` (inputs and
Mamdani outputs) and as Takagi-Sugeno consequents reading the inputs and the outputs
before their own; checked against pyfuzzylite, written back to .fll (which
pyfuzzylite reads), refused by .fis and C, with finite gradients."""

from __future__ import annotations

import fuzzylite as fl
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
from fuzzyjax.io import FormatError, fis, fll, save_c

SUGENO = """\
Engine: fn
InputVariable: a
  enabled: true
  range: 0.000 10.000
  term: low Function 1 - x / 10
  term: high Triangle 0 10 10
InputVariable: b
  enabled: true
  range: -1.000 1.000
  term: neg Ramp 0 -1
  term: pos Function max(0, min(1, x ^ 2 * 2))
OutputVariable: y
  enabled: true
  range: -10.000 10.000
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  default: nan
  term: wave Function sin(a) * b + 0.5
  term: flat Constant 1.5
OutputVariable: z
  enabled: true
  range: -10.000 10.000
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  default: nan
  term: twice Function 2 * y - fabs(b) / (a + 1) + pow(.-b, 2)
  term: other Function .-(a) * 0.25 - .-3
RuleBlock:
  enabled: true
  conjunction: Minimum
  disjunction: Maximum
  implication: none
  activation: General
  rule: if a is low and b is neg then y is wave and z is twice
  rule: if a is high or b is pos then y is flat and z is other
"""

MAMDANI = """\
Engine: shapes
InputVariable: a
  enabled: true
  range: 0.000 1.000
  term: low Function 1 - x
  term: high Function x ^ 2
OutputVariable: y
  enabled: true
  range: 0.000 1.000
  aggregation: Maximum
  defuzzifier: Centroid 101
  default: nan
  term: small Function exp(.-20 * (x - 0.25) ^ 2)
  term: big Triangle 0.5 0.8 1.0
RuleBlock:
  enabled: true
  conjunction: none
  disjunction: none
  implication: Minimum
  activation: General
  rule: if a is low then y is small
  rule: if a is high then y is big
"""


@pytest.fixture(scope="module", autouse=True)
def x64():
    with jax.enable_x64(True):
        yield


def inputs(system, n=64, seed=0):
    lo = [v.universe[0] for v in system.inputs]
    hi = [v.universe[1] for v in system.inputs]
    return np.random.default_rng(seed).uniform(lo, hi, (n, len(lo)))


def pyfuzzylite(text, x):
    engine = fl.FllImporter().from_string(text)
    out = []
    for row in x:
        for variable, value in zip(engine.input_variables, row, strict=True):
            variable.value = float(value)
        engine.process()
        out.append([v.value for v in engine.output_variables])
    return np.array(out)


def ours(system, x, params=None):
    params = params or system.init_params(np.float64)
    return np.asarray(fj.evaluate(system, params, x))


def test_term_numbers_are_its_parameters():
    t = fj.Term("f", "function", (), formula="2*x + .5")
    assert t.parameters == (2.0, 0.5) and t.formula == "2.0 * x + 0.5"
    tuned = fj.Term("f", "function", (3.0, -1.0), formula=t.formula)
    assert tuned.formula == "3.0 * x + (-1.0)"
    with pytest.raises(ValueError, match="has 2 numbers, got 1 parameters"):
        fj.Term("f", "function", (1.0,), formula="2*x + .5")
    with pytest.raises(ValueError, match="formula '2 \\*': expected"):
        fj.Term("f", "function", (), formula="2 *")
    with pytest.raises(ValueError, match="a formula is for function terms"):
        fj.Term("f", "triangle", (0, 1, 2), formula="x")


@pytest.mark.parametrize("text", [SUGENO, MAMDANI], ids=["sugeno", "mamdani"])
def test_agrees_with_pyfuzzylite(text):
    system, _ = fll.loads(text)
    x = inputs(system)
    np.testing.assert_allclose(ours(system, x), pyfuzzylite(text, x), atol=1e-10)


def _closed_form(a, b, two=2.0):
    """The SUGENO engine by hand: rule 1 ``min(low(a), neg(b))``, rule 2
    ``max(high(a), pos(b))``, weighted averages; ``two``: the first number of
    'twice'."""
    w1 = min(1 - a / 10, max(0.0, min(1.0, -b)))
    w2 = max(a / 10, max(0.0, min(1.0, 2 * b**2)))
    y = (w1 * (np.sin(a) * b + 0.5) + w2 * 1.5) / (w1 + w2)
    twice = two * y - abs(b) / (a + 1) + b**2
    z = (w1 * twice + w2 * (-a * 0.25 + 3)) / (w1 + w2)
    return y, z


def test_consequent_reads_inputs_and_earlier_outputs_in_closed_form():
    system, params = fll.loads(SUGENO)
    x = np.array([[0.0, -1.0], [2.5, -0.3], [7.0, 0.6]])
    expected = [_closed_form(a, b) for a, b in x]
    np.testing.assert_allclose(ours(system, x), expected, rtol=1e-12)
    # the formula's numbers are parameters: 2 * y becomes 3 * y
    block = dict(params.outputs["z"])
    block["twice"] = jnp.asarray([3.0, 1.0, 2.0])
    tuned = params._replace(outputs={**params.outputs, "z": block})
    expected = [_closed_form(a, b, two=3.0) for a, b in x]
    np.testing.assert_allclose(ours(system, x, tuned), expected, rtol=1e-12)


@pytest.mark.parametrize("text", [SUGENO, MAMDANI], ids=["sugeno", "mamdani"])
def test_fll_round_trip_and_pyfuzzylite_reads_what_is_written(text):
    system, params = fll.loads(text)
    written = fll.dumps(system, params)
    back, _ = fll.loads(written)
    assert back == system
    x = inputs(system, seed=1)
    np.testing.assert_allclose(pyfuzzylite(written, x), ours(system, x), atol=1e-10)


def test_gradients_finite_for_any_input():
    system, params = fll.loads(SUGENO)
    x = np.array([[0.0, 0.0], [np.nan, 0.5], [np.inf, -np.inf], [10.0, 1.0]])

    def loss(p):
        return jnp.sum(fj.evaluate(system, p, x))

    assert np.isfinite(ours(system, x)).all()
    leaves = jax.tree_util.tree_leaves(jax.grad(loss)(params))
    assert all(np.isfinite(np.asarray(g)).all() for g in leaves)
    assert any(np.abs(np.asarray(g)).max() > 0 for g in leaves)


def _line(text, fragment):
    return next(i for i, t in enumerate(text.splitlines(), 1) if fragment in t)


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("2 * y - fabs", "2 * q - fabs", "reads 'q', which is not an input or an"),
        ("2 * y - fabs", "2 * z - fabs", "reads 'z', which is not an input or an"),
        ("2 * y - fabs", "2 * (y - fabs", "expected ')'"),
        ("fabs(b)", "fabz(b)", "unknown function 'fabz'"),
        ("1 - x / 10", "1 - a / 10", "reads 'a', which is not 'x'"),
    ],
)
def test_refused_with_the_line(old, new, message):
    text = SUGENO.replace(old, new)
    with pytest.raises(FormatError) as e:
        fll.loads(text)
    assert message in e.value.reason
    assert e.value.line == _line(text, new)


def test_the_system_refuses_names_a_function_cannot_read():
    system, _ = fll.loads(SUGENO)
    swapped = (system.outputs[1], system.outputs[0])  # z before y: y is later
    rules = [r for r in system.rules]
    with pytest.raises(ValueError, match="reads 'y', which is not one of 'a', 'b'"):
        fj.FuzzySystem(
            system.inputs, swapped, rules, kind="sugeno", defuzzifier="weighted_average"
        )


def test_fis_and_c_refuse_function_terms(tmp_path):
    system, params = fll.loads(MAMDANI)
    with pytest.raises(ValueError, match="cannot write .fis: .*function"):
        fis.dumps(system, params, fuzzylite_mfs=True)
    with pytest.raises(ValueError, match="C export cannot express .*formula"):
        save_c(system, params, tmp_path)
