"""Bounded adjoints: the closed loop's backward pass never overflows or gives NaN.

Reverse-mode differentiation of a closed loop carries the adjoint ``dJ/dx_k`` (the
cotangent of the state at step ``k``) back through every step, multiplying it by
the step's Jacobian. Where the loop is sensitive (near-coincident membership
peaks make the controller steep, a chattering loop switches every step) the
product over thousands of steps grows geometrically: to ``inf`` in float32, and
``inf * 0`` is NaN.

``guard`` is an identity on the scan body's inputs with a custom backward pass:

- the state's adjoint has every non-finite element set to zero, then its global
  norm clipped to ``ADJOINT_BOUND``;
- the cotangents of the controller's and the plant's parameters that one step
  contributes have non-finite elements set to zero and their global norm clipped
  to ``ADJOINT_BOUND`` too, so the sum over the steps stays finite.

The forward pass is untouched (the identity adds no operation, so every value
is bit-identical), and where the adjoint stays below the bound the gradient is
the exact one. Where it was clipped the gradient is that of a loop whose
sensitivity to its past is capped: a finite, still informative direction, not
the exact derivative (which has overflowed).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

# The largest global norm of the state's adjoint (and of one step's parameter
# cotangent), in units of cost per unit of state.
ADJOINT_BOUND = 1e3


def _inexact(x) -> bool:
    return jnp.issubdtype(jnp.result_type(x), jnp.inexact)


def _global_norm(leaves):
    """The 2-norm of all leaves together, without overflow (scaled by the max)."""
    if not leaves:
        return jnp.zeros(())
    peak = jnp.max(jnp.stack([jnp.max(jnp.abs(x), initial=0.0) for x in leaves]))
    safe = jnp.where(peak > 0, peak, 1.0)
    total = sum(jnp.sum(jnp.square(x / safe)) for x in leaves)
    return peak * jnp.sqrt(total)


def bound_cotangent(tree, bound: float = ADJOINT_BOUND):
    """Zero the non-finite elements of ``tree``, then clip its global norm.

    Args:
        tree: a pytree of cotangents (non-float leaves pass through).
        bound: the largest global norm.

    Returns:
        The same structure, finite, with global norm at most ``bound``.
    """
    leaves, treedef = jax.tree.flatten(tree)
    floats = [i for i, x in enumerate(leaves) if _inexact(x)]
    finite = {i: jnp.where(jnp.isfinite(leaves[i]), leaves[i], 0) for i in floats}
    norm = _global_norm(list(finite.values()))
    scale = jnp.where(norm > bound, bound / jnp.where(norm > 0, norm, 1.0), 1.0)
    out = list(leaves)
    for i, x in finite.items():
        out[i] = (x * scale.astype(x.dtype)).astype(x.dtype)
    return jax.tree.unflatten(treedef, out)


def _split(tree):
    leaves, treedef = jax.tree.flatten(tree)
    floats = tuple(x for x in leaves if _inexact(x))
    return floats, (leaves, treedef)


def _merge(floats, rest):
    leaves, treedef = rest
    it = iter(floats)
    out = [next(it) if _inexact(x) else x for x in leaves]
    return jax.tree.unflatten(treedef, out)


@jax.custom_vjp
def _bounded(floats):
    return floats


def _bounded_fwd(floats):
    return floats, None


def _bounded_bwd(_, cotangent):
    return (bound_cotangent(cotangent),)


_bounded.defvjp(_bounded_fwd, _bounded_bwd)


def bounded(tree):
    """The identity on ``tree``, whose backward pass is ``bound_cotangent``."""
    floats, rest = _split(tree)
    if not floats:
        return tree
    return _merge(_bounded(floats), rest)


def guard(state, params, plant_params):
    """The identity on one step's inputs; bounds their adjoints (module docstring).

    Args:
        state: the state entering the step.
        params: the controller's parameters.
        plant_params: the plant's parameters.

    Returns:
        ``(state, params, plant_params)``, unchanged.
    """
    return bounded(state), bounded(params), bounded(plant_params)
