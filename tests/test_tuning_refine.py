"""Refinement (optax, keep-best) on the real four-path objective and on toys."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tuning import refine
from tuning.paper import objectives

# The same objective and settings as the script's small run, so the compiled
# refinement is shared with tests/test_tuning_cli.py.
OBJECTIVE = objectives.paper_objective(
    ("straight", "circular", "triangular", "lissajous"), seed=3, dtype="float32"
)


# ``refine`` jitted with the objective as a pytree argument (its arrays are leaves)
_jitted_refine = jax.jit(
    refine.refine,
    static_argnames=(
        "steps",
        "optimizer",
        "learning_rate",
        "clip_norm",
        "project",
        "patience",
    ),
)


def _refine(x0):
    return _jitted_refine(
        objectives.with_truncation(OBJECTIVE, 100),
        jnp.asarray(x0, jnp.float32),
        steps=3,
        optimizer="adam",
        learning_rate=0.2,
        clip_norm=1e-2,
        project=objectives.project_vector,
    )


def test_refinement_lowers_the_cost_of_the_default_start():
    result = _refine(objectives.DEFAULT_VECTOR)
    start = float(OBJECTIVE.jitted("cost")(jnp.asarray(objectives.DEFAULT_VECTOR)))
    assert float(result.start_cost) == pytest.approx(start, rel=1e-4)
    assert start == pytest.approx(0.0383, abs=1e-3)  # evenly spaced default
    assert float(result.cost) < start - 5e-4
    assert float(result.cost) == float(np.min(np.asarray(result.history)))
    again = float(OBJECTIVE.jitted("cost")(result.params))
    assert again == pytest.approx(float(result.cost), rel=1e-3)
    x = np.asarray(result.params)
    assert np.all(np.diff(x[[4, 3, 0, 1, 2]]) >= 0) and np.all(np.diff(x[5:]) >= 0)


def test_keep_best_never_returns_worse():
    # A start at the minimum with a huge step: every iterate is worse.
    def bowl(x):
        return jnp.sum((x - 2.0) ** 2)

    run = jax.jit(
        lambda x: refine.refine(bowl, x, steps=5, learning_rate=50.0, clip_norm=None)
    )
    result = run(jnp.full(3, 2.0))
    np.testing.assert_array_equal(np.asarray(result.params), 2.0)
    assert float(result.cost) == 0.0 and int(result.best_step) == 0

    # NaN costs along the way never win.
    def spiky(x):
        c = jnp.sum((x - 2.0) ** 2)
        return jnp.where(c < 0.5, jnp.nan, c)

    result = jax.jit(lambda x: refine.refine(spiky, x, steps=40, learning_rate=0.1))(
        jnp.zeros(3)
    )
    assert np.isfinite(float(result.cost)) and float(result.cost) >= 0.5


@pytest.mark.parametrize("optimizer", ["adam", "lbfgs"])
def test_optimizers_converge_on_a_quadratic(optimizer):
    def quad(p):
        return jnp.sum((p["a"] - 1.0) ** 2) + 3.0 * (p["b"] + 0.5) ** 2

    start = {"a": jnp.zeros(2), "b": jnp.asarray(0.0)}
    result = jax.jit(
        lambda s: refine.refine(
            quad, s, steps=200, optimizer=optimizer, learning_rate=0.05, clip_norm=10.0
        )
    )(start)
    np.testing.assert_allclose(np.asarray(result.params["a"]), 1.0, atol=1e-2)
    assert float(result.params["b"]) == pytest.approx(-0.5, abs=1e-2)


def test_bad_refinement_options():
    with pytest.raises(ValueError, match="optimizer"):
        refine.make_optimizer("sgd")
    with pytest.raises(ValueError, match="clip_norm"):
        refine.make_optimizer("adam", clip_norm=0.0)
    with pytest.raises(ValueError, match="steps"):
        refine.refine(lambda x: x, 1.0, steps=-1)


def test_order_repair_and_robust_cost():
    v = jnp.array([10.0, -5.0, 100.0, 50.0, -170.0, 30.0, 20.0, 40.0, 10.0])
    fixed = np.asarray(objectives.order_vector(v))
    np.testing.assert_array_equal(fixed[[4, 3, 0, 1, 2]], [-170, -5, 10, 50, 100])
    np.testing.assert_array_equal(fixed[5:], [10, 20, 30, 40])
    clipped = np.asarray(objectives.project_vector(v.at[2].set(400.0)))
    assert clipped.max() <= 180.0
    with pytest.raises(ValueError, match="unknown path"):
        objectives.paper_objective(("straight", "spiral"))
    with pytest.raises(ValueError, match="noise_seeds"):
        objectives.paper_objective(noise_seeds=-1)


def test_refinement_reports_its_start_gradient_and_stops_early():
    def bowl(x):
        return jnp.sum((x - 2.0) ** 2)

    x0 = jnp.array([0.0, 1.0, 5.0])
    full = jax.jit(lambda x: refine.refine(bowl, x, steps=6, learning_rate=0.1))(x0)
    assert int(full.steps_taken) == 6
    # |grad| = |2 (x0 - 2)| = 2 sqrt(4 + 1 + 9).
    assert float(full.start_grad_norm) == pytest.approx(2 * np.sqrt(14.0), rel=1e-6)
    assert float(full.gain) == pytest.approx(1 - float(full.cost) / 14.0, rel=1e-6)

    # At the minimum nothing moves: the start's update, three idle ones, then the
    # rest are skipped; the last point (after 4 updates) is history[4].
    at_min = jax.jit(
        lambda x: refine.refine(bowl, x, steps=10, learning_rate=5.0, patience=3)
    )(jnp.full(3, 2.0))
    assert int(at_min.steps_taken) == 4 and float(at_min.start_grad_norm) == 0.0
    history = np.asarray(at_min.history)
    assert history.shape == (11,) and history[0] == 0.0
    assert np.all(np.isfinite(history[:5])) and np.all(np.isinf(history[5:]))
    assert float(at_min.cost) == 0.0 and int(at_min.best_step) == 0
    assert float(at_min.gain) == 0.0

    # Without patience the numbers are those of the full run, bit for bit.
    same = jax.jit(
        lambda x: refine.refine(bowl, x, steps=6, learning_rate=0.1, patience=100)
    )(x0)
    np.testing.assert_array_equal(np.asarray(same.history), np.asarray(full.history))
    np.testing.assert_array_equal(np.asarray(same.params), np.asarray(full.params))

    summary = refine.report(at_min, seconds=1.5)
    assert summary["steps_taken"] == 4 and summary["seconds"] == 1.5
    assert summary["gain_percent"] == 0.0 and summary["start_grad_norm"] == 0.0
    with pytest.raises(ValueError, match="patience"):
        refine.refine(bowl, x0, steps=3, patience=0)


def test_a_non_finite_start_gradient_is_reported_as_inf():
    def kink(x):
        return jnp.sum(jnp.sqrt(jnp.abs(x)))  # infinite slope at 0

    result = refine.refine(kink, jnp.zeros(2), steps=2, learning_rate=0.1)
    assert np.isinf(float(result.start_grad_norm))
    assert float(result.cost) == 0.0


@pytest.mark.parametrize(
    "options",
    [{}, {"noise_seeds": 3, "seed": 1}, {"noise_seeds": 3, "reduce": "quantile"}],
)
def test_population_costs_are_each_members_cost(options):
    """The population innermost in the batched rollouts, the same numbers as each
    member's own cost (in a Python loop)."""
    objective = objectives.paper_objective(
        ("straight", "lissajous"), duration=2.0, dtype="float32", **options
    )
    rng = np.random.default_rng(5)
    population = jnp.asarray(
        np.asarray(objectives.PUBLISHED_VECTOR) + rng.normal(0.0, 3.0, (5, 9)),
        jnp.float32,
    )
    batch = np.asarray(jax.jit(objective.batch_path_costs)(population))
    one = jax.jit(objective.path_costs)
    loop = np.stack([np.asarray(one(d)) for d in population])
    assert batch.shape == (5, 2) and len(np.unique(batch)) == batch.size
    np.testing.assert_allclose(batch, loop, rtol=1e-6, atol=0)
    np.testing.assert_allclose(
        jax.jit(objective.batch_cost)(population), loop.mean(-1), rtol=1e-6, atol=0
    )
