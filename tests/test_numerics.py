"""Adversarial numerics of the fuzzy core, each defect class with its smallest case:
NaN / infinite rows and gradients, overflowing consequents, infinite parameters, output
universes against the evaluation dtype, half-precision inputs, near-coincident knots,
the no-fire threshold and small API gaps."""

from functools import partial

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from compiled import evaluate_and_gradient

import fuzzyjax as fj
from fuzzyjax import membership as mf

T, V = fj.Term, fj.Variable
BAD = [np.nan, np.inf, -np.inf]


def mamdani(universe=(0.0, 10.0), **kw):
    lo, hi = universe
    x = V("x", (0.0, 10.0), (T("lo", "triangle", (0.0, 0.0, 5.0)),
                             T("hi", "gaussian", (10.0, 2.0))))  # fmt: skip
    y = V("y", universe, (T("a", "triangle", (lo, lo, hi)),
                          T("b", "triangle", (lo, hi, hi))))  # fmt: skip
    rules = ["if x is lo then y is a", "if x is hi then y is b"]
    return fj.FuzzySystem((x,), (y,), rules, **kw)


def sugeno(consequent=(1e38, 0.0)):
    x = V("x", (0.0, 10.0), (T("lo", "triangle", (0.0, 0.0, 5.0)),
                             T("hi", "gaussian", (10.0, 2.0))))  # fmt: skip
    y = V("y", (0.0, 10.0), (T("a", "constant", (1.0,)),
                             T("b", "linear", consequent)))  # fmt: skip
    rules = ["if x is lo then y is a", "if x is hi then y is b"]
    return fj.FuzzySystem(
        (x,), (y,), rules, kind="sugeno", defuzzifier="weighted_average"
    )


def outputs_and_grads(system, params, x):
    """``fj.evaluate``'s outputs and the gradient of their sum with respect to the
    parameters, flattened, from one compiled program (tests/compiled.py)."""
    y, g = evaluate_and_gradient(system, params, x)
    return np.asarray(y), np.concatenate(
        [np.ravel(leaf) for leaf in jax.tree.leaves(g)]
    )


def grads(system, params, x):
    return outputs_and_grads(system, params, x)[1]


@partial(jax.jit, static_argnums=0)
def membership_and_gradients(f, p, x):
    """``f(x, *p)`` and the gradients of its sum with respect to ``p`` and ``x``."""
    return f(x, *p), jax.grad(lambda p, x: f(x, *p).sum(), argnums=(0, 1))(p, x)


# ------------------------------------------------------------------ defect 1


@pytest.mark.parametrize("kind", ["mamdani", "sugeno"])
def test_a_nan_row_contributes_nothing_to_the_gradient(kind):
    system = mamdani() if kind == "mamdani" else sugeno((0.5, 1.0))
    params = system.init_params()
    clean = jnp.array([[1.0], [7.0], [9.5]])
    want = grads(system, params, clean)
    assert np.isfinite(want).all() and np.abs(want).sum() > 0
    for bad in BAD:
        x = jnp.array([[1.0], [bad], [7.0], [9.5]])
        y, got = outputs_and_grads(system, params, x)
        assert np.isfinite(got).all(), bad
        assert np.isfinite(y).all()
        if np.isnan(bad):  # exactly the gradient of the other rows
            np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-6)
            assert y[1, 0] == pytest.approx(5.0)  # no rule fires: the midpoint


def test_gradient_with_respect_to_the_inputs_is_finite_and_zero_on_nan_rows():
    system = mamdani()
    x = jnp.array([[np.nan], [np.inf], [-np.inf], [3e38], [2.0]])
    gx = jax.jit(
        jax.grad(lambda x: fj.evaluate(system, system.init_params(), x).sum())
    )(x)
    assert np.isfinite(np.asarray(gx)).all()
    assert gx[0, 0] == 0.0 and gx[4, 0] != 0.0


# ------------------------------------------------------------------ defect 2


def test_overflowing_sugeno_consequent_gives_a_finite_output():
    system = sugeno((1e38, 0.0))  # 1e38 * x overflows float32 for x > 3.4
    y = np.asarray(fj.evaluate(system, system.init_params(), jnp.array([[9.0], [3.0]])))
    assert np.isfinite(y).all()
    big = float(np.finfo(np.float32).max)
    assert y[0, 0] == pytest.approx(big, rel=1e-6)  # all weight on the clamped value
    lo, hi = 1 - 3 / 5, float(np.exp(-(49 / 8)))  # degrees at x = 3
    want = (lo * 1.0 + hi * 3e38) / (lo + hi)
    assert y[1, 0] == pytest.approx(want, rel=1e-5)


def test_sugeno_weighted_average_of_constants_stays_between_them():
    system = sugeno((0.0, 10.0))
    x = jnp.linspace(-1.0, 11.0, 257)[:, None]
    y = np.asarray(fj.evaluate(system, system.init_params(), x))
    assert (y >= 1.0).all() and (y <= 10.0).all()


# ------------------------------------------------------------------ defect 3


@pytest.mark.parametrize(
    "shape,params,label",
    [
        ("sigmoid", (np.inf, 0.0), "slope"),
        ("bell", (1.0, np.inf, 0.0), "b"),
        ("concave", (-np.inf, 1.0), "inflection"),
        ("gaussian", (0.0, np.inf), "sigma"),
        ("ramp", (0.0, -np.inf), "end"),
    ],
)
def test_infinite_parameters_are_refused_naming_term_and_parameter(
    shape, params, label
):
    with pytest.raises(ValueError, match=rf"'odd' \({shape}\): parameter {label}"):
        T("odd", shape, params)


def test_open_shoulders_are_still_accepted_and_finite():
    x = V("x", (0.0, 10.0), (T("l", "trapezoid", (-np.inf, -np.inf, 2.0, 4.0)),
                             T("r", "triangle", (6.0, 8.0, np.inf))))  # fmt: skip
    y = V("y", (0.0, 1.0), (T("a", "triangle", (0.0, 0.0, 1.0)),
                            T("b", "triangle", (0.0, 1.0, 1.0))))  # fmt: skip
    s = fj.FuzzySystem((x,), (y,), ["if x is l then y is a", "if x is r then y is b"])
    xs = jnp.array([[-1e30], [1.0], [3.0], [9.0], [1e30], [np.inf]])
    y, g = outputs_and_grads(s, s.init_params(), xs)
    assert np.isfinite(y).all()
    assert np.isfinite(g[2:]).all()  # finite parameters


def test_a_nan_degree_never_counts_as_firing():
    system = mamdani()
    p = system.init_params()
    inputs = {"x": {**p.inputs["x"], "hi": jnp.array([np.nan, 2.0])}}
    p = p._replace(inputs=inputs)
    # only "hi" could fire at x = 9.5: with a NaN mean it does not, so the midpoint
    y = fj.evaluate(system, p, jnp.array([[9.5]]))
    assert float(y[0, 0]) == 5.0
    s = fj.firing_strengths(system, p, jnp.array([[9.5]]))
    np.testing.assert_array_equal(s, [[0.0, 0.0]])
    nan_weight = p._replace(rule_weights=jnp.array([1.0, np.nan]))
    assert float(fj.evaluate(system, nan_weight, jnp.array([[9.5]]))[0, 0]) == 5.0


# ------------------------------------------------------------------ defect 4


@pytest.mark.parametrize("universe", [(-1e300, 1e300), (1e39, 2e39)])
def test_universes_are_checked_against_the_evaluation_dtype(universe):
    system = mamdani(universe)
    # parameters that do not fit float32 are refused where they are cast
    with pytest.raises(ValueError, match=r"output 'y' term '\w+': .* float32"):
        system.init_params(jnp.float32)
    # and the universe where the system is evaluated, whatever the parameters
    with jax.enable_x64(True):
        shapes = system.init_params(jnp.float64)
    zeros = jax.tree.map(lambda a: np.zeros(np.shape(a), np.float32), shapes)
    with pytest.raises(ValueError, match=r"output 'y': universe .* float32"):
        fj.evaluate(system, zeros, jnp.ones((2, 1), jnp.float32))
    with jax.enable_x64(True):
        y = fj.evaluate(system, system.init_params(jnp.float64), jnp.ones((2, 1)))
        assert y.dtype == jnp.float64 and np.isfinite(np.asarray(y)).all()
        assert universe[0] <= float(y[0, 0]) <= universe[1]


@pytest.mark.parametrize(
    "universe", [(1e6, 1e6 + 1), (0.0, 1.0), (-3.1, 7.7), (1e-30, 3e-30)]
)
def test_outputs_lie_inside_the_universe_in_float32(universe):
    system = mamdani(universe, resolution=101)
    x = jnp.linspace(-2.0, 12.0, 2001, dtype=jnp.float32)[:, None]
    y = np.asarray(fj.evaluate(system, system.init_params(), x))
    lo, hi = np.float32(universe[0]), np.float32(universe[1])
    assert np.isfinite(y).all()
    assert (y >= lo).all() and (y <= hi).all()


def test_centroid_relative_to_the_universe_matches_float64():
    # a far-off universe: in float32 an absolute sum(mu z) / sum(mu) loses the offset
    universe = (1e5, 1e5 + 2.0)
    system = mamdani(universe, resolution=101)
    x = jnp.linspace(0.0, 10.0, 11)[:, None]
    y32 = np.asarray(fj.evaluate(system, system.init_params(), x), float)
    with jax.enable_x64(True):
        y64 = np.asarray(fj.evaluate(system, system.init_params(jnp.float64), x))
    np.testing.assert_allclose(y32, y64, rtol=0, atol=2 * 0.0078125)  # 2 ulp at 1e5


# ------------------------------------------------------------------ defect 5


@pytest.mark.parametrize("dtype", [jnp.float16, jnp.bfloat16])
def test_half_precision_inputs_are_computed_in_float32(dtype):
    system = mamdani((0.0, 1e5))  # above float16's largest value, 65504
    x = jnp.array([[1.0], [4.0], [10.0]], dtype)
    y = fj.evaluate(system, system.init_params(), x)
    assert y.dtype == jnp.float32
    want = fj.evaluate(system, system.init_params(), x.astype(jnp.float32))
    np.testing.assert_array_equal(y, want)
    # at x = 10 only b = triangle(0, 1e5, 1e5) fires: its centroid is about 2e5 / 3
    assert float(y[2, 0]) == pytest.approx(2e5 / 3, rel=5e-3) and y[2, 0] > 65504


def test_complex_inputs_are_refused_not_truncated():
    # (a cast would drop the imaginary part without a word)
    system = mamdani((0.0, 10.0))
    x = jnp.array([[1.0 + 2.0j]], jnp.complex64)
    with pytest.raises(ValueError, match="x must be real, got complex64"):
        fj.evaluate(system, system.init_params(), x)
    y = fj.evaluate(system, system.init_params(), jnp.array([[1]], jnp.int32))
    assert y.dtype == jnp.float32 and np.isfinite(y).all()


# ------------------------------------------------------------------ defect 6


@pytest.mark.parametrize("width", [1e-20, 1e-30, 1e-38, 1e-44, 1e-5])
def test_near_coincident_knots_have_finite_gradients(width):
    x = jnp.array([0.0, 0.5 * width, width, 2 * width, 1.0], jnp.float32)
    for f, p in [
        (mf.triangle, (0.0, width, 1.0)),
        (mf.trapezoid, (0.0, width, 2 * width, 1.0)),
        (mf.sshape, (0.0, width)),
        (mf.gaussian, (0.0, width)),
        (mf.bell, (width, 2.0, 0.0)),
        (mf.cosine, (0.0, width)),
        (mf.spike, (0.0, width)),
    ]:
        p = jnp.asarray(p, jnp.float32)  # (traced: one compile per shape)
        value, (gp, gx) = membership_and_gradients(f, p, x)
        assert np.isfinite(np.asarray(gp)).all(), (f.__name__, width)
        assert np.isfinite(np.asarray(gx)).all(), (f.__name__, width)
        assert np.isfinite(np.asarray(value)).all()


@pytest.mark.parametrize("a", [1e-10, 1e-15, 1e-18])
def test_a_narrow_bell_is_one_at_its_centre(a):
    # log|(x - c) / a| at x == c must not count -log(a) * 2b as the exponent
    x = jnp.array([0.0, 0.5 * a, 3 * a], jnp.float32)
    got = np.asarray(jax.jit(mf.bell)(x, jnp.float32(a), 4.0, 0.0))
    np.testing.assert_allclose(got, [1.0, 1 / (1 + 0.5**8), 1 / (1 + 3.0**8)], 1e-4)
    assert got[0] == 1.0


def test_huge_widths_do_not_flush_to_zero():
    # 1 / 3e38 is subnormal in float32: the ratios must not become 0
    x = jnp.array([1e37, 2e38], jnp.float32)
    np.testing.assert_allclose(
        jax.jit(mf.triangle)(x, -3e38, 0.0, 3e38), [1 - 1 / 30, 1 / 3], rtol=1e-6
    )
    np.testing.assert_allclose(
        jax.jit(mf.gaussian)(x, 0.0, 3e38),
        np.exp(-0.5 * (np.array([1e37, 2e38]) / 3e38) ** 2),
        rtol=1e-6,
    )


# ------------------------------------------------------------------ no-fire threshold


def test_a_tiny_firing_strength_still_decides_the_output():
    # MATLAB: gaussmf [1 0] on [0 10], one rule to constant 7: 7 at x = 8 (w = e^-32)
    x = V("x", (0.0, 10.0), (T("g", "gaussian", (0.0, 1.0)),))
    y = V("y", (0.0, 10.0), (T("c", "constant", (7.0,)),))
    s = fj.FuzzySystem(
        (x,), (y,), ["if x is g then y is c"], kind="sugeno",
        defuzzifier="weighted_average",
    )  # fmt: skip
    got, g = outputs_and_grads(s, s.init_params(), jnp.array([[8.0], [13.0], [20.0]]))
    # e^-32 = 1.3e-14 fires; e^-84.5 and e^-200 are past float32's exponent bound
    # (fj.membership.max_exponent, 80): exactly 0
    np.testing.assert_array_equal(got[:, 0], [7.0, 5.0, 5.0])
    assert np.isfinite(g).all()
    with jax.enable_x64(True):  # e^-200 fires in float64, as in MATLAB
        x64 = jnp.array([[20.0], [40.0]], jnp.float64)
        got, g = outputs_and_grads(s, s.init_params(jnp.float64), x64)
    np.testing.assert_array_equal(got[:, 0], [7.0, 5.0])  # (e^-800: past 707)
    assert np.isfinite(g).all()


def test_tiny_mamdani_sets_defuzzify_as_their_shape():
    system = mamdani(implication="product")  # scaled sets: the same centroid
    p = system.init_params()
    x = jnp.array([[8.0]])  # (one compiled program: the weights are traced)
    want = float(outputs_and_grads(system, p, x)[0][0, 0])
    for w in (1e-20, 1e-30):
        scaled = p._replace(rule_weights=jnp.array([w, w]))
        got, g = outputs_and_grads(system, scaled, x)
        assert float(got[0, 0]) == pytest.approx(want, rel=1e-5), w
        assert np.isfinite(g).all()
    none = p._replace(rule_weights=jnp.array([0.0, 0.0]))
    got, g = outputs_and_grads(system, none, x)
    assert float(got[0, 0]) == 5.0
    assert np.isfinite(g).all()


# ------------------------------------------------------------------ defect 9


@pytest.mark.parametrize(
    "text",
    [
        "if (x is lo then y is a",
        "if x is lo) then y is a",
        "if (x is lo and (x is hi) then y is a",
        "if x is lo) and (x is hi then y is a",
        "if x is lo then (y is a",
    ],
)
def test_unbalanced_parentheses_are_refused(text):
    with pytest.raises(ValueError, match="unbalanced parentheses"):
        fj.parse_rule(text)


def test_balanced_parentheses_still_parse():
    r = fj.parse_rule("if (x is lo) and (z is not hi) then (y is a)")
    assert r.antecedent == (("x", "lo", False), ("z", "hi", True))


def test_small_api_gaps():
    s = mamdani(resolution=np.int64(101))
    assert s.resolution == 101 and type(s.resolution) is int
    with pytest.raises(ValueError, match="resolution"):
        mamdani(resolution=True)
    with pytest.raises(ValueError, match="variable 'x': universe"):
        V("x", None, (T("a", "triangle", (0.0, 1.0, 2.0)),))
    with pytest.raises(ValueError, match="term 'a': parameters None"):
        T("a", "triangle", None)
    with pytest.raises(ValueError, match="term 'a': parameters"):
        T("a", "triangle", (0.0, None, 1.0))
    x = V("x", (0.0, 1.0), (T("a", "triangle", (0.0, 0.5, 1.0)),))
    with pytest.raises(ValueError, match="rules must be a sequence.*wrap"):
        fj.FuzzySystem((x,), (V("y", (0, 1), x.terms),), "if x is a then y is a")


def test_a_triangle_peak_is_exactly_one_so_its_negation_is_zero():
    peak = np.float32(0.3)
    x = V("x", (0.0, 1.0), (T("p", "triangle", (0.1, 0.3, 0.7)),))
    y = V("y", (0.0, 1.0), (T("a", "triangle", (0.0, 0.5, 1.0)),))
    s = fj.FuzzySystem((x,), (y,), ["if x is not p then y is a"])
    strength = fj.firing_strengths(s, s.init_params(), jnp.array([[peak]]))
    assert float(strength[0, 0]) == 0.0
    assert float(mf.triangle(jnp.float32(0.3), 0.1, 0.3, 0.7)) == 1.0
    assert float(fj.evaluate(s, s.init_params(), jnp.array([[peak]]))[0, 0]) == 0.5
