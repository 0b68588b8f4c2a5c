"""Fuzzy operators (Section 3.2): t-norms for AND, s-norms for OR, implication and
aggregation, each named as MATLAB and fuzzylite name them (the functions of two
degrees are in ``fuzzyjax.norms``).

All reductions act along one axis and keep values in [0, 1] for inputs in [0, 1]
(``sum`` aggregation may exceed 1, as in MATLAB).
"""

from __future__ import annotations

from functools import reduce

import jax.numpy as jnp

from .norms import SNORMS, TNORMS

AND_METHODS = tuple(TNORMS)
OR_METHODS = tuple(SNORMS)
IMPLICATIONS = tuple(TNORMS)
AGGREGATIONS = tuple(SNORMS)


def _probor(m, axis):
    return 1.0 - jnp.prod(1.0 - m, axis=axis)


def _fold(norm, values, axis):
    """``norm`` applied left to right along ``axis`` (a static length)."""
    values = jnp.moveaxis(jnp.asarray(values), axis, 0)
    return reduce(norm, list(values))


def conjunction(method: str, degrees, axis: int = -1):
    """AND of degrees along ``axis`` with the t-norm ``method``."""
    if method == "min":
        return jnp.min(degrees, axis=axis)
    if method == "product":
        return jnp.prod(degrees, axis=axis)
    return _fold(TNORMS[method], degrees, axis)


def disjunction(method: str, degrees, axis: int = -1):
    """OR of degrees along ``axis`` with the s-norm ``method``."""
    if method == "max":
        return jnp.max(degrees, axis=axis)
    if method == "probor":
        return _probor(degrees, axis)
    return _fold(SNORMS[method], degrees, axis)


def implication(method: str, strength, membership):
    """A consequent set implied by a firing strength: clipped (``min``), scaled
    (``product``) or any other t-norm of the two."""
    return TNORMS[method](strength, membership)


def aggregation(method: str, sets, axis: int):
    """Combine implied sets along ``axis`` with the s-norm ``method`` (in order:
    ``normalized_sum`` is not associative)."""
    if method == "max":
        return jnp.max(sets, axis=axis)
    if method == "sum":
        return jnp.sum(sets, axis=axis)
    if method == "probor":
        return _probor(sets, axis)
    return _fold(SNORMS[method], sets, axis)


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
