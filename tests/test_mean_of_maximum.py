"""The two means of maximum: MATLAB's ``mom`` (the mean of every maximum point) and
fuzzylite's MeanOfMaximum, ``middle_of_first_maximum`` (the middle of the first run
of maximum points). They differ where two plateaus tie (fuzzylite's Laundry)."""

from __future__ import annotations

from dataclasses import replace

import fuzzylite as fl
import jax
import numpy as np
import pytest
from test_io_matlab import PLATEAU

import fuzzyjax as fj
from fuzzyjax.io import fis, fll

TEXT = """\
Engine: ties
InputVariable: a
  enabled: true
  range: 0.000 1.000
  term: lo Ramp 1 0
  term: hi Ramp 0 1
OutputVariable: y
  enabled: true
  range: 0.000 10.000
  aggregation: Maximum
  defuzzifier: MeanOfMaximum 100
  default: nan
  term: left Trapezoid 0 1 3 4
  term: right Triangle 5 8 9
RuleBlock:
  enabled: true
  conjunction: none
  disjunction: none
  implication: Minimum
  activation: General
  rule: if a is lo then y is left
  rule: if a is hi then y is right
"""
X = np.concatenate([[0.5, 0.25, 0.75], np.random.default_rng(0).uniform(0, 1, 40)])
X = X[:, None]


@pytest.fixture(scope="module", autouse=True)
def x64():
    with jax.enable_x64(True):
        yield


def pyfuzzylite(text, x):
    engine = fl.FllImporter().from_string(text)
    out = []
    for row in x:
        engine.input_variables[0].value = float(row[0])
        engine.process()
        out.append([engine.output_variables[0].value])
    return np.array(out)


def ours(system, x=X):
    return np.asarray(fj.evaluate(system, system.init_params(np.float64), x))


def test_fll_loads_fuzzylites_meaning_and_agrees_with_pyfuzzylite():
    system, _ = fll.loads(TEXT)
    assert system.defuzzifier == "middle_of_first_maximum"
    np.testing.assert_allclose(ours(system), pyfuzzylite(TEXT, X), atol=1e-12)


def test_the_two_means_in_closed_form_at_a_tie():
    system, _ = fll.loads(TEXT)
    z = np.asarray(fj.output_grid(system, 0, np.float64))
    x = np.array([[0.5]])  # both rules at 0.5: plateaus [0.5, 3.5] and [6.5, 8.5]
    left = z[(z >= 0.5) & (z <= 3.5)]
    both = z[((z >= 0.5) & (z <= 3.5)) | ((z >= 6.5) & (z <= 8.5))]
    first = float(ours(system, x)[0, 0])
    assert first == pytest.approx(0.5 * (left[0] + left[-1]), abs=1e-12)
    mom = float(ours(replace(system, defuzzifier="mom"), x)[0, 0])
    assert mom == pytest.approx(both.mean(), abs=1e-12)
    assert abs(first - mom) > 1.0
    # no tie: one plateau, the same number
    x = np.array([[0.2]])
    one = float(ours(system, x)[0, 0])
    assert one == pytest.approx(
        float(ours(replace(system, defuzzifier="mom"), x)[0, 0])
    )


def test_fll_keeps_each_meaning_and_fis_refuses_fuzzylites():
    system, params = fll.loads(TEXT)
    back, _ = fll.loads(fll.dumps(system, params))
    assert back == system
    mom = replace(system, defuzzifier="mom")
    written = fll.dumps(mom, params)
    assert "# fuzzyjax: defuzzifier=mom" in written and "MeanOfMaximum 100" in written
    assert fll.loads(written)[0] == mom
    with pytest.raises(ValueError, match="middle_of_first_maximum"):
        fis.dumps(system, params, fuzzylite_mfs=True)
    assert fis.loads(fis.dumps(mom, params, fuzzylite_mfs=True))[0].defuzzifier == "mom"


def test_gradients_finite():
    system, params = fll.loads(TEXT)
    x = np.array([[0.5], [np.nan], [np.inf], [0.1]])
    leaves = jax.tree_util.tree_leaves(
        jax.grad(lambda p: fj.evaluate(system, p, x).sum())(params)
    )
    assert all(np.isfinite(np.asarray(g)).all() for g in leaves)


# A bell so flat on top that a wide run of its samples is within 1e-6 of its peak,
# and only 0.5 <= z <= 1.5 equal to it in doubles (near-ties of this kind decide
# the point in the corpus's som / lom files).
FLAT_TOP = PLATEAU.replace("Range=[-1 1]", "Range=[-5 5]").replace(
    "MF1='low':'trapmf',[-1 -0.8 -0.2 0]", "MF1='top':'gbellmf',[5 8 1]"
)
assert "gbellmf" in FLAT_TOP and "[-5 5]" in FLAT_TOP


@pytest.mark.parametrize("method", ["som", "lom", "mom"])
def test_matlabs_maxima_are_the_samples_equal_to_the_maximum(method):
    """MATLAB's defuzz takes the samples where mf == max(mf), with no tolerance:
    the flat bell's maximum points are 0.5 ... 1.5 (a tolerance of 1e-6 of the peak
    took -1.1 ... 3.1, giving lom 3.1 and som 0)."""
    from matlab_reference import evalfis, read

    text = FLAT_TOP.format(method=method)
    system, params = fis.loads(text)
    x = np.array([[0.5], [0.25]])
    want = evalfis(read(text), x)
    np.testing.assert_allclose(ours(system, x), want, atol=1e-12)
    assert want[0, 0] == {"som": 0.5, "lom": 1.5, "mom": 1.0}[method]


def test_fuzzylites_maxima_are_within_its_absolute_macheps():
    """fuzzylite compares memberships within an absolute 1e-6 (Op::isEq): plateaus
    at 0.0100005 and 0.01 tie for its LargestOfMaximum and MeanOfMaximum, where a
    tolerance relative to the peak (1e-8 here) told them apart."""
    text = TEXT.replace("term: lo Ramp 1 0", "term: lo Ramp 0 0.99995")
    x = np.array([[0.01]])  # lo: 0.0100005, hi: 0.01
    for fuzzylite_name, ours_name in [
        ("LargestOfMaximum", "rightmost_maximum"),
        ("SmallestOfMaximum", "leftmost_maximum"),
        ("MeanOfMaximum", "middle_of_first_maximum"),
    ]:
        engine = text.replace("MeanOfMaximum 100", f"{fuzzylite_name} 100")
        system, _ = fll.loads(engine)
        assert system.defuzzifier == ours_name
        np.testing.assert_allclose(ours(system, x), pyfuzzylite(engine, x), atol=1e-12)
    rightmost = fll.loads(text.replace("MeanOfMaximum", "LargestOfMaximum"))[0]
    assert float(ours(rightmost, x)[0, 0]) > 8.0  # the lower plateau, on the right
