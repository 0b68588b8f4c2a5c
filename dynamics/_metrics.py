"""Tracking metrics of a rollout (Tables IV and V).

- ``rms``, ``max``, ``std`` of ``e_xy(t_k)``, ``k = 0..N-1`` (population standard
  deviation); ``rms`` is also the PSO cost of eq. (3.1c).
- ``max_right``, ``max_left``: ``max |wR|``, ``max |wL|`` of the applied wheel speeds
  (rad/s); ``effort``: ``sum_k (|wR| + |wL|) dt``, the integral of ``|wR| + |wL|``
  with the speeds held over each step (rad).
- ``settling_time``: the first time after which ``e_xy`` stays below the threshold
  (0.02 m): ``t_{j+1}`` for the last step ``j`` at or above it, 0 if there is none,
  ``inf`` if the last step is above it.

All are jitted and work on any leading batch shape of a (vmapped) ``Trajectory``.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from ._rollout import Trajectory

SETTLING_THRESHOLD = 0.02


class Metrics(NamedTuple):
    """Metrics of one rollout (or a batch of them); see the module docstring."""

    rms: jax.Array
    max: jax.Array
    std: jax.Array
    max_right: jax.Array
    max_left: jax.Array
    effort: jax.Array
    settling_time: jax.Array


@jax.jit
def settling_time(position_error, dt, threshold: float = SETTLING_THRESHOLD):
    """The first time after which ``position_error`` stays below ``threshold``.

    Args:
        position_error: ``(..., N)`` errors at ``t_k = k dt``.
        dt: step length, scalar or ``(...)``.
        threshold: the settling band (m).

    Returns:
        ``(...)`` times (s); ``inf`` where the last sample is not below the band.
    """
    n = position_error.shape[-1]
    above = position_error >= threshold
    index = jnp.arange(n)
    last_above = jnp.max(jnp.where(above, index, -1), axis=-1)
    t = (last_above + 1) * jnp.asarray(dt)
    return jnp.where(above[..., -1], jnp.inf, t).astype(position_error.dtype)


@jax.jit
def metrics(trajectory: Trajectory, threshold: float = SETTLING_THRESHOLD) -> Metrics:
    """Tables IV-V metrics of a trajectory (batched over leading axes).

    Args:
        trajectory: from ``dynamics.rollout`` (possibly vmapped).
        threshold: settling band for ``settling_time`` (m).

    Returns:
        ``Metrics``, each field of the trajectory's batch shape.
    """
    e = trajectory.position_error
    w = jnp.abs(trajectory.wheel_speeds)
    dt = jnp.asarray(trajectory.dt)
    return Metrics(
        rms=jnp.sqrt(jnp.mean(e * e, axis=-1)),
        max=jnp.max(e, axis=-1),
        std=jnp.std(e, axis=-1),
        max_right=jnp.max(w[..., 0], axis=-1),
        max_left=jnp.max(w[..., 1], axis=-1),
        effort=jnp.sum(w[..., 0] + w[..., 1], axis=-1) * dt,
        settling_time=settling_time(e, dt, threshold),
    )
