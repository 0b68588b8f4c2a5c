"""Bounded adjoints: finite gradients through every closed loop, exact ones below
the bound, forward values untouched (the digests are in test_dynamics_rollout.py).

The property test draws random decisions inside the paper's bounds (with
coincident peaks and peaks on the bounds among them) and the two PSO optima of
issue 15. ``ADJOINT_CASES=N`` draws ``N`` random vectors per setting instead of 2.
"""

import os

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import dynamics as dyn
from dynamics import _adjoint
from dynamics import controllers as ctl
from tuning import paper

CASES = int(os.environ.get("ADJOINT_CASES", "2"))

# The PSO optima at which the exact gradient of the four-path cost overflowed
# (issue 15): ``python -m tuning --refine-steps 0`` (plain) and with
# ``--noise-seeds 4`` (robust), seed 0, 50 particles x 100 iterations, float32.
PSO_PLAIN = (
    23.572309494018555,
    27.044620513916016,
    38.86769104003906,
    -37.263397216796875,
    -78.48512268066406,
    12.398436546325684,
    12.473782539367676,
    28.01007080078125,
    29.82291603088379,
)
PSO_ROBUST = (
    5.238702297210693,
    5.281672954559326,
    25.073389053344727,
    -17.62395477294922,
    -17.89254379272461,
    16.70382308959961,
    17.274072647094727,
    19.6856632232666,
    39.19268035888672,
)


def test_bound_cotangent_zeroes_non_finite_and_clips_without_overflow():
    tree = {
        "x": jnp.array([jnp.nan, 3e30, -4e30], jnp.float32),
        "y": jnp.array([jnp.inf], jnp.float32),
        "rules": jnp.arange(3),
    }
    out = _adjoint.bound_cotangent(tree, 10.0)
    np.testing.assert_allclose(np.asarray(out["x"]), [0.0, 6.0, -8.0], rtol=1e-6)
    np.testing.assert_array_equal(np.asarray(out["y"]), [0.0])
    np.testing.assert_array_equal(np.asarray(out["rules"]), [0, 1, 2])
    assert out["x"].dtype == jnp.float32
    small = {"x": jnp.array([3.0, -4.0])}
    np.testing.assert_array_equal(
        np.asarray(_adjoint.bound_cotangent(small, 10.0)["x"]), [3.0, -4.0]
    )
    zero = _adjoint.bound_cotangent({"x": jnp.zeros(2)}, 1.0)
    np.testing.assert_array_equal(np.asarray(zero["x"]), 0.0)


def test_bounded_is_the_identity_with_a_clipped_backward_pass():
    x = jnp.array([1.0, 2.0])
    np.testing.assert_array_equal(np.asarray(_adjoint.bounded(x)), np.asarray(x))

    def steep(x):
        return jnp.sum(1e5 * _adjoint.bounded(x) ** 2)

    grad = np.asarray(jax.grad(steep)(x))
    exact = 2e5 * np.asarray(x)
    np.testing.assert_allclose(grad, exact / np.linalg.norm(exact) * 1e3, rtol=1e-5)

    def gentle(x, guard=_adjoint.bounded):
        return jnp.sum(1e-2 * guard(x) ** 2)

    # Below the bound: exactly the unguarded gradient.
    np.testing.assert_array_equal(
        np.asarray(jax.grad(gentle)(x)),
        np.asarray(jax.grad(lambda x: gentle(x, lambda y: y))(x)),
    )

    def overflowing(x):
        return jnp.sum(jnp.exp(_adjoint.bounded(x) * 1e3))

    assert np.all(np.isfinite(np.asarray(jax.grad(overflowing)(x))))


def _vectors(seed, dtype):
    """Random decisions inside the bounds: uniform, then with coincident peaks and
    peaks on the bounds; then the published vector and the PSO optima."""
    lower, upper = (np.asarray(b, float) for b in paper.paper_bounds())
    rng = np.random.default_rng(seed)
    out = rng.uniform(lower, upper, (CASES, 9))
    out[1::2, 6] = out[1::2, 5]  # SD and MD on one peak
    out[1::2, 1] = out[1::2, 0] + 1e-3  # PA next to ZA
    out[2::4, 8] = upper[8]
    out[2::4, 4] = lower[4]
    known = np.array([paper.PUBLISHED_VECTOR, PSO_PLAIN, PSO_ROBUST])
    return jnp.asarray(np.concatenate([out, known]), dtype)


@pytest.mark.parametrize("dtype", ["float32", "float64"])
def test_gradients_are_finite_everywhere_in_the_bounds(dtype):
    """Four paths, 3000 steps, plain and noisy; with truncation too in float32."""
    with jax.enable_x64(dtype == "float64"):
        costs = {
            "plain": paper.paper_objective(dtype=dtype),
            "noisy": paper.paper_objective(dtype=dtype, noise_seeds=2),
        }
        if dtype == "float32":
            costs["truncated"] = paper.paper_objective(dtype=dtype, truncate=300)

        @jax.jit
        def grads(vectors):
            def one(v):
                return tuple(jax.grad(f)(v) for f in costs.values())

            return jax.vmap(one)(vectors)

        vectors = _vectors(0 if dtype == "float32" else 1, dtype)
        for name, g in zip(costs, grads(vectors), strict=True):
            g = np.asarray(g)
            assert g.dtype == np.dtype(dtype)
            assert np.all(np.isfinite(g)), (name, g)
            # Informative, not zeroed: every vector has a non-zero gradient.
            assert np.all(np.abs(g).max(axis=1) > 0), (name, g)


def test_closed_loop_cost_gradient_is_finite_at_the_pso_optimum():
    plant = dyn.plants.make("robot", ["path=straight"])
    controller, base = ctl.paper_fuzzy()
    vector = jnp.asarray(PSO_PLAIN, jnp.float32)

    def cost(v):
        params = ctl.params_from_vector(paper.order_vector(v), base)
        return dyn.closed_loop_cost(plant, controller, params)

    grad = np.asarray(jax.jit(jax.grad(cost))(vector))
    assert np.all(np.isfinite(grad)) and np.abs(grad).max() > 0
