"""fuzzylite's norms (fuzzyjax.norms) and Discrete and Binary terms, against
pyfuzzylite as the oracle: each function of two degrees, whole engines that use them
as AND, OR, implication and aggregation, gradients, and the C export's refusal."""

from __future__ import annotations

import fuzzylite as fl
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
from fuzzyjax.io import dumps_c
from fuzzyjax.io import fll as fllio
from fuzzyjax.io._fll_format import _SNORMS, _TNORMS
from fuzzyjax.membership import binary, discrete
from fuzzyjax.norms import SNORMS, TNORMS

NORMS = {**{n: TNORMS[n] for n in TNORMS}, **{n: SNORMS[n] for n in SNORMS}}
FUZZYLITE = {ours: getattr(fl, theirs) for theirs, ours in _TNORMS.items()} | {
    ours: getattr(fl, theirs) for theirs, ours in _SNORMS.items()
}
# Degrees at the corners and edges of [0, 1]^2, where the norms have their cases,
# and random ones.
EDGES = np.array([0.0, 1e-300, 1e-7, 0.25, 0.5, 0.75, 1 - 1e-7, 1.0])
_rng = np.random.default_rng(0)
A = np.concatenate([np.repeat(EDGES, len(EDGES)), _rng.uniform(0, 1, 200)])
B = np.concatenate([np.tile(EDGES, len(EDGES)), _rng.uniform(0, 1, 200)])


def test_every_norm_has_a_fuzzylite_name():
    assert set(FUZZYLITE) == set(NORMS)
    assert set(TNORMS) <= set(fj.operators.AND_METHODS)
    assert set(SNORMS) == set(fj.operators.AGGREGATIONS)


@pytest.mark.parametrize("name", sorted(NORMS))
def test_norm_matches_fuzzylite(name):
    theirs = FUZZYLITE[name]()
    expected = np.array([theirs.compute(a, b) for a, b in zip(A, B, strict=True)])
    with jax.enable_x64(True):
        ours = np.asarray(NORMS[name](jnp.asarray(A), jnp.asarray(B)))
    # fuzzylite's textbook Hamacher sum cancels near (1, 1): at a = b = 1 - 1e-7 it
    # gives 1.0000000011, the exact value being 2a / (1 + a) = 0.99999995
    atol = 2e-9 if name == "hamacher_sum" else 1e-15
    np.testing.assert_allclose(ours, expected, rtol=1e-12, atol=atol)
    if name == "hamacher_sum":
        a = 1.0 - 1e-7
        np.testing.assert_allclose(ours[A == B][-2], 2 * a / (1 + a), rtol=1e-15)
    # and in float32, on the same points rounded
    a32, b32 = np.float32(A), np.float32(B)
    expected = np.array(
        [theirs.compute(float(a), float(b)) for a, b in zip(a32, b32, strict=True)]
    )
    ours32 = np.asarray(NORMS[name](jnp.asarray(a32), jnp.asarray(b32)))
    assert np.isfinite(ours32).all()
    np.testing.assert_allclose(ours32, expected, atol=2e-6)


@pytest.mark.parametrize("name", sorted(NORMS))
def test_norm_stays_a_degree_next_to_one_in_float32(name):
    """Degrees a few ulps below 1 (where a textbook quotient cancels): every norm
    but the unbounded sum stays in [0, 1] and near fuzzylite's value in double."""
    near = np.float32(1.0) - np.arange(12, dtype=np.float32) * np.float32(2.0**-24)
    a32 = np.concatenate([np.repeat(near, len(near)), near, np.zeros_like(near)])
    b32 = np.concatenate([np.tile(near, len(near)), np.zeros_like(near), near])
    ours = np.asarray(NORMS[name](jnp.asarray(a32), jnp.asarray(b32)), np.float64)
    theirs = FUZZYLITE[name]()
    expected = [
        theirs.compute(float(a), float(b)) for a, b in zip(a32, b32, strict=True)
    ]
    if name != "sum":
        assert ((ours >= 0.0) & (ours <= 1.0)).all(), ours.max()
    if not name.startswith(("drastic", "nilpotent")):  # steps: rounding decides
        np.testing.assert_allclose(ours, expected, atol=1e-6)


@pytest.mark.parametrize("name", sorted(NORMS))
def test_norm_is_commutative_with_its_neutral_element(name):
    norm = NORMS[name]
    a, b = jnp.asarray(A), jnp.asarray(B)
    np.testing.assert_array_equal(norm(a, b), norm(b, a))
    neutral = 1.0 if name in TNORMS else 0.0
    np.testing.assert_allclose(
        norm(a, jnp.full_like(a, neutral)), a, rtol=1e-6, atol=1e-7
    )


@pytest.mark.parametrize("name", sorted(NORMS))
def test_norm_gradients_are_finite(name):
    grad = jax.jit(jax.vmap(jax.grad(NORMS[name], argnums=(0, 1))))
    for dtype in (jnp.float32, jnp.float64):
        with jax.enable_x64(dtype == jnp.float64):
            da, db = grad(jnp.asarray(A, dtype), jnp.asarray(B, dtype))
            assert np.isfinite(np.asarray(da)).all()
            assert np.isfinite(np.asarray(db)).all()
            assert np.asarray(da).dtype == np.dtype(dtype)


def random_discrete(rng, lo, hi):
    """x y pairs with sorted x (sometimes a repeated x: a step) and y in [0, 1]."""
    n = int(rng.integers(1, 7))
    xs = np.sort(rng.uniform(lo, hi, n))
    if n > 2 and rng.random() < 0.5:
        xs[1] = xs[2]
    ys = rng.uniform(0, 1, n)
    return tuple(np.stack([xs, ys], axis=1).ravel())


def test_discrete_matches_fuzzylite():
    rng = np.random.default_rng(1)
    for _ in range(40):
        points = random_discrete(rng, -5.0, 5.0)
        theirs = fl.Discrete("d", [float(p) for p in points])
        x = np.concatenate([rng.uniform(-7, 7, 60), points[0::2]])
        if len(set(points[0::2])) < len(points) // 2:  # a step: its x is ambiguous
            x = x[~np.isin(x, points[0::2])]
        expected = np.array([theirs.membership(v) for v in x])
        with jax.enable_x64(True):
            ours = np.asarray(discrete(jnp.asarray(x), jnp.asarray(points)))
        np.testing.assert_allclose(ours, expected, rtol=1e-12, atol=1e-15)


def test_discrete_gradients_are_finite_everywhere():
    points = jnp.array([0.0, 0.0, 1.0, 1.0, 1.0, 0.5, 3.0, 0.0])  # with a step at 1
    x = jnp.array([-jnp.inf, -1.0, 0.0, 0.5, 1.0, 2.0, 3.0, 9.0, jnp.inf])
    value = discrete(x, points)
    np.testing.assert_allclose(value, [0, 0, 0, 0.5, 0.5, 0.25, 0, 0, 0])
    g_x = jax.vmap(jax.grad(discrete), in_axes=(0, None))(x, points)
    g_p = jax.vmap(jax.grad(discrete, argnums=1), in_axes=(0, None))(x, points)
    assert np.isfinite(g_x).all() and np.isfinite(g_p).all()


def test_binary_matches_fuzzylite():
    rng = np.random.default_rng(4)
    cases = [(0.5, 2.0), (0.5, -3.0), (1.0, 1.0), (-2.0, 9.0)]
    cases += [(0.5, np.inf), (0.5, -np.inf)]  # fuzzylite's sides: +-inf
    for start, direction in cases:
        theirs = fl.Binary("b", start, direction)
        x = np.concatenate([rng.uniform(-5, 5, 50), [start, -np.inf, np.inf]])
        expected = np.array([theirs.membership(v) for v in x])
        np.testing.assert_array_equal(
            binary(jnp.asarray(x), start, direction), expected
        )
        g = jax.vmap(jax.grad(binary, argnums=(0, 1, 2)), in_axes=(0, None, None))(
            jnp.asarray(x, jnp.float32), start, direction
        )
        assert all(np.isfinite(np.asarray(part)).all() for part in g)


def test_binary_with_an_infinite_direction_loads_writes_and_exports():
    text = BINARY_ENGINE
    system, _ = fllio.loads(text)
    with jax.enable_x64(True):
        params = system.init_params(np.float64)
    assert system.inputs[0].terms[0].parameters == (0.4, np.inf)
    assert fllio.loads(fllio.dumps(system, params))[0] == system
    back = fj.io.fis.loads(fj.io.fis.dumps(system, params, fuzzylite_mfs=True))[0]
    assert back.inputs == system.inputs
    assert "HUGE_VAL" not in dumps_c(system, params)[1]  # (only its side matters)
    engine = fl.FllImporter().from_string(text)
    x = np.linspace(0, 1, 41)[:, None]
    expected = []
    for row in x:
        engine.input_variables[0].value = float(row[0])
        engine.process()
        expected.append(engine.output_variables[0].value)
    with jax.enable_x64(True):
        ours = fj.evaluate(system, params, x)[:, 0]
    np.testing.assert_allclose(np.asarray(ours), expected, atol=1e-12)
    with pytest.raises(ValueError, match="parameters contain NaN"):
        fj.Term("b", "binary", (0.0, np.nan))


BINARY_ENGINE = """\
Engine: sides
InputVariable: a
  enabled: true
  range: 0.000 1.000
  term: up Binary 0.4 inf
  term: down Binary 0.6 -inf
OutputVariable: y
  enabled: true
  range: 0.000 1.000
  aggregation: Maximum
  defuzzifier: Centroid 100
  default: nan
  term: lo Triangle 0 0.2 0.5
  term: hi Triangle 0.5 0.8 1
RuleBlock:
  enabled: true
  conjunction: none
  disjunction: none
  implication: Minimum
  activation: General
  rule: if a is up then y is hi
  rule: if a is down then y is lo
"""


def test_discrete_terms_are_checked():
    with pytest.raises(ValueError, match="points of 2 numbers"):
        fj.Term("d", "discrete", (0.0, 1.0, 2.0))
    with pytest.raises(ValueError, match="non-decreasing x"):
        fj.Term("d", "discrete", (1.0, 1.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="finite"):
        fj.Term("d", "discrete", (0.0, np.nan))


# ------------------------------------------------------------- whole engines

PAIRS = [  # (conjunction and implication, disjunction and aggregation)
    (t, s)
    for t, s in zip(
        sorted(TNORMS) + ["einstein_product", "hamacher_product"],
        sorted(SNORMS),
        strict=True,
    )
]


def engine_system(tnorm, snorm):
    x = fj.Variable(
        "x",
        (0.0, 10.0),
        (
            fj.Term("low", "discrete", (0.0, 1.0, 2.0, 0.8, 6.0, 0.0)),
            fj.Term("mid", "triangle", (2.0, 5.0, 8.0)),
            fj.Term("high", "gaussian", (10.0, 3.0)),
            fj.Term("far", "binary", (8.5, 10.0)),
        ),
    )
    z = fj.Variable(
        "z",
        (-1.0, 1.0),
        (
            fj.Term("a", "gaussian", (-0.5, 0.2)),
            fj.Term("b", "triangle", (-0.5, 0.0, 0.6)),
            fj.Term("c", "discrete", (0.0, 0.0, 0.5, 1.0, 1.0, 0.3)),
        ),
    )
    y = fj.Variable(
        "y",
        (0.0, 1.0),
        (
            fj.Term("small", "ramp", (0.6, 0.0)),
            fj.Term("medium", "discrete", (0.2, 0.0, 0.5, 1.0, 0.5, 0.7, 0.8, 0.0)),
            fj.Term("large", "sshape", (0.4, 1.0)),
        ),
    )
    rules = [
        "if x is low and z is a then y is small",
        "if x is mid or z is b then y is medium",
        "if x is high and z is not c then y is large",
        "if x is mid and z is c then y is large with 0.7",
        "if x is low or z is c then y is medium",
        "if x is far then y is small with 0.4",
    ]
    return fj.FuzzySystem(
        (x, z),
        (y,),
        rules,
        and_method=tnorm,
        or_method=snorm,
        implication=tnorm,
        aggregation=snorm,
        resolution=300,
        grid="midpoints",
    )


@pytest.mark.parametrize(("tnorm", "snorm"), PAIRS)
def test_engine_matches_pyfuzzylite(tnorm, snorm, monkeypatch):
    """The .fll that save_fll writes, run by pyfuzzylite (every rule kept: tolerance
    0), against fj.evaluate in float64."""
    monkeypatch.setattr(fl.lib, "abs_tolerance", 0.0)
    system = engine_system(tnorm, snorm)
    with jax.enable_x64(True):
        params = system.init_params(jnp.float64)
        text = fllio.dumps(system, params)
        assert fllio.loads(text)[0] == system
        engine = fl.FllImporter().from_string(text)
        rng = np.random.default_rng(2)
        x = np.column_stack([rng.uniform(-1, 11, 60), rng.uniform(-1.2, 1.2, 60)])
        ours = np.asarray(fj.evaluate(system, params, x))[:, 0]
    theirs = []
    for a, b in x:
        engine.input_variables[0].value = float(a)
        engine.input_variables[1].value = float(b)
        try:
            engine.process()
            theirs.append(engine.output_variables[0].value)
        except ZeroDivisionError:  # pyfuzzylite's centroid of an empty set
            theirs.append(np.nan)
    theirs = np.array(theirs)
    fired = ~np.isnan(theirs)
    assert fired.sum() >= 10
    np.testing.assert_allclose(ours[fired], theirs[fired], atol=1e-9)
    np.testing.assert_array_equal(ours[~fired], system.default_values()[0])


def test_engine_outputs_and_gradients_are_finite_for_inf_inputs():
    """Values finite for NaN and infinite inputs; gradients finite for infinite
    inputs, here through Discrete terms and the new norms (the other shapes' limits
    at infinity are the core numerics' concern)."""
    system = engine_system("hamacher_product", "einstein_sum")
    x = system.inputs[0]
    inputs = (
        fj.Variable(
            "x",
            x.universe,
            (x.terms[0], fj.Term("mid", "discrete", (2, 0, 5, 1, 8, 0))),
        ),
        fj.Variable(
            "z",
            (-1.0, 1.0),
            (
                fj.Term("a", "discrete", (-1, 1, 0, 0)),
                fj.Term("b", "discrete", (-0.5, 0, 0, 1, 0.5, 0)),
                fj.Term("c", "discrete", (0, 0, 1, 1)),
            ),
        ),
    )
    system = fj.FuzzySystem(
        inputs,
        system.outputs,
        [
            r
            for r in system.rules
            if all(t not in ("high", "far") for _, t, _ in r.antecedent)
        ],
        and_method="hamacher_product",
        or_method="einstein_sum",
        implication="einstein_product",
        aggregation="normalized_sum",
    )
    params = system.init_params()
    rows = jnp.array([[1.0, 0.2], [jnp.inf, -jnp.inf], [-jnp.inf, 0.1], [5.0, jnp.inf]])

    def loss(params, x):
        return jnp.sum(fj.evaluate(system, params, x))

    y = fj.evaluate(
        system, params, jnp.concatenate([rows, jnp.array([[jnp.nan, 0.3]])])
    )
    assert np.isfinite(np.asarray(y)).all()
    g_params, g_x = jax.jit(jax.grad(loss, argnums=(0, 1)))(params, rows)
    leaves = jax.tree_util.tree_leaves(g_params)
    assert all(np.isfinite(np.asarray(leaf)).all() for leaf in leaves)
    assert np.isfinite(np.asarray(g_x)).all()


def test_c_export_writes_every_norm():
    # (tests/test_io_c.py compiles and runs every norm against fj.evaluate)
    system = engine_system("einstein_product", "max")
    assert "fj_t_einstein_product(" in dumps_c(system, system.init_params()).source
    system = engine_system("min", "hamacher_sum")
    assert "fj_s_hamacher_sum(" in dumps_c(system, system.init_params()).source
    system = engine_system("min", "max")
    assert "fj_t_" not in dumps_c(system, system.init_params()).source


@pytest.mark.parametrize("implication", sorted(fj.operators.IMPLICATIONS))
def test_a_rule_that_does_not_fire_adds_nothing_whatever_its_sets_degrees(implication):
    """A discrete output term may have degrees above 1, and the bounded difference of
    0 and 2 is 1: the rule must still add nothing where it does not fire (as the C
    export and fuzzylite, which triggers only rules that fire), so the output is the
    default where no rule fires, for every defuzzifier."""
    x_var = fj.Variable("x", (0.0, 1.0), (fj.Term("low", "triangle", (0.0, 0.0, 0.5)),))
    high = fj.Term("high", "discrete", (0.0, 2.0, 10.0, 2.0))
    mid = fj.Term("mid", "triangle", (2.0, 5.0, 8.0))
    y_var = fj.Variable("y", (0.0, 10.0), (high, mid))
    rules = (fj.Rule((("x", "low", False),), (("y", "high"),)),)
    for defuzzifier in fj.defuzzify.MAMDANI_DEFUZZIFIERS:
        system = fj.FuzzySystem(
            (x_var,),
            (y_var,),
            rules,
            implication=implication,
            defuzzifier=defuzzifier,
            defaults=(3.0,),
        )
        y = fj.evaluate(system, system.init_params(), jnp.asarray([[0.9], [0.1]]))
        assert float(y[0, 0]) == 3.0, (defuzzifier, y)  # "low" is 0 at x = 0.9
        assert 0.0 <= float(y[1, 0]) <= 10.0
        if implication != "drastic_product":  # (drastic: 0 unless a degree is 1)
            assert float(y[1, 0]) != 3.0, (defuzzifier, y)  # "low" fires 0.8
