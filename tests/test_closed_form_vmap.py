"""The closed-form / grid choice under ``jax.vmap`` (``fuzzyjax.closed_form.dispatch``):
the whole vmapped batch counts, one ``cond`` runs, one controller out of order sends
the batch to the grid, and reverse mode is the grid pass's."""

import jax
import jax.numpy as jnp
import numpy as np

import fuzzyjax as fj
from fuzzyjax import inference, presets

SYSTEM, PARAMS = presets.paper_controller()
VECTORS = np.asarray(presets.PUBLISHED_VECTOR) + np.random.default_rng(0).normal(
    0.0, 2.0, (3, 9)
)
CONTROLLERS = jax.vmap(presets.vector_to_params, (0, None))(
    jnp.asarray(VECTORS, jnp.float32), PARAMS
)
ROWS = jnp.asarray(
    np.random.default_rng(1).uniform([0.0, -180.0], [80.0, 180.0], (5, 2)),
    jnp.float32,
)


def _evaluate(p, x):
    return fj.evaluate(SYSTEM, p, x)


def _path(closed):
    def one(p, x):  # one row, as the controller in a rollout evaluates it
        return inference._rows(SYSTEM, p, x[None], closed)[0]

    return one


def _over_controllers_and_rows(fn):
    return jax.jit(jax.vmap(jax.vmap(fn, (None, 0)), (0, None)))


def _conds(fn, *args):
    return str(jax.make_jaxpr(fn)(*args)).count("cond[")


def test_a_vmapped_batch_takes_the_closed_form_in_one_cond():
    assert 3 * 5 >= inference.CLOSED_FORM_VMAPPED_ROWS
    y = _over_controllers_and_rows(_evaluate)(CONTROLLERS, ROWS)
    closed = _over_controllers_and_rows(_path(True))(CONTROLLERS, ROWS)
    grid = _over_controllers_and_rows(_path(False))(CONTROLLERS, ROWS)
    np.testing.assert_array_equal(y, closed)
    assert not np.array_equal(y, grid)  # (the two paths differ by rounding)
    span = np.array([20.0, 360.0])
    assert np.abs(np.asarray(y - grid)).max(axis=(0, 1)).max() < 1e-5 * span.max()
    assert np.all(np.abs(np.asarray(y - grid)) <= 1e-5 * span)
    batched = jax.vmap(jax.vmap(_evaluate, (None, 0)), (0, None))
    assert _conds(batched, CONTROLLERS, ROWS) == 1  # not a select of both branches


def test_fewer_vmapped_rows_take_the_grid():
    few = inference.CLOSED_FORM_VMAPPED_ROWS - 1
    y = jax.jit(jax.vmap(_evaluate, (None, 0)))(PARAMS, ROWS[:few])
    grid = jax.jit(jax.vmap(_path(False), (None, 0)))(PARAMS, ROWS[:few])
    np.testing.assert_array_equal(y, grid)
    assert _conds(jax.vmap(_evaluate, (None, 0)), PARAMS, ROWS[:few]) == 0


def test_one_controller_out_of_order_sends_the_batch_to_the_grid():
    wide = (
        CONTROLLERS.outputs["omega"]["ZAV"]
        .at[1]
        .set(
            jnp.array([-170.0, 0.0, 170.0])  # overlaps beyond its neighbours
        )
    )
    omega = {**CONTROLLERS.outputs["omega"], "ZAV": wide}
    crowded = CONTROLLERS._replace(outputs={**CONTROLLERS.outputs, "omega": omega})
    y = _over_controllers_and_rows(_evaluate)(crowded, ROWS)
    grid = _over_controllers_and_rows(_path(False))(crowded, ROWS)
    np.testing.assert_array_equal(y, grid)
    closed = _over_controllers_and_rows(_path(True))(crowded, ROWS)
    assert not np.array_equal(closed, grid)  # (so the grid's bits say it ran)


def test_reverse_mode_under_vmap_is_the_grid_pass():
    with jax.enable_x64(True):
        system, params = presets.paper_controller(dtype=jnp.float64)
        rows = ROWS.astype(jnp.float64)
        weights = jnp.array([1.0, 0.01])

        def cost(fn):
            def total(p):
                return jnp.sum(jax.vmap(fn, (None, 0))(p, rows) * weights)

            return jax.jit(jax.value_and_grad(total))

        def grid(p, x):
            return inference._rows(system, p, x[None], False)[0]

        value, g = cost(lambda p, x: fj.evaluate(system, p, x))(params)
        value_grid, g_grid = cost(grid)(params)
        np.testing.assert_allclose(value, value_grid, rtol=1e-12)
        for a, b in zip(jax.tree.leaves(g), jax.tree.leaves(g_grid), strict=True):
            assert np.all(np.isfinite(a))
            np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-12)
