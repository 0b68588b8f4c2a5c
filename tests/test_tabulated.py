"""The sampled centroid of large min / sum rule bases from tabulated set sums
(fuzzyjax.tabulated) equals a rule-by-rule Python loop over the sampled sets, for
every output shape, AND / OR / negated / hedged clauses, weights of 0 and 1 (the
tables) and others (the grid), under jax.vmap over the parameters, with gradients."""

from __future__ import annotations

import dataclasses
import os

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
from fuzzyjax import defuzzify as dz
from fuzzyjax import firing, tabulated

# Every kind of output set: closed-form tents (triangle, trapezoid, rectangle, open
# shoulders) and the shapes tabulated on the grid.
OUTPUT_TERMS = (
    fj.Term("s0", "trapezoid", (-np.inf, -np.inf, 0.1, 0.3)),
    fj.Term("s1", "triangle", (0.1, 0.3, 0.5)),
    fj.Term("s2", "gaussian", (0.5, 0.08)),
    fj.Term("s3", "trapezoid", (0.4, 0.55, 0.6, 0.8)),
    fj.Term("s4", "rectangle", (0.62, 0.7)),
    fj.Term("s5", "bell", (0.1, 2.0, 0.75)),
    fj.Term("s6", "sigmoid", (30.0, 0.85)),
    fj.Term("s7", "triangle", (0.8, 1.0, 1.0)),
)


def random_system(n_rules=90, seed=0, resolution=51, grid="endpoints", **options):
    """Three inputs of four terms; random rules of 1-3 clauses, some negated or
    hedged, a fifth OR; one output with the eight sets above (or ``options``)."""
    rng = np.random.default_rng(seed)
    shapes = ("triangle", "gaussian", "trapezoid", "triangle")

    def term(k):
        c = k / 3
        if shapes[k] == "gaussian":
            return fj.Term(f"t{k}", "gaussian", (c, 0.2))
        if shapes[k] == "trapezoid":
            return fj.Term(f"t{k}", "trapezoid", (c - 0.4, c - 0.1, c + 0.1, c + 0.4))
        return fj.Term(f"t{k}", "triangle", (c - 0.4, c, c + 0.4))

    inputs = tuple(
        fj.Variable(f"x{i}", (0.0, 1.0), tuple(term(k) for k in range(4)))
        for i in range(3)
    )
    rules = []
    for _ in range(n_rules):
        used = sorted(rng.choice(3, int(rng.integers(1, 4)), replace=False))
        clauses = tuple(
            (f"x{i}", f"t{rng.integers(4)}", bool(rng.random() < 0.15)) for i in used
        )
        hedges = tuple(("very",) if rng.random() < 0.1 else () for _ in used)
        rules.append(
            fj.Rule(
                clauses,
                (("y", f"s{rng.integers(len(OUTPUT_TERMS))}"),),
                "or" if rng.random() < 0.2 else "and",
                float(rng.choice([1.0, 1.0, 1.0, 0.0])),
                hedges if any(hedges) else (),
            )
        )
    output = fj.Variable("y", (0.0, 1.0), OUTPUT_TERMS)
    options = {"aggregation": "sum", "resolution": resolution, "grid": grid, **options}
    return fj.FuzzySystem(inputs, (output,), tuple(rules), **options)


def python_loop(system, params, x):
    """The sampled centroid in float64, rule by rule: each rule's set clipped at its
    weighted strength, summed on the grid."""
    strength = np.asarray(fj.firing_strengths(system, params, x), np.float64)
    var = system.outputs[0]
    z = dz.grid_points(var.universe, system.resolution_of(0), system.grid)
    zj = jnp.asarray(z, x.dtype)
    degrees, order = firing.sample_terms(var, params.outputs[var.name], zj)
    sets = np.clip(np.asarray(degrees, np.float64).T[np.argsort(order)], 0.0, 1.0)
    agg = np.zeros((x.shape[0], z.size))
    for r, k in enumerate(system.tables.consequent[:, 0]):
        a = np.clip(strength[:, r : r + 1], 0.0, 1.0)
        agg += np.minimum(a, sets[k][None, :])
    total = agg.sum(1)
    default = system.default_values()[0]
    with np.errstate(invalid="ignore", divide="ignore"):
        value = (agg @ z) / total
    return np.where(total > 0, np.clip(value, z[0], z[-1]), default)


def inputs(n, seed=1, dtype=jnp.float32):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-0.1, 1.1, (n, 3))
    x[:8] = rng.choice([0.0, 1 / 3, 2 / 3, 1.0], (8, 3))  # on the terms' knots
    x[8] = np.nan  # nothing fires: the default
    x[9, 1] = np.nan
    return jnp.asarray(x, dtype)


@pytest.mark.parametrize(
    "resolution, grid",
    [
        (2, "endpoints"),
        (3, "endpoints"),
        (51, "endpoints"),
        (301, "endpoints"),
        (40, "midpoints"),
    ],
)
def test_tabulated_equals_the_rule_by_rule_loop(resolution, grid):
    system = random_system(resolution=resolution, grid=grid)
    assert tabulated.applies(system, 0)
    with jax.enable_x64(True):
        x = inputs(64, dtype=jnp.float64)
        params = system.init_params(jnp.float64)
        assert bool(tabulated.binary_weights(params))
        y = np.asarray(fj.evaluate(system, params, x))[:, 0]
        np.testing.assert_allclose(y, python_loop(system, params, x), atol=1e-12)
    x32 = inputs(64)
    y32 = np.asarray(fj.evaluate(system, system.init_params(), x32))[:, 0]
    np.testing.assert_allclose(y32, y, atol=1e-5)  # (range 1)
    assert y[8] == system.default_values()[0]


def test_weights_other_than_0_and_1_take_the_grid():
    system = random_system(seed=3)
    params = system.init_params()
    params = params._replace(rule_weights=params.rule_weights.at[5].set(0.5))
    assert not bool(tabulated.binary_weights(params))
    x = inputs(32)
    y = np.asarray(fj.evaluate(system, params, x))[:, 0]
    np.testing.assert_allclose(y, python_loop(system, params, x), atol=2e-6)


def test_under_vmap_over_parameters():
    system = random_system(seed=4)
    base = system.init_params()
    x = inputs(16)
    members = [base]
    for scale in (0.9, 1.1):
        outputs = jax.tree_util.tree_map(lambda p, s=scale: p * s, base.outputs)
        members.append(base._replace(outputs=outputs))
    for half in (False, True):  # (one member with a weight of 0.5: all on the grid)
        if half:
            members[2] = members[2]._replace(
                rule_weights=members[2].rule_weights.at[0].set(0.5)
            )
        stacked = jax.tree_util.tree_map(lambda *p: jnp.stack(p), *members)
        y = jax.vmap(lambda p: fj.evaluate(system, p, x))(stacked)
        for m, p in enumerate(members):
            np.testing.assert_allclose(
                np.asarray(y[m, :, 0]), python_loop(system, p, x), atol=2e-6
            )


def test_gradients_match_finite_differences():
    system = random_system(seed=5)
    with jax.enable_x64(True):
        params = system.init_params(jnp.float64)
        knots = dict(params.outputs["y"])  # (off the grid: no kink at the knots)
        knots["s1"] = jnp.asarray([0.113, 0.317, 0.529])
        knots["s2"] = jnp.asarray([0.507, 0.083])
        params = params._replace(outputs={"y": knots})
        x = inputs(24, seed=6, dtype=jnp.float64)[10:]

        def loss(p):
            return jnp.sum(fj.evaluate(system, p, x) ** 2)

        grad = jax.grad(loss)(params)
        leaves = jax.tree_util.tree_leaves(grad)
        assert all(np.isfinite(np.asarray(g)).all() for g in leaves)
        for name, i in [("s1", 0), ("s1", 1), ("s1", 2), ("s2", 0), ("s2", 1)]:
            shift = jnp.zeros(len(knots[name])).at[i].set(1e-6)

            def moved(s, name=name, shift=shift):
                outputs = dict(knots)
                outputs[name] = knots[name] + s * shift
                return params._replace(outputs={"y": outputs})

            fd = (loss(moved(1.0)) - loss(moved(-1.0))) / 2e-6
            g = float(grad.outputs["y"][name][i])
            np.testing.assert_allclose(g, float(fd), rtol=1e-5, atol=1e-8)


@pytest.mark.parametrize(
    "options",
    [
        {"implication": "product"},
        {"aggregation": "max"},
        {"aggregation": "probor"},
        {"defuzzifier": "bisector"},
        {"and_method": "product"},
    ],
)
def test_static_choice(options):
    assert not tabulated.applies(random_system(**options), 0)
    assert not tabulated.applies(random_system(n_rules=63), 0)


def _random_output_term(rng, k):
    """A random output set on [0, 1]: any shape with a closed form or none, knots
    possibly on grid points, outside the universe, or degenerate."""
    c = float(rng.choice([rng.uniform(-0.2, 1.2), round(rng.uniform(0, 1), 1)]))
    w = float(rng.choice([rng.uniform(0.01, 0.6), 0.0, 0.1]))
    shape = str(
        rng.choice(
            [
                "triangle",
                "trapezoid",
                "rectangle",
                "gaussian",
                "bell",
                "sigmoid",
                "gaussian2",
                "pishape",
                "sshape",
                "zshape",
                "cosine",
                "ramp",
            ]
        )
    )
    p = {
        "triangle": (c - w, c, c + 2 * w),
        "trapezoid": (c - w, c, c + w / 2, c + w),
        "rectangle": (c - w, c + w),
        "gaussian": (c, w),
        "bell": (w + 0.01, float(rng.uniform(0.5, 4)), c),
        "sigmoid": (float(rng.normal(0, 30)), c),
        "gaussian2": (c - w, w + 0.01, c + w, w / 2 + 0.01),
        "pishape": (c - 2 * w, c - w, c + w, c + 2 * w),
        "sshape": (c - w, c + w),
        "zshape": (c - w, c + w),
        "cosine": (c, 2 * w),
        "ramp": (c - w, c + w),
    }[shape]
    return fj.Term(f"s{k}", shape, tuple(float(v) for v in p))


CASES = int(os.environ.get("FUZZYJAX_TABULATED_CASES", "2"))


@pytest.mark.parametrize("case", range(CASES))
def test_random_systems_equal_the_rule_by_rule_loop(case):
    """Random output sets of every shape, random 0 / 1 weights, random resolution
    and grid rule, inputs with NaN and infinities: the tables give the loop's
    numbers in float64."""
    rng = np.random.default_rng(100 + case)
    terms = tuple(_random_output_term(rng, k) for k in range(int(rng.integers(1, 9))))
    base = random_system(
        n_rules=int(rng.integers(64, 200)),
        seed=case,
        resolution=int(rng.choice([2, 5, 101, 201, 401])),
        grid=str(rng.choice(["endpoints", "midpoints"])),
    )
    rules = tuple(
        fj.Rule(
            r.antecedent,
            (("y", terms[int(rng.integers(len(terms)))].name),),
            r.connective,
            float(rng.choice([0.0, 1.0, 1.0])),
            r.hedges,
        )
        for r in base.rules
    )
    output = fj.Variable("y", (0.0, 1.0), terms)
    system = dataclasses.replace(base, outputs=(output,), rules=rules)
    assert tabulated.applies(system, 0)
    with jax.enable_x64(True):
        params = system.init_params(jnp.float64)
        x = np.array(inputs(48, seed=case, dtype=jnp.float64))
        x[10, 0], x[11, 2] = np.inf, -np.inf
        x = jnp.asarray(x)
        y = np.asarray(fj.evaluate(system, params, x))[:, 0]
        np.testing.assert_allclose(y, python_loop(system, params, x), atol=1e-12)
