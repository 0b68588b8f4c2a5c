"""Property tests of the fuzzy core (hypothesis).

For the paper's controller and for two systems that mix every membership shape,
negation, OR rules, don't-care inputs, rule weights, zero-width sets and every
operator: a centroid lies in its output universe and is finite for any finite input
(huge ones and ones far off the universe included); gradients with respect to every
parameter are finite; ``vmap`` over parameters equals a Python loop; a batch of any
leading shape equals row-by-row evaluation. Inputs and parameters are float32, the
default, with fixed shapes so that no example recompiles.
"""

from __future__ import annotations

import functools
import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import fuzzyjax as fj

SETTINGS = settings(max_examples=25, deadline=None)
BATCH = 16
POPULATION = 4
FLOAT32_MAX = float(np.finfo(np.float32).max)
# (as float32 holds them: hypothesis refuses a value the array's dtype would round)
EXTREMES = [
    float(np.float32(v)) for v in (FLOAT32_MAX, -FLOAT32_MAX, 1e30, -1e30, 1e-45)
]

# Any finite float32, with the extremes and the universes' neighbourhoods made likely.
ANY_INPUT = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False, width=32),
    st.sampled_from([*EXTREMES, 0.0]),
    st.floats(-2.0, 2.0, width=32),
    st.floats(-400.0, 400.0, width=32),
)
MODERATE_INPUT = st.one_of(
    st.floats(-2.0, 2.0, width=32), st.floats(-400.0, 400.0, width=32)
)


def mixed_system(**operators) -> fj.FuzzySystem:
    """Three inputs, two outputs, every shape, NOT, OR, don't care, shared
    consequents, weights; a spike and a step among the input sets."""
    inf = math.inf
    u = fj.Variable(
        "u",
        (-1.0, 1.0),
        (
            fj.Term("left", "trapezoid", (-inf, -inf, -0.8, -0.3)),
            fj.Term("mid", "triangle", (-0.6, -0.1, 0.4)),
            fj.Term("round", "gaussian", (0.3, 0.2)),
            fj.Term("bell", "bell", (0.3, 2.0, 0.6)),
            fj.Term("rise", "sigmoid", (12.0, 0.5)),
        ),
    )
    v = fj.Variable(
        "v",
        (0.0, 50.0),
        (
            fj.Term("plateau", "trapezoid", (10.0, 20.0, 30.0, 40.0)),
            fj.Term("spike", "triangle", (20.0, 20.0, 20.0)),
            fj.Term("step", "trapezoid", (30.0, 30.0, inf, inf)),
            fj.Term("narrow", "gaussian", (5.0, 0.3)),
            fj.Term("fall", "sigmoid", (-0.4, 25.0)),
        ),
    )
    w = fj.Variable(
        "w",
        (-100.0, 100.0),
        (
            fj.Term("neg", "triangle", (-100.0, -50.0, 0.0)),
            fj.Term("wide", "bell", (60.0, 1.5, 20.0)),
            fj.Term("pos", "trapezoid", (0.0, 50.0, inf, inf)),
        ),
    )
    p = fj.Variable(
        "p",
        (0.0, 10.0),
        (
            fj.Term("low", "triangle", (0.0, 2.0, 4.0)),
            fj.Term("centre", "gaussian", (5.0, 1.0)),
            fj.Term("high", "trapezoid", (6.0, 8.0, 10.0, 10.0)),
        ),
    )
    q = fj.Variable(
        "q",
        (-5.0, 5.0),
        (
            fj.Term("neg", "bell", (2.0, 3.0, -3.0)),
            fj.Term("zero", "triangle", (-1.0, 0.0, 1.0)),
            fj.Term("pos", "trapezoid", (1.0, 3.0, 5.0, 7.0)),
        ),
    )
    rules = (
        "if u is left and v is plateau then p is low and q is neg",
        "if u is not mid or w is neg then p is centre with 0.7",
        "if v is spike then q is zero",
        "if u is round and v is not step and w is wide then p is high and q is pos "
        "with 0.4",
        "if u is bell or v is narrow then p is low",
        "if w is pos then q is pos",
        "if u is rise and v is fall then p is centre and q is zero with 0.9",
        "if v is step or w is neg then q is neg",
    )
    return fj.FuzzySystem((u, v, w), (p, q), rules, **operators)


@functools.cache
def get(name):
    """``(system, params)`` by name, float32."""
    if name == "paper":
        return fj.presets.paper_controller()
    if name == "mixed-product-sum":
        system = mixed_system(
            and_method="product",
            or_method="probor",
            implication="product",
            aggregation="sum",
        )
    else:
        system = mixed_system(
            and_method="min", or_method="max", implication="min", aggregation="probor"
        )
    return system, system.init_params()


ALL = ("paper", "mixed-product-sum", "mixed-min-probor")
# Compiling a gradient takes several times as long as compiling an evaluation, so the
# gradient and batching properties run on two of the systems.
TWO = ("paper", "mixed-product-sum")


def perturbed(system, params, rng) -> fj.Params:
    """Random valid parameters near ``params``: every membership parameter moved by a
    few percent of its variable's width (piecewise-linear ones kept in order, infinite
    ends kept), random rule weights including exact 0 and 1."""

    def block(variables, values):
        out = {}
        for v in variables:
            width = v.universe[1] - v.universe[0]
            out[v.name] = {}
            for t in v.terms:
                p = np.asarray(values[v.name][t.name], np.float64)
                q = p + rng.normal(0.0, 0.05 * width, p.shape)
                if fj.membership.SHAPES[t.shape].ordered:
                    q = np.sort(q)
                out[v.name][t.name] = jnp.asarray(q, jnp.float32)
        return out

    weights = rng.uniform(0.0, 1.0, system.n_rules)
    weights[rng.random(system.n_rules) < 0.2] = 0.0
    weights[rng.random(system.n_rules) < 0.2] = 1.0
    return fj.Params(
        block(system.inputs, params.inputs),
        block(system.outputs, params.outputs),
        jnp.asarray(weights, jnp.float32),
    )


def _inputs(system, shape, elements=ANY_INPUT):
    return hnp.arrays(np.float32, (*shape, len(system.inputs)), elements=elements)


@jax.jit
def _gradient(system, params, x):
    return jax.grad(lambda p: jnp.sum(fj.evaluate(system, p, x)))(params)


@jax.jit
def _evaluate_population(system, population, x):
    return jax.vmap(fj.evaluate, in_axes=(None, 0, None))(system, population, x)


def _check_inside(system, y):
    assert np.isfinite(y).all()
    for o, v in enumerate(system.outputs):
        lo, hi = v.universe
        slack = 1e-5 * (hi - lo)
        assert (y[..., o] >= lo - slack).all(), (v.name, y[..., o].min())
        assert (y[..., o] <= hi + slack).all(), (v.name, y[..., o].max())


def _check_finite(tree):
    for path, leaf in jax.tree_util.tree_leaves_with_path(tree):
        leaf = np.asarray(leaf)
        assert np.isfinite(leaf).all(), (jax.tree_util.keystr(path), leaf)


# ---------------------------------------------------------------- outputs
@pytest.mark.parametrize("name", ALL)
@SETTINGS
@given(data=st.data())
def test_centroid_is_finite_and_inside_its_universe(name, data):
    system, params = get(name)
    x = data.draw(_inputs(system, (BATCH,)))
    y = np.asarray(fj.evaluate(system, params, x))
    assert y.shape == (BATCH, len(system.outputs))
    _check_inside(system, y)


def _extreme_inputs(system):
    """Huge values and values far off the universe, mixed across the columns."""
    rng = np.random.default_rng(0)
    columns = []
    for v in system.inputs:
        lo, hi = v.universe
        width = hi - lo
        choices = list(EXTREMES)
        choices += [hi + 1e4 * width, lo - 1e4 * width, hi + 1e-3, lo - 1e-3]
        columns.append(rng.choice(choices, BATCH))
    return np.stack(columns, axis=-1).astype(np.float32)


@pytest.mark.parametrize("name", ALL)
def test_extreme_inputs_give_finite_outputs_and_gradients(name):
    system, params = get(name)
    x = _extreme_inputs(system)
    _check_inside(system, np.asarray(fj.evaluate(system, params, x)))
    if name in TWO:
        _check_finite(_gradient(system, params, x))


@SETTINGS
@given(data=st.data())
def test_paper_inputs_off_the_universe_act_as_its_edge(data):
    """The paper's outermost sets are shoulders that reach past the universe, so an
    input beyond it gives what the universe's edge gives."""
    system, params = get("paper")
    x = data.draw(_inputs(system, (BATCH,)))
    lo = np.array([v.universe[0] for v in system.inputs], np.float32)
    hi = np.array([v.universe[1] for v in system.inputs], np.float32)
    y = np.asarray(fj.evaluate(system, params, x))
    y_edge = np.asarray(fj.evaluate(system, params, np.clip(x, lo, hi)))
    np.testing.assert_allclose(y, y_edge, rtol=1e-6, atol=1e-5)


# ---------------------------------------------------------------- gradients
@pytest.mark.parametrize("name", TWO)
@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), data=st.data())
def test_gradients_are_finite_at_random_points(name, seed, data):
    system, params = get(name)
    params = perturbed(system, params, np.random.default_rng(seed))
    x = data.draw(_inputs(system, (BATCH,)))
    grads = _gradient(system, params, x)
    _check_finite(grads)
    assert jax.tree.structure(grads) == jax.tree.structure(params)


# ---------------------------------------------------------------- batching
def _population(name, system, params, rng):
    """POPULATION parameter sets: for the paper, random ordered decision vectors (the
    PSO's view); otherwise random perturbations."""
    if name == "paper":
        vectors = []
        for _ in range(POPULATION):
            heading = np.sort(rng.uniform(-180.0, 180.0, 5))  # a4 < a3 < a0 < a1 < a2
            distance = np.sort(rng.uniform(0.5, 100.0, 4))
            vectors.append(np.r_[heading[2:], heading[1], heading[0], distance])
        return [
            fj.presets.vector_to_params(jnp.asarray(v, jnp.float32), params)
            for v in vectors
        ]
    return [perturbed(system, params, rng) for _ in range(POPULATION)]


@pytest.mark.parametrize("name", TWO)
@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), data=st.data())
def test_vmap_over_params_equals_a_loop(name, seed, data):
    system, params = get(name)
    population = _population(name, system, params, np.random.default_rng(seed))
    stacked = jax.tree.map(lambda *leaves: jnp.stack(leaves), *population)
    x = data.draw(_inputs(system, (BATCH,), MODERATE_INPUT))
    y = np.asarray(_evaluate_population(system, stacked, x))
    loop = np.stack([np.asarray(fj.evaluate(system, p, x)) for p in population])
    assert y.shape == (POPULATION, BATCH, len(system.outputs))
    widths = np.array([v.universe[1] - v.universe[0] for v in system.outputs])
    assert (np.abs(y - loop) <= 1e-5 * widths).all(), np.abs(y - loop).max()


@SETTINGS
@given(data=st.data())
def test_batch_of_any_shape_equals_row_by_row(data):
    system, params = get("mixed-product-sum")
    x = data.draw(_inputs(system, (3, 4)))
    y = np.asarray(fj.evaluate(system, params, x))
    assert y.shape == (3, 4, len(system.outputs))
    rows = np.array(
        [
            [np.asarray(fj.evaluate(system, params, x[i, j])) for j in range(4)]
            for i in range(3)
        ]
    )
    assert rows.shape == y.shape
    widths = np.array([v.universe[1] - v.universe[0] for v in system.outputs])
    assert (np.abs(y - rows) <= 1e-5 * widths).all(), np.abs(y - rows).max()
