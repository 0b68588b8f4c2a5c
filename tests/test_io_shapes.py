"""The membership shapes the formats brought in, against MATLAB's closed-form
definitions, and every .fll term against pyfuzzylite's own."""

from __future__ import annotations

import math

import fuzzylite as fl
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from fuzzyjax import membership as mf
from fuzzyjax.io import fll as fllio


# --------------------------------------------------- new shapes vs MATLAB's formulas
def matlab_smf(x, a, b):
    if a >= b:
        return (x >= (a + b) / 2).astype(float)
    m = (a + b) / 2
    return np.select(
        [x <= a, x <= m, x <= b],
        [0.0, 2 * ((x - a) / (b - a)) ** 2, 1 - 2 * ((x - b) / (b - a)) ** 2],
        1.0,
    )


def matlab_zmf(x, a, b):
    if a >= b:
        return (x <= (a + b) / 2).astype(float)
    m = (a + b) / 2
    return np.select(
        [x <= a, x <= m, x <= b],
        [1.0, 1 - 2 * ((x - a) / (b - a)) ** 2, 2 * ((x - b) / (b - a)) ** 2],
        0.0,
    )


def matlab_sigmf(x, a, c):
    return 1 / (1 + np.exp(-a * (x - c)))


def matlab_gaussmf(x, sigma, c):
    return np.exp(-((x - c) ** 2) / (2 * sigma**2))


def matlab_gauss2mf(x, s1, c1, s2, c2):
    y1 = np.where(x <= c1, matlab_gaussmf(x, s1, c1), 1.0)
    y2 = np.where(x >= c2, matlab_gaussmf(x, s2, c2), 1.0)
    return y1 * y2


X = np.linspace(-3, 13, 1601)


@pytest.mark.parametrize(
    "shape, ours, reference",
    [
        ("sshape", (2.0, 7.0), lambda x: matlab_smf(x, 2.0, 7.0)),
        ("sshape", (4.0, 4.0), lambda x: matlab_smf(x, 4.0, 4.0)),
        ("zshape", (2.0, 7.0), lambda x: matlab_zmf(x, 2.0, 7.0)),
        ("zshape", (4.0, 4.0), lambda x: matlab_zmf(x, 4.0, 4.0)),
        (
            "pishape",
            (1.0, 4.0, 5.0, 9.0),
            lambda x: matlab_smf(x, 1.0, 4.0) * matlab_zmf(x, 5.0, 9.0),
        ),
        (
            "gaussian2",
            (3.0, 1.0, 6.0, 2.0),
            lambda x: matlab_gauss2mf(x, 1.0, 3.0, 2.0, 6.0),
        ),
        (
            "gaussian2",
            (6.0, 1.0, 3.0, 2.0),  # c1 > c2: the peak stays below 1, as in MATLAB
            lambda x: matlab_gauss2mf(x, 1.0, 6.0, 2.0, 3.0),
        ),
        (
            "sigmoid_difference",
            (5.0, 2.0, 3.0, 8.0),
            lambda x: matlab_sigmf(x, 5.0, 2.0) - matlab_sigmf(x, 3.0, 8.0),
        ),
        (
            "sigmoid_product",
            (2.0, 3.0, -5.0, 8.0),
            lambda x: matlab_sigmf(x, 2.0, 3.0) * matlab_sigmf(x, -5.0, 8.0),
        ),
    ],
)
def test_new_shapes_match_matlab(shape, ours, reference):
    got = np.asarray(mf.membership(shape, jnp.asarray(X), jnp.asarray(ours)))
    np.testing.assert_allclose(got, reference(X), rtol=1e-5, atol=1e-6)


NEW_SHAPES = {
    "gaussian2": [(3.0, 1.0, 6.0, 2.0), (3.0, 0.0, 3.0, 0.0)],
    "sshape": [(2.0, 7.0), (4.0, 4.0), (-math.inf, 4.0)],
    "zshape": [(2.0, 7.0), (4.0, 4.0), (4.0, math.inf)],
    "pishape": [(1.0, 4.0, 5.0, 9.0), (4.0, 4.0, 4.0, 4.0)],
    "rectangle": [(2.0, 7.0), (4.0, 4.0)],
    "sigmoid_difference": [(5.0, 2.0, 3.0, 8.0), (0.0, 2.0, 0.0, 2.0)],
    "sigmoid_product": [(2.0, 3.0, -5.0, 8.0)],
    "ramp": [(2.0, 7.0), (7.0, 2.0), (4.0, 4.0)],
    "cosine": [(4.0, 3.0), (4.0, 0.0)],
    "spike": [(4.0, 3.0), (4.0, 0.0)],
    "concave": [(2.0, 7.0), (7.0, 2.0), (4.0, 4.0)],
}


@pytest.mark.parametrize("shape", list(NEW_SHAPES))
def test_new_shapes_have_finite_values_and_gradients(shape):
    """Values in [0, 1], finite gradients in x and in every parameter, at the knots,
    for zero-width and half-infinite sets and far off the universe."""
    params = jnp.asarray(NEW_SHAPES[shape])  # (sets, n_parameters)
    knots = {p for ps in NEW_SHAPES[shape] for p in ps if math.isfinite(p)}
    x = jnp.asarray(sorted({*np.linspace(-5, 15, 41), *knots, 1e6, -1e6}))

    def total(x, p):
        return jnp.sum(mf.membership(shape, x, p))

    @jax.jit
    def check(x, params):
        values = jax.vmap(lambda p: mf.membership(shape, x, p))(params)
        gx, gp = jax.vmap(jax.grad(total, argnums=(0, 1)), in_axes=(None, 0))(x, params)
        return values, gx, gp

    values, gx, gp = check(x, params)
    assert bool(jnp.all((values >= 0) & (values <= 1)))
    assert bool(jnp.all(jnp.isfinite(gx))) and bool(jnp.all(jnp.isfinite(gp)))


# ----------------------------------------------- every term against pyfuzzylite's
TERMS = [
    ("Triangle 1 4 8", "triangle"),
    ("Trapezoid 1 3 5 8", "trapezoid"),
    ("Trapezoid -inf -inf 3 6", "trapezoid"),
    ("Gaussian 4 1.5", "gaussian"),
    ("GaussianProduct 3 1 6 2", "gaussian2"),
    ("Bell 4 2 3", "bell"),
    ("Sigmoid 4 -2", "sigmoid"),
    ("SigmoidDifference 2 5 3 8", "sigmoid_difference"),
    ("SigmoidProduct 3 2 -5 8", "sigmoid_product"),
    ("SShape 2 7", "sshape"),
    ("ZShape 2 7", "zshape"),
    ("PiShape 1 4 5 9", "pishape"),
    ("Rectangle 2 7", "rectangle"),
    ("Ramp 2 7", "ramp"),
    ("Ramp 7 2", "ramp"),
    ("Cosine 4 3", "cosine"),
    ("Spike 4 3", "spike"),
    ("Concave 2 7", "concave"),
    ("Concave 7 2", "concave"),
]


@pytest.mark.parametrize("text, shape", TERMS)
def test_terms_match_pyfuzzylite(text, shape):
    block = (
        "Engine: e\nInputVariable: x\n  range: -3 13\n"
        f"  term: t {text}\nOutputVariable: y\n  range: 0 1\n"
        "  aggregation: Maximum\n  defuzzifier: Centroid 10\n"
        "  term: a Triangle 0 0.5 1\nRuleBlock:\n  implication: Minimum\n"
        "  rule: if x is t then y is a\n"
    )
    system, params = fllio.loads(block)
    assert system.inputs[0].terms[0].shape == shape
    theirs = fl.FllImporter().from_string(block).input_variables[0].terms[0]
    x = np.linspace(-3, 13, 641)
    x = x[~np.isin(x, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])]  # off the knots
    ours = np.asarray(mf.membership(shape, jnp.asarray(x), params.inputs["x"]["t"]))
    np.testing.assert_allclose(
        ours, [theirs.membership(float(v)) for v in x], rtol=1e-5, atol=1e-6
    )
