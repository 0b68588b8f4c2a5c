"""Fuzzy operators (Section 3.2): t-norms for AND, s-norms for OR, implication and
aggregation, each named as MATLAB and fuzzylite name them.

All reductions act along one axis and keep values in [0, 1] for inputs in [0, 1]
(``sum`` aggregation may exceed 1, as in MATLAB).
"""

from __future__ import annotations

import jax.numpy as jnp

AND_METHODS = ("min", "product")
OR_METHODS = ("max", "probor")
IMPLICATIONS = ("min", "product")
AGGREGATIONS = ("max", "sum", "probor")


def _probor(m, axis):
    return 1.0 - jnp.prod(1.0 - m, axis=axis)


def conjunction(method: str, degrees, axis: int = -1):
    """AND of degrees along ``axis``: ``min`` or ``product``."""
    if method == "min":
        return jnp.min(degrees, axis=axis)
    return jnp.prod(degrees, axis=axis)


def disjunction(method: str, degrees, axis: int = -1):
    """OR of degrees along ``axis``: ``max`` or ``probor`` (probabilistic sum)."""
    if method == "max":
        return jnp.max(degrees, axis=axis)
    return _probor(degrees, axis)


def implication(method: str, strength, membership):
    """Clip (``min``) or scale (``product``) a consequent set by a firing strength."""
    if method == "min":
        return jnp.minimum(strength, membership)
    return strength * membership


def aggregation(method: str, sets, axis: int):
    """Combine implied sets along ``axis``: ``max``, ``sum`` or ``probor``."""
    if method == "max":
        return jnp.max(sets, axis=axis)
    if method == "sum":
        return jnp.sum(sets, axis=axis)
    return _probor(sets, axis)


def select_min(a, b):
    """``min`` as a select: equal to ``jnp.minimum`` on operands that are never NaN,
    without the NaN propagation that costs extra instructions on the CPU."""
    return jnp.where(a < b, a, b)


def select_max(a, b):
    """``max`` as a select (see ``select_min``)."""
    return jnp.where(a > b, a, b)


def check_method(kind: str, method: str, allowed: tuple[str, ...]) -> None:
    if method not in allowed:
        raise ValueError(f"{kind} {method!r} is not one of {', '.join(allowed)}")
