"""The batch-innermost log-space firing of large product-AND rule bases
(fuzzyjax.log_firing by rows) against its batch-outermost form
(log_firing.relative_by_batch) and, for 20-degree products that underflow float32,
against a float64 Python loop over the rules: random systems with NOT and OR
clauses, weights 0, 1 and between, NaN inputs, two outputs, Sugeno and Mamdani;
values and gradients."""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from test_gathered_rows import _rows
from test_gathered_rows import random_system as hedged_system
from test_log_firing import N_INPUTS, anfis, loop_sugeno

import fuzzyjax as fj
from fuzzyjax import gathered, log_firing


def random_system(kind, seed=0, **operators):
    """``test_gathered_rows.random_system`` without hedges (those act on the
    strengths themselves: not in log space), 150 rules: two blocks of rules per
    batch block's worth of rows."""
    system = hedged_system(kind, seed, n_rules=150, **operators)
    rules = tuple(dataclasses.replace(r, hedges=()) for r in system.rules)
    return dataclasses.replace(system, rules=rules)


CASES = {
    "sugeno": ("sugeno", dict(defuzzifier="weighted_average")),
    "mamdani product/sum": (
        "mamdani",
        dict(or_method="probor", implication="product", aggregation="sum"),
    ),
    "mamdani product/max": ("mamdani", dict(implication="product")),
}


def _weights(system, params):
    """Rule weights with exact 0s and 1s among them."""
    w = np.asarray(params.rule_weights).copy()
    w[::7], w[3::11] = 0.0, 1.0
    return jnp.asarray(w, params.rule_weights.dtype)


by_rows = jax.jit(log_firing.relative_activations, static_argnums=0)
by_batch = jax.jit(log_firing.relative_by_batch, static_argnums=0)


@pytest.mark.parametrize("name", CASES)
def test_rows_form_equals_the_batch_form(name):
    kind, operators = CASES[name]
    system = random_system(kind, seed=len(name), and_method="product", **operators)
    assert log_firing.applies(system) and system.n_rules >= gathered.LARGE
    assert system.tables.is_or.any() and system.tables.negated.any()
    params = system.init_params()
    x = _rows(300, 4)  # two full blocks of gathered.ROWS and a padded one
    args = (params.inputs, _weights(system, params), x)
    expected, got = by_batch(system, *args), by_rows(system, *args)
    for o, (a, b) in enumerate(zip(expected, got, strict=True)):
        a, b = np.asarray(a), np.asarray(b)
        assert b.shape == a.shape == (300, len(gathered.items_of(system, o)))
        np.testing.assert_allclose(b, a, rtol=2e-6, atol=2e-7)
        assert (a.max(1) >= 1.0 - 1e-6).all()  # the largest rule's relative 1
    if name == "mamdani product/sum":  # (evaluate compiles slowly: one case)
        y = np.asarray(fj.evaluate(system, params, x))
        assert np.isfinite(y).all() and np.ptp(y[:, 0]) > 0.1


def test_rows_form_gradients_equal_the_batch_forms():
    system = random_system("sugeno", seed=3, and_method="product", **CASES["sugeno"][1])
    params = system.init_params()
    x = _rows(130, 5)  # a full block and a padded one
    args = (params.inputs, _weights(system, params), x)
    cot = [
        jnp.asarray(np.random.default_rng(o).normal(size=a.shape))
        for o, a in enumerate(by_batch(system, *args))
    ]

    def loss(f, *a):
        return sum(jnp.sum(c * v) for c, v in zip(cot, f(system, *a), strict=True))

    g_batch = jax.jit(
        jax.grad(lambda *a: loss(log_firing.relative_by_batch, *a), (0, 1, 2))
    )(*args)
    g_rows = jax.jit(
        jax.grad(lambda *a: loss(log_firing.relative_activations, *a), (0, 1, 2))
    )(*args)
    for a, b in zip(jax.tree.leaves(g_batch), jax.tree.leaves(g_rows), strict=True):
        a, b = np.asarray(a), np.asarray(b)
        assert np.isfinite(b).all()
        np.testing.assert_allclose(
            b, a, rtol=1e-4, atol=1e-5 * max(1.0, np.abs(a).max())
        )
    assert np.abs(np.asarray(g_rows[1])).max() > 0  # the weights' gradient


def test_large_anfis_products_of_twenty_degrees_in_float32():
    """70 rules of 20 product-ANDed Gaussian degrees each: every strength underflows
    float32 (``firing_strengths`` is 0), the outputs are the float64 loop's."""
    system = anfis("sugeno", n_rules=gathered.LARGE + 6, seed=4)
    assert log_firing.applies(system) and system.n_rules >= gathered.LARGE
    params = system.init_params()
    x = np.random.default_rng(6).uniform(-1.0, 1.0, (40, N_INPUTS))
    x = x.astype(np.float32)
    x[7] = np.nan
    strengths = np.asarray(fj.firing_strengths(system, params, x))
    ok = np.arange(40) != 7
    assert (strengths[ok].max(-1) == 0).all()  # underflow
    y = np.asarray(fj.evaluate(system, params, x))[:, 0]
    expected = loop_sugeno(system, x[ok])
    scale = np.abs(expected).max()
    np.testing.assert_allclose(y[ok], expected, rtol=0, atol=2e-5 * scale)
    assert y[7] == system.default_values()[0]


@pytest.mark.parametrize("and_method", ["min", "product"])
def test_no_rows_give_no_outputs(and_method):
    """A batch of 0 rows through the batch-innermost firing (min: gathered's,
    product: log_firing's): shape (0, n_outputs), no division by the block size."""
    system = random_system("sugeno", 1, and_method=and_method, **CASES["sugeno"][1])
    assert system.n_rules >= gathered.LARGE
    assert log_firing.applies(system) == (and_method == "product")
    y = fj.evaluate(system, system.init_params(), jnp.zeros((0, 4), jnp.float32))
    assert y.shape == (0, 2)
