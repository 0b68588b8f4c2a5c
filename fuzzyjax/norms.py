"""T-norms and s-norms of two degrees (Section 3.2: AND, OR, implication and
aggregation), under the names a ``FuzzySystem`` takes, with fuzzylite's definitions.

t-norms (AND, implication):

- ``min``: ``min(a, b)`` (fuzzylite Minimum, MATLAB min)
- ``product``: ``a b`` (AlgebraicProduct, prod)
- ``bounded_difference``: ``max(0, a + b - 1)``
- ``drastic_product``: ``min(a, b)`` where ``max(a, b) == 1``, else 0
- ``einstein_product``: ``a b / (2 - (a + b - a b))``
- ``hamacher_product``: ``a b / (a + b - a b)``, 0 where ``a + b == 0``
- ``nilpotent_minimum``: ``min(a, b)`` where ``a + b > 1``, else 0

s-norms (OR, aggregation):

- ``max``: ``max(a, b)`` (Maximum, max)
- ``probor``: ``a + b - a b`` (AlgebraicSum, probor)
- ``bounded_sum``: ``min(1, a + b)``
- ``drastic_sum``: ``max(a, b)`` where ``min(a, b) == 0``, else 1
- ``einstein_sum``: ``(a + b) / (1 + a b)``
- ``hamacher_sum``: ``(a + b - 2 a b) / (1 - a b)``, 1 where ``a b == 1`` (computed
  as ``1 - p q / (p + q - p q)``, ``p = 1 - a``, ``q = 1 - b``, which does not cancel)
- ``nilpotent_maximum``: ``max(a, b)`` where ``a + b < 1``, else 1
- ``normalized_sum``: ``(a + b) / max(1, a + b)``
- ``sum``: ``a + b``, unbounded (UnboundedSum, sum)

fuzzylite's class names are the CamelCase of these names; its .fis files use them
in snake case.

Every function is elementwise and broadcasting; where a quotient's denominator can
vanish the operand is replaced before dividing (the double-``where`` rule), so values
and gradients stay finite for any finite degrees. ``0`` is the neutral element of
every s-norm (and ``normalized_sum`` on degrees in [0, 1]), ``1`` of every t-norm.
"""

from __future__ import annotations

from collections.abc import Callable

import jax.numpy as jnp


def _safe_ratio(numerator, denominator, fallback):
    """``numerator / denominator``, or ``fallback`` where the denominator is below
    the square root of the dtype's smallest normal (about 1e-154 in float64, 1e-19
    in float32): there the quotient's derivative, over ``denominator ** 2``, would
    overflow, and the fallback differs from the quotient by less than that bound in
    the norms here."""
    denominator = jnp.asarray(denominator)
    dtype = jnp.result_type(numerator, denominator)
    tiny = float(jnp.finfo(dtype).tiny) ** 0.5
    ok = jnp.abs(denominator) >= tiny
    return jnp.where(ok, numerator / jnp.where(ok, denominator, 1.0), fallback)


def minimum(a, b):
    return jnp.minimum(a, b)


def product(a, b):
    return a * b


def bounded_difference(a, b):
    return jnp.maximum(0.0, a + b - 1.0)


def drastic_product(a, b):
    return jnp.where(jnp.maximum(a, b) == 1.0, jnp.minimum(a, b), 0.0)


def einstein_product(a, b):
    return _safe_ratio(a * b, 2.0 - (a + b - a * b), 0.0)


def hamacher_product(a, b):
    return _safe_ratio(a * b, a + b - a * b, 0.0)


def nilpotent_minimum(a, b):
    return jnp.where(a + b > 1.0, jnp.minimum(a, b), 0.0)


def maximum(a, b):
    return jnp.maximum(a, b)


def probor(a, b):
    return a + b - a * b


def bounded_sum(a, b):
    return jnp.minimum(1.0, a + b)


def drastic_sum(a, b):
    return jnp.where(jnp.minimum(a, b) == 0.0, jnp.maximum(a, b), 1.0)


def einstein_sum(a, b):
    return _safe_ratio(a + b, 1.0 + a * b, 1.0)


def hamacher_sum(a, b):
    # (a + b - 2ab) / (1 - ab) = 1 - pq / (p + q - pq), p = 1 - a, q = 1 - b: the
    # textbook form cancels near a = b = 1 (a ratio of two rounding errors, up to 2
    # in float32); this one stays in [0, 1] (p + q - pq >= max(p, q) >= pq)
    p, q = 1.0 - a, 1.0 - b
    pq = p * q
    return 1.0 - _safe_ratio(pq, p + q - pq, 0.0)


def nilpotent_maximum(a, b):
    return jnp.where(a + b < 1.0, jnp.maximum(a, b), 1.0)


def normalized_sum(a, b):
    return (a + b) / jnp.maximum(1.0, a + b)


def unbounded_sum(a, b):
    return a + b


TNORMS: dict[str, Callable] = {
    "min": minimum,
    "product": product,
    "bounded_difference": bounded_difference,
    "drastic_product": drastic_product,
    "einstein_product": einstein_product,
    "hamacher_product": hamacher_product,
    "nilpotent_minimum": nilpotent_minimum,
}
SNORMS: dict[str, Callable] = {
    "max": maximum,
    "probor": probor,
    "bounded_sum": bounded_sum,
    "drastic_sum": drastic_sum,
    "einstein_sum": einstein_sum,
    "hamacher_sum": hamacher_sum,
    "nilpotent_maximum": nilpotent_maximum,
    "normalized_sum": normalized_sum,
    "sum": unbounded_sum,
}
