"""Hedges (fuzzyjax.hedges) in rule premises and conclusions, against pyfuzzylite:
each hedge, engines that use them, rule text, .fll and .fis (fuzzylite's index
codes), and the exporters that refuse them."""

from __future__ import annotations

from dataclasses import replace
from functools import partial

import fuzzylite as fl
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from compiled import evaluate_and_gradient

import fuzzyjax as fj
from fuzzyjax.hedges import HEDGES
from fuzzyjax.io import dumps_c
from fuzzyjax.io import fis as fisio
from fuzzyjax.io import fll as fllio

FUZZYLITE = {
    "very": fl.Very,
    "somewhat": fl.Somewhat,
    "extremely": fl.Extremely,
    "seldom": fl.Seldom,
    "not": fl.Not,
    "any": fl.Any,
}
D = np.concatenate(
    [
        [0.0, 1e-300, 1e-9, 0.5 - 1e-12, 0.5, 0.5 + 1e-12, 1.0 - 1e-12, 1.0],
        np.random.default_rng(0).uniform(0, 1, 100),
    ]
)


@partial(jax.jit, static_argnums=0)
def hedge_and_gradient(name, d):
    """The hedge at ``d`` and its derivative there, from one compiled program."""
    return HEDGES[name](d), jax.vmap(jax.grad(HEDGES[name]))(d)


@pytest.mark.parametrize("name", sorted(HEDGES))
def test_hedge_matches_fuzzylite_with_finite_gradients(name):
    theirs = FUZZYLITE[name]()
    expected = np.array([theirs.hedge(float(d)) for d in D])
    with jax.enable_x64(True):
        ours, grad = hedge_and_gradient(name, jnp.asarray(D))
    np.testing.assert_allclose(np.asarray(ours), expected, rtol=1e-12, atol=1e-15)
    assert np.isfinite(np.asarray(grad)).all()
    grad32 = hedge_and_gradient(name, jnp.float32(D))[1]
    assert np.isfinite(np.asarray(grad32)).all()


def hedged_system(kind):
    x = fj.Variable(
        "x",
        (0.0, 1.0),
        (fj.Term("lo", "ramp", (1.0, 0.0)), fj.Term("hi", "sshape", (0.0, 1.0))),
    )
    z = fj.Variable(
        "z",
        (0.0, 1.0),
        (
            fj.Term("a", "triangle", (0.0, 0.3, 0.8)),
            fj.Term("b", "gaussian", (1.0, 0.4)),
        ),
    )
    if kind == "sugeno":
        terms = (
            fj.Term("p", "constant", (0.1,)),
            fj.Term("q", "linear", (0.5, -0.2, 0.6)),
        )
        options = dict(kind="sugeno", defuzzifier="weighted_average")
    else:
        terms = (
            fj.Term("p", "triangle", (0.0, 0.2, 0.6)),
            fj.Term("q", "ramp", (0.3, 1.0)),
        )
        options = dict(resolution=200, grid="midpoints", aggregation="max")
    y1 = fj.Variable("y1", (0.0, 1.0), terms)
    y2 = fj.Variable("y2", (0.0, 1.0), terms)
    rules = [
        "if x is not extremely lo and z is very a then y1 is somewhat p and y2 is q",
        "if x is seldom hi or z is not b then y1 is q and y2 is extremely p",
        "if x is very very hi then y1 is very q and y2 is p",
        "if z is somewhat b then y1 is p with 0.6",
    ]
    return fj.FuzzySystem((x, z), (y1, y2), rules, **options)


def conclusions(rule):
    """A rule's premise and its conclusions with their hedges, in any order."""
    parts = (
        rule.consequent[k] + (rule.conclusion_hedges(k),)
        for k in range(len(rule.consequent))
    )
    return rule.antecedent, rule.hedges, sorted(parts)


@pytest.mark.parametrize("kind", ["mamdani", "sugeno", "sugeno-product"])
def test_engine_with_hedges_matches_pyfuzzylite(kind, monkeypatch):
    """save_fll's text run by pyfuzzylite, against fj.evaluate (float64); the
    conclusions' hedges are written so that fuzzylite's carrying of one
    conclusion's hedges to the next gives each its own."""
    monkeypatch.setattr(fl.lib, "abs_tolerance", 0.0)
    system = hedged_system(kind.split("-")[0])
    if kind == "sugeno-product":  # (not the log-space firing: hedges need degrees)
        system = replace(system, and_method="product")
    with jax.enable_x64(True):
        params = system.init_params(jnp.float64)
        text = fllio.dumps(system, params)
        assert "y1 is very q and y2 is p" not in text  # p carries q's 'very'
        loaded = fllio.loads(text)[0]
        assert [conclusions(r) for r in loaded.rules] == [
            conclusions(r) for r in system.rules
        ]  # (the conclusions written fewest hedges first)
        x = np.random.default_rng(3).uniform(-0.1, 1.1, (50, 2))
        ours = np.asarray(fj.evaluate(system, params, x))
    engine = fl.FllImporter().from_string(text)
    theirs = np.empty_like(ours)
    for r, row in enumerate(x):
        for v, value in zip(engine.input_variables, row, strict=True):
            v.value = float(value)
        engine.process()
        theirs[r] = [v.value for v in engine.output_variables]
    fired = ~np.isnan(theirs)
    assert fired.mean() > 0.8
    np.testing.assert_allclose(ours[fired], theirs[fired], atol=1e-9)


def test_gradients_are_finite():
    system = hedged_system("mamdani")
    params = system.init_params()
    x = jnp.array([[0.0, 0.0], [1.0, 1.0], [0.5, 0.3], [0.99, 0.01]])
    y, g = evaluate_and_gradient(system, params, x)
    assert np.isfinite(np.asarray(y)).all()
    assert all(
        np.isfinite(np.asarray(leaf)).all() for leaf in jax.tree_util.tree_leaves(g)
    )


def test_rule_text_round_trips():
    system = hedged_system("mamdani")
    for rule in system.rules:
        assert fj.parse_rule(str(rule)) == rule
    rule = fj.parse_rule("if x is not very very lo then y is extremely p")
    assert rule.antecedent == (("x", "lo", True),)
    assert rule.hedges == (("very", "very"),)
    assert rule.consequent_hedges == (("extremely",),)
    # a term may be named like a hedge: the last word is the term
    assert fj.parse_rule("if x is very very then y is p").antecedent == (
        ("x", "very", False),
    )
    with pytest.raises(ValueError, match="unknown hedge 'slightly'"):
        fj.Rule((("x", "lo", False),), (("y", "p"),), hedges=(("slightly",),))


def test_fis_codes_hedges_as_fuzzylite_does():
    base = hedged_system("sugeno")

    def system(*rules):
        return replace(base, rules=rules)

    good = system(
        "if x is not extremely lo and z is very a then y1 is q and y2 is somewhat p",
        "if x is very very hi then y1 is very q and y2 is very p",
        "if z is seldom b then y2 is p",
    )
    params = good.init_params()
    with pytest.raises(ValueError, match="fuzzylite_mfs=True"):
        fisio.dumps(good, params)
    text = fisio.dumps(good, params, fuzzylite_mfs=True)
    # not extremely lo, very a; q, somewhat p / very very hi; very q, p (carried)
    assert "-1.30 1.20, 2 1.05 (1) : 1" in text
    assert "2.40 0, 2.20 1 (1) : 1" in text
    assert "0 2.01, 0 1 (1) : 1" in text
    assert fisio.loads(text)[0].rules == good.rules
    for rule, match in (
        ("if x is somewhat very lo then y1 is p", "no .fis code"),
        ("if x is lo then y1 is somewhat q and y2 is p", "do not end with"),
    ):
        bad = system(rule)
        with pytest.raises(ValueError, match=match):
            fisio.dumps(bad, bad.init_params(), fuzzylite_mfs=True)


def test_exporters_that_cannot_say_hedges_refuse():
    system = hedged_system("mamdani")
    # C writes them (tests/test_io_c.py compiles and runs every hedge)
    assert "fj_h_" in dumps_c(system, system.init_params()).source
    with pytest.raises(ValueError, match="hedges"):
        fj.type2.Type2System(system)
    uneven = fj.FuzzySystem(
        system.inputs,
        system.outputs,
        [
            fj.Rule(
                (("x", "lo", False),),
                (("y1", "p"), ("y2", "q")),
                consequent_hedges=(("very",), ("somewhat",)),
            )
        ],
    )
    with pytest.raises(ValueError, match="do not end with"):
        fllio.dumps(uneven, uneven.init_params())
