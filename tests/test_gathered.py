"""Large rule bases: the matrix form of the firing (fuzzyjax.gathered) gives the
values of the unrolled one (fuzzyjax.firing.activations), and fj.evaluate takes it
from gathered.LARGE rules on."""

from __future__ import annotations

import itertools

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from compiled import evaluate_and_gradient

import fuzzyjax as fj
from fuzzyjax import firing, gathered


def grid_system(kind, **operators):
    """Three inputs of four terms, every combination a rule (64 = LARGE), some
    negated, some OR, weights below 1; each output term concluded by many rules."""
    rng = np.random.default_rng(0)
    inputs = tuple(
        fj.Variable(
            f"x{i}",
            (0.0, 1.0),
            tuple(
                fj.Term(f"t{k}", "triangle", (k / 3 - 0.4, k / 3, k / 3 + 0.4))
                for k in range(4)
            ),
        )
        for i in range(3)
    )
    shape = "constant" if kind == "sugeno" else "triangle"
    terms = tuple(
        fj.Term(
            f"c{j}",
            shape,
            (j / 4,) if kind == "sugeno" else (j / 4 - 0.3, j / 4, j / 4 + 0.3),
        )
        for j in range(5)
    )
    rules = tuple(
        fj.Rule(
            tuple(
                (f"x{i}", f"t{k}", bool(rng.random() < 0.2))
                for i, k in enumerate(combo)
            ),
            (("y", f"c{rng.integers(5)}"),),
            "or" if rng.random() < 0.2 else "and",
            float(rng.choice([1.0, 0.5])),
        )
        for combo in itertools.product(range(4), repeat=3)
    )
    return fj.FuzzySystem(
        inputs, (fj.Variable("y", (0.0, 1.0), terms),), rules, kind=kind, **operators
    )


CASES = {
    "mamdani-max": ("mamdani", dict()),
    "mamdani-product-sum": (
        "mamdani",
        dict(
            and_method="product",
            or_method="probor",
            implication="product",
            aggregation="sum",
        ),
    ),
    "mamdani-probor": ("mamdani", dict(aggregation="probor")),
    "sugeno": ("sugeno", dict(defuzzifier="weighted_average")),
}


@pytest.mark.parametrize("name", CASES)
def test_matrix_form_equals_the_unrolled_one(name):
    kind, operators = CASES[name]
    system = grid_system(kind, **operators)
    assert system.n_rules >= gathered.LARGE
    params = system.init_params()
    x = np.random.default_rng(1).uniform(-0.2, 1.2, (64, 3)).astype(np.float32)
    x[3, 1] = np.nan
    args = (system, params.inputs, params.rule_weights, jnp.asarray(x))
    unrolled = jax.jit(firing.activations, static_argnums=0)(*args)
    matrix = jax.jit(gathered.activations, static_argnums=0)(*args)
    for o, (a, b) in enumerate(zip(unrolled, matrix, strict=True)):
        a = np.asarray(a)
        if kind == "sugeno":  # one item per consequent term: the sum of its rules'
            column = {
                rules[0]: p for p, (_, rules) in enumerate(firing.items(system, o))
            }
            a = np.stack(
                [
                    a[:, [column[r] for r in rules]].sum(1)
                    for _, rules in gathered.items_of(system, o)
                ],
                1,
            )
            assert a.shape[1] == len(system.outputs[o].terms) < system.n_rules
        np.testing.assert_allclose(np.asarray(b), a, rtol=1e-6, atol=1e-6)
        assert a.max() > 0.1
    y, g = evaluate_and_gradient(system, params, x)
    assert np.isfinite(np.asarray(y)).all()
    assert all(np.isfinite(np.asarray(leaf)).all() for leaf in jax.tree.leaves(g))


@pytest.mark.parametrize(
    "and_method, or_method",
    [("min", "max"), ("product", "probor"), ("einstein_product", "hamacher_sum")],
)
def test_gathered_strengths_equal_the_one_hot_products(and_method, or_method):
    """The gathered clause table (each rule's clauses only) against the one-hot
    products over every input (firing.rule_strengths), NOT, OR and NaN included."""
    system = grid_system("mamdani", and_method=and_method, or_method=or_method)
    params = system.init_params()
    x = np.random.default_rng(4).uniform(-0.2, 1.2, (32, 3)).astype(np.float32)
    x[2, 0] = np.nan
    args = (system, params.inputs, params.rule_weights, jnp.asarray(x))
    one_hot = np.asarray(jax.jit(firing.rule_strengths, static_argnums=0)(*args))
    table = np.asarray(jax.jit(gathered.rule_strengths, static_argnums=0)(*args))
    np.testing.assert_allclose(table, one_hot, rtol=1e-6, atol=1e-7)
    assert one_hot.max() > 0.3 and (one_hot == 0).any()
