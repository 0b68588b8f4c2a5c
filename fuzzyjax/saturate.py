"""Gradients that never overflow: the identity, with a backward pass that keeps the
cotangents finite.

Some derivatives of a fuzzy system are larger than any float: the weighted average
of a Sugeno system where a single rule fires at 1e-28 moves by (value - output) /
1e-28 per unit of another rule's strength. Inside ``fj.evaluate`` such a cotangent
is clamped where it arises (``defuzzify.relative``), but the chain rule then
multiplies it by further derivatives and sums it over rules and rows, and a product
can overflow again (and ``inf * 0`` is NaN). ``saturated`` is applied to the
parameters and inputs where ``fj.evaluate`` receives them: an infinite cotangent
takes the largest finite value of its sign, and a NaN one (an overflow met a zero
derivative, or two overflows of opposite sign met) counts as 0. Finite cotangents
pass unchanged, so every ordinary gradient is exact.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp


@jax.custom_vjp
def saturated(tree):
    """``tree`` unchanged; its cotangents finite (see the module docstring)."""
    return tree


def _fwd(tree):
    return tree, None


def _bwd(_, cotangent):
    def finite(g):
        if not jnp.issubdtype(g.dtype, jnp.inexact):
            return g
        big = jnp.finfo(g.dtype).max
        return jnp.where(jnp.isnan(g), 0.0, jnp.clip(g, -big, big)).astype(g.dtype)

    return (jax.tree.map(finite, cotangent),)


saturated.defvjp(_fwd, _bwd)
