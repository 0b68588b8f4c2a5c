"""The population axis sharded over 4 CPU devices gives the unsharded results."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# A subprocess on 4 devices compiling the objective twice: make test-slow.
pytestmark = pytest.mark.slow

SCRIPT = textwrap.dedent(
    """
    import jax, jax.numpy as jnp, numpy as np
    assert jax.device_count() == 4, jax.devices()
    import tuning
    from tuning import strategy
    from tuning.paper import objectives

    # The real objective on short (1 s) paths: 8 particles, 3 iterations.
    objective = objectives.paper_objective(duration=1.0)
    swarm = tuning.pso.pso(8, *objectives.paper_bounds(),
                           repair=objectives.project_vector)
    sharding = tuning.population_sharding()
    key = jax.random.key(0)
    plain, h1 = strategy.jit_run(swarm, objective.batch_cost, key, 3, None, None)
    shard, h2 = strategy.jit_run(swarm, objective.batch_cost, key, 3, None, sharding)
    assert len(shard.position.sharding.device_set) == 4, shard.position.sharding
    # States and best costs to rounding: each device compiles the cost for its
    # quarter of the swarm, and XLA may round another batch size differently (bit
    # for bit on jax 0.10; on jax 0.12 within 2.4e-5 after three iterations). The
    # population's mean cost is a sum across devices in another order.
    for a, b in zip(jax.tree.leaves(plain), jax.tree.leaves(shard)):
        a, b = np.asarray(a), np.asarray(b)
        if np.issubdtype(a.dtype, np.floating):
            np.testing.assert_allclose(a, b, rtol=1e-4, atol=1e-4)
        else:
            np.testing.assert_array_equal(a, b)
    np.testing.assert_allclose(np.asarray(h1.best_cost), np.asarray(h2.best_cost),
                               rtol=1e-4)
    np.testing.assert_allclose(np.asarray(h1.mean_cost), np.asarray(h2.mean_cost),
                               rtol=1e-4)
    # A GA population too.
    ga = tuning.ga.ga(8, 16)
    cost = lambda pop: jnp.sum(pop, axis=-1).astype(jnp.float32)
    g1, _ = strategy.jit_run(ga, cost, key, 5, None, None)
    g2, _ = strategy.jit_run(ga, cost, key, 5, None, sharding)
    np.testing.assert_array_equal(np.asarray(g1.population), np.asarray(g2.population))
    print("OK", float(plain.global_best_cost))
    """
)


def test_sharded_run_equals_unsharded():
    env = {
        **os.environ,
        "XLA_FLAGS": "--xla_force_host_platform_device_count=4",
        "JAX_PLATFORMS": "cpu",
        "PYTHONPATH": str(ROOT),
    }
    result = subprocess.run(
        [sys.executable, "-c", SCRIPT],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.startswith("OK")
