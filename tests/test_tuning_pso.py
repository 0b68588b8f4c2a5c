"""PSO: known minima, determinism, ask/tell against scan, NaN costs, bounds."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tuning import pso, strategy


def sphere(x):
    return jnp.sum((x - 1.0) ** 2, axis=-1)


def rosenbrock(x):
    return jnp.sum(
        100.0 * (x[..., 1:] - x[..., :-1] ** 2) ** 2 + (1.0 - x[..., :-1]) ** 2, axis=-1
    )


def rastrigin(x):
    return 10.0 * x.shape[-1] + jnp.sum(x**2 - 10.0 * jnp.cos(2 * jnp.pi * x), -1)


def _box(d, half):
    return -half * jnp.ones(d), half * jnp.ones(d)


@pytest.mark.parametrize(
    ("fn", "d", "half", "particles", "iterations", "minimum", "tol", "topology"),
    [
        (sphere, 5, 5.0, 32, 150, np.ones(5), 1e-3, "global"),
        (rosenbrock, 2, 2.0, 64, 300, np.ones(2), 2e-2, "global"),
        (rastrigin, 2, 5.12, 128, 200, np.zeros(2), 1e-2, "ring"),
    ],
)
def test_known_minima(fn, d, half, particles, iterations, minimum, tol, topology):
    swarm = pso.pso(particles, *_box(d, half), topology=topology)
    state, history = strategy.jit_run(swarm, fn, jax.random.key(1), iterations)
    x, cost = swarm.best(state)
    np.testing.assert_allclose(np.asarray(x), minimum, atol=tol)
    assert float(cost) < 1e-3
    best = np.asarray(history.best_cost)
    assert np.all(np.diff(best) <= 0), "the best cost never increases"
    assert best[-1] == float(cost)


def test_same_key_bit_identical_and_other_key_differs():
    swarm = pso.pso(16, *_box(3, 5.0))
    a, ha = strategy.jit_run(swarm, rastrigin, jax.random.key(7), 20)
    b, hb = strategy.jit_run(swarm, rastrigin, jax.random.key(7), 20)
    c, _ = strategy.jit_run(swarm, rastrigin, jax.random.key(8), 20)
    for u, v in zip(jax.tree.leaves((a, ha)), jax.tree.leaves((b, hb)), strict=True):
        np.testing.assert_array_equal(np.asarray(u), np.asarray(v))
    assert not np.array_equal(np.asarray(a.position), np.asarray(c.position))


def test_ask_tell_loop_equals_scan_and_chunks():
    swarm = pso.pso(16, *_box(3, 5.0), topology="ring")
    key = jax.random.key(3)
    scanned, history = strategy.jit_run(swarm, rastrigin, key, 12)
    # A Python loop of jitted ask / tell with the same keys: the same numbers up to
    # the rounding of differently fused kernels.
    ask, tell = jax.jit(swarm.ask), jax.jit(swarm.tell)
    state = swarm.init(jax.random.split(key)[0])
    run_key = strategy.run_key(key)
    for t in range(12):
        x, state = ask(jax.random.fold_in(run_key, t), state, swarm.default_hyper)
        state = tell(state, x, rastrigin(x), swarm.default_hyper)
    for u, v in zip(jax.tree.leaves(state), jax.tree.leaves(scanned), strict=True):
        np.testing.assert_allclose(np.asarray(u), np.asarray(v), rtol=1e-4, atol=1e-4)
    assert float(state.global_best_cost) == pytest.approx(
        float(scanned.global_best_cost), rel=1e-4
    )
    # Chunks of 4 + 4 + 4 equal the single scan, bit for bit.
    state = strategy.jit_init_state(swarm, key, None)
    bests = []
    for n in (4, 4, 4):
        state, h = strategy.jit_run_chunk(
            swarm, rastrigin, run_key, state, n, None, None
        )
        bests.append(np.asarray(h.best_cost))
    for u, v in zip(jax.tree.leaves(state), jax.tree.leaves(scanned), strict=True):
        np.testing.assert_array_equal(np.asarray(u), np.asarray(v))
    np.testing.assert_array_equal(np.concatenate(bests), np.asarray(history.best_cost))


def test_nan_and_inf_costs_never_win():
    def poisoned(x):
        # NaN near the true minimum, -inf elsewhere nearby: neither may become a best.
        c = sphere(x)
        c = jnp.where(jnp.linalg.norm(x - 1.0, axis=-1) < 1.0, jnp.nan, c)
        return jnp.where(x[..., 0] < -3.0, -jnp.inf, c)

    swarm = pso.pso(32, *_box(3, 5.0))
    state, history = strategy.jit_run(swarm, poisoned, jax.random.key(0), 40)
    assert np.isfinite(float(state.global_best_cost))
    assert np.all(np.isfinite(np.asarray(history.best_cost)))
    x = np.asarray(state.global_best_position)
    assert np.linalg.norm(x - 1.0) >= 1.0 - 1e-6
    assert x[0] >= -3.0
    np.testing.assert_allclose(
        float(state.global_best_cost), float(sphere(x)), rtol=1e-6
    )
    # All-NaN costs: no best at all (inf), positions still inside the box.
    state, _ = strategy.jit_run(
        swarm, lambda x: jnp.full(x.shape[:1], jnp.nan), jax.random.key(0), 3
    )
    assert float(state.global_best_cost) == np.inf
    assert np.all(np.isinf(np.asarray(state.best_cost)))


@pytest.mark.parametrize("boundary", ["reflect", "clip"])
def test_bounds_hold(boundary):
    lo, hi = jnp.array([-1.0, 0.0, 10.0]), jnp.array([1.0, 0.5, 20.0])
    # The minimum lies outside the box: particles press on the bounds.
    swarm = pso.pso(24, lo, hi, boundary=boundary)

    def far(x):
        return jnp.sum((x - jnp.array([5.0, -3.0, 30.0])) ** 2, -1)

    hyper = pso.PSOHyper(max_velocity=1.0)  # big steps
    ask, tell = jax.jit(swarm.ask), jax.jit(swarm.tell)
    state = swarm.init(jax.random.key(0))
    for t in range(30):
        x, state = ask(jax.random.key(t), state, hyper)
        xs = np.asarray(x)
        assert np.all(xs >= np.asarray(lo)) and np.all(xs <= np.asarray(hi))
        v = np.abs(np.asarray(state.velocity))
        assert np.all(v <= 1.0 * np.asarray(hi - lo) + 1e-6)
        state = tell(state, x, far(x), hyper)
    np.testing.assert_allclose(
        np.asarray(state.global_best_position), [1.0, 0.0, 20.0], atol=0.05
    )


def test_pytree_decision_and_repair():
    lower = {"a": jnp.zeros(2), "b": jnp.asarray(-1.0)}
    upper = {"a": jnp.ones(2), "b": jnp.asarray(1.0)}

    def cost(tree):
        return (
            (tree["a"][:, 0] - 0.3) ** 2 + (tree["a"][:, 1] - 0.7) ** 2 + tree["b"] ** 2
        )

    def repair(flat):  # flat = (a0, a1, b): keep a0 <= a1
        return jnp.concatenate([jnp.sort(flat[:2]), flat[2:]])

    swarm = pso.pso(16, lower, upper, repair=repair)
    state, _ = strategy.jit_run(swarm, cost, jax.random.key(2), 60)
    x, c = swarm.best(state)
    assert set(x) == {"a", "b"} and x["a"].shape == (2,)
    positions = np.asarray(state.position)
    assert np.all(positions[:, 0] <= positions[:, 1])
    np.testing.assert_allclose(np.asarray(x["a"]), [0.3, 0.7], atol=1e-2)
    assert float(c) < 1e-3


def test_bad_configuration():
    lo, hi = jnp.zeros(2), jnp.ones(2)
    with pytest.raises(ValueError, match="num_particles"):
        pso.pso(0, lo, hi)
    with pytest.raises(ValueError, match="topology"):
        pso.pso(4, lo, hi, topology="star")
    with pytest.raises(ValueError, match="boundary"):
        pso.pso(4, lo, hi, boundary="wrap")
    with pytest.raises(ValueError, match="exceed"):
        pso.pso(4, hi, lo)
    with pytest.raises(ValueError, match="finite"):
        pso.pso(4, lo, jnp.array([1.0, jnp.inf]))
