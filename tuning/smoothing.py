"""Refinement on a Gaussian-smoothed cost, for optima where the exact cost is rough.

At the optima a swarm finds, the cost of a long closed loop is rough: its exact
gradient is huge and points nowhere useful (a step along it gains nothing), while
the cost averaged over a small neighbourhood still slopes. ``smoothed_refine``
descends the Gaussian-smoothed cost ``E[cost(x + sigma * s * eps)]``, ``eps ~
N(0, I)``, ``s = upper - lower`` per coordinate, with a spread ``sigma`` that
shrinks geometrically from ``sigma_start`` to ``sigma_end`` over the steps (coarse
to fine), and ``num_samples`` perturbations per step, all vmapped:

- ``estimator="antithetic"`` (default): the gradient of the smoothed cost from
  antithetic pairs, ``mean_i (c(x + d_i) - c(x - d_i)) eps_i / (2 sigma s)``: only
  forward rollouts, one batched call per step, as cheap as a swarm iteration;
- ``estimator="pathwise"``: the mean of the exact gradients at the perturbed points
  (``jax.grad`` through the rollouts, a backward pass per sample).

Adam takes the step (its rate shrinks with ``sigma``); ``project`` keeps every point
feasible. Every point evaluated, the iterates and the perturbed points alike, is
scored with the exact cost, and the best of them is returned (keep-best): the
result is never worse than the start.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import optax

from .refine import RefineResult

ESTIMATORS = ("antithetic", "pathwise")


def _check(steps, num_samples, sigma_start, sigma_end, learning_rate, estimator):
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
        raise ValueError(f"steps must be a non-negative integer, got {steps!r}")
    if (
        isinstance(num_samples, bool)
        or not isinstance(num_samples, int)
        or num_samples < 1
    ):
        raise ValueError(f"num_samples must be a positive integer, got {num_samples!r}")
    if not 0 < sigma_end <= sigma_start:
        raise ValueError(
            "the spreads must satisfy 0 < sigma_end <= sigma_start, got "
            f"sigma_start={sigma_start}, sigma_end={sigma_end}"
        )
    if not learning_rate > 0:
        raise ValueError(f"learning_rate must be positive, got {learning_rate}")
    if estimator not in ESTIMATORS:
        raise ValueError(
            f"unknown estimator {estimator!r}; choose one of {', '.join(ESTIMATORS)}"
        )


def spread(step, steps: int, sigma_start: float, sigma_end: float):
    """The schedule: ``sigma_start`` at step 0, geometric to ``sigma_end`` at the
    last step."""
    fraction = step / max(steps - 1, 1)
    return sigma_start * (sigma_end / sigma_start) ** fraction


def smoothed_refine(
    batch_cost,
    x0,
    lower,
    upper,
    key,
    *,
    steps: int = 20,
    num_samples: int = 8,
    sigma_start: float = 0.02,
    sigma_end: float = 0.002,
    learning_rate: float = 0.5,
    estimator: str = "antithetic",
    project=None,
) -> RefineResult:
    """Descend the Gaussian-smoothed cost from ``x0``, keeping the best point seen.

    Args:
        batch_cost: ``(n, d) -> (n,)`` exact costs (static under jit), e.g.
            ``objective.batch_cost``.
        x0: the start, ``(d,)`` (e.g. the swarm's best).
        lower, upper: the box, ``(d,)``; the spreads are fractions of its width.
        key: PRNG key of the perturbations.
        steps: optimiser updates (static).
        num_samples: perturbations per step (antithetic pairs for the default
            estimator; static).
        sigma_start, sigma_end: the spread's schedule, fractions of the box width.
        learning_rate: Adam's step size at ``sigma_start`` (decision units); it
            shrinks in proportion to the spread.
        estimator: ``"antithetic"`` or ``"pathwise"`` (module docstring; static).
        project: optional map onto the feasible set, applied to every point.

    Returns:
        A ``RefineResult``: the best point evaluated and its exact cost;
        ``history`` holds the best exact cost after each step (``steps + 1``).
    """
    _check(steps, num_samples, sigma_start, sigma_end, learning_rate, estimator)
    project = (lambda v: v) if project is None else project
    project_all = jax.vmap(project)
    x0 = jnp.asarray(x0)
    dtype = x0.dtype
    width = (jnp.asarray(upper, dtype) - jnp.asarray(lower, dtype)).astype(dtype)
    tx = optax.adam(1.0)

    def finite(c):
        return jnp.where(jnp.isfinite(c), c, jnp.inf)

    def pathwise_cost(x, eps, sigma):
        points = project_all(x[None] + sigma * width * eps)
        costs = finite(batch_cost(points))
        return jnp.mean(jnp.where(jnp.isfinite(costs), costs, 0.0)), (points, costs)

    def estimate(x, eps, sigma):
        """(gradient estimate, every point evaluated, their exact costs)."""
        if estimator == "pathwise":
            grad, (points, costs) = jax.grad(pathwise_cost, has_aux=True)(x, eps, sigma)
            return grad, points, costs
        delta = sigma * width * eps
        points = project_all(jnp.concatenate([x[None] + delta, x[None] - delta]))
        costs = finite(batch_cost(points))
        plus, minus = costs[:num_samples], costs[num_samples:]
        diff = jnp.where(jnp.isfinite(plus - minus), plus - minus, 0.0)
        grad = jnp.mean(diff[:, None] * eps, axis=0) / (2 * sigma * width)
        return grad, points, costs

    start_cost = finite(batch_cost(x0[None])[0])

    def body(carry, step):
        x, opt_state, best_x, best_cost, best_step = carry
        sigma = spread(step, steps, sigma_start, sigma_end).astype(dtype)
        eps = jax.random.normal(jax.random.fold_in(key, step), (num_samples,) + x.shape)
        grad, points, costs = estimate(x, eps.astype(dtype), sigma)
        grad = jnp.where(jnp.isfinite(grad), grad, 0.0)
        updates, opt_state = tx.update(grad, opt_state, x)
        rate = learning_rate * sigma / sigma_start
        x = project(x + rate * updates)
        # Exact cost of the new iterate, then keep-best over everything seen.
        x_cost = finite(batch_cost(x[None])[0])
        points = jnp.concatenate([points, x[None]])
        costs = jnp.concatenate([costs, x_cost[None]])
        i = jnp.argmin(costs)
        better = costs[i] < best_cost
        best_x = jnp.where(better, points[i], best_x)
        best_cost = jnp.where(better, costs[i], best_cost)
        best_step = jnp.where(better, step + 1, best_step)
        return (x, opt_state, best_x, best_cost, best_step), best_cost

    carry = (x0, tx.init(x0), x0, start_cost, jnp.zeros((), jnp.int32))
    (_, _, best_x, best_cost, best_step), history = jax.lax.scan(
        body, carry, jnp.arange(steps, dtype=jnp.int32)
    )
    history = jnp.concatenate([start_cost[None], history.astype(start_cost.dtype)])
    return RefineResult(best_x, best_cost, start_cost, history, best_step)
