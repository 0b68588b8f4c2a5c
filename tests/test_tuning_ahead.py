"""Compiling ahead (``tuning.ahead``): the program compiled in a background thread is
the one the call runs for arguments of the compiled shapes and dtypes, with the
jitted function's results; other arguments, or a failed compile, take the jitted
function. ``tune(..., compile_ahead=True)`` gives the same result as without, and
the paper run's report warm-up compiles the programs that the report then uses."""

from functools import partial

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import tuning
from tuning.ahead import Ahead, in_background
from tuning.paper import objectives, outputs
from tuning.paper.command import settings
from tuning.paper.controllers import spec
from tuning.paper.run import RunInfo


def scaled():
    """A new jitted function (its own compilation cache) of ``(tree, x, power)``."""

    @partial(jax.jit, static_argnums=(2,))
    def f(tree, x, power):
        return tree["a"] * x**power + tree["b"]

    return f


def tree_and_x(dtype=jnp.float32):
    tree = {"a": jnp.arange(3, dtype=dtype), "b": jnp.ones((), dtype)}
    return tree, jnp.linspace(0.0, 1.0, 3, dtype=dtype)


def test_the_compiled_program_is_run_for_its_shapes_and_the_jitted_one_otherwise():
    tree, x = tree_and_x()
    jitted, reference = scaled(), scaled()
    ahead = Ahead(jitted, (tree, jax.ShapeDtypeStruct(x.shape, x.dtype)), (3,))
    got = ahead(tree, x)
    assert jitted._cache_size() == 0  # the compiled program ran, not the jitted one
    np.testing.assert_array_equal(got, reference(tree, x, 3))
    other = jnp.arange(3, dtype=jnp.int32)
    np.testing.assert_array_equal(ahead(tree, other), reference(tree, other, 3))
    assert jitted._cache_size() == 1  # another dtype: the jitted function


def test_a_failed_compile_leaves_the_error_to_the_jitted_call():
    @partial(jax.jit, static_argnums=(1,))
    def picky(x, n):
        if x.shape[0] != n:
            raise ValueError(f"wants {n} values")
        return x * 2

    ahead = Ahead(picky, (jax.ShapeDtypeStruct((2,), jnp.float32),), (3,))
    np.testing.assert_array_equal(ahead(jnp.ones(3)), jnp.full(3, 2.0))
    with pytest.raises(ValueError, match="wants 3 values"):
        Ahead(picky, (jnp.ones(2),), (3,))(jnp.ones(2))


def test_the_callers_dtype_setting_holds_in_the_thread():
    with jax.enable_x64(True):
        tree, x = tree_and_x(jnp.float64)
        jitted = scaled()
        ahead = Ahead(jitted, (tree, x), (2,))
        got = ahead(tree, x)
        assert got.dtype == jnp.float64 and jitted._cache_size() == 0
        seen = []
        in_background(lambda: seen.append(jnp.zeros(()).dtype)).join()
        assert seen == [jnp.float64]


def test_tune_compiled_ahead_is_tune():
    space = tuning.SearchSpace.from_functions(
        jnp.zeros(3),
        jnp.full(3, 4.0),
        lambda v: v,
        lambda p: p,
        points={"initial": jnp.array([0.5, 1.0, 1.5])},
    )

    def cost(p):
        return jnp.sum((p - jnp.array([3.0, 2.0, 1.0])) ** 2 + 0.1 * jnp.sin(5 * p))

    options = dict(key=0, particles=16, iterations=6, refine_steps=15, chunk=3)
    plain = tuning.tune(space, cost, **options)
    ahead = tuning.tune(space, cost, **options, compile_ahead=True)
    np.testing.assert_array_equal(ahead.vector, plain.vector)
    assert ahead.cost == plain.cost and ahead.refinement == {
        **plain.refinement,
        "seconds": ahead.refinement["seconds"],
    }
    assert plain.refinement["steps_taken"] > 0


@pytest.mark.parametrize("controller", ["fuzzy", "sliding_mode"])
def test_the_report_warm_up_compiles_the_programs_the_report_runs(controller):
    args = settings(controller=controller, duration=2.0, eval_noise_seeds=2)
    run = RunInfo(args, None, tuple(args.paths.split(",")), {})
    space = spec(controller).space(args.dtype)
    jax.clear_caches()
    outputs.warm(run, space)
    programs = (objectives.batch_path_costs, objectives.trajectories)
    compiled = [f._cache_size() for f in programs]
    assert all(n > 0 for n in compiled)
    tuned = space.project(jnp.asarray(space.upper) * 0.9)
    build, _, vectors, drawn = outputs.evaluated(run, space, tuned)
    objective, plain, noisy = outputs.plain_and_noisy(run, build, vectors)
    for params in drawn.values():
        objectives.trajectories(objective, params)
    assert [f._cache_size() for f in programs] == compiled  # nothing new compiled
    assert np.all(np.isfinite(plain)) and np.all(np.isfinite(noisy))
