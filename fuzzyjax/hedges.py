"""Linguistic hedges: functions of a degree that qualify a clause (``x is very
high``), as fuzzylite defines them.

- ``very``: ``d^2``
- ``somewhat``: ``sqrt(d)``
- ``extremely``: ``2 d^2`` up to 0.5, ``1 - 2 (1 - d)^2`` above
- ``seldom``: ``sqrt(d / 2)`` up to 0.5, ``1 - sqrt((1 - d) / 2)`` above
- ``not``: ``1 - d``
- ``any``: 1, whatever the degree (fuzzylite's ``x is any``: the clause always
  holds; a NaN input still matches nothing)

A rule stores a clause's hedges outermost first, as they are written: ``x is not
very high`` is ``not(very(high(x)))``. The square roots have infinite slope at 0;
there their derivative is taken as 0 (the double-``where`` rule), so gradients stay
finite.
"""

from __future__ import annotations

from collections.abc import Callable

import jax.numpy as jnp


def _sqrt(d):
    """``sqrt(d)`` for ``d >= 0`` with a derivative of 0 (not infinity) at 0."""
    positive = d > 0
    return jnp.where(positive, jnp.sqrt(jnp.where(positive, d, 1.0)), 0.0)


def very(d):
    return d * d


def somewhat(d):
    return _sqrt(d)


def extremely(d):
    return jnp.where(d <= 0.5, 2.0 * d * d, 1.0 - 2.0 * (1.0 - d) * (1.0 - d))


def seldom(d):
    return jnp.where(d <= 0.5, _sqrt(0.5 * d), 1.0 - _sqrt(0.5 * (1.0 - d)))


def negation(d):
    return 1.0 - d


def any_(d):
    return jnp.ones_like(d)


HEDGES: dict[str, Callable] = {
    "very": very,
    "somewhat": somewhat,
    "extremely": extremely,
    "seldom": seldom,
    "not": negation,
    "any": any_,
}


def apply(hedges: tuple[str, ...], degree):
    """``degree`` qualified by ``hedges`` (outermost first)."""
    for name in reversed(hedges):
        degree = HEDGES[name](degree)
    return degree


def check(hedges, what: str) -> tuple[str, ...]:
    """``hedges`` as a tuple of known names, or a ``ValueError`` naming ``what``."""
    hedges = tuple(str(h) for h in hedges)
    for h in hedges:
        if h not in HEDGES:
            raise ValueError(
                f"{what}: unknown hedge {h!r} (known: {', '.join(HEDGES)})"
            )
    return hedges
