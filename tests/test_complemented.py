"""Complemented consequents, MATLAB's negated ones (a negative output index in a
Mamdani .fis rule: the rule implies with ``1 - mu``, the complement of the set):
they load, agree with an independent evaluation with MATLAB's semantics
(``matlab_reference``) for small and large rule bases and every aggregation path,
save back to .fis, export to C, read and write as rule text, and are refused by
name where they have no meaning (Sugeno, .fll, interval type-2)."""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _c_build import build, c_compilers
from matlab_reference import evalfis, read

import fuzzyjax as fj
from fuzzyjax import type2
from fuzzyjax.io import fis as fisio
from fuzzyjax.io import fll as fllio
from fuzzyjax.rules import parse_rule

HEAD = """[System]
Name='complements'
Type='mamdani'
Version=2.0
NumInputs=2
NumOutputs=2
NumRules={n}
AndMethod='{and_}'
OrMethod='max'
ImpMethod='{imp}'
AggMethod='{agg}'
DefuzzMethod='centroid'

[Input1]
Name='x1'
Range=[0 10]
NumMFs=3
MF1='low':'trimf',[-5 0 5]
MF2='mid':'trimf',[0 5 10]
MF3='high':'trapmf',[5 8 10 12]

[Input2]
Name='x2'
Range=[0 10]
NumMFs=2
MF1='small':'gaussmf',[2.5 0]
MF2='large':'gaussmf',[2.5 10]

[Output1]
Name='y'
Range=[0 10]
NumMFs=3
MF1='a':'trimf',[0 2 4]
MF2='b':'trapmf',[3 4 6 7]
MF3='c':'gaussmf',[1.2 8]

[Output2]
Name='u'
Range=[-1 1]
NumMFs=2
MF1='neg':'trimf',[-1 -1 0.2]
MF2='pos':'trimf',[-0.2 1 1]

[Rules]
"""

SMALL = [
    "1 1, -2 1 (1) : 1",
    "2 0, 1 -2 (1) : 1",
    "3 -2, -3 0 (0.8) : 1",
    "-1 2, 3 2 (1) : 2",
    "2 2, -1 -1 (0.6) : 1",
]
METHODS = [
    ("min", "min", "max"),
    ("prod", "prod", "sum"),
    ("min", "min", "probor"),
    ("min", "min", "sum"),
    ("prod", "min", "max"),
]


def _large(n: int, seed: int = 0) -> list[str]:
    """``n`` random rules, about a third of the consequents complemented: enough
    for the gathered firing and the binned aggregation (``fuzzyjax.aggregation``)."""
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(n):
        ins = [int(rng.integers(1, 4)) * rng.choice([1, 1, -1]), rng.integers(0, 3)]
        outs = [int(rng.integers(1, 4)), int(rng.integers(1, 3))]
        outs = [k * int(rng.choice([1, 1, -1])) for k in outs]
        w = rng.choice([1.0, 0.5])
        rows.append(f"{ins[0]} {ins[1]}, {outs[0]} {outs[1]} ({w}) : 1")
    return rows


def _text(rows, methods=METHODS[0]) -> str:
    and_, imp, agg = methods
    return HEAD.format(n=len(rows), and_=and_, imp=imp, agg=agg) + "\n".join(rows)


def _inputs(rows=300, seed=1):
    x = np.random.default_rng(seed).uniform(0, 10, (rows, 2))
    x[:5] = [[0, 0], [5, 5], [10, 10], [8, 2.5], [2.5, 10]]  # knots, and the ends
    return x


def _outputs(text, x, dtype):
    system, _ = fisio.loads(text)
    with jax.enable_x64(dtype == jnp.float64):
        return np.asarray(fj.evaluate(system, system.init_params(dtype), x))


@pytest.mark.parametrize("methods", METHODS, ids="-".join)
@pytest.mark.parametrize("size", ["small", "large"])
def test_agrees_with_matlab_semantics(methods, size):
    rows = SMALL if size == "small" else _large(90)
    text = _text(rows, methods)
    system, _ = fisio.loads(text)
    assert any(r.complemented for r in system.rules)
    x = _inputs()
    want = evalfis(read(text), x)
    span = np.array([10.0, 2.0])
    got64 = _outputs(text, x, jnp.float64)
    np.testing.assert_array_less(np.abs(got64 - want) / span, 1e-9)
    got32 = _outputs(text, x.astype(np.float32), jnp.float32)
    np.testing.assert_array_less(np.abs(got32 - want) / span, 1e-4)


def test_the_complement_changes_the_output():
    """Read as the plain set, the same rules give other numbers (the reference
    itself is not blind to the sign)."""
    x = _inputs(50)
    negated = evalfis(read(_text(SMALL)), x)
    plain = evalfis(read(_text([r.replace("-", "") for r in SMALL])), x)
    assert np.abs(negated - plain).max() > 0.5
    np.testing.assert_allclose(
        _outputs(_text(SMALL), x, jnp.float64), negated, rtol=0, atol=1e-12
    )


def test_no_fast_path_takes_a_complemented_output():
    system, params = fisio.loads(_text(SMALL, ("min", "min", "sum")))
    assert all(system.has_complements(o) for o in range(2))
    assert not fj.closed_form.reach(system, 0)
    x = jnp.asarray(_inputs(40), jnp.float32)
    grid = fj.evaluate(system, params, x, closed_form=False)
    np.testing.assert_array_equal(
        np.asarray(fj.evaluate(system, params, x, closed_form=True)), np.asarray(grid)
    )
    # Prepared, the complemented sets are sampled in a program of their own: on jax
    # 0.10 bit for bit, on jax 0.12 one output in 80 differed in its last bit.
    np.testing.assert_allclose(
        np.asarray(fj.evaluate(system, fj.prepare(system, params), x)),
        np.asarray(grid),
        rtol=2.5e-7,
    )
    with pytest.raises(ValueError):
        fj.continuous_centroid(system, params, x)


def test_gradients_are_finite_and_match_finite_differences():
    system, _ = fisio.loads(_text(SMALL))
    # (random rows, distinct weights: no two activations tie; two rules of equal
    # strength and weight concluding overlapping sets are a kink of max)
    with jax.enable_x64(True):
        params = system.init_params(jnp.float64)
        x = jnp.asarray(np.random.default_rng(4).uniform(0, 10, (64, 2)))
        f = lambda w: fj.evaluate(system, params._replace(rule_weights=w), x).sum()  # noqa: E731
        w = params.rule_weights * jnp.linspace(0.513, 0.937, len(system.rules))
        g = jax.grad(f)(w)
        assert np.isfinite(np.asarray(g)).all()
        h = 1e-6
        for r in range(len(system.rules)):
            e = jnp.zeros_like(w).at[r].set(h)
            fd = (f(w + e) - f(w - e)) / (2 * h)
            np.testing.assert_allclose(float(g[r]), float(fd), rtol=1e-4, atol=1e-6)


@pytest.mark.parametrize("size", ["small", "large"])
def test_fis_round_trip_keeps_the_complements(size):
    rows = SMALL if size == "small" else _large(70, seed=2)
    system, params = fisio.loads(_text(rows, ("min", "min", "probor")))
    text = fisio.dumps(system, params)
    again, params2 = fisio.loads(text)
    for a, b in zip(again.rules, system.rules, strict=True):
        assert (a.antecedent, a.consequent, a.complemented) == (
            b.antecedent,
            b.consequent,
            b.complemented,
        )
    if size == "small":  # (the first rule, as the file writes it)
        written = [line for line in text.splitlines() if line.endswith(": 1")]
        assert written[0].startswith("1 1, -2 1")
    x = jnp.asarray(_inputs(80), jnp.float32)
    np.testing.assert_array_equal(
        np.asarray(fj.evaluate(again, params2, x)),
        np.asarray(fj.evaluate(system, params, x)),
    )


def test_rule_text_spells_the_complement():
    rule = parse_rule("if x1 is low then y is very complement b and u is complement")
    assert rule.complemented == (True, False)
    assert rule.consequent == (("y", "b"), ("u", "complement"))
    assert rule.consequent_hedges == (("very",), ())
    assert parse_rule(str(rule)) == rule
    assert str(rule) == "if x1 is low then y is very complement b and u is complement"
    system, _ = fisio.loads(_text(SMALL))
    for r in system.rules:
        assert parse_rule(str(r)) == r
    with pytest.raises(ValueError, match="cannot read clause"):
        parse_rule("if x1 is complement low then y is b")
    with pytest.raises(ValueError, match="complemented has 2 entries for 1"):
        fj.Rule((("x1", "low", False),), (("y", "b"),), complemented=(True, False))


def test_refused_where_it_has_no_meaning():
    system, params = fisio.loads(_text(SMALL))
    with pytest.raises(ValueError, match="cannot write .fll: rule .* complement"):
        fllio.dumps(system, params)
    with pytest.raises(ValueError, match="complemented set"):
        type2.Type2System(system)
    terms = lambda v: tuple(  # noqa: E731
        fj.Term(t.name, "constant", (float(k),)) for k, t in enumerate(v.terms)
    )
    outputs = tuple(dataclasses.replace(v, terms=terms(v)) for v in system.outputs)
    with pytest.raises(ValueError, match="Sugeno output has no set to complement"):
        dataclasses.replace(
            system, kind="sugeno", outputs=outputs, defuzzifier="weighted_average"
        )
    sugeno_text = (
        _text(["1 1, -1 (1) : 1"])
        .replace("Type='mamdani'", "Type='sugeno'")
        .replace("NumOutputs=2", "NumOutputs=1")
        .replace("DefuzzMethod='centroid'", "DefuzzMethod='wtaver'")
        .split("[Output1]")[0]
    )
    sugeno_text += (
        "[Output1]\nName='y'\nRange=[0 10]\nNumMFs=1\nMF1='a':'constant',[1]\n\n"
        "[Rules]\n1 1, -1 (1) : 1\n"
    )
    with pytest.raises(fj.io.FormatError, match=r"line \d+: negated consequent"):
        fisio.loads(sugeno_text)


@pytest.mark.skipif(not c_compilers(), reason="no C compiler")
def test_c_export_implies_the_complements(tmp_path):
    with jax.enable_x64(True):
        cases = []
        for rows, methods in ((SMALL, METHODS[0]), (_large(80), METHODS[2])):
            system, _ = fisio.loads(_text(rows, methods))
            cases.append((system, system.init_params(jnp.float64)))
        driver = build(cases, "double", c_compilers()[0], tmp_path)
        x = _inputs(120, seed=5)
        for i, (system, params) in enumerate(cases):
            ours = np.asarray(fj.evaluate(system, params, jnp.asarray(x)))
            np.testing.assert_allclose(driver.run(i, x), ours, rtol=0, atol=1e-12)
        source = (tmp_path / "s0.c").read_text()
        assert "complement of b" in source
