"""Smoothed refinement, the memetic PSO and the minimum peak gap, on toys with known
answers (the measurements on the paper's objective are in benchmarks/refine.py)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tuning import gaps, memetic, pso, refine, smoothing, strategy
from tuning.paper import gaps as paper_gaps
from tuning.paper import objectives

LOWER, UPPER = -jnp.ones(3), jnp.ones(3)
TARGET = jnp.array([0.3, -0.2, 0.1])


def rough(x):
    """A bowl at TARGET with a fine ripple: the exact gradient is dominated by
    the ripple (slope up to 20), the smoothed cost by the bowl."""
    return jnp.sum((x - TARGET) ** 2) + 2e-3 * jnp.sum(jnp.sin(1e4 * x))


def rough_batch(population):
    return jax.vmap(rough)(population)


@pytest.mark.parametrize("estimator", ["antithetic", "pathwise"])
def test_smoothed_refinement_descends_a_rough_bowl_where_gradients_do_not(estimator):
    x0 = jnp.array([-0.6, 0.7, 0.8])
    run = jax.jit(
        lambda x, k: smoothing.smoothed_refine(
            rough_batch,
            x,
            LOWER,
            UPPER,
            k,
            steps=60,
            num_samples=8,
            sigma_start=0.05,
            sigma_end=0.005,
            learning_rate=0.1,
            estimator=estimator,
        )
    )
    result = run(x0, jax.random.key(0))
    start = float(rough(x0))
    assert float(result.start_cost) == pytest.approx(start, rel=1e-6)
    # The exact cost of the returned point, and the best in the history.
    assert float(result.cost) == pytest.approx(float(rough(result.params)), rel=1e-6)
    assert float(result.cost) == float(np.min(np.asarray(result.history)))
    assert np.all(np.diff(np.asarray(result.history)) <= 0)
    if estimator == "antithetic":
        assert float(result.cost) < 0.02 * start
        np.testing.assert_allclose(np.asarray(result.params), TARGET, atol=0.05)
    # Plain Adam on the exact (rippled) gradient stalls far from the bowl's floor
    # (0.76 of the start with jax 0.10.2, 0.90 with 0.8.0: the ripple is sin(1e4 x)
    # in float32, whose last bits are the library's).
    adam = jax.jit(
        lambda x: refine.refine(rough, x, steps=60, learning_rate=0.1, clip_norm=None)
    )(x0)
    if estimator == "antithetic":
        assert float(result.cost) < 0.5 * float(adam.cost)
    else:
        # The mean of 8 rippled gradients is noisier: where one run lands depends on
        # its key (0.004-0.5 of the start over 8 keys), so the claim is the median's.
        keys = jax.random.split(jax.random.key(0), 8)
        costs = np.asarray(jax.vmap(lambda k: run(x0, k).cost)(keys))
        assert np.median(costs) < 0.4 * start, costs / start
        assert np.median(costs) < 0.5 * float(adam.cost), costs / start


def test_smoothed_refinement_keeps_the_best_and_stays_feasible():
    # A start at the minimum of a bowl: nothing is better, the start comes back.
    def bowl(population):
        return jnp.sum((population - TARGET) ** 2, axis=-1)

    result = smoothing.smoothed_refine(
        bowl, TARGET, LOWER, UPPER, jax.random.key(1), steps=5, learning_rate=1.0
    )
    np.testing.assert_array_equal(np.asarray(result.params), np.asarray(TARGET))
    assert float(result.cost) == 0.0 and int(result.best_step) == 0

    # NaN costs never win; the projection holds every point in the box.
    def spiky(population):
        c = bowl(population)
        return jnp.where(c < 0.05, jnp.nan, c)

    seen = []

    def project(x):
        return jnp.clip(x, 0.0, 1.0)

    result = smoothing.smoothed_refine(
        spiky,
        jnp.array([0.9, 0.9, 0.9]),
        LOWER,
        UPPER,
        jax.random.key(2),
        steps=30,
        learning_rate=0.3,
        project=project,
    )
    seen.append(np.asarray(result.params))
    assert np.isfinite(float(result.cost)) and float(result.cost) >= 0.05
    assert np.all(seen[0] >= 0.0) and np.all(seen[0] <= 1.0)


def test_spread_schedule_and_bad_options():
    assert float(smoothing.spread(0, 10, 0.02, 0.002)) == pytest.approx(0.02)
    assert float(smoothing.spread(9, 10, 0.02, 0.002)) == pytest.approx(0.002)
    assert float(smoothing.spread(3, 7, 0.1, 0.001)) == pytest.approx(0.01)
    for bad, match in (
        ({"steps": -1}, "steps"),
        ({"num_samples": 0}, "num_samples"),
        ({"sigma_start": 0.01, "sigma_end": 0.1}, "sigma_end"),
        ({"learning_rate": 0.0}, "learning_rate"),
        ({"estimator": "spsa"}, "estimator"),
    ):
        with pytest.raises(ValueError, match=match):
            smoothing.smoothed_refine(
                rough_batch, TARGET, LOWER, UPPER, jax.random.key(0), **bad
            )


SWARM = pso.pso(8, LOWER, UPPER)


def test_memetic_pso_with_a_refinement_that_never_gains_is_plain_pso():
    def idle(x, key):  # its best is always worse than the swarm's
        c = rough(x) + 1.0
        return refine.RefineResult(x, c, c, c[None], jnp.zeros((), jnp.int32))

    out = memetic.memetic_pso(SWARM, rough_batch, jax.random.key(3), 12, 5, idle)
    state, history = strategy.run(SWARM, rough_batch, jax.random.key(3), 12)
    for a, b in zip(out.state, state, strict=True):
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))
    np.testing.assert_array_equal(np.asarray(out.best_cost), history.best_cost)
    assert out.refine_gain.shape == (2,)
    np.testing.assert_array_equal(np.asarray(out.refine_gain), 0.0)


def test_memetic_pso_injects_the_refined_best():
    def polish(x, key):
        return smoothing.smoothed_refine(
            rough_batch, x, LOWER, UPPER, key, steps=30, learning_rate=0.1
        )

    polish = jax.jit(polish)
    out = memetic.memetic_pso(SWARM, rough_batch, jax.random.key(3), 12, 4, polish)
    _, history = strategy.run(SWARM, rough_batch, jax.random.key(3), 12)
    assert float(out.state.global_best_cost) < float(history.best_cost[-1])
    assert np.all(np.asarray(out.refine_gain) >= 0)
    assert float(np.sum(out.refine_gain)) > 0
    # The swarm's best is the exact cost of its position, and a personal best.
    best = out.state.global_best_position
    assert float(out.state.global_best_cost) == pytest.approx(float(rough(best)))
    assert float(jnp.min(out.state.best_cost)) == float(out.state.global_best_cost)
    with pytest.raises(ValueError, match="every"):
        memetic.memetic_pso(SWARM, rough_batch, jax.random.key(3), 12, 0, polish)


def test_inject_only_when_lower():
    state = SWARM.init(jax.random.key(4))
    state = SWARM.tell(state, state.position, jnp.arange(8.0) + 1.0)
    x = jnp.array([0.5, 0.5, 0.5])
    same = memetic.inject(state, x, jnp.asarray(2.0))
    np.testing.assert_array_equal(
        np.asarray(same.best_cost), np.asarray(state.best_cost)
    )
    new = memetic.inject(state, x, jnp.asarray(0.5))
    assert float(new.global_best_cost) == 0.5
    np.testing.assert_array_equal(np.asarray(new.best_position[0]), np.asarray(x))
    np.testing.assert_array_equal(
        np.asarray(new.best_cost[1:]), np.asarray(state.best_cost[1:])
    )


def test_spaced_peaks_closed_form_and_gaps():
    np.testing.assert_allclose(
        np.asarray(gaps.spaced(jnp.zeros(3), 0.0, 10.0, 1.0)), [0.0, 1.0, 2.0]
    )
    np.testing.assert_allclose(
        np.asarray(gaps.spaced(jnp.array([0.0, 10.0]), 0.0, 10.0, 1.0)), [0.0, 10.0]
    )
    # A fixed first peak at the lower bound keeps its distance too.
    np.testing.assert_allclose(
        np.asarray(gaps.spaced(jnp.array([0.0, 5.0]), 0.0, 10.0, 2.0, True)),
        [2.0, 2.0 + 5.0 * 6.0 / 10.0 + 2.0],
    )
    rng = np.random.default_rng(0)
    lower, upper = (np.asarray(b) for b in objectives.paper_bounds())
    for _ in range(20):
        v = rng.uniform(lower, upper)
        v[6] = v[5]  # two coincident peaks
        q = np.asarray(paper_gaps.paper_spaced(jnp.asarray(v), 0.01))
        heading, distance = q[[4, 3, 0, 1, 2]], np.concatenate([[0.0], q[5:]])
        assert np.all(np.diff(heading) >= 3.6 - 1e-4)
        assert np.all(np.diff(distance) >= 1.0 - 1e-4)
        assert np.all(q >= lower) and np.all(q <= upper)
    v = jnp.asarray(objectives.PUBLISHED_VECTOR)
    # No gap: the order repair alone (up to float32 rounding of the affine map).
    np.testing.assert_allclose(
        np.asarray(paper_gaps.paper_spaced(v, 0.0)),
        np.asarray(objectives.order_vector(v)),
        rtol=1e-6,
        atol=1e-4,
    )
    with pytest.raises(ValueError, match="gap fraction"):
        paper_gaps.gap_objective(0.3)
