"""Chained engines: rule premises that name outputs (fuzzylite's SimpleDimmerChained,
Laundry). Within one evaluation, such a premise reads the output term's activation by
the rules before it (fuzzylite's ``Aggregated.activation_degree`` within one
``process()``), not a previous row's value: checked against pyfuzzylite, in closed
form, written back to .fll, refused by .fis, C and type-2."""

from __future__ import annotations

import fuzzylite as fl
import jax
import numpy as np
import pytest
from compiled import evaluate_and_gradient

import fuzzyjax as fj
from fuzzyjax.io import FormatError, fis, fll, save_c

HEAD = """\
Engine: chain
InputVariable: ambient
  enabled: true
  range: 0.000 1.000
  term: DARK Triangle 0.000 0.250 0.500
  term: MEDIUM Triangle 0.250 0.500 0.750
  term: BRIGHT Triangle 0.500 0.750 1.000
OutputVariable: power
  enabled: true
  range: 0.000 1.000
  aggregation: AGGREGATION
  defuzzifier: Centroid 200
  default: nan
  term: LOW Triangle 0.000 0.250 0.500
  term: MEDIUM Triangle 0.250 0.500 0.750
  term: HIGH Triangle 0.500 0.750 1.000
OutputVariable: inverse
  enabled: true
  range: 0.000 1.000
  aggregation: AGGREGATION
  defuzzifier: Centroid 500
  default: nan
  term: LOW Cosine 0.200 0.500
  term: MEDIUM Cosine 0.500 0.500
  term: HIGH Cosine 0.800 0.500
RuleBlock:
  enabled: true
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: General
"""
DIMMER = [
    "if ambient is DARK then power is HIGH",
    "if ambient is MEDIUM then power is MEDIUM",
    "if ambient is BRIGHT then power is LOW",
    "if ambient is MEDIUM then power is HIGH with 0.5",
    "if power is LOW then inverse is HIGH",
    "if power is very MEDIUM or power is LOW then inverse is MEDIUM",
    "if power is not HIGH and ambient is not DARK then inverse is LOW",
]


def engine(rules, aggregation="Maximum"):
    text = HEAD.replace("AGGREGATION", aggregation)
    return text + "".join(f"  rule: {r}\n" for r in rules)


@pytest.fixture(scope="module", autouse=True)
def x64():
    with jax.enable_x64(True):
        yield


X = np.random.default_rng(0).uniform(0.0, 1.0, (60, 1))


def pyfuzzylite(text, x):
    e = fl.FllImporter().from_string(text)
    out = []
    for row in x:
        e.input_variables[0].value = float(row[0])
        e.process()
        out.append([v.value for v in e.output_variables])
    return np.array(out)


def ours(system, x=X):
    return np.asarray(fj.evaluate(system, system.init_params(np.float64), x))


def compare(text):
    system, _ = fll.loads(text)
    theirs = pyfuzzylite(text, X)
    mine = ours(system)
    fired = ~np.isnan(theirs)  # (nan: nothing fired; ours is the default there)
    np.testing.assert_allclose(mine[fired], theirs[fired], atol=1e-9)
    defaults = np.broadcast_to(system.default_values(), mine.shape)
    np.testing.assert_array_equal(mine[~fired], defaults[~fired])
    return system, fired


@pytest.mark.parametrize("aggregation", ["Maximum", "AlgebraicSum", "UnboundedSum"])
def test_agrees_with_pyfuzzylite(aggregation):
    system, fired = compare(engine(DIMMER, aggregation))
    assert system.is_chained and fired.all(axis=0).any()


def test_a_premise_reads_only_the_rules_before_it():
    # the chained rule first: power has no activation yet, inverse never fires
    rules = [DIMMER[4], *DIMMER[:4]]
    system, fired = compare(engine(rules))
    assert fired[:, 0].any() and not fired[:, 1].any()


def test_closed_form_of_one_chained_premise():
    system, params = fll.loads(engine(DIMMER[:5]))
    x = np.array([[0.6], [0.7]])
    strengths = np.asarray(fj.firing_strengths(system, params, x))
    bright = np.clip((x[:, 0] - 0.5) / 0.25, 0, 1)
    # rule 5 reads 'power is LOW', concluded by rule 3 (BRIGHT) alone
    np.testing.assert_allclose(strengths[:, 4], bright, rtol=1e-12)
    weighted = fll.loads(engine([DIMMER[2] + " with 0.25", DIMMER[4]]))[0]
    s = np.asarray(fj.firing_strengths(weighted, weighted.init_params(np.float64), x))
    np.testing.assert_allclose(s[:, 1], 0.25 * bright, rtol=1e-12)


def test_gradients_finite_and_jit_once():
    system, params = fll.loads(engine(DIMMER))
    x = np.array([[0.3], [np.nan], [np.inf], [0.74]])
    y, g = evaluate_and_gradient(system, params, x)  # (one compiled program)
    leaves = jax.tree_util.tree_leaves(g)
    assert all(np.isfinite(np.asarray(g)).all() for g in leaves)
    assert np.isfinite(np.asarray(y)).all()


def test_fll_round_trip():
    system, params = fll.loads(engine(DIMMER))
    written = fll.dumps(system, params)
    assert fll.loads(written)[0] == system
    np.testing.assert_allclose(pyfuzzylite(written, X), ours(system), atol=1e-9)


def test_refused_where_not_expressible(tmp_path):
    system, params = fll.loads(engine(DIMMER))
    with pytest.raises(ValueError, match="rule 5 reads an output in its premise"):
        fis.dumps(system, params)
    with pytest.raises(ValueError, match="rule 5: a premise on an output"):
        save_c(system, params, tmp_path)
    with pytest.raises(ValueError, match="chained engine"):
        fj.Type2System(system)
    with pytest.raises(ValueError, match="only 'general' and 'threshold'"):
        fj.FuzzySystem(
            system.inputs, system.outputs, system.rules, activation="highest"
        )


def test_unknown_premise_names_say_inputs_and_outputs():
    with pytest.raises(FormatError, match="no input or output variable 'dim'"):
        fll.loads(engine(["if dim is LOW then power is HIGH"]))


SUGENO = """\
Engine: chained_sugeno
InputVariable: u
  enabled: true
  range: 0.000 1.000
  term: lo Triangle 0 0.2 0.7
  term: hi Triangle 0.3 0.8 1
OutputVariable: y
  enabled: true
  range: 0.000 2.000
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  default: nan
  term: a Constant 0.5
  term: b Constant 1.5
OutputVariable: z
  enabled: true
  range: 0.000 2.000
  aggregation: none
  defuzzifier: WeightedSum TakagiSugeno
  default: nan
  term: c Constant 1.0
  term: d Linear 2 0.1
RuleBlock:
  enabled: true
  conjunction: AlgebraicProduct
  disjunction: AlgebraicSum
  implication: none
  activation: General
  rule: if u is lo then y is a
  rule: if u is hi then y is a with 0.5
  rule: if u is hi then y is b
  rule: if y is a then z is c
  rule: if y is somewhat b or u is lo then z is d
"""


def test_sugeno_premises_sum_the_activations_so_far():
    # (fuzzylite: with no aggregation a term concluded twice sums its degrees)
    compare(SUGENO)
    system, params = fll.loads(SUGENO)
    x = np.array([[0.5]])  # lo = 0.4, hi = 0.4: 'y is a' = 0.4 + 0.5 * 0.4
    strengths = np.asarray(fj.firing_strengths(system, params, x))[0]
    np.testing.assert_allclose(strengths[3], 0.4 + 0.2, rtol=1e-12)
