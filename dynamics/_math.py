"""Small numerics shared by the robot, the controllers and the metrics.

Each function is finite, with finite gradients, where the naive form is not: the
heading error of a target at zero distance (``atan2(0, 0)``), the distance itself
(``sqrt`` at 0), and the arc integration at zero yaw rate (``sin(t)/t``).
"""

from __future__ import annotations

import math

import jax.numpy as jnp

# |t| below which sin(t)/t is replaced by its Taylor series (error below t^6/5040).
_SINC_SMALL = 1e-2


def wrap_angle(angle):
    """Wrap an angle (rad) to ``(-pi, pi]``; the derivative is 1 everywhere."""
    return math.pi - jnp.mod(math.pi - angle, 2.0 * math.pi)


def safe_norm(v, axis=-1):
    """Euclidean norm with a zero (not NaN) gradient at the origin."""
    sq = jnp.sum(v * v, axis=axis)
    positive = sq > 0
    return jnp.where(positive, jnp.sqrt(jnp.where(positive, sq, 1.0)), 0.0)


def safe_atan2(y, x):
    """``atan2(y, x)``, equal to 0 with a zero gradient at ``x = y = 0``."""
    nonzero = (x != 0) | (y != 0)
    x_safe = jnp.where(nonzero, x, 1.0)
    y_safe = jnp.where(nonzero, y, 0.0)
    return jnp.where(nonzero, jnp.arctan2(y_safe, x_safe), 0.0)


def sinc(t):
    """``sin(t) / t`` (unnormalised), 1 at ``t = 0``, smooth with finite gradients."""
    small = jnp.abs(t) < _SINC_SMALL
    t_safe = jnp.where(small, 1.0, t)
    t2 = t * t
    return jnp.where(small, 1.0 - t2 / 6.0 + t2 * t2 / 120.0, jnp.sin(t_safe) / t_safe)


def cosc(t):
    """``(1 - cos(t)) / t``, 0 at ``t = 0``, without cancellation for small ``t``."""
    half = 0.5 * t
    return jnp.sin(half) * sinc(half)
