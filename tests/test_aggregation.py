"""Min-implied sets aggregated from binned activations (fuzzyjax.aggregation) equal
the rule-by-rule fold (inference.aggregate_sets), for every aggregation it covers,
on activations and sets with exact zeros, ones and ties, and inside fj.evaluate."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from compiled import evaluate_and_gradient

import fuzzyjax as fj
from fuzzyjax import aggregation, firing, gathered, inference
from fuzzyjax.norms import SNORMS

NORMS = (*aggregation.GENERATORS, *aggregation.BY_LARGEST)


def random_system(norm, n_rules=96, seed=0):
    """Three inputs of four triangles (peaks at 0 and 1 included), random AND / OR
    rules of 1-3 clauses, some negated, weights 1 or 0.5; five output triangles."""
    rng = np.random.default_rng(seed)

    def triangles(n):
        return tuple(
            fj.Term(
                f"t{k}", "triangle", (k / (n - 1) - 0.4, k / (n - 1), k / (n - 1) + 0.4)
            )
            for k in range(n)
        )

    inputs = tuple(fj.Variable(f"x{i}", (0.0, 1.0), triangles(4)) for i in range(3))
    rules = []
    for _ in range(n_rules):
        used = sorted(rng.choice(3, int(rng.integers(1, 4)), replace=False))
        clauses = tuple(
            (f"x{i}", f"t{rng.integers(4)}", bool(rng.random() < 0.15)) for i in used
        )
        rules.append(
            fj.Rule(
                clauses,
                (("y", f"t{rng.integers(5)}"),),
                "or" if rng.random() < 0.2 else "and",
                float(rng.choice([1.0, 1.0, 0.5])),
            )
        )
    output = fj.Variable("y", (0.0, 1.0), triangles(5))
    return fj.FuzzySystem(
        inputs, (output,), tuple(rules), aggregation=norm, resolution=51
    )


def rule_by_rule(system, activation, sets):
    """The fold, on per-item sets."""
    terms = np.array([k for k, _ in firing.items(system, 0)])
    return inference.aggregate_sets(system, activation, sets[terms])


def python_fold(system, activation, sets):
    """A Python loop over the rules in float64: each rule's min-implied set, folded
    with the aggregation."""
    norm = SNORMS[system.aggregation]
    agg = None
    for p, (k, _) in enumerate(firing.items(system, 0)):
        implied = np.minimum(activation[:, p : p + 1], sets[k][None, :].astype(float))
        agg = implied if agg is None else np.asarray(norm(agg, implied))
    return agg


@pytest.mark.parametrize("norm", NORMS)
def test_binned_aggregation_equals_the_fold(norm):
    system = random_system(norm)
    assert aggregation.applies(system, 0)
    n = len(firing.items(system, 0))
    rng = np.random.default_rng(2)
    # activations: exact 0 and 1, ties, small values (so sums stay below 1 at times)
    a = rng.choice([0.0, 1.0, 0.25, 0.5], (16, n)) * (rng.random((16, n)) < 0.5)
    a = np.where(rng.random((16, n)) < 0.5, a, rng.random((16, n)) * 0.03)
    a[0] = 0.0  # nothing fires
    a[1] = 0.0
    a[1, 5] = 0.7  # one rule fires
    a[2] = 1.0  # everything saturates
    sets = rng.choice([0.0, 1.0, 0.5, 0.25], (5, 51))
    sets = np.where(rng.random((5, 51)) < 0.5, sets, rng.random((5, 51)))
    a, sets = jnp.asarray(a, jnp.float32), jnp.asarray(sets, jnp.float32)
    fast = jax.jit(aggregation.aggregate, static_argnums=(0, 1))(system, 0, a, sets)
    with jax.enable_x64(True):
        slow = python_fold(system, np.asarray(a, np.float64), np.asarray(sets))
    np.testing.assert_allclose(np.asarray(fast), slow, rtol=2e-5, atol=2e-6)
    assert slow.std() > 0.01  # (not a constant)
    g = jax.grad(lambda a: aggregation.aggregate(system, 0, a, sets).sum())(a)
    assert np.isfinite(np.asarray(g)).all()
    if norm in ("sum", "probor"):  # gradients: the fold's, away from ties
        a = jnp.asarray(rng.random((4, n)) * 0.01, jnp.float32)  # sums below 1
        sets = jnp.asarray(
            rng.uniform(0.001, 0.02, (5, 51)), jnp.float32
        )  # a < m, a > m
        cotangent = jnp.asarray(rng.normal(size=(4, 51)), jnp.float32)

        def grad(f):
            return jax.grad(lambda a, m: (f(system, 0, a, m) * cotangent).sum(), (0, 1))

        # (the fold's gradient op by op: compiled, its 96 unrolled steps took a minute)
        grads = [
            jax.jit(grad(aggregation.aggregate))(a, sets),
            grad(lambda s, o, a, m: rule_by_rule(s, a, m))(a, sets),
        ]
        for fast, fold in zip(*grads, strict=True):
            assert np.abs(np.asarray(fold)).max() > 1e-3
            np.testing.assert_allclose(
                np.asarray(fast), np.asarray(fold), rtol=1e-4, atol=1e-5
            )


@pytest.mark.parametrize("norm", ("probor", "drastic_sum"))
def test_evaluate_takes_it_with_the_fold_s_values(norm):
    system = random_system(norm, seed=1)
    params = system.init_params()
    rng = np.random.default_rng(3)
    x = rng.uniform(-0.1, 1.1, (40, 3)).astype(np.float32)
    x[:4] = rng.choice([0.0, 1.0], (4, 3))  # degrees of exactly 1
    x[5, 1] = np.nan

    @jax.jit
    def folded(params, x):
        acts = gathered.activations(system, params.inputs, params.rule_weights, x)[0]
        z = inference.output_grid(system, 0, jnp.float32)
        degrees, order = firing.sample_terms(system.outputs[0], params.outputs["y"], z)
        return rule_by_rule(system, acts, degrees.T[np.argsort(order)])

    sets = fj.aggregated_output(system, params, x).membership[:, 0]
    np.testing.assert_allclose(
        np.asarray(sets),
        np.asarray(folded(params, jnp.asarray(x))),
        rtol=2e-6,
        atol=2e-6,
    )
    y, g = evaluate_and_gradient(system, params, jnp.asarray(x))
    assert np.isfinite(np.asarray(y)).all()
    assert all(np.isfinite(np.asarray(leaf)).all() for leaf in jax.tree.leaves(g))
