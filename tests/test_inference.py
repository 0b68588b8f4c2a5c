"""Inference against a direct, rule-by-rule numpy reference and closed forms; the
empty and NaN cases (jit, vmap and grad: tests/test_inference_transforms.py)."""

import itertools

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
from fuzzyjax import firing, presets

INF = float("inf")


# ------------------------------------------------------------------ a numpy reference


def reference(system, params, x):
    """Mamdani / Sugeno inference written out rule by rule, with no shortcut."""
    x = np.asarray(x, float)
    tables = system.tables

    def degree(var, term, values, block):
        p = np.asarray(block[var.name][term.name], float)
        return np.asarray(fj.membership.membership(term.shape, values, p), float)

    memberships = [
        [degree(v, t, x[:, i], params.inputs) for t in v.terms]
        for i, v in enumerate(system.inputs)
    ]
    strengths = []
    for r, rule in enumerate(system.rules):
        degrees = []
        for i in range(len(system.inputs)):
            k = tables.antecedent[r, i]
            if k >= 0:
                m = memberships[i][k]
                degrees.append(1 - m if tables.negated[r, i] else m)
        degrees = np.array(degrees)
        if rule.connective == "or" and system.or_method == "max":
            s = degrees.max(0)
        elif rule.connective == "or":
            s = 1 - np.prod(1 - degrees, axis=0)
        elif system.and_method == "min":
            s = degrees.min(0)
        else:
            s = np.prod(degrees, axis=0)
        strengths.append(s * float(params.rule_weights[r]))
    out = np.zeros((x.shape[0], len(system.outputs)))
    for o, var in enumerate(system.outputs):
        default = system.default_values()[o]
        used = [r for r in range(system.n_rules) if tables.consequent[r, o] >= 0]
        terms = [var.terms[tables.consequent[r, o]] for r in used]
        w = np.array([strengths[r] for r in used])  # (R_o, B)
        if system.kind == "sugeno":
            z = []
            for t in terms:
                p = np.asarray(params.outputs[var.name][t.name], float)
                z.append(
                    np.full(len(x), p[0])
                    if t.shape == "constant"
                    else x @ p[:-1] + p[-1]
                )
            z, total = np.array(z), w.sum(0)
            value = (w * z).sum(0)
            if system.defuzzifier == "weighted_average":
                value = value / np.where(total > 1e-12, total, 1.0)
            out[:, o] = np.where(total > 1e-12, value, default)
            continue
        lo, hi = var.universe
        n = system.resolution
        grid = (
            lo + (hi - lo) * (np.arange(n) + 0.5) / n
            if system.grid == "midpoints"
            else lo + (hi - lo) * np.arange(n) / (n - 1)  # (MATLAB's linspace)
        )
        mu = np.array([degree(var, t, grid, params.outputs) for t in terms])  # (R_o, G)
        for b in range(len(x)):
            s = w[:, b : b + 1]
            implied = np.minimum(s, mu) if system.implication == "min" else s * mu
            if system.aggregation == "max":
                agg = implied.max(0)
            elif system.aggregation == "sum":
                agg = implied.sum(0)
            else:
                agg = 1 - np.prod(1 - implied, axis=0)
            out[b, o] = defuzzify_reference(system.defuzzifier, agg, grid, default)
    return out


def defuzzify_reference(method, agg, grid, default):
    if agg.sum() <= 1e-12:
        return default
    if method == "centroid":
        return (agg * grid).sum() / agg.sum()
    if method == "bisector":
        c = np.cumsum(agg)
        return grid[np.nonzero(c >= c[-1] / 2)[0][0]]
    at = np.nonzero(agg >= agg.max() * (1 - 1e-6))[0]
    top = grid[at]
    run = at[: np.argmax(np.diff(np.append(at, at[-1] + 2)) > 1) + 1]  # the first run
    return {
        "middle_of_first_maximum": 0.5 * (grid[run[0]] + grid[run[-1]]),  # fuzzylite
        "mom": top.mean(),
        "som": top[np.argmin(np.abs(top))],  # MATLAB: smallest absolute value
        "lom": top[np.argmax(np.abs(top))],
        "leftmost_maximum": top[0],  # fuzzylite
        "rightmost_maximum": top[-1],
    }[method]


def random_system(seed, **options):
    """Two inputs of mixed shapes; one output; shared consequents, NOT, don't care."""
    rng = np.random.default_rng(seed)
    a = fj.strong_partition("a", (-1.0, 1.0), ("n", "z", "p"), [-0.7, 0.1, 0.6])
    b = fj.Variable(
        "b",
        (0.0, 10.0),
        (
            fj.Term("lo", "gaussian", (2.0, 1.5 + rng.uniform())),
            fj.Term("mid", "bell", (2.0, 2.5, 5.0 + rng.uniform())),
            fj.Term("hi", "sigmoid", (1.5, 7.0)),
        ),
    )
    c = fj.Variable(
        "c",
        (-5.0, 5.0),
        (
            fj.Term("neg", "trapezoid", (-6.0, -5.0, -3.0, 0.0)),
            fj.Term("zero", "triangle", (-2.0, 0.0, 2.5)),
            fj.Term("pos", "gaussian", (3.0, 1.2)),
        ),
    )
    rules = [
        "if a is n and b is lo then c is neg",
        "if a is n and b is hi then c is neg",  # shares a consequent
        "if a is z then c is zero with 0.8",  # don't care on b
        "if a is not z and b is mid then c is zero",
        "if a is p or b is hi then c is pos",
        "if a is p and b is not lo then c is pos with 0.6",
    ]
    return fj.FuzzySystem((a, b), (c,), rules, **options)


def sample_inputs(n, seed=1):
    rng = np.random.default_rng(seed)
    x = np.stack([rng.uniform(-1.2, 1.2, n), rng.uniform(-1.0, 11.0, n)], axis=-1)
    x[:3] = [[-0.7, 2.0], [0.1, 5.0], [0.6, 7.0]]  # on the kinks and peaks
    return x


COMBINATIONS = list(
    itertools.product(
        ("min", "product"),
        ("max", "probor"),
        ("min", "product"),
        ("max", "sum", "probor"),
    )
)


@pytest.mark.parametrize("and_, or_, imp, agg", COMBINATIONS)
def test_mamdani_matches_rule_by_rule_reference(and_, or_, imp, agg):
    with jax.enable_x64(True):
        system = random_system(
            0,
            and_method=and_,
            or_method=or_,
            implication=imp,
            aggregation=agg,
            resolution=101,
        )
        params = system.init_params(jnp.float64)
        x = sample_inputs(40)
        got = np.asarray(fj.evaluate(system, params, jnp.asarray(x)))
        np.testing.assert_allclose(
            got, reference(system, params, x), rtol=1e-10, atol=1e-10
        )
        # the forward (column) and gradient (matrix) formulations are one function
        args = (system, params.inputs, params.rule_weights, jnp.asarray(x))
        by_columns = firing._activations_by_columns(*args)
        by_matrix = firing._activations_by_matrix(*args)
        for a, b in zip(by_columns, by_matrix, strict=True):
            np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("method", fj.defuzzify.MAMDANI_DEFUZZIFIERS)
@pytest.mark.parametrize("grid", ["endpoints", "midpoints"])
def test_defuzzifiers_match_reference(method, grid):
    with jax.enable_x64(True):
        system = random_system(3, defuzzifier=method, grid=grid, resolution=64)
        params = system.init_params(jnp.float64)
        x = sample_inputs(30, seed=5)
        got = np.asarray(fj.evaluate(system, params, jnp.asarray(x)))
        np.testing.assert_allclose(
            got, reference(system, params, x), rtol=1e-9, atol=1e-9
        )


def sugeno_system(defuzzifier="weighted_average"):
    a = fj.strong_partition("a", (0.0, 1.0), ("s", "l"), [0.2, 0.8])
    b = fj.Variable("b", (0.0, 1.0), (fj.Term("q", "gaussian", (0.5, 0.2)),))
    y = fj.Variable(
        "y",
        (-10.0, 10.0),
        (fj.Term("k", "constant", (3.0,)), fj.Term("lin", "linear", (2.0, -1.0, 0.5))),
    )
    rules = [
        "if a is s then y is k",
        "if a is l and b is q then y is lin",
        "if b is not q then y is lin with 0.5",
    ]
    return fj.FuzzySystem((a, b), (y,), rules, kind="sugeno", defuzzifier=defuzzifier)


@pytest.mark.parametrize("defuzzifier", ["weighted_average", "weighted_sum"])
def test_sugeno_zero_and_first_order(defuzzifier):
    with jax.enable_x64(True):
        system = sugeno_system(defuzzifier)
        params = system.init_params(jnp.float64)
        x = np.random.default_rng(2).uniform(0, 1, (25, 2))
        got = np.asarray(fj.evaluate(system, params, jnp.asarray(x)))
        np.testing.assert_allclose(got, reference(system, params, x), rtol=1e-12)
        # one point by hand: a = 0.5 (s: 0.5, l: 0.5), b = 0.5 (q: 1)
        w = np.array([0.5, 0.5, 0.0])
        z = np.array([3.0, 2 * 0.5 - 0.5 + 0.5, 2 * 0.5 - 0.5 + 0.5])
        want = (
            (w * z).sum() / w.sum()
            if defuzzifier == "weighted_average"
            else (w * z).sum()
        )
        assert float(
            fj.evaluate(system, params, jnp.array([0.5, 0.5]))[0]
        ) == pytest.approx(want)


# ------------------------------------------------------------------ closed forms


def one_rule_system(resolution=201):
    x = fj.Variable(
        "x", (0.0, 1.0), (fj.Term("on", "trapezoid", (0.0, 1.0, INF, INF)),)
    )
    y = fj.Variable("y", (0.0, 10.0), (fj.Term("t", "triangle", (2.0, 4.0, 8.0)),))
    return fj.FuzzySystem(
        (x,), (y,), ("if x is on then y is t",), resolution=resolution
    )


def clipped_triangle_centroid(alpha, a=2.0, b=4.0, c=8.0):
    """Exact centroid of min(alpha, triangle(a, b, c))."""
    p, q = a + alpha * (b - a), c - alpha * (c - b)  # plateau
    pieces = [  # (z0, z1, mu0, mu1) linear pieces
        (a, p, 0.0, alpha),
        (p, q, alpha, alpha),
        (q, c, alpha, 0.0),
    ]
    area = moment = 0.0
    for z0, z1, m0, m1 in pieces:
        h = z1 - z0
        area += h * (m0 + m1) / 2
        moment += h * (m0 * (2 * z0 + z1) + m1 * (z0 + 2 * z1)) / 6
    return moment / area


@pytest.mark.parametrize("alpha", [1.0, 0.5, 0.2])
def test_clipped_triangle_centroid_converges_to_closed_form(alpha):
    with jax.enable_x64(True):
        exact = clipped_triangle_centroid(alpha)
        errors = []
        for n in (101, 401, 1601):
            system = one_rule_system(n)
            y = float(
                fj.evaluate(
                    system, system.init_params(jnp.float64), jnp.array([alpha])
                )[0]
            )
            errors.append(abs(y - exact))
        assert errors[-1] < 1e-4
        assert errors[0] > errors[1] > errors[2] or errors[0] < 1e-9


def test_rules_with_the_same_consequent_combine():
    x = fj.Variable(
        "x",
        (0.0, 1.0),
        (
            fj.Term("a", "triangle", (0.0, 0.0, 1.0)),
            fj.Term("b", "triangle", (0.0, 1.0, 1.0)),
        ),
    )
    y = fj.Variable(
        "y",
        (0.0, 10.0),
        (
            fj.Term("lo", "triangle", (0.0, 2.0, 4.0)),
            fj.Term("hi", "triangle", (6, 8, 10)),
        ),
    )
    rules = (
        "if x is a then y is lo",
        "if x is b then y is lo",
        "if x is b then y is hi",
    )
    with jax.enable_x64(True):
        for aggregation in ("max", "sum"):
            system = fj.FuzzySystem((x,), (y,), rules, aggregation=aggregation)
            params = system.init_params(jnp.float64)
            got = float(fj.evaluate(system, params, jnp.array([0.3]))[0])
            grid = np.linspace(0, 10, 201)
            lo = np.clip(1 - np.abs(grid - 2) / 2, 0, 1)
            hi = np.clip(1 - np.abs(grid - 8) / 2, 0, 1)
            parts = [np.minimum(0.7, lo), np.minimum(0.3, lo), np.minimum(0.3, hi)]
            agg = np.max(parts, 0) if aggregation == "max" else np.sum(parts, 0)
            assert got == pytest.approx((agg * grid).sum() / agg.sum(), rel=1e-12)
        # and the shared consequent is not lost: max-aggregation with only rule 2 firing
        system = fj.FuzzySystem((x,), (y,), rules)
        strengths = fj.firing_strengths(system, system.init_params(), jnp.array([1.0]))
        np.testing.assert_allclose(strengths, [0.0, 1.0, 1.0])


def test_paper_controller_firing_strengths_by_hand():
    system, params = presets.paper_controller()
    s = np.asarray(fj.firing_strengths(system, params, jnp.array([14.0, 25.0])))
    # e_d = 14 mm: SD 1 - (14 - 9.428)/(19.51 - 9.428), MD the rest; e_theta = 25 deg:
    # ZA (50 - 25)/(50 - 0.0532), PA the rest.
    sd = 1 - (14 - 9.428) / (19.51 - 9.428)
    za = (50 - 25) / (50 - 0.0532)
    want = np.zeros(25)
    want[5] = min(sd, za)  # SD, ZA
    want[6] = min(sd, 1 - za)  # SD, PA
    want[10] = min(1 - sd, za)  # MD, ZA
    want[11] = min(1 - sd, 1 - za)  # MD, PA
    np.testing.assert_allclose(s, want, rtol=1e-5, atol=1e-7)
    # fuzzify takes the same inputs, of any batch shape, and gives those degrees
    e_d, e_theta = (np.asarray(d) for d in fj.fuzzify(system, params, [14.0, 25.0]))
    np.testing.assert_allclose(e_d[1:3], [sd, 1 - sd], rtol=1e-5)
    np.testing.assert_allclose(e_theta[2:4], [za, 1 - za], rtol=1e-5)
    x = jnp.asarray(np.random.default_rng(0).uniform(-50, 150, (2, 3, 2)))
    batched = fj.fuzzify(system, params, x)
    flat = fj.fuzzify(system, params, x.reshape(6, 2))
    for b, f, v in zip(batched, flat, system.inputs, strict=True):
        assert b.shape == (2, 3, len(v.terms))
        np.testing.assert_array_equal(np.asarray(b).reshape(6, -1), f)
    with pytest.raises(ValueError, match=r"x must have shape \(\.\.\., 2\)"):
        fj.fuzzify(system, params, jnp.zeros((4, 3)))


def test_aggregated_output_defuzzifies_to_evaluate():
    system, params = presets.paper_controller()
    x = jnp.array([[14.0, 25.0], [70.0, -130.0]])
    sets = fj.aggregated_output(system, params, x)
    assert sets.grid.shape == (2, 201) and sets.membership.shape == (2, 2, 201)
    m, z = np.asarray(sets.membership, float), np.asarray(sets.grid, float)
    centroid = (m * z).sum(-1) / m.sum(-1)
    np.testing.assert_allclose(centroid, fj.evaluate(system, params, x), rtol=1e-5)


# ------------------------------------------------------------------ empty and NaN


def test_no_rule_fires_gives_the_midpoint_or_the_default():
    x = fj.Variable("x", (0.0, 10.0), (fj.Term("a", "triangle", (1.0, 2.0, 3.0)),))
    y = fj.Variable("y", (-4.0, 10.0), (fj.Term("b", "triangle", (0.0, 1.0, 2.0)),))
    system = fj.FuzzySystem((x,), (y,), ("if x is a then y is b",))
    params = system.init_params()
    off = jnp.array([[5.0], [0.0], [1e30], [-1e30]])
    np.testing.assert_array_equal(fj.evaluate(system, params, off), 3.0)
    custom = fj.FuzzySystem((x,), (y,), ("if x is a then y is b",), defaults=(-1.5,))
    np.testing.assert_array_equal(fj.evaluate(custom, params, off), -1.5)
    grads = jax.grad(lambda p: fj.evaluate(system, p, off).sum())(params)
    assert all(np.isfinite(np.asarray(g)).all() for g in jax.tree.leaves(grads))


def test_nan_input_matches_no_term():
    system = random_system(0)
    params = system.init_params()
    x = jnp.array([[jnp.nan, 5.0], [0.1, jnp.nan], [jnp.nan, jnp.nan]])
    y = np.asarray(fj.evaluate(system, params, x))
    assert np.isfinite(y).all()
    s = np.asarray(fj.firing_strengths(system, params, x))
    # a = NaN: only rule 5's "b is hi" clause can fire (an OR); b = NaN: only rule 3
    # (which does not test b) fires.
    b_hi = float(fj.sigmoid(5.0, 1.5, 7.0))
    np.testing.assert_allclose(s[0], [0, 0, 0, 0, b_hi, 0], atol=1e-7)
    a_z = float(fj.triangle(0.1, -0.7, 0.1, 0.6))
    np.testing.assert_allclose(s[1], [0, 0, 0.8 * a_z, 0, 0, 0], atol=1e-7)
    assert y[2, 0] == 0.0  # nothing fires: the midpoint of (-5, 5)
