"""Inference under jax's transformations: batch shapes and vmap against Python loops,
chunked batches, no recompile for new values, gradients finite at kinks and off the
universe and equal to finite differences (the paper controller)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
from fuzzyjax import inference, presets


def test_batch_shapes_and_vmap_equal_python_loops():
    system, params = presets.paper_controller()
    x = jnp.asarray(np.random.default_rng(0).uniform([0, -180], [100, 180], (3, 4, 2)))
    y = fj.evaluate(system, params, x)
    assert y.shape == (3, 4, 2)
    loop = np.array(
        [[fj.evaluate(system, params, x[i, j]) for j in range(4)] for i in range(3)]
    )
    np.testing.assert_allclose(y, loop, rtol=1e-5, atol=1e-5)
    vectors = jnp.asarray(
        [
            presets.PUBLISHED_VECTOR,
            presets.DEFAULT_VECTOR,
            [5, 60, 170, -60, -170, 8, 20, 40, 70],
        ],
        jnp.float32,
    )
    batched = jax.vmap(
        lambda v: fj.evaluate(system, presets.vector_to_params(v, params), x)
    )(vectors)
    for k, v in enumerate(vectors):
        single = fj.evaluate(system, presets.vector_to_params(v, params), x)
        np.testing.assert_allclose(batched[k], single, rtol=1e-5, atol=1e-5)


def crowded(params):
    """The paper's omega sets with ZAV overlapping beyond its neighbours: the closed
    form's order guard fails and its grid pass runs."""
    wide = dict(params.outputs["omega"])
    wide["ZAV"] = jnp.array([-170.0, 0.0, 170.0], jnp.float32)
    return params._replace(outputs={**params.outputs, "omega": wide})


@pytest.mark.parametrize("closed_form", [True, False])
@pytest.mark.parametrize("in_order", [True, False])
def test_chunked_large_batch_equals_direct_evaluation(
    monkeypatch, closed_form, in_order
):
    # Short chunks (and a batch shape that no other test compiles, so that they are
    # traced here): several loop steps on each path, and where the closed form's
    # order guard fails, its grid pass in chunks inside each chunk.
    monkeypatch.setattr(inference, "CHUNK", 256)
    monkeypatch.setattr(inference, "CLOSED_CHUNK", 1024)
    system, params = presets.paper_controller()
    if not in_order:
        params = crowded(params)
    n = 3 * 1024 + 37
    x = jnp.asarray(
        np.random.default_rng(1).uniform([0, -180], [100, 180], (n, 2)), jnp.float32
    )
    chunked = fj.evaluate(system, params, x, closed_form=closed_form)
    direct = jax.jit(inference._evaluate_rows, static_argnames="closed")(
        system, params, x, closed=closed_form
    )  # one chunk
    np.testing.assert_allclose(chunked, direct, rtol=1e-6, atol=1e-5)
    if not in_order:  # omega out of order: the grid's numbers, bit for bit
        grid = fj.evaluate(system, params, x, closed_form=False)
        np.testing.assert_array_equal(chunked[:, 1], grid[:, 1])


def test_second_call_with_new_values_does_not_recompile():
    system, params = presets.paper_controller()
    _, params0 = presets.paper_controller(optimised=False)
    x = jnp.ones((8, 2), jnp.float32)
    fj.evaluate(system, params, x).block_until_ready()
    before = fj.evaluate._cache_size()
    fj.evaluate(system, params0, x + 3.0).block_until_ready()
    fj.evaluate(presets.paper_system(), params, 2 * x).block_until_ready()
    assert fj.evaluate._cache_size() == before


def test_gradients_finite_at_kinks_without_firing_and_off_universe():
    system, params = presets.paper_controller()
    x = jnp.array(
        [
            [0.0, 0.0532],  # on peaks
            [9.428, 50.0],
            [19.51, -80.0],
            [54.58, -168.0],
            [1e6, 1e6],  # far off the universe
            [-1e6, -1e6],
            [0.0, 180.0],
        ]
    )

    def cost(v, x):
        return jnp.sum(fj.evaluate(system, presets.vector_to_params(v, params), x) ** 2)

    v = jnp.asarray(presets.PUBLISHED_VECTOR, jnp.float32)
    gv, gx = jax.jit(jax.grad(cost, argnums=(0, 1)))(v, x)
    assert np.isfinite(np.asarray(gv)).all() and np.isfinite(np.asarray(gx)).all()
    g = jax.jit(jax.grad(lambda p: fj.evaluate(system, p, x).sum()))(params)
    for leaf in jax.tree.leaves(g):
        assert np.isfinite(np.asarray(leaf)).all()


def test_gradients_match_finite_differences():
    with jax.enable_x64(True):
        system, params = presets.paper_controller(dtype=jnp.float64)
        x = jnp.asarray(np.random.default_rng(4).uniform([2, -150], [70, 150], (64, 2)))

        @jax.jit
        def cost_and_gradient(v, w):
            """The cost and its gradient with respect to the decision vector and the
            rule weights, one program (the differences call it too)."""

            def cost(v, w):
                p = presets.vector_to_params(v, params)._replace(rule_weights=w)
                return jnp.sum(fj.evaluate(system, p, x) * jnp.array([1.0, 0.01]))

            return jax.value_and_grad(cost, argnums=(0, 1))(v, w)

        v = jnp.asarray(presets.PUBLISHED_VECTOR, jnp.float64)
        w0 = params.rule_weights * 0.9
        _, (g, gw) = cost_and_gradient(v, w0)
        h = 1e-5
        for i in range(9):
            e = jnp.zeros(9).at[i].set(h)
            fd = (cost_and_gradient(v + e, w0)[0] - cost_and_gradient(v - e, w0)[0]) / (
                2 * h
            )
            np.testing.assert_allclose(g[i], fd, rtol=1e-4, atol=1e-6)
        # rule weights too
        for r in (0, 7, 13):
            e = jnp.zeros(25).at[r].set(h)
            fd = (cost_and_gradient(v, w0 + e)[0] - cost_and_gradient(v, w0 - e)[0]) / (
                2 * h
            )
            np.testing.assert_allclose(gw[r], fd, rtol=1e-4, atol=1e-6)


def test_outputs_lie_in_their_universe():
    system, params = presets.paper_controller()
    n = inference.CHUNK * 2 + 37
    x = jnp.asarray(np.random.default_rng(7).uniform([-50, -400], [300, 400], (n, 2)))
    y = np.asarray(fj.evaluate(system, params, x))
    assert (y[:, 0] >= 0).all() and (y[:, 0] <= 20).all()
    assert (y[:, 1] >= -180).all() and (y[:, 1] <= 180).all()
