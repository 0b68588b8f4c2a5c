"""tune()'s options for callers with their own spaces: a layout's repair in the
swarm, no initial point, a refinement cost, the GA's key, settings in checkpoints."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import tuning
from tuning import checkpoint

TARGET = jnp.array([3.0, 2.0, 1.0])


def cost(x):
    return jnp.sum((x - TARGET) ** 2)


def space(repair=None):
    return tuning.SearchSpace.from_functions(
        jnp.zeros(3),
        jnp.full(3, 4.0),
        lambda v: v,
        lambda p: p,
        points={"initial": jnp.array([0.5, 1.0, 1.5])},
        repair=repair,
    )


OPTIONS = dict(key=0, particles=16, iterations=6, refine_steps=0, chunk=3)


def test_the_swarm_moves_through_the_layouts_repair():
    free = tuning.tune(space(), cost, **OPTIONS)
    ordered = tuning.tune(space(jnp.sort), cost, **OPTIONS)
    # Unrepaired, the best heads to the decreasing target; repaired, every
    # position is increasing, so the best is too, and costs more.
    assert not np.all(np.diff(free.vector) >= 0)
    assert np.all(np.diff(ordered.vector) >= 0)
    assert ordered.cost > free.cost
    s = space(jnp.sort)
    np.testing.assert_array_equal(s.project(jnp.array([3.0, 1.0, 2.0])), [1, 2, 3])
    np.testing.assert_array_equal(space().project(jnp.array([5.0, -1, 2])), [4, 0, 2])


def test_without_an_initial_point_the_swarms_best_stands():
    # A point that beats any swarm: with it the swarm's best is replaced.
    best = tuning.SearchSpace.from_functions(
        jnp.zeros(3), jnp.full(3, 4.0), lambda v: v, lambda p: p,
        points={"initial": TARGET},
    )  # fmt: skip
    kept = tuning.tune(best, cost, **OPTIONS)
    assert kept.cost == 0.0 and kept.initial_cost == 0.0
    swarm = tuning.tune(best, cost, **OPTIONS, initial=None, seed_points=())
    assert swarm.cost > 0.0 and swarm.initial_cost is None
    assert swarm.pso_cost == swarm.cost
    with pytest.raises(ValueError, match="initial point"):
        tuning.tune(best, cost, **OPTIONS, initial=None, strategy="none")


def test_the_refinement_descends_its_own_cost():
    def other(x):  # same minimiser on the first two coordinates, not the third
        return jnp.sum((x - jnp.array([3.0, 2.0, 3.5])) ** 2)

    options = {**OPTIONS, "refine_steps": 200, "learning_rate": 0.05}
    plain = tuning.tune(space(), cost, **options, strategy="none")
    own = tuning.tune(space(), cost, **options, strategy="none", refine_cost=other)
    assert plain.vector[2] == pytest.approx(1.0, abs=0.05)
    assert own.vector[2] == pytest.approx(3.5, abs=0.05)


class Bits:
    """A GA stage whose fitness counts the bits that differ from a pattern."""

    generations = 4
    pattern = jnp.array([True, False] * 3)

    def config(self):
        return {"bits": 6}

    def problem(self, cost, params):
        return Fitness(), None

    def strategy(self, fitness, seed, dtype):
        return _GA

    def result(self, fitness, chromosome, seed, params, cost):
        return np.asarray(chromosome)


class Fitness:
    def batch(self, population):
        return jnp.sum(population != Bits.pattern, axis=-1).astype(jnp.float32)


jax.tree_util.register_pytree_node(Fitness, lambda f: ((), None), lambda *_: Fitness())
_GA = tuning.ga.ga(6, 6)


def _ga_history(result):
    return [row[2:] for row in result.history if row[0] == "ga"]


def test_the_ga_key_is_the_callers_or_folded_from_the_key():
    default = tuning.tune(space(), cost, **OPTIONS, ga=Bits())
    folded = jax.random.fold_in(jax.random.key(0), 1)
    same = tuning.tune(space(), cost, **OPTIONS, ga=Bits(), ga_key=folded)
    assert _ga_history(same) == _ga_history(default)
    histories = {
        tuple(map(tuple, _ga_history(tuning.tune(space(), cost, **OPTIONS, ga=Bits(),
                                                 ga_key=k))))
        for k in range(2, 6)
    }  # fmt: skip
    assert len(histories) > 1


def test_settings_are_kept_in_the_checkpoint_and_checked_on_resume(tmp_path):
    path = tmp_path / "run.npz"
    options = {**OPTIONS, "checkpoint": path, "settings": {"label": "a"}}
    whole = tuning.tune(space(), cost, **options)
    _, header = checkpoint.load(path)
    assert header["config"]["settings"] == {"label": "a"}
    again = tuning.tune(space(), cost, **options, resume=True)
    np.testing.assert_array_equal(again.vector, whole.vector)
    with pytest.raises(checkpoint.CheckpointError, match="another run"):
        tuning.tune(space(), cost, **{**options, "settings": {"label": "b"}},
                    resume=True)  # fmt: skip


def test_bad_keys_costs_and_checkpoint_paths_are_refused_before_any_work(tmp_path):
    options = {k: v for k, v in OPTIONS.items() if k != "key"}
    for key in ("abc", 1.5, jax.random.split(jax.random.key(0), 2), True):
        with pytest.raises(TypeError, match="key must be one JAX PRNG key"):
            tuning.tune(space(), cost, key=key, **options)
    legacy = tuning.tune(space(), cost, key=jax.random.PRNGKey(0), **options)
    assert legacy.cost == tuning.tune(space(), cost, key=0, **options).cost

    for bad, got in (
        (lambda x: x - TARGET, r"shape \(3,\)"),
        (lambda x: x[0] > 1, "bool"),
    ):
        with pytest.raises(
            ValueError, match=f"cost must return one real number.*{got}"
        ):
            tuning.tune(space(), bad, **OPTIONS)
    with pytest.raises(ValueError, match="validation must return one real number"):
        tuning.tune(space(), cost, **OPTIONS, validation=lambda x: x)

    folder = tmp_path / "runs"
    folder.mkdir()
    with pytest.raises(IsADirectoryError, match="is a directory"):
        tuning.tune(space(), cost, **OPTIONS, checkpoint=folder)
    with pytest.raises(FileNotFoundError, match="no folder"):
        tuning.tune(space(), cost, **OPTIONS, checkpoint=tmp_path / "no" / "c.npz")
    assert [p.name for p in tmp_path.iterdir()] == ["runs"]
    assert list(folder.iterdir()) == []
