"""fuzzylite's activation methods (fuzzyjax.activation): each on random strengths
against a Python loop written from fuzzylite's definitions, and whole engines
against pyfuzzylite; .fll reads and writes them, .fis and C refuse them."""

from __future__ import annotations

from dataclasses import replace

import fuzzylite as fl
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
from fuzzyjax.activation import COMPARISONS, Activation, activate
from fuzzyjax.io import dumps_c
from fuzzyjax.io import fis as fisio
from fuzzyjax.io import fll as fllio

SETTINGS = [
    Activation("general"),
    Activation("proportional"),
    Activation("threshold", threshold=0.3, comparison=">="),
    Activation("threshold", threshold=0.5, comparison="<"),
    Activation("first", rules=2, threshold=0.2),
    Activation("last", rules=2),
    Activation("highest", rules=2),
    Activation("lowest", rules=3),
]


def reference(a: Activation, row):
    """One row, rule by rule, as fuzzylite's activation methods do."""
    out = np.zeros_like(row)
    positive = [r for r in range(len(row)) if row[r] > 0]
    if a.method == "general":
        return row.copy()
    if a.method == "proportional":
        total = sum(row[r] for r in positive)
        for r in positive:
            out[r] = row[r] / total
        return out
    if a.method == "threshold":
        keep = [
            r for r in range(len(row)) if COMPARISONS[a.comparison](row[r], a.threshold)
        ]
    elif a.method in ("first", "last"):
        order = positive if a.method == "first" else positive[::-1]
        keep = [r for r in order if row[r] >= a.threshold][: a.rules]
    else:
        key = (
            (lambda r: (-row[r], r))
            if a.method == "highest"
            else (lambda r: (row[r], r))
        )
        keep = sorted(positive, key=key)[: a.rules]
    for r in keep:
        out[r] = row[r]
    return out


@pytest.mark.parametrize("a", SETTINGS, ids=lambda a: f"{a.method}-{a.comparison}")
def test_activation_matches_its_definition(a):
    rng = np.random.default_rng(0)
    s = rng.uniform(0, 1, (40, 6))
    s[rng.uniform(size=s.shape) < 0.3] = 0.0  # rules that do not fire
    s[5] = 0.0
    s[6, :3] = s[6, 3]  # ties
    ours = np.asarray(activate(a, jnp.asarray(s)))
    expected = np.stack([reference(a, row) for row in s])
    np.testing.assert_allclose(ours, expected, rtol=1e-6)
    g = jax.grad(lambda s: jnp.sum(activate(a, s) ** 2))(jnp.asarray(s))
    assert np.isfinite(np.asarray(g)).all()


def engine(a: Activation):
    x = fj.Variable(
        "x",
        (0.0, 1.0),
        tuple(
            fj.Term(f"t{k}", "triangle", (k / 4 - 0.3, k / 4, k / 4 + 0.3))
            for k in range(5)
        ),
    )
    y = fj.Variable(
        "y",
        (0.0, 1.0),
        (fj.Term("a", "gaussian", (0.2, 0.1)), fj.Term("b", "ramp", (0.4, 1.0))),
    )
    rules = [f"if x is t{k} then y is {'ab'[k % 2]}" for k in range(5)]
    rules.append("if x is not t2 then y is a with 0.6")
    # one setting with product AND and implication (which would otherwise take the
    # log-space firing, relative to the largest strength)
    product = a in (Activation("proportional"), Activation("highest", rules=2))
    return fj.FuzzySystem(
        (x,),
        (y,),
        rules,
        resolution=150,
        grid="midpoints",
        activation=a,
        **(dict(and_method="product", implication="product") if product else {}),
    )


@pytest.mark.parametrize("a", SETTINGS, ids=lambda a: f"{a.method}-{a.comparison}")
def test_engine_matches_pyfuzzylite(a, monkeypatch):
    monkeypatch.setattr(fl.lib, "abs_tolerance", 0.0)
    system = engine(a)
    with jax.enable_x64(True):
        params = system.init_params(jnp.float64)
        text = fllio.dumps(system, params)
        assert fllio.loads(text)[0] == system
        x = np.linspace(-0.05, 1.05, 45)[:, None]
        ours = np.asarray(fj.evaluate(system, params, x))[:, 0]
    fle = fl.FllImporter().from_string(text)
    theirs = []
    for v in x[:, 0]:
        fle.input_variables[0].value = float(v)
        fle.process()
        theirs.append(fle.output_variables[0].value)
    theirs = np.array(theirs)
    fired = ~np.isnan(theirs)
    assert fired.sum() > 30
    np.testing.assert_allclose(ours[fired], theirs[fired], atol=1e-9)
    np.testing.assert_array_equal(ours[~fired], 0.5)  # the midpoint default


def test_formats_without_activation_methods_refuse_them():
    system = engine(Activation("highest", rules=2))
    with pytest.raises(ValueError, match="activation 'highest'"):
        fisio.dumps(system, system.init_params())
    # C writes them (tests/test_io_c.py compiles and runs every method)
    assert "activation: highest" in dumps_c(system, system.init_params()).source
    with pytest.raises(ValueError, match="activation"):
        fj.type2.Type2System(system)
    assert fj.FuzzySystem(
        system.inputs, system.outputs, system.rules, activation="proportional"
    ).activation == Activation("proportional")
    with pytest.raises(ValueError, match="'sometimes' is not one of"):
        replace(system, activation=Activation("sometimes"))
    bad = fllio.dumps(system, system.init_params()).replace("Highest 2", "Highest x")
    with pytest.raises(fj.io.FormatError, match="rules 'x' is not valid"):
        fllio.loads(bad)
