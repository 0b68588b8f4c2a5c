"""Rule activation (fuzzylite's activation methods): which rules fire, and with
what degree, given every rule's weighted firing strength.

- ``general``: every rule, with its strength (MATLAB's and fuzzylite's default).
- ``proportional``: every rule, its strength divided by the sum of all strengths.
- ``threshold``: the rules whose strength ``s`` satisfies ``s <comparison>
  threshold`` (``<``, ``<=``, ``==``, ``!=``, ``>=``, ``>``).
- ``first`` / ``last``: the first (last) ``rules`` rules in rule order whose
  strength is positive and at least ``threshold``.
- ``highest`` / ``lowest``: the ``rules`` rules of highest (lowest) positive
  strength; ties go to the earlier rule.

Which rules fire is a mask that depends on the strengths, but not differentiably:
the derivatives are those of the kept strengths (and of the proportional sum).
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass

import jax.numpy as jnp

METHODS = ("general", "proportional", "threshold", "first", "last", "highest", "lowest")
COMPARISONS = {
    "<": operator.lt,
    "<=": operator.le,
    "==": operator.eq,
    "!=": operator.ne,
    ">=": operator.ge,
    ">": operator.gt,
}


@dataclass(frozen=True)
class Activation:
    """An activation method and its settings (see the module docstring).

    Args:
        method: one of ``METHODS``.
        rules: how many rules ``first``, ``last``, ``highest`` and ``lowest`` keep.
        threshold: the bound of ``threshold``, ``first`` and ``last``.
        comparison: ``threshold``'s comparison, a key of ``COMPARISONS``.
    """

    method: str = "general"
    rules: int = 1
    threshold: float = 0.0
    comparison: str = ">="

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(
                f"activation {self.method!r} is not one of {', '.join(METHODS)}"
            )
        if self.comparison not in COMPARISONS:
            raise ValueError(
                f"activation comparison {self.comparison!r} is not one of "
                f"{', '.join(COMPARISONS)}"
            )
        if not isinstance(self.rules, int) or self.rules < 1:
            raise ValueError(f"activation rules must be an integer >= 1: {self.rules}")
        object.__setattr__(self, "threshold", float(self.threshold))
        if math.isnan(self.threshold):
            raise ValueError("activation threshold is NaN")


GENERAL = Activation()


def _rank(key, ascending: bool):
    """Per row, each column's 0-based rank in a stable sort of ``key`` (ties: the
    earlier column first)."""
    order = jnp.argsort(key if ascending else -key, axis=-1, stable=True)
    return jnp.argsort(order, axis=-1, stable=True)


def activate(activation: Activation, strength):
    """The activation degree of every rule, shape ``(B, R)`` like ``strength``."""
    a = activation
    if a.method == "general" or strength.shape[-1] == 0:  # (no rules: nothing)
        return strength
    positive = strength > 0
    if a.method == "proportional":
        total = jnp.sum(strength, axis=-1, keepdims=True)
        some = total > 0
        return jnp.where(some, strength / jnp.where(some, total, 1.0), 0.0)
    if a.method == "threshold":
        keep = COMPARISONS[a.comparison](strength, a.threshold)
    elif a.method in ("first", "last"):
        eligible = positive & (strength >= a.threshold)
        count = eligible if a.method == "first" else eligible[..., ::-1]
        count = jnp.cumsum(count.astype(jnp.int32), axis=-1)
        if a.method == "last":
            count = count[..., ::-1]
        keep = eligible & (count <= a.rules)
    else:
        ascending = a.method == "lowest"
        key = jnp.where(positive, strength, jnp.inf if ascending else -jnp.inf)
        keep = positive & (_rank(key, ascending) < a.rules)
    return jnp.where(keep, strength, 0.0)
