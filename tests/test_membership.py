"""Membership functions against their closed forms, at and around every kink."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj

EPS = 1e-4


def tri_ref(x, a, b, c):
    x = np.asarray(x, float)
    out = np.zeros_like(x)
    left = (x > a) & (x < b)
    right = (x >= b) & (x < c)
    out[left] = (x[left] - a) / (b - a)
    out[right] = (c - x[right]) / (c - b)
    out[x == b] = 1.0
    return out


def trap_ref(x, a, b, c, d):
    x = np.asarray(x, float)
    up = np.ones_like(x) if np.isneginf(a) else np.clip((x - a) / (b - a), 0, 1)
    down = np.ones_like(x) if np.isposinf(d) else np.clip((d - x) / (d - c), 0, 1)
    return np.minimum(up, down)


def around(*points):
    return np.array(sorted({p + e for p in points for e in (-EPS, 0.0, EPS)}))


@pytest.mark.parametrize("abc", [(-1.0, 0.5, 3.0), (0.0, 0.0, 2.0), (-2.0, 1.0, 1.0)])
def test_triangle_matches_closed_form_at_kinks(abc):
    a, b, c = abc
    x = np.concatenate([around(a, b, c), np.linspace(a - 2, c + 2, 101)])
    got = np.asarray(fj.triangle(jnp.asarray(x, jnp.float32), a, b, c))
    want = tri_ref(x, a, b, c)
    if a == b:  # a vertical left flank: 1 from b on
        want = np.where(x == b, 1.0, want)
    np.testing.assert_allclose(got, want, atol=2e-6)
    assert got[np.argmin(np.abs(x - b))] == 1.0


def test_triangle_peak_and_feet_exact():
    assert float(fj.triangle(0.5, -1.0, 0.5, 3.0)) == 1.0
    assert float(fj.triangle(-1.0, -1.0, 0.5, 3.0)) == 0.0
    assert float(fj.triangle(3.0, -1.0, 0.5, 3.0)) == 0.0
    assert float(fj.triangle(-0.25, -1.0, 0.5, 3.0)) == pytest.approx(0.5)


@pytest.mark.parametrize(
    "abcd",
    [
        (-1.0, 0.0, 1.0, 3.0),
        (-np.inf, -np.inf, 1.0, 3.0),
        (-1.0, 0.0, np.inf, np.inf),
        (0.0, 0.0, 1.0, 1.0),
    ],
)
def test_trapezoid_matches_closed_form(abcd):
    a, b, c, d = abcd
    finite = [p for p in abcd if np.isfinite(p)]
    x = np.concatenate([around(*finite), np.linspace(-5, 5, 101), [-1e6, 1e6]])
    got = np.asarray(fj.trapezoid(jnp.asarray(x), a, b, c, d))
    if a == b and np.isfinite(a):  # vertical flanks: closed at the top's ends
        want = ((x >= b) & (x <= c)).astype(float)
    else:
        want = trap_ref(x, a, b, c, d)
    np.testing.assert_allclose(got, want, atol=2e-6)


def test_open_shoulders_flat_beyond_peak():
    x = jnp.array([-1e30, -1e6, -200.0, 1.0])
    np.testing.assert_array_equal(fj.trapezoid(x, -jnp.inf, -jnp.inf, 1.0, 3.0), 1.0)
    x = jnp.array([1e30, 1e6, 200.0, 0.0])
    np.testing.assert_array_equal(fj.trapezoid(x, -1.0, 0.0, jnp.inf, jnp.inf), 1.0)


def test_gaussian_bell_sigmoid_closed_forms():
    x = np.linspace(-6, 6, 241)
    np.testing.assert_allclose(
        fj.gaussian(jnp.asarray(x), 1.0, 0.7),
        np.exp(-((x - 1.0) ** 2) / (2 * 0.7**2)),
        rtol=1e-5,
        atol=1e-7,
    )
    np.testing.assert_allclose(
        fj.bell(jnp.asarray(x), 2.0, 3.0, 0.5),
        1 / (1 + np.abs((x - 0.5) / 2.0) ** 6),
        rtol=1e-5,
        atol=1e-7,
    )
    np.testing.assert_allclose(
        fj.sigmoid(jnp.asarray(x), 2.5, -1.0),
        1 / (1 + np.exp(-2.5 * (x + 1.0))),
        rtol=1e-5,
        atol=1e-7,
    )
    assert float(fj.bell(0.5, 2.0, 3.0, 0.5)) == 1.0
    assert float(fj.bell(2.5, 2.0, 3.0, 0.5)) == pytest.approx(0.5)
    # b <= 0: 0^(2b) at the centre is inf (an inverted bell: 0) or 1 (1/2), as in
    # MATLAB's gbellmf and fuzzylite's Bell; elsewhere the same formula
    x = np.array([-3.0, 0.5, 0.5 + 1e-3, 2.5, 9.0])
    for b in (-3.0, -0.5, 0.0):
        want = 1 / (1 + np.abs((x - 0.5) / 2.0) ** (2 * b))
        want[1] = {-3.0: 0.0, -0.5: 0.0, 0.0: 0.5}[b]
        with jax.enable_x64(True):
            got = fj.bell(jnp.asarray(x, jnp.float64), 2.0, b, 0.5)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)
    assert float(fj.gaussian(1.0, 1.0, 0.7)) == 1.0
    assert float(fj.sigmoid(-1.0, 2.5, -1.0)) == pytest.approx(0.5)


def test_zero_width_sets_are_spikes():
    x = jnp.array([-1.0, 0.0, 1e-6, 1.0])
    np.testing.assert_array_equal(fj.gaussian(x, 0.0, 0.0), [0, 1, 0, 0])
    np.testing.assert_array_equal(fj.bell(x, 0.0, 2.0, 0.0), [0, 1, 0, 0])
    np.testing.assert_array_equal(fj.triangle(x, 0.0, 0.0, 0.0), [0, 1, 0, 0])


SHAPES = {
    "triangle": (-1.0, 0.5, 3.0),
    "trapezoid": (-1.0, 0.0, 1.0, 3.0),
    "shoulder": (-np.inf, -np.inf, 1.0, 3.0),
    "gaussian": (0.5, 1.3),
    "bell": (1.5, 2.0, 0.3),
    "sigmoid": (3.0, 0.2),
}
FUNCTIONS = {
    "triangle": fj.triangle,
    "trapezoid": fj.trapezoid,
    "shoulder": fj.trapezoid,
    "gaussian": fj.gaussian,
    "bell": fj.bell,
    "sigmoid": fj.sigmoid,
}


@pytest.mark.parametrize("name", list(SHAPES))
def test_gradients_finite_everywhere(name):
    f, p = FUNCTIONS[name], jnp.asarray(SHAPES[name], jnp.float32)
    finite = [v for v in SHAPES[name] if np.isfinite(v)]
    x = jnp.asarray(
        np.concatenate([around(*finite), [-1e30, -1e6, 1e6, 1e30, 0.0]]), jnp.float32
    )

    def total(p, x):
        return f(x, *p).sum()

    gp, gx = jax.grad(total, argnums=(0, 1))(p, x)
    assert np.isfinite(np.asarray(gx)).all()
    if name != "shoulder":  # the infinite parameters have no meaningful gradient
        assert np.isfinite(np.asarray(gp)).all()
    else:
        assert np.isfinite(np.asarray(gp)[2:]).all()


def test_gradients_finite_for_degenerate_parameters():
    x = jnp.linspace(-2.0, 2.0, 9)
    for f, p in [
        (fj.triangle, (0.0, 0.0, 0.0)),
        (fj.trapezoid, (0.0, 0.0, 0.0, 0.0)),
        (fj.gaussian, (0.0, 0.0)),
        (fj.bell, (0.0, 0.0, 0.0)),
        (fj.sigmoid, (0.0, 0.0)),
    ]:
        g = jax.grad(lambda p, f=f: f(x, *p).sum())(jnp.asarray(p))
        assert np.isfinite(np.asarray(g)).all(), f.__name__


@pytest.mark.parametrize(
    "name", ["triangle", "trapezoid", "gaussian", "bell", "sigmoid"]
)
def test_gradients_match_finite_differences(name):
    f = FUNCTIONS[name]
    with jax.enable_x64(True):
        p = jnp.asarray(SHAPES[name], jnp.float64)
        x = jnp.asarray([-0.77, -0.2, 0.31, 1.43, 2.2], jnp.float64)  # off the kinks
        g = jax.grad(lambda p: (f(x, *p) * jnp.arange(1.0, 6.0)).sum())(p)
        h = 1e-6
        for i in range(p.shape[0]):
            e = jnp.zeros_like(p).at[i].set(h)
            fd = ((f(x, *(p + e)) - f(x, *(p - e))) * jnp.arange(1.0, 6.0)).sum() / (
                2 * h
            )
            np.testing.assert_allclose(g[i], fd, rtol=1e-5, atol=1e-8)


def test_membership_dispatch_uses_parameter_order():
    x = jnp.linspace(-2, 2, 11)
    np.testing.assert_array_equal(
        fj.membership.membership("gaussian", x, jnp.array([0.5, 1.3])),
        fj.gaussian(x, 0.5, 1.3),
    )
