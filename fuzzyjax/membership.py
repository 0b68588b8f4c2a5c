"""Membership functions (paper Section 3.1: fuzzification).

Every function maps an input array ``x`` and its parameters (scalars or arrays that
broadcast against ``x``) to degrees in [0, 1]. They are pure, jittable and vmappable,
and they are written so that values *and gradients* stay finite everywhere: at the
kinks, for zero-width sets (a step or a spike) and for inputs far off the universe.

Parameter conventions (the order in which a term stores its parameters):

========== ======================== =============================================
shape      parameters               meaning
========== ======================== =============================================
triangle   ``(a, b, c)``            feet ``a``, ``c``, peak ``b``
trapezoid  ``(a, b, c, d)``         feet ``a``, ``d``, shoulders ``b``, ``c``;
                                    ``a = b = -inf`` or ``c = d = inf`` make open
                                    shoulders (flat at 1 beyond ``b`` or ``c``)
gaussian   ``(mean, sigma)``        ``exp(-(x - mean)^2 / (2 sigma^2))``
bell       ``(a, b, c)``            ``1 / (1 + |(x - c) / a|^(2 b))`` (MATLAB gbellmf)
sigmoid    ``(slope, center)``      ``1 / (1 + exp(-slope (x - center)))``
constant   ``(c,)``                 Sugeno consequent ``c``
linear     ``(k_1, ..., k_n, c)``   Sugeno consequent ``k . x + c``
========== ======================== =============================================
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import jax.numpy as jnp

# Exponent bound: exp(-MAX_EXPONENT) is below the smallest float64 normal, so clipping
# an argument here changes no value but keeps every gradient finite.
MAX_EXPONENT = 80.0


def _rise(x, a, b):
    """Left flank: 0 below ``a``, 1 from ``b`` on, linear between.

    ``a == -inf`` is an open shoulder (1 everywhere); ``a == b`` is a step at ``b``.
    """
    width = b - a
    sloped = (width > 0) & jnp.isfinite(width)
    safe_width = jnp.where(sloped, width, 1.0)
    safe_a = jnp.where(jnp.isfinite(a), a, 0.0)
    ramp = jnp.clip((x - safe_a) / safe_width, 0.0, 1.0)
    step = jnp.where(x >= b, 1.0, 0.0)
    return jnp.where(jnp.isneginf(a), 1.0, jnp.where(sloped, ramp, step))


def _fall(x, c, d):
    """Right flank: 1 up to ``c``, 0 from ``d`` on, linear between (mirror of _rise)."""
    return _rise(-x, -d, -c)


def triangle(x, a, b, c):
    """Triangle with feet ``a``, ``c`` and peak ``b`` (``a <= b <= c``)."""
    return jnp.minimum(_rise(x, a, b), _fall(x, b, c))


def trapezoid(x, a, b, c, d):
    """Trapezoid with feet ``a``, ``d`` and top ``[b, c]``; infinite ends are open."""
    return jnp.minimum(_rise(x, a, b), _fall(x, c, d))


def gaussian(x, mean, sigma):
    """Gaussian bell; ``sigma == 0`` is a spike (1 at ``mean``, 0 elsewhere)."""
    spread = jnp.abs(sigma)
    positive = spread > 0
    safe = jnp.where(positive, spread, 1.0)
    t = jnp.where(positive, (x - mean) / safe, jnp.where(x == mean, 0.0, 1e3))
    t = jnp.clip(t, -jnp.sqrt(2 * MAX_EXPONENT), jnp.sqrt(2 * MAX_EXPONENT))
    return jnp.exp(-0.5 * t * t)


def bell(x, a, b, c):
    """Generalised bell ``1 / (1 + |(x - c) / a|^(2 b))``; ``a == 0`` is a spike."""
    width = jnp.abs(a)
    positive = width > 0
    safe = jnp.where(positive, width, 1.0)
    t = jnp.abs(jnp.where(positive, (x - c) / safe, jnp.where(x == c, 0.0, 1e3)))
    nonzero = t > 0
    log_t = jnp.log(jnp.where(nonzero, t, 1.0))
    exponent = jnp.clip(2.0 * b * log_t, -MAX_EXPONENT, MAX_EXPONENT)
    power = jnp.where(nonzero, jnp.exp(exponent), 0.0)
    return 1.0 / (1.0 + power)


def sigmoid(x, slope, center):
    """Logistic ``1 / (1 + exp(-slope (x - center)))``."""
    z = jnp.clip(slope * (x - center), -MAX_EXPONENT, MAX_EXPONENT)
    return 1.0 / (1.0 + jnp.exp(-z))


class Shape(NamedTuple):
    """A membership shape: its function and the names of its parameters in order."""

    function: Callable
    parameters: tuple[str, ...]
    ordered: bool  # whether the parameters must be non-decreasing (piecewise-linear)


SHAPES: dict[str, Shape] = {
    "triangle": Shape(triangle, ("a", "b", "c"), True),
    "trapezoid": Shape(trapezoid, ("a", "b", "c", "d"), True),
    "gaussian": Shape(gaussian, ("mean", "sigma"), False),
    "bell": Shape(bell, ("a", "b", "c"), False),
    "sigmoid": Shape(sigmoid, ("slope", "center"), False),
}

# Sugeno consequents: functions of the crisp inputs, not membership functions.
SUGENO_SHAPES = ("constant", "linear")


def membership(shape: str, x, params):
    """Degree of ``x`` in a term of the given shape with a parameter vector ``params``.

    Args:
        shape: a key of ``SHAPES``.
        x: inputs, any shape.
        params: the term's parameters, shape ``(n_parameters,)``.

    Returns:
        Degrees with the shape of ``x``.
    """
    spec = SHAPES[shape]
    return spec.function(x, *(params[i] for i in range(len(spec.parameters))))
