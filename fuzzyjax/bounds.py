"""The numerical bounds of the membership functions: the exponent past which a degree
is exactly 0 (or 1), the narrowest width that is a slope rather than a step, and a
ratio that stays exact where a reciprocal would be subnormal."""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp


def max_exponent(dtype) -> float:
    """Exponent bound of ``dtype``: where a function's exponent passes it, the degree
    is exactly 0 (or 1), and ``exp(bound)`` stays finite, so values and gradients do.
    707 in float64 (``exp(-707)`` ~ 9.8e-308, still a normal number): a degree that
    small still counts as firing, as MATLAB counts any positive strength. 80 in
    float32 (``exp(-80)`` ~ 1.8e-35): closer to float32's smallest normal the last
    bits of such a degree differ between two compiled programs (a ``prepare``d
    system's sets against those sampled inside ``evaluate``), which a bound of 86
    let through to the outputs."""
    if jnp.finfo(dtype).bits <= 32:
        return 80.0
    return float(math.floor(-math.log(float(jnp.finfo(dtype).tiny)))) - 1.0


def gaussian_reach(dtype) -> float:
    """``|x - mean| / sigma`` beyond which a Gaussian's exponent passes
    ``max_exponent``."""
    return (2.0 * max_exponent(dtype)) ** 0.5


def min_width(*arrays) -> float:
    """Narrowest width (of a flank, or a sigma) treated as a slope rather than a step.

    ``sqrt`` of the dtype's smallest normal (1.1e-19 in float32, 1.5e-154 in float64):
    below it ``1 / width**2`` would overflow, so a flank that narrow is a step (its
    value differs from the slope's on an interval narrower than one ulp of ``x`` for
    any ``|x| >= 1e-12``), and the gradients stay finite for every width.
    """
    dtype = jnp.result_type(*arrays, 0.0)
    return float(jnp.finfo(dtype).tiny) ** 0.5


def bounded_ratio(a, b):
    """``a / b`` for ``b > 0`` and ``|a| <= b``, also where ``1 / b`` is subnormal.

    XLA divides by a broadcast divisor through its reciprocal, and the CPU flushes a
    subnormal reciprocal to zero (``1 / 3e38`` in float32), which would make every such
    ratio 0. Above ``1 / tiny`` the ratio is taken as ``(a r) r`` with
    ``r = 1 / sqrt(b)``; both factors stay normal when ``|a| <= b``.
    """
    large = 1.0 / jnp.finfo(jnp.result_type(a, b, 0.0)).tiny
    wide = b > large
    r = jax.lax.rsqrt(jnp.where(wide, b, 1.0))
    return jnp.where(wide, (a * r) * r, a / jnp.where(wide, 1.0, b))
