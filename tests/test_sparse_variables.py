"""Inputs without terms (read only by Sugeno linear consequents, as in MATLAB's
slcp1) and one-point universes (fuzzylite's juggler): built, evaluated, written and
read back; refused where they have no meaning."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
from fuzzyjax.io import dumps_c
from fuzzyjax.io import fis as fisio
from fuzzyjax.io import fll as fllio


def linear_system():
    """y = 2 u - v + 1 where x is low, 3 where x is high; u and v have no terms."""
    x = fj.Variable(
        "x",
        (0.0, 1.0),
        (
            fj.Term("low", "triangle", (-1.0, 0.0, 1.0)),
            fj.Term("high", "triangle", (0.0, 1.0, 2.0)),
        ),
    )
    u, v = fj.Variable("u", (-1.0, 1.0), ()), fj.Variable("v", (2.0, 2.0), ())
    y = fj.Variable(
        "y",
        (0.0, 0.0),  # one point: a Sugeno output is not clipped to its range
        (
            fj.Term("line", "linear", (0.0, 2.0, -1.0, 1.0)),
            fj.Term("three", "constant", (3.0,)),
        ),
    )
    rules = ["if x is low then y is line", "if x is high then y is three"]
    return fj.FuzzySystem(
        (x, u, v), (y,), rules, kind="sugeno", defuzzifier="weighted_average"
    )


def test_inputs_without_terms_reach_linear_consequents():
    system = linear_system()
    params = system.init_params()
    rng = np.random.default_rng(0)
    x = np.column_stack(
        [rng.uniform(0, 1, 20), rng.uniform(-1, 1, 20), rng.uniform(1, 3, 20)]
    )
    low, high = 1.0 - x[:, 0], x[:, 0]
    expected = (low * (2 * x[:, 1] - x[:, 2] + 1) + high * 3.0) / (low + high)
    ours = np.asarray(fj.evaluate(system, params, x))[:, 0]
    np.testing.assert_allclose(ours, expected, rtol=1e-5, atol=1e-5)
    g = jax.grad(lambda p: jnp.sum(fj.evaluate(system, p, x)))(params)
    assert all(np.isfinite(np.asarray(a)).all() for a in jax.tree_util.tree_leaves(g))
    assert fj.fuzzify(system, params, jnp.asarray(x, jnp.float32))[1].shape == (20, 0)


def test_files_write_and_read_them_back():
    system = linear_system()
    params = system.init_params()
    assert fllio.loads(fllio.dumps(system, params))[0] == system
    assert fisio.loads(fisio.dumps(system, params))[0] == system


def test_where_they_have_no_meaning_they_are_refused():
    system = linear_system()
    # The C export reads such an input in the linear consequents only (its values
    # against fj.evaluate: tests/test_io_c.py, "termless-input").
    code = dumps_c(system, system.init_params())
    assert "_IN_u 1 /* u on [-1, 1]; no terms */" in code.header
    assert "mu1[" not in code.source
    with pytest.raises(ValueError, match="output 'y' has no terms"):
        fj.FuzzySystem(
            system.inputs[:1],
            (fj.Variable("y", (0.0, 1.0), ()),),
            ["if x is low then y is a"],
            kind="sugeno",
            defuzzifier="weighted_average",
        )
    point = fj.Variable("z", (1.0, 1.0), (fj.Term("a", "triangle", (0, 1, 2)),))
    with pytest.raises(ValueError, match="Mamdani output 'z'.* no width"):
        fj.FuzzySystem(system.inputs[:1], (point,), ["if x is low then z is a"])
    with pytest.raises(ValueError, match="lo <= hi"):
        fj.Variable("w", (1.0, 0.0), ())
