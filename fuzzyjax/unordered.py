"""fuzzylite's Triangle and Trapezoid for vertices in any order.

fuzzylite evaluates these terms branch by branch, and does not require their vertices
to be in order: ``Triangle 0.05 0.0 0.1`` (peak left of both feet, as genetic tuners
write them) is ``(0.1 - x) / 0.1`` on ``[0.05, 0.1]`` and 0 elsewhere, with a jump at
0.05; ``Trapezoid -0.2 -0.25 0.25 0.2`` is 1 on ``[-0.2, 0.2]``. Where the vertices
are in order these are ``triangle`` and ``trapezoid``; ``load_fll`` gives a term
whose vertices are out of order one of these shapes instead, so that it keeps
fuzzylite's meaning.

The branches, in fuzzylite's order (``h`` = 1):

- Triangle ``(a, b, c)``: 0 outside ``[a, c]``; ``(x - a) / (b - a)`` below ``b``
  (1 where ``a = -inf``); 1 at ``b``; ``(c - x) / (c - b)`` above ``b`` (1 where
  ``c = inf``).
- Trapezoid ``(a, b, c, d)``: 0 outside ``[a, d]``; ``(x - a) / (b - a)`` below ``b``
  (1 where ``a = -inf``); 1 on ``[b, c]``; ``(d - x) / (d - c)`` above ``c`` (1 where
  ``d = inf``).

In each branch the divisor is larger than the dividend, so every value is in
``[0, 1]``; values and gradients are finite for any parameters.
"""

from __future__ import annotations

import jax.numpy as jnp

from .bounds import bounded_ratio

# The ordered shape each of these stands for where its vertices are out of order.
UNORDERED = {"triangle": "unordered_triangle", "trapezoid": "unordered_trapezoid"}


def _ratio(num, den, chosen, infinite):
    """``num / den`` where ``chosen`` (there ``0 <= num < den``), 1 where
    ``infinite``, and finite elsewhere, with finite gradients (the ratio is taken
    only where it is chosen)."""
    safe = chosen & (den > 0) & jnp.isfinite(den)
    value = bounded_ratio(jnp.where(safe, num, 0.0), jnp.where(safe, den, 1.0))
    return jnp.where(infinite, 1.0, jnp.where(jnp.isinf(den), 0.0, value))


def unordered_triangle(x, a, b, c):
    """fuzzylite's Triangle ``(a, b, c)``, its vertices in any order."""
    x = jnp.asarray(x)
    inside = (x >= a) & (x <= c)
    below = x < b
    rise = _ratio(x - a, b - a, inside & below, jnp.isneginf(a))
    fall = _ratio(c - x, c - b, inside & (x > b), jnp.isposinf(c))
    value = jnp.where(x == b, 1.0, jnp.where(below, rise, fall))
    return jnp.where(inside, value, 0.0)


def unordered_trapezoid(x, a, b, c, d):
    """fuzzylite's Trapezoid ``(a, b, c, d)``, its vertices in any order."""
    x = jnp.asarray(x)
    inside = (x >= a) & (x <= d)
    below = x < b
    top = (x >= b) & (x <= c)
    rise = _ratio(x - a, b - a, inside & below, jnp.isneginf(a))
    fall = _ratio(d - x, d - c, inside & (x > c), jnp.isposinf(d))
    value = jnp.where(below, rise, jnp.where(top, 1.0, fall))
    return jnp.where(inside, value, 0.0)
