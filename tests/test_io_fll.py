"""fuzzylite .fll reading and writing (fuzzyjax.io.fll), cross-checked against
pyfuzzylite itself."""

from __future__ import annotations

import math
from dataclasses import replace

import fuzzylite as fl
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from io_systems import (
    FUZZYLITE_ONLY_SHAPES,
    MATLAB_SHAPES,
    UNORDERED_SHAPES,
    random_system,
)

import fuzzyjax as fj
from fuzzyjax.io import FormatError, load_fll, save_fll
from fuzzyjax.io import fll as fllio
from fuzzyjax.io.common import bake

ALL_SHAPES = MATLAB_SHAPES + FUZZYLITE_ONLY_SHAPES + UNORDERED_SHAPES


def without_units(system):
    """``system`` with every variable's unit dropped (neither format stores units)."""
    strip = lambda vs: tuple(replace(v, unit="") for v in vs)  # noqa: E731
    return replace(system, inputs=strip(system.inputs), outputs=strip(system.outputs))


# fuzzylite's smallest / largest of maximum are the leftmost / rightmost maximum
FLL_DEFUZZIFIERS = (
    "centroid",
    "bisector",
    "mom",
    "leftmost_maximum",
    "rightmost_maximum",
    "middle_of_first_maximum",
)


def assert_round_trip(system, params, loaded):
    baked = without_units(bake(system, params, "test"))
    assert loaded[0] == baked
    for a, b in zip(
        jax.tree_util.tree_leaves(loaded[1]),
        jax.tree_util.tree_leaves(baked.init_params()),
        strict=True,
    ):
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))


def fuzzylite_outputs(engine, x):
    """pyfuzzylite's outputs for each row of ``x``."""
    out = np.empty((len(x), len(engine.output_variables)))
    for r, row in enumerate(x):
        for variable, value in zip(engine.input_variables, row, strict=True):
            variable.value = float(value)
        engine.process()
        out[r] = [v.value for v in engine.output_variables]
    return out


def inputs_for(system, rng, n):
    lo = np.array([v.universe[0] for v in system.inputs])
    hi = np.array([v.universe[1] for v in system.inputs])
    return rng.uniform(lo, hi, (n, len(lo)))


# ---------------------------------------------------------------------- round trips
@pytest.mark.parametrize("optimised", [False, True])
def test_paper_controller_round_trip(tmp_path, optimised):
    system, params = fj.presets.paper_controller(optimised=optimised)
    path = tmp_path / "paper.fll"
    save_fll(system, params, path)
    loaded = load_fll(path)
    assert_round_trip(system, params, loaded)
    if not optimised:
        assert loaded[0] == without_units(system)


def test_paper_controller_text():
    system, params = fj.presets.paper_controller()
    text = fllio.dumps(system, params)
    assert "term: ZD Trapezoid -inf -inf 0 9.428000450134277" in text
    assert "term: VPA Trapezoid 50 151 inf inf" in text
    assert "defuzzifier: Centroid 201" in text
    # 201 end points over [0, 20] are 201 cell midpoints over [-0.05, 20.05]
    assert "range: -0.05 20.05" in text and "default: 10" in text
    assert "rule: if e_d is ZD and e_theta is ZA then V is SS and omega is ZAV" in text


@pytest.mark.parametrize("seed", range(12))
def test_random_systems_round_trip(seed):
    rng = np.random.default_rng(seed)
    kind = "mamdani" if seed % 3 else "sugeno"
    system, params = random_system(
        rng,
        kind,
        shapes=ALL_SHAPES,
        defaults=True,
        sugeno_operators=False,
        defuzzifiers=FLL_DEFUZZIFIERS,
    )
    assert_round_trip(system, params, fllio.loads(fllio.dumps(system, params)))


def test_defaults_nan_and_midpoint_load_as_the_midpoint_default():
    system, params = fj.presets.paper_controller()
    text = fllio.dumps(system, params)
    assert fllio.loads(text.replace("default: 10", "default: nan"))[0].defaults is None
    explicit = fllio.loads(text.replace("default: 10", "default: 2.5"))[0]
    assert explicit.defaults == (2.5, None)


def test_edited_widened_range_is_taken_as_written():
    system, params = fj.presets.paper_controller()
    text = fllio.dumps(system, params).replace("range: -0.05 20.05", "range: 0 20")
    loaded, _ = fllio.loads(text)
    assert loaded.grid == "midpoints" and loaded.outputs[0].universe == (0, 20)


# ------------------------------------------------------------- against pyfuzzylite
@pytest.fixture
def float64():
    with jax.enable_x64(True):
        yield


def test_paper_controller_agrees_with_pyfuzzylite(float64):
    """The tuned controller saved as .fll, run by pyfuzzylite (100 inputs: pyfuzzylite
    takes 15-40 ms per evaluation of it; the 1,000-input checks are below)."""
    system, params = fj.presets.paper_controller(dtype=jnp.float64)
    engine = fl.FllImporter().from_string(fllio.dumps(system, params))
    x = np.random.default_rng(0).uniform([0, -180], [100, 180], (100, 2))
    theirs = fuzzylite_outputs(engine, x)
    ours = np.asarray(fj.evaluate(system, params, jnp.asarray(x)))
    assert ours.dtype == np.float64
    np.testing.assert_allclose(ours, theirs, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize(
    "seed, kind, grid, n",
    [
        (1, "mamdani", "endpoints", 1000),
        (2, "mamdani", "midpoints", 200),
        (3, "sugeno", None, 1000),
    ],
)
def test_random_systems_agree_with_pyfuzzylite(
    float64, monkeypatch, seed, kind, grid, n
):
    """fuzzylite leaves out rules activated below ``lib.abs_tolerance`` (1e-5); with
    the tolerance at 0 both run the same inference. Rows where no rule fires above
    1e-6 (but some above 0) are left out: there the two differ on purpose (fuzzylite
    computes a centroid of a vanishing set, fuzzyjax returns the default below a
    total of 1e-12)."""
    monkeypatch.setattr(fl.lib, "abs_tolerance", 0.0)
    rng = np.random.default_rng(seed)
    system, params = random_system(
        rng,
        kind,
        shapes=ALL_SHAPES,
        defaults=True,
        sugeno_operators=False,
        defuzzifiers=("centroid",),
    )
    if grid is not None:
        system = fj.FuzzySystem(
            system.inputs,
            system.outputs,
            system.rules,
            kind=kind,
            and_method=system.and_method,
            or_method=system.or_method,
            implication=system.implication,
            aggregation=system.aggregation,
            resolution=int(rng.integers(11, 41)),  # pyfuzzylite's time is per sample
            grid=grid,
            defaults=system.defaults,
        )
        params = system.init_params()
    params = jax.tree_util.tree_map(lambda a: jnp.asarray(a, jnp.float64), params)
    engine = fl.FllImporter().from_string(fllio.dumps(system, params))
    x = inputs_for(system, rng, n)
    strongest = np.asarray(fj.firing_strengths(system, params, jnp.asarray(x))).max(1)
    clear = ~((strongest > 0) & (strongest < 1e-6))
    assert clear.mean() > 0.8
    theirs = fuzzylite_outputs(engine, x[clear])
    ours = np.asarray(fj.evaluate(system, params, jnp.asarray(x[clear])))
    span = max(v.universe[1] - v.universe[0] for v in system.outputs)
    np.testing.assert_allclose(ours, theirs, rtol=1e-6, atol=1e-9 * span)


# ---------------------------------------------------------------- hand-written files
HAND_WRITTEN = """\
# The tipping problem in the FuzzyLite Language, written by hand.
Engine:   tipper
  description: tips, from service and food

InputVariable:    service
  enabled: true
  range: 0.000   10.000     # inline comment
  lock-range: false
  term:  poor       Gaussian   0.000 1.500
  term: good Gaussian 5.000 1.500 1.0
  term: excellent Gaussian 10.000 1.500

InputVariable: food
  range: 0 10
  term: rancid Trapezoid -inf -inf 1 3
  term: delicious Trapezoid 7 9 inf inf

OutputVariable: tip
  enabled: true
  range: 0.000 30.000
  lock-range: false
  accumulation: Maximum
  defuzzifier: Centroid 200
  default: nan
  lock-previous: false
  term: cheap Triangle 0.000 5.000 10.000
  term: average Triangle 10.000 15.000 20.000
  term: generous Triangle 20.000 25.000 30.000

RuleBlock: mamdani
  enabled: true
  conjunction: Minimum
  disjunction: Maximum
  activation: Minimum
  rule: if service is poor or food is rancid then tip is cheap
  rule: if service is good then tip is average with 0.75
  rule: if (service is excellent) or (food is not rancid) then tip is generous
"""


def test_hand_written_file_loads_and_agrees_with_fuzzylite(tmp_path):
    path = tmp_path / "tipper.fll"
    path.write_text(HAND_WRITTEN)
    system, params = load_fll(path)
    assert system.name == "tipper" and system.kind == "mamdani"
    assert (system.implication, system.aggregation) == ("min", "max")
    assert (system.resolution, system.grid) == (200, "midpoints")
    assert system.inputs[1].terms[0] == fj.Term(
        "rancid", "trapezoid", (-math.inf, -math.inf, 1, 3)
    )
    assert system.rules[1].weight == 0.75
    assert system.rules[2].antecedent == (
        ("service", "excellent", False),
        ("food", "rancid", True),
    )
    # fuzzylite 6 reads 'activation: General' with 'implication: Minimum'
    modern = HAND_WRITTEN.replace(
        "  activation: Minimum", "  implication: Minimum\n  activation: General"
    ).replace("accumulation:", "aggregation:")
    engine = fl.FllImporter().from_string(modern)
    x = np.array([[1.0, 2.0], [5.0, 5.0], [9.0, 8.5]])
    np.testing.assert_allclose(
        np.asarray(fj.evaluate(system, params, x)),
        fuzzylite_outputs(engine, x),
        rtol=1e-5,
    )


SUGENO = """\
Engine: approx
InputVariable: x
  enabled: true
  range: -1 1
  term: low Bell -1 0.5 2
  term: high Sigmoid 0 8
OutputVariable: y
  enabled: true
  range: -5 5
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  default: 0
  term: flat Constant 1.5
  term: line Linear 2 -1
RuleBlock:
  conjunction: none
  disjunction: none
  implication: none
  activation: General
  rule: if x is low then y is flat
  rule: if x is high then y is line
"""


def test_hand_written_sugeno_loads():
    system, params = fllio.loads(SUGENO)
    assert system.kind == "sugeno" and system.defuzzifier == "weighted_average"
    assert system.inputs[0].terms[0] == fj.Term("low", "bell", (0.5, 2, -1))
    assert system.inputs[0].terms[1] == fj.Term("high", "sigmoid", (8, 0))
    assert system.outputs[0].terms[1] == fj.Term("line", "linear", (2, -1))
    x = np.array([[0.25]])
    low = 1 / (1 + (1.25 / 0.5) ** 4)
    high = 1 / (1 + math.exp(-8 * 0.25))
    expected = (low * 1.5 + high * (2 * 0.25 - 1)) / (low + high)
    y = float(fj.evaluate(system, params, x)[0, 0])
    assert abs(y - expected) < 1e-5


# ------------------------------------------------------------------------ bad input
def error_of(text) -> FormatError:
    with pytest.raises(FormatError) as info:
        fllio.loads(text, "bad.fll")
    return info.value


def line_of(text: str, fragment: str) -> int:
    for n, line in enumerate(text.splitlines(), start=1):
        if fragment in line:
            return n
    raise AssertionError(fragment)


def test_truncated_file_names_the_end_and_what_was_expected():
    cut = HAND_WRITTEN[: HAND_WRITTEN.index("RuleBlock:")]
    e = error_of(cut)
    assert e.line == len(cut.splitlines())
    assert "RuleBlock" in e.reason and "file ends" in e.reason
    assert str(e).startswith("bad.fll, line ")
    e = error_of(HAND_WRITTEN[: HAND_WRITTEN.index("OutputVariable:")])
    assert "OutputVariable" in e.reason and "file ends" in e.reason
    # A RuleBlock with no rules yet loads (nothing fires: every output its default).
    system, _ = fllio.loads(HAND_WRITTEN[: HAND_WRITTEN.index("  rule:")])
    assert system.n_rules == 0


@pytest.mark.parametrize(
    "old, new, expected",
    [
        ("Gaussian 10.000 1.500", "Wavy 10.000 1.500", "Wavy is not supported"),
        ("Gaussian 10.000 1.500", "Discrete 1 0 0 1", "non-decreasing x"),
        ("Gaussian 10.000 1.500", "Discrete 0 1 1 0 0.5", "height 0.5"),
        ("Gaussian 10.000 1.500", "Gaussian 10.000", "Gaussian takes 2 parameters"),
        ("Gaussian 10.000 1.500", "Gaussian 10 1.5 0.5", "height 0.5"),
        ("tip is average with", "tip is medium with", "no term 'medium'"),
        (
            "service is good then",
            "servce is good then",
            "no input or output variable 'servce'",
        ),
        ("then tip is cheap", "then tip is any cheap", "hedge 'any'"),
        ("service is good then", "service is slightly good then", "'slightly'"),
        ("service is good then", "service is very then", "hedge 'very'"),
        ("then tip is cheap", "then tip is not cheap", "in a consequent"),
        (
            "service is poor or food is rancid",
            "service is poor and food is rancid and service is good",
            "names 'service' twice in one conjunction",
        ),
        ("(service is excellent)", "(service is excellent", "unbalanced parentheses"),
        ("with 0.75", "with 1.5", "weight must be in [0, 1]"),
        ("Centroid 200", "Centroid many", "resolution 'many'"),
        ("Centroid 200", "Tsukamoto", "defuzzifier 'Tsukamoto' is not supported"),
        ("conjunction: Minimum", "conjunction: EinsteinSum", "'EinsteinSum'"),
        ("accumulation: Maximum", "accumulation: Minimum", "'Minimum'"),
        ("  range: 0 10", "  range: 10 0", "finite lo <= hi"),
        ("  range: 0 10", "  range: 0 10\n  enabled: false", "disabled input 'food'"),
        ("  range: 0 10", "  range: 0 10\n  colour: red", "'colour' is not a key"),
        ("Trapezoid 7 9 inf inf", "SShape 9 7", "non-decreasing"),
        ("term: cheap Triangle", "term: cheap Constant 5 #", "Takagi-Sugeno output"),
        ("activation: Minimum", "activation: Sometimes 2", "activation 'Sometimes 2'"),
        ("activation: Minimum", "activation: Highest two", "rules 'two' is not valid"),
    ],
)
def test_bad_input_names_the_line(old, new, expected):
    assert old in HAND_WRITTEN
    text = HAND_WRITTEN.replace(old, new, 1)
    e = error_of(text)
    assert expected in e.reason
    last_new_line = new.split("\n")[-1].split("#")[0].strip()
    assert e.line == line_of(text, last_new_line)


def test_an_output_in_a_premise_reads_its_activation_so_far():
    chained = HAND_WRITTEN + (
        "  rule: if tip is cheap then tip is average\n"  # an output as a premise
    )
    system, _ = fllio.loads(chained)
    cheap = system.outputs[0].term_names.index("cheap")
    assert system.chained_clauses[-1] == ((0, cheap, False, ()),)
    assert not any(system.chained_clauses[:-1])


def test_nothing_half_loaded_and_file_errors_name_the_path(tmp_path):
    path = tmp_path / "broken.fll"
    path.write_text(HAND_WRITTEN.replace("Gaussian 10.000 1.500", "Gaussian 10"))
    with pytest.raises(FormatError, match=r"broken\.fll, line 11: term 'excellent'"):
        load_fll(path)


def test_a_check_of_the_whole_system_names_the_variable_s_block():
    # Refused by the system, not by its block: the error names the output's line.
    text = HAND_WRITTEN.replace("range: 0.000 30.000", "range: 0 0")
    e = error_of(text)
    assert "no width to defuzzify over" in e.reason
    assert e.line == line_of(text, "OutputVariable: tip")


def test_a_parameter_too_large_for_float32_names_its_variable():
    """Valid in fuzzylite's doubles, 1e80 does not fit the default float32: the
    load is a FormatError at the variable's line, and loads in float64."""
    text = HAND_WRITTEN.replace("Gaussian 5.000 1.500 1.0", "Gaussian 1e80 1.500 1.0")
    e = error_of(text)
    assert e.line == line_of(text, "InputVariable:    service")
    assert "1e+80 does not fit float32" in e.reason and "float64" in e.reason
    with jax.enable_x64(True):
        _, params = fllio.loads(text)
        assert params.inputs["service"]["good"].dtype == jnp.float64
