"""The batch-innermost firing of large rule bases (fuzzyjax.gathered, by rows) and
the degrees side by side across inputs (fuzzyjax.side_by_side) against the rule-by-
rule form (fuzzyjax.firing.activations): random systems with NOT and OR clauses,
hedges, weights below 1 and NaN inputs, several t-norms, Mamdani and Sugeno; values
and gradients."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
from fuzzyjax import firing, gathered

SHAPES = (
    ("triangle", lambda c, w: (c - w, c, c + w)),
    ("trapezoid", lambda c, w: (c - w, c - w / 4, c + w / 4, c + w)),
    ("gaussian", lambda c, w: (c, w / 2)),
    ("bell", lambda c, w: (w, 2.0, c)),
)


def random_system(kind, seed=0, n_rules=gathered.LARGE + 6, **operators):
    """Four inputs of 3-5 terms of mixed shapes, two outputs; each rule tests 1-4
    inputs (20 % negated, some with hedges), 20 % OR, random weights; some rules
    conclude on one output only."""
    rng = np.random.default_rng(seed)
    inputs = []
    for i in range(4):
        n = int(rng.integers(3, 6))
        terms = []
        for k in range(n):
            shape, params = SHAPES[rng.integers(len(SHAPES))]
            terms.append(fj.Term(f"t{k}", shape, params(k / (n - 1), 1.0 / (n - 1))))
        inputs.append(fj.Variable(f"x{i}", (0.0, 1.0), tuple(terms)))
    outputs = []
    for o in range(2):
        if kind == "sugeno":
            terms = tuple(
                fj.Term(f"c{j}", "linear", tuple(rng.normal(0, 1, 5)))
                if j % 2
                else fj.Term(f"c{j}", "constant", (j / 4,))
                for j in range(5)
            )
        else:
            terms = tuple(
                fj.Term(f"c{j}", "triangle", (j / 4 - 0.3, j / 4, j / 4 + 0.3))
                for j in range(5)
            )
        outputs.append(fj.Variable(f"y{o}", (0.0, 1.0), terms))
    rules = []
    for _ in range(n_rules):
        used = sorted(rng.choice(4, int(rng.integers(1, 5)), replace=False))
        clauses = tuple(
            (
                f"x{i}",
                f"t{rng.integers(len(inputs[i].terms))}",
                bool(rng.random() < 0.2),
            )
            for i in used
        )
        hedges = tuple(
            ("very",)
            if rng.random() < 0.1
            else ("somewhat",)
            if rng.random() < 0.05
            else ()
            for _ in used
        )
        concluded = [o for o in range(2) if rng.random() < 0.7] or [0]
        rules.append(
            fj.Rule(
                clauses,
                tuple((f"y{o}", f"c{rng.integers(5)}") for o in concluded),
                "or" if rng.random() < 0.2 else "and",
                float(rng.uniform(0.3, 1.0)),
                hedges if any(hedges) else (),
            )
        )
    return fj.FuzzySystem(
        tuple(inputs), tuple(outputs), tuple(rules), kind=kind, **operators
    )


CASES = {
    "mamdani min/max": ("mamdani", dict()),
    "mamdani product/sum": (
        "mamdani",
        dict(
            and_method="product",
            or_method="probor",
            implication="product",
            aggregation="sum",
        ),
    ),
    "mamdani einstein/max": (
        "mamdani",
        dict(and_method="einstein_product", or_method="hamacher_sum"),
    ),
    "sugeno min weighted_average": ("sugeno", dict(defuzzifier="weighted_average")),
    "sugeno product weighted_sum": (
        "sugeno",
        dict(and_method="product", defuzzifier="weighted_sum"),
    ),
}


# (the gradients compile slowly: two cases of the connectives' two kinds)
GRADIENTS = ("mamdani product/sum", "sugeno min weighted_average")


def reference(system, inputs, weights, x):
    """``firing.activations`` combined as ``gathered.items_of`` (Sugeno: the sum of
    the rules' activations per consequent term)."""
    acts = firing.activations(system, inputs, weights, x)
    if system.kind != "sugeno":
        return acts
    result = []
    for o, a in enumerate(acts):
        column = {rules[0]: p for p, (_, rules) in enumerate(firing.items(system, o))}
        result.append(
            jnp.stack(
                [
                    a[:, [column[r] for r in rules]].sum(1)
                    for _, rules in gathered.items_of(system, o)
                ],
                1,
            )
        )
    return tuple(result)


def _rows(n, seed):
    x = np.random.default_rng(seed).uniform(-0.2, 1.2, (n, 4)).astype(np.float32)
    x[1, 2] = np.nan
    x[3] = [0.0, 0.5, 1.0, 0.25]
    return jnp.asarray(x)


@pytest.mark.parametrize("name", CASES)
def test_rows_form_equals_the_rule_by_rule_one(name):
    kind, operators = CASES[name]
    system = random_system(kind, seed=len(name), **operators)
    assert gathered.by_rows(system) and system.n_rules >= gathered.LARGE
    params = system.init_params()
    # 300 rows: two full blocks of gathered.ROWS and a padded one
    x = _rows(300, 1)
    args = (params.inputs, params.rule_weights, x)
    expected = jax.jit(reference, static_argnums=0)(system, *args)
    got = jax.jit(gathered.activations, static_argnums=0)(system, *args)
    for o, (a, b) in enumerate(zip(expected, got, strict=True)):
        a, b = np.asarray(a), np.asarray(b)
        assert b.shape == a.shape == (300, len(gathered.items_of(system, o)))
        np.testing.assert_allclose(b, a, rtol=2e-6, atol=2e-6)
        assert a.max() > 0.2 and (a[1:] > 0).mean() > 0.3
    if name not in GRADIENTS:
        return
    # cotangents on every item; gradients with respect to every parameter and x
    cot = [
        jnp.asarray(np.random.default_rng(o).normal(size=a.shape))
        for o, a in enumerate(expected)
    ]

    def loss(f, inputs, weights, x):
        return sum(
            jnp.sum(c * a)
            for c, a in zip(cot, f(system, inputs, weights, x), strict=True)
        )

    g_ref = jax.jit(jax.grad(lambda *a: loss(reference, *a), argnums=(0, 1, 2)))(*args)
    g_rows = jax.jit(
        jax.grad(lambda *a: loss(gathered.activations, *a), argnums=(0, 1, 2))
    )(*args)
    for a, b in zip(jax.tree.leaves(g_ref), jax.tree.leaves(g_rows), strict=True):
        a, b = np.asarray(a), np.asarray(b)
        assert np.isfinite(b).all()
        np.testing.assert_allclose(
            b, a, rtol=1e-4, atol=1e-4 * max(1.0, np.abs(a).max())
        )
    assert np.abs(np.asarray(g_rows[1])).max() > 0  # the weights' gradient


def test_a_few_rows_need_no_padding():
    system = random_system("mamdani")
    params = system.init_params()
    x = _rows(5, 2)
    args = (system, params.inputs, params.rule_weights, x)
    ref, rows = (
        jax.jit(f, static_argnums=0) for f in (reference, gathered.activations)
    )
    for a, b in zip(ref(*args), rows(*args), strict=True):
        np.testing.assert_allclose(np.asarray(b), np.asarray(a), rtol=2e-6, atol=2e-6)


def test_sugeno_evaluates_to_the_weighted_average_of_its_rules():
    """The per-term sums of the large Sugeno path give each output's weighted
    average over the rules (numpy, from the rule-by-rule activations)."""
    system = random_system("sugeno", seed=5, defuzzifier="weighted_average")
    params = system.init_params()
    x = _rows(40, 3)
    y = np.asarray(fj.evaluate(system, params, x))
    acts = jax.jit(firing.activations, static_argnums=0)(
        system, params.inputs, params.rule_weights, x
    )
    xs = np.nan_to_num(np.asarray(x, np.float64))
    for o, var in enumerate(system.outputs):
        values = np.stack(
            [
                np.full(len(xs), t.parameters[0])
                if t.shape == "constant"
                else xs @ np.asarray(t.parameters[:-1]) + t.parameters[-1]
                for t in var.terms
            ],
            1,
        )
        plan = firing.items(system, o)
        z = values[:, [k for k, _ in plan]]
        w = np.asarray(acts[o], np.float64)
        expected = (w * z).sum(1) / w.sum(1)
        np.testing.assert_allclose(y[:, o], expected, rtol=1e-4, atol=1e-5)


def test_side_by_side_degrees_are_each_inputs_own():
    """Every column of the side-by-side degrees against the input's own terms
    (``fj.fuzzify``), hedges and negations included; NaN reads 0 everywhere."""
    system = random_system("mamdani", seed=3)
    params = system.init_params()
    x = _rows(50, 4)
    flat, columns = gathered.side_by_side(system, params.inputs, x)
    flat = np.asarray(flat)
    own = [np.asarray(d) for d in fj.fuzzify(system, params, x)]
    tables = system.tables
    for r, rule in enumerate(system.rules):
        tested = np.flatnonzero(tables.antecedent[r] >= 0)
        for c, i in enumerate(tested):
            d = own[i][:, tables.antecedent[r, i]]
            k = [v for v, _, _ in rule.antecedent].index(f"x{i}")
            d = np.asarray(fj.hedges.apply(rule.clause_hedges(k), jnp.asarray(d)))
            if tables.negated[r, i]:
                d = 1.0 - d
            d = np.where(np.isnan(np.asarray(x)[:, i]), 0.0, d)
            np.testing.assert_allclose(flat[:, columns[r, c]], d, rtol=1e-6, atol=1e-7)
        pad = flat[:, columns[r, len(tested) :]]
        assert (pad == (0.0 if tables.is_or[r] else 1.0)).all()
