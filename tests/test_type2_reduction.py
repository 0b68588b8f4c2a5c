"""The exhaustive type reduction (every switch point, found in two levels of blocks)
against a brute-force search in float64 at grid sizes around the block sizes, against
Karnik-Mendel and EIASC, on the paper controller, and its gradients."""

import jax
import jax.flatten_util
import jax.numpy as jnp
import numpy as np
import pytest
from test_type2 import brute_force, random_interval_sets

import fuzzyjax as fj
from fuzzyjax.type2 import reduction

# Block sizes 2, 3, 4, 4, 4, 5, 8, 8, 9, 15 and 15: a switch point on a block's start,
# a last block that is full or holds one sample, and the paper's 201 points.
GRIDS = (2, 3, 9, 15, 16, 17, 61, 64, 65, 200, 201)


def single_gaps(grid):
    """Rows whose gap is at one sample, each sample in turn: the switch points of
    both ends land on every index, block starts and the last sample included."""
    z = np.linspace(-1.0, 2.0, grid)
    lower = np.tile(np.clip(1.0 - np.abs(z - 0.5), 0.05, 1.0), (grid, 1))
    upper = lower + 2.0 * np.eye(grid)
    return lower, upper, z


def rows_at(grid):
    rng = np.random.default_rng(grid)
    lower, upper, z = random_interval_sets(rng, 24, grid)
    lo, hi, _ = single_gaps(grid)
    return np.concatenate([lower, lo]), np.concatenate([upper, hi]), z


def expected_of(lower, upper, z, default):
    out = np.array(
        [brute_force(lo, hi, z) for lo, hi in zip(lower, upper, strict=True)]
    )
    return np.where(np.isnan(out), default, out)


@pytest.mark.parametrize("grid", GRIDS)
def test_exhaustive_is_the_brute_force_in_float64(grid):
    lower, upper, z = rows_at(grid)
    expected = expected_of(lower, upper, z, 0.25)
    with jax.enable_x64(True):
        got = {
            m: fj.interval_centroid(lower, upper, z, default=0.25, method=m)
            for m in ("exhaustive", "km", "eiasc")
        }
    for method, out in got.items():
        np.testing.assert_allclose(
            np.stack([out.left, out.right], -1),
            expected,
            rtol=1e-12,
            atol=1e-12,
            err_msg=f"{method} at {grid} points",
        )
    assert np.all(np.asarray(got["exhaustive"].left_iterations) == grid + 1)


def test_exhaustive_switch_points_bracket_the_centroids():
    # Karnik and Mendel's switch point: z_(s-1) <= y <= z_s for both ends, so a
    # switch point found in the wrong block fails here.
    for grid in GRIDS:
        lower, upper, z = rows_at(grid)
        expected = np.array(
            [brute_force(lo, hi, z) for lo, hi in zip(lower, upper, strict=True)]
        )
        with jax.enable_x64(True):
            switch = jax.jit(reduction._switch_points, static_argnums=(3, 4))(
                jnp.asarray(lower), jnp.asarray(upper), jnp.asarray(z), "exhaustive", 0
            )
        for s, y in zip(switch[:2], expected.T, strict=True):
            s, fired = np.asarray(s), ~np.isnan(y)
            assert np.all((s >= 0) & (s <= grid))
            below = np.where(s > 0, z[np.maximum(s - 1, 0)], -np.inf)
            above = np.where(s < grid, z[np.minimum(s, grid - 1)], np.inf)
            tol = 1e-12
            assert np.all(below[fired] <= y[fired] + tol), grid
            assert np.all(y[fired] <= above[fired] + tol), grid


def test_exhaustive_agrees_with_karnik_mendel_in_float32():
    rng = np.random.default_rng(11)
    lower, upper, z = random_interval_sets(rng, 256, 201)
    args = jnp.asarray(lower, jnp.float32), jnp.asarray(upper, jnp.float32)
    expected = expected_of(lower, upper, z, 1.0)
    for method in ("exhaustive", "km"):
        out = fj.interval_centroid(*args, z, default=1.0, method=method)
        got = np.stack([out.left, out.right], -1)
        np.testing.assert_allclose(got, expected, atol=3e-6 * 8, err_msg=method)


@pytest.fixture(scope="module")
def paper_rows():
    rng = np.random.default_rng(5)
    x = np.c_[rng.uniform(-5, 120, 512), rng.uniform(-200, 200, 512)]
    x[:3] = [[0.0, 0.0], [1e6, -1e6], [np.nan, 10.0]]
    return jnp.asarray(x, jnp.float32)


@pytest.mark.parametrize("footprint", [0.0, 0.1, 0.2, 0.7])
def test_paper_controller_exhaustive_equals_karnik_mendel(paper_rows, footprint):
    out = {}
    for method in ("km", "exhaustive"):
        system, params = fj.paper_controller_type2(footprint, type_reduction=method)
        out[method] = fj.type_reduce(system, params, paper_rows)
    # V spans 20 cm/s and omega 360 deg/s: a few float32 ulps of either.
    for end in ("left", "right"):
        for o, atol in enumerate((2e-5, 4e-4)):
            np.testing.assert_allclose(
                getattr(out["exhaustive"], end)[:, o],
                getattr(out["km"], end)[:, o],
                rtol=0,
                atol=atol,
                err_msg=f"{end} of output {o}",
            )
    if footprint == 0.0:  # every switch point gives the same set: bit for bit
        base, base_params = fj.presets.paper_controller()
        y = fj.evaluate_type2(system, params, paper_rows)
        np.testing.assert_array_equal(
            np.asarray(y), np.asarray(0.5 * (out["km"].left + out["km"].right))
        )
        np.testing.assert_allclose(
            y, fj.evaluate(base, base_params, paper_rows), rtol=0, atol=4e-4
        )
    else:
        width = np.asarray(out["exhaustive"].right - out["exhaustive"].left)
        assert np.all(width >= 0) and width.max() > 1.0


def test_exhaustive_gradients_finite_and_match_karnik_mendel(paper_rows):
    system, params = fj.paper_controller_type2(0.2, type_reduction="exhaustive")
    km = fj.Type2System(system.base, type_reduction="km")

    def loss(system, params):
        return jnp.sum(fj.evaluate_type2(system, params, paper_rows[:64]))

    grad = jax.jit(jax.grad(loss, 1))
    g_ex = jax.flatten_util.ravel_pytree(grad(system, params))[0]
    g_km = jax.flatten_util.ravel_pytree(grad(km, params))[0]
    assert np.all(np.isfinite(g_ex)) and np.any(g_ex != 0)
    # The same switch points give the same derivative (to rounding).
    np.testing.assert_allclose(g_ex, g_km, rtol=1e-3, atol=1e-3)
