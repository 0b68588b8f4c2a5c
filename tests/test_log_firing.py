"""Products of many degrees (product AND) do not underflow to a wrong answer in float32:
fuzzyjax.log_firing against float64 and a Python loop over the rules."""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
from fuzzyjax import log_firing

N_INPUTS = 20


def _gaussian(x, mean, sigma):
    return math.exp(-0.5 * ((x - mean) / sigma) ** 2)


def anfis(kind: str = "sugeno", n: int = N_INPUTS, n_rules: int = 6, seed: int = 0):
    """``n`` inputs with two Gaussian terms each, ``n_rules`` product-AND rules over
    every input (an ANFIS-style model): the strengths are products of ``n``
    degrees."""
    rng = np.random.default_rng(seed)
    inputs = tuple(
        fj.Variable(
            f"x{i}",
            (-10.0, 10.0),
            (
                fj.Term("lo", "gaussian", (-5.0, 1.2)),
                fj.Term("hi", "gaussian", (5.0, 1.2)),
            ),
        )
        for i in range(n)
    )
    if kind == "sugeno":
        terms = tuple(
            fj.Term(f"c{j}", "linear", tuple(rng.uniform(-0.1, 0.1, n)) + (2.0 + j,))
            for j in range(n_rules)
        )
        options = dict(kind="sugeno", defuzzifier="weighted_average")
    else:
        terms = tuple(
            fj.Term(f"c{j}", "triangle", (j - 1.0, float(j), j + 1.0))
            for j in range(n_rules)
        )
        options = dict(implication="product", aggregation="sum")
    output = fj.Variable("y", (-1.0, float(n_rules)), terms)
    rules = []
    for j in range(n_rules):
        picks = rng.choice(["lo", "hi"], n)
        negate = rng.random(n) < 0.1
        clauses = [
            f"x{i} is {'not ' if neg else ''}{t}"
            for i, (t, neg) in enumerate(zip(picks, negate, strict=True))
        ]
        rules.append(f"if {' and '.join(clauses)} then y is c{j}")
    return fj.FuzzySystem(
        inputs, (output,), tuple(rules), and_method="product", **options
    )


def loop_sugeno(system, x):
    """Weighted average in float64, one rule at a time, strengths in log space."""
    out = []
    for row in np.asarray(x, np.float64):
        logs, values = [], []
        for r in range(system.n_rules):
            total = 0.0
            for i, k in enumerate(system.tables.antecedent[r]):
                mean, sigma = system.inputs[i].terms[k].parameters
                d = _gaussian(row[i], mean, sigma)
                d = 1.0 - d if system.tables.negated[r, i] else d
                total += math.log(d) if d > 0 else -math.inf
            logs.append(total)
            term = system.outputs[0].terms[system.tables.consequent[r, 0]]
            values.append(
                float(np.dot(term.parameters[:-1], row)) + term.parameters[-1]
            )
        logs = np.asarray(logs)
        w = np.exp(logs - logs.max())
        out.append(float(np.dot(w, values) / w.sum()))
    return np.asarray(out)


def test_gaussian_weight_exp_minus_32_decides_the_output():
    """MATLAB: gaussmf [1 0] on [0 10], one rule to constant 7, gives 7 at x = 8."""
    x = fj.Variable("x", (0.0, 10.0), (fj.Term("g", "gaussian", (0.0, 1.0)),))
    y = fj.Variable("y", (0.0, 10.0), (fj.Term("c", "constant", (7.0,)),))
    for and_method in ("min", "product"):
        system = fj.FuzzySystem(
            (x,),
            (y,),
            ("if x is g then y is c",),
            kind="sugeno",
            defuzzifier="weighted_average",
            and_method=and_method,
        )
        got = fj.evaluate(system, system.init_params(), jnp.asarray([[8.0]]))
        assert float(got[0, 0]) == 7.0


def far_clusters():
    """Two product-AND rules on Gaussian clusters at 0 and 1 of [-50, 50]: far from
    both, every degree is far below float32's (and float64's) range."""
    x = fj.Variable(
        "x",
        (-50.0, 50.0),
        (fj.Term("a", "gaussian", (0.0, 1.0)), fj.Term("b", "gaussian", (1.0, 1.0))),
    )
    z = fj.Variable("z", (-1.0, 1.0), (fj.Term("u", "gaussian", (0.0, 1e3)),))
    y = fj.Variable(
        "y",
        (0.0, 10.0),
        (fj.Term("p", "constant", (2.0,)), fj.Term("q", "constant", (6.0,))),
    )
    return fj.FuzzySystem(
        (x, z),
        (y,),
        ("if x is a and z is u then y is p", "if x is b and z is u then y is q"),
        kind="sugeno",
        defuzzifier="weighted_average",
        and_method="product",
    )


def test_gaussian_degrees_below_the_dtype_keep_their_logs():
    """Every degree far below float32's range, as at a point far from every cluster
    of a subtractive-clustering ANFIS: the weighted average from the exact logs.
    At x = 37 rule 1's log is -0.5 * 37^2 = -684.5 against rule 2's -648, so its
    weight is exp(-36.5) times rule 2's. As in MATLAB's doubles, a rule below the
    smallest positive double (log -744.4) does not fire: at x = 39 rule 1's log is
    -760.5 (rule 2 alone gives 6), at x = 40 both are (the default, 5)."""
    system = far_clusters()
    assert log_firing.applies(system)
    r = math.exp(-36.5)  # x = 37: w1 / w2; x = -36 (-648 against -684.5): w2 / w1
    rows = [[37.0, 0.0], [-36.0, 0.0], [39.0, 0.0], [40.0, 0.0], [37.0, np.nan]]
    want_rows = [(2 * r + 6) / (r + 1), (2 + 6 * r) / (1 + r), 6.0, 5.0, 5.0]
    rows.append([np.inf, 0.0])
    want_rows.append(5.0)
    for dtype, tol in ((jnp.float32, 1e-6), (jnp.float64, 1e-14)):
        with jax.enable_x64(dtype == jnp.float64):
            params = system.init_params(dtype)
            xs = jnp.asarray(rows, dtype)
            got = np.asarray(fj.evaluate(system, params, xs))[:, 0]
            np.testing.assert_allclose(got, want_rows, rtol=0, atol=tol * 10)
            g = jax.grad(lambda p, xs=xs: fj.evaluate(system, p, xs).sum())(params)
            assert all(np.isfinite(np.asarray(v)).all() for v in jax.tree.leaves(g))


def test_the_exponent_bound_is_the_dtypes():
    assert fj.membership.max_exponent(jnp.float32) == 80.0
    assert fj.membership.max_exponent(jnp.float64) == 707.0
    with jax.enable_x64(True):  # exp(-450): cut to 0 by a float32 bound, not here
        d = fj.membership.gaussian(jnp.asarray(30.0, jnp.float64), 0.0, 1.0)
        assert float(d) == pytest.approx(math.exp(-450.0), rel=1e-12)
    d = fj.membership.gaussian(jnp.asarray(12.0, jnp.float32), 0.0, 1.0)
    assert float(d) == pytest.approx(math.exp(-72.0), rel=1e-5)
    assert float(fj.membership.gaussian(jnp.asarray(13.0), 0.0, 1.0)) == 0.0  # 84.5


@pytest.fixture(scope="module")
def sugeno_case():
    system = anfis("sugeno")
    rng = np.random.default_rng(1)
    x = rng.uniform(-1.0, 1.0, (64, N_INPUTS)).astype(np.float32)
    x[5] = np.nan  # a NaN row: the default, and zero gradient
    return system, x


def test_many_degree_products_in_float32(sugeno_case):
    system, x = sugeno_case
    params = system.init_params()
    assert log_firing.applies(system)
    strengths = np.asarray(fj.firing_strengths(system, params, x))
    assert (strengths[np.arange(64) != 5].max(-1) == 0).all()  # underflow
    y = np.asarray(fj.evaluate(system, params, x))[:, 0]
    ok = np.arange(64) != 5
    expected = loop_sugeno(system, x[ok])
    np.testing.assert_allclose(y[ok], expected, rtol=0, atol=2e-5 * 6)
    assert y[5] == system.default_values()[0]
    with jax.enable_x64(True):
        y64 = np.asarray(
            fj.evaluate(system, system.init_params(jnp.float64), x.astype(np.float64))
        )[:, 0]
    np.testing.assert_allclose(y64[ok], expected, rtol=0, atol=1e-10)


def test_gradients_finite_and_nan_rows_add_nothing(sugeno_case):
    system, x = sugeno_case
    params = system.init_params()

    def loss(p, rows):
        return fj.evaluate(system, p, rows).sum()

    g_all = jax.grad(loss)(params, x)
    g_clean = jax.grad(loss)(params, np.delete(x, 5, axis=0))
    for a, b in zip(jax.tree.leaves(g_all), jax.tree.leaves(g_clean), strict=True):
        a, b = np.asarray(a), np.asarray(b)
        assert np.isfinite(a).all()
        np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6)
    assert any(np.abs(np.asarray(leaf)).max() > 0 for leaf in jax.tree.leaves(g_all))


def test_mamdani_product_implication_in_float32():
    system = anfis("mamdani", n_rules=4, seed=3)
    assert log_firing.applies(system)
    rng = np.random.default_rng(2)
    x = rng.uniform(-1.0, 1.0, (32, N_INPUTS)).astype(np.float32)
    y32 = np.asarray(fj.evaluate(system, system.init_params(), x))
    with jax.enable_x64(True):
        y64 = np.asarray(
            fj.evaluate(system, system.init_params(jnp.float64), x.astype(np.float64))
        )
    default = system.default_values()[0]
    assert (y64 != default).all()
    np.testing.assert_allclose(y32, y64, rtol=0, atol=1e-4)


def test_only_product_and_with_scale_free_outputs():
    sugeno = anfis("sugeno", n=2, n_rules=2)
    assert log_firing.applies(sugeno)
    assert not log_firing.applies(
        fj.FuzzySystem(
            sugeno.inputs,
            sugeno.outputs,
            sugeno.rules,
            kind="sugeno",
            defuzzifier="weighted_sum",
            and_method="product",
        )
    )
    assert not log_firing.applies(
        fj.FuzzySystem(
            sugeno.inputs,
            sugeno.outputs,
            sugeno.rules,
            kind="sugeno",
            defuzzifier="weighted_average",
            and_method="min",
        )
    )
    mamdani = anfis("mamdani", n=2, n_rules=2)
    assert log_firing.applies(mamdani)
    for implication, aggregation in (("min", "sum"), ("product", "probor")):
        other = fj.FuzzySystem(
            mamdani.inputs,
            mamdani.outputs,
            mamdani.rules,
            and_method="product",
            implication=implication,
            aggregation=aggregation,
        )
        assert not log_firing.applies(other)
