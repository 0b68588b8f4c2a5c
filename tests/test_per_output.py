"""One defuzzifier and one resolution per output (fuzzylite's per output variable;
MATLAB's one per system stays the default): evaluation against a loop over
single-output systems and against pyfuzzylite, .fll round trips, the .fis refusal,
and the C export."""

from __future__ import annotations

from dataclasses import replace

import fuzzylite as fl
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _c_build import build, c_compilers

import fuzzyjax as fj
from fuzzyjax.io import FormatError, fis, fll, save_c

ENGINE = """\
Engine: dimmer
InputVariable: ambient
  enabled: true
  range: 0.000 1.000
  lock-range: false
  term: DARK Triangle 0.000 0.250 0.500
  term: MEDIUM Triangle 0.250 0.500 0.750
  term: BRIGHT Triangle 0.500 0.750 1.000
OutputVariable: power
  enabled: true
  range: 0.000 1.000
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 200
  default: nan
  lock-previous: false
  term: LOW Triangle 0.000 0.250 0.500
  term: MEDIUM Triangle 0.250 0.500 0.750
  term: HIGH Triangle 0.500 0.750 1.000
OutputVariable: inverse
  enabled: true
  range: 0.000 1.000
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 500
  default: nan
  lock-previous: false
  term: LOW Cosine 0.200 0.500
  term: MEDIUM Cosine 0.500 0.500
  term: HIGH Cosine 0.800 0.500
OutputVariable: third
  enabled: true
  range: -1.000 1.000
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 31
  default: nan
  lock-previous: false
  term: NEG Triangle -1.000 -0.500 0.000
  term: POS Trapezoid -0.500 0.000 0.500 1.000
RuleBlock:
  enabled: true
  conjunction: none
  disjunction: none
  implication: Minimum
  activation: General
  rule: if ambient is DARK then power is HIGH and inverse is LOW and third is NEG
  rule: if ambient is MEDIUM then power is MEDIUM and inverse is MEDIUM
  rule: if ambient is BRIGHT then power is LOW and inverse is HIGH and third is POS
"""

SUGENO = """\
Engine: mixed
InputVariable: x
  enabled: true
  range: 0.000 1.000
  term: low Ramp 1.000 0.000
  term: high Ramp 0.000 1.000
OutputVariable: average
  enabled: true
  range: 0.000 4.000
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  default: nan
  term: one Constant 1.000
  term: line Linear 3.000 0.500
OutputVariable: total
  enabled: true
  range: 0.000 4.000
  aggregation: none
  defuzzifier: WeightedSum TakagiSugeno
  default: nan
  term: one Constant 1.000
  term: line Linear 3.000 0.500
RuleBlock:
  enabled: true
  conjunction: none
  disjunction: none
  implication: none
  activation: General
  rule: if x is low then average is one and total is one
  rule: if x is high then average is line and total is line
"""


@pytest.fixture(scope="module")
def x64():
    with jax.enable_x64(True):
        yield


def _loaded(text):
    system, _ = fll.loads(text)
    return system, system.init_params(np.float64)


def _inputs(n=97, seed=0):
    # inside every term's support (no row where nothing fires)
    return np.random.default_rng(seed).uniform(0.02, 0.98, (n, 1))


def _single(system, o):
    """Output ``o`` alone, with its own defuzzifier and resolution."""
    v = system.outputs[o]
    rules = [
        replace(r, consequent=tuple(c for c in r.consequent if c[0] == v.name))
        for r in system.rules
        if any(c[0] == v.name for c in r.consequent)
    ]
    return replace(
        system,
        outputs=(v,),
        rules=tuple(rules),
        defuzzifier=system.defuzzifier_of(o),
        resolution=system.resolution_of(o),
    )


def test_settings_are_read_per_output():
    system, _ = fll.loads(ENGINE)
    assert system.defuzzifier == "centroid"
    assert fll.loads(ENGINE.replace("Centroid 500", "Bisector 500"))[0].defuzzifier == (
        "centroid",
        "bisector",
        "centroid",
    )
    assert system.resolution == (200, 500, 31)
    assert [system.resolution_of(o) for o in range(3)] == [200, 500, 31]
    assert not system.uniform_outputs
    sugeno, _ = fll.loads(SUGENO)
    assert sugeno.defuzzifier == ("weighted_average", "weighted_sum")


def test_equal_settings_collapse_to_one():
    system, _ = fll.loads(ENGINE)
    same = replace(system, defuzzifier=("centroid",) * 3, resolution=[64, 64, 64])
    one = replace(system, defuzzifier="centroid", resolution=64)
    assert (same.defuzzifier, same.resolution) == ("centroid", 64)
    assert same == one and hash(same) == hash(one) and same.uniform_outputs


@pytest.mark.parametrize(
    "change, message",
    [
        ({"resolution": (200, 500)}, "resolution: 2 values for 3 outputs"),
        ({"resolution": (200, 1, 31)}, "resolution (output 'inverse') must be"),
        ({"resolution": (200, 2.5, 31)}, "resolution (output 'inverse') must be"),
        ({"defuzzifier": ("centroid", "mom")}, "defuzzifier: 2 values for 3"),
        (
            {"defuzzifier": ("centroid", "mom", "weighted_sum")},
            "mamdani defuzzifier (output 'third') 'weighted_sum' is not one of",
        ),
    ],
)
def test_bad_settings_name_the_output(change, message):
    system, _ = fll.loads(ENGINE)
    with pytest.raises(ValueError) as e:
        replace(system, **change)
    assert message in str(e.value)


def test_each_output_equals_its_single_output_system(x64):
    system, params = _loaded(ENGINE)
    system = replace(system, defuzzifier=("centroid", "bisector", "mom"))
    x = _inputs()
    y = np.asarray(fj.evaluate(system, params, x))
    for o, v in enumerate(system.outputs):
        alone = _single(system, o)
        p = params._replace(
            outputs={v.name: params.outputs[v.name]},
            rule_weights=jnp.ones(alone.n_rules),
        )
        np.testing.assert_array_equal(
            y[:, o], np.asarray(fj.evaluate(alone, p, x))[:, 0]
        )
    # and the resolution matters: one for all gives other numbers
    uniform = replace(system, resolution=200)
    assert np.abs(np.asarray(fj.evaluate(uniform, params, x)) - y).max() > 1e-4


def _fuzzylite(text, x):
    engine = fl.FllImporter().from_string(text)
    out = np.empty((len(x), len(engine.output_variables)))
    for r, row in enumerate(x):
        engine.input_variables[0].value = float(row[0])
        engine.process()
        out[r] = [v.value for v in engine.output_variables]
    return out


@pytest.mark.parametrize("text", [ENGINE, SUGENO], ids=["mamdani", "sugeno"])
def test_agrees_with_pyfuzzylite(text, x64):
    system, params = _loaded(text)
    x = _inputs()
    ours = np.asarray(fj.evaluate(system, params, x))
    np.testing.assert_allclose(ours, _fuzzylite(text, x), rtol=0, atol=1e-9)


def test_gradients_are_finite(x64):
    system, params = _loaded(ENGINE)
    x = np.array([[0.3], [np.nan], [np.inf], [0.0], [0.71]])

    def loss(p):
        return jnp.sum(fj.evaluate(system, p, x) ** 2)

    grads = jax.grad(loss)(params)
    leaves = jax.tree_util.tree_leaves(grads)
    assert all(np.isfinite(np.asarray(g)).all() for g in leaves)
    assert any(np.abs(np.asarray(g)).max() > 0 for g in leaves)
    assert np.isfinite(np.asarray(fj.evaluate(system, params, x))).all()


@pytest.mark.parametrize("text", [ENGINE, SUGENO], ids=["mamdani", "sugeno"])
def test_fll_round_trip_and_fuzzylite_reads_it(text, x64):
    system, params = _loaded(text)
    written = fll.dumps(system, params)
    back, back_params = fll.loads(written)
    assert (back.defuzzifier, back.resolution) == (
        system.defuzzifier,
        system.resolution,
    )
    x = _inputs(seed=1)
    ours = np.asarray(fj.evaluate(system, params, x))
    again = np.asarray(fj.evaluate(back, back.init_params(np.float64), x))
    np.testing.assert_array_equal(ours, again)
    np.testing.assert_allclose(_fuzzylite(written, x), ours, rtol=0, atol=1e-9)


def test_fll_end_point_grids_are_widened_per_output(x64):
    system, params = _loaded(ENGINE)
    ends = replace(system, grid="endpoints")
    back, _ = fll.loads(fll.dumps(ends, params))
    assert back == ends
    x = _inputs(seed=2)
    np.testing.assert_allclose(
        np.asarray(fj.evaluate(ends, params, x)),
        _fuzzylite(fll.dumps(ends, params), x),
        rtol=0,
        atol=1e-9,
    )


def test_mixed_mamdani_and_sugeno_outputs_are_refused_with_the_line():
    text = ENGINE.replace(
        "  defuzzifier: Centroid 500", "  defuzzifier: WeightedAverage TakagiSugeno"
    )
    with pytest.raises(FormatError) as e:
        fll.loads(text)
    assert "Mamdani and Takagi-Sugeno outputs" in e.value.reason
    lines = text.splitlines()
    assert (
        e.value.line == lines.index("  defuzzifier: WeightedAverage TakagiSugeno") + 1
    )


def test_save_fis_refuses_per_output_settings():
    system, params = fll.loads(ENGINE)
    with pytest.raises(ValueError, match=r"resolutions \(200, 500, 31\) \(one per"):
        fis.dumps(system, params, fuzzylite_mfs=True)
    mixed = replace(system, defuzzifier=("centroid", "mom", "centroid"), resolution=101)
    with pytest.raises(ValueError, match="one defuzzifier for the whole system"):
        fis.dumps(mixed, params, fuzzylite_mfs=True)
    sugeno, sugeno_params = fll.loads(SUGENO)
    with pytest.raises(ValueError, match="one defuzzifier for the whole system"):
        fis.dumps(sugeno, sugeno_params)
    # one setting for all: written and read back
    uniform = replace(system, defuzzifier="centroid", resolution=101)
    back, _ = fis.loads(fis.dumps(uniform, params, fuzzylite_mfs=True))
    assert (back.defuzzifier, back.resolution) == ("centroid", 101)


def test_aggregated_output_refuses_grids_of_several_sizes():
    system, params = fll.loads(ENGINE)
    with pytest.raises(ValueError, match=r"resolutions \(200, 500, 31\)"):
        fj.aggregated_output(system, params, np.zeros((1, 1)))
    grid = fj.output_grid(system, 1, np.float32)
    assert grid.shape == (500,)


@pytest.mark.skipif(not c_compilers(), reason="no C compiler")
def test_c_export_emits_each_output_its_own(tmp_path, x64):
    cases = [_loaded(ENGINE), _loaded(SUGENO)]
    driver = build(cases, "double", c_compilers()[0], tmp_path)
    x = _inputs(seed=3)
    for i, (system, params) in enumerate(cases):
        ours = np.asarray(fj.evaluate(system, params, x))
        np.testing.assert_allclose(driver.run(i, x), ours, rtol=0, atol=1e-12)
    header, source = save_c(*cases[0], tmp_path / "one", name="dimmer")
    text = source.read_text()
    assert "centroid on 200 points; centroid on 500 points; centroid on 31" in text
    assert "dimmer_unit0[200]" in text and "dimmer_unit1[500]" in text
