"""Centroid type reduction: the interval ``[y_l, y_r]`` of the centroids of every
embedded type-1 set, by Karnik-Mendel, EIASC or every switch point at once."""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp

from .. import defuzzify as dz
from .. import operators as op
from .system import TYPE_REDUCTIONS, TypeReduced


def _safe_mean(w, z):
    den = jnp.sum(w)
    ok = den > dz.EMPTY
    return jnp.where(ok, jnp.sum(w * z) / jnp.where(ok, den, 1.0), 0.0)


def _km_switch(z, lower, upper, limit: int):
    """Karnik-Mendel for ``y_l``: from the centroid of the mid-degrees, put the
    samples at or below the current centroid on the upper bound and the rest on the
    lower one, recompute the centroid, and repeat while the switch point changes and
    the centroid decreases (in exact arithmetic it does whenever the switch point
    changes, so the second test only ends rounding ties). One row: ``(G,)`` arrays.
    """

    def switch(y):
        return jnp.sum(z <= y).astype(jnp.int32)

    def centroid(s):
        w = _weights(lower, upper, s)
        den = jnp.sum(w)
        ok = den > dz.EMPTY
        return jnp.where(ok, jnp.sum(w * z) / jnp.where(ok, den, 1.0), jnp.inf)

    def cond(carry):
        return ~carry[3] & (carry[2] < limit)

    def body(carry):
        s, y, it, _ = carry
        s_new = switch(y)
        y_new = centroid(s_new)
        better = (s_new != s) & (y_new < y)
        s, y = jnp.where(better, s_new, s), jnp.where(better, y_new, y)
        return s, y, it + 1, ~better

    s0 = switch(_safe_mean(0.5 * (lower + upper), z))
    init = (s0, centroid(s0), jnp.int32(1), jnp.asarray(False))
    s, _, it, _ = jax.lax.while_loop(cond, body, init)
    return s, it


def _eiasc_switch(z, lower, upper, limit: int):
    """EIASC for ``y_l``: from the all-lower set, move the switch point one sample at
    a time from the left, updating the centroid's numerator and denominator, until
    the centroid is at or below the next sample. One row: ``(G,)`` arrays."""
    G = z.shape[0]
    gap = upper - lower

    def cond(carry):
        return ~carry[3] & (carry[4] < limit)

    def body(carry):
        s, a, b, _, it = carry
        a = a + z[s] * gap[s]
        b = b + gap[s]
        s = s + 1
        stop = (s >= G) | ((b > dz.EMPTY) & (a <= z[jnp.minimum(s, G - 1)] * b))
        return s, a, b, stop, it + 1

    empty = jnp.sum(upper) <= dz.EMPTY
    init = (jnp.int32(0), jnp.sum(z * lower), jnp.sum(lower), empty, jnp.int32(0))
    s, _, _, _, it = jax.lax.while_loop(cond, body, init)
    return s, it


def _exhaustive_switch(z, lower, upper, limit: int):
    """Every switch point at once: cumulative sums give the centroid of each
    embedded set of the family, and the smallest is taken. One row."""
    del limit
    zero = jnp.zeros((1,), z.dtype)

    def prefix(a):
        return jnp.concatenate([zero, jnp.cumsum(a)])

    # Samples below s on the upper bound, from s on the lower one, s = 0..G.
    num = prefix(z * upper) + jnp.sum(z * lower) - prefix(z * lower)
    den = prefix(upper) + jnp.sum(lower) - prefix(lower)
    ok = den > dz.EMPTY
    y = jnp.where(ok, num / jnp.where(ok, den, 1.0), jnp.inf)
    return jnp.argmin(y).astype(jnp.int32), jnp.int32(z.shape[0] + 1)


_SWITCH = {"km": _km_switch, "eiasc": _eiasc_switch, "exhaustive": _exhaustive_switch}


def _weights(lower, upper, s, right: bool = False):
    """Embedded set of switch point ``s``: for ``y_l`` the samples below ``s`` take
    their upper degree and the others their lower one; the reverse for ``y_r``."""
    below = jnp.arange(lower.shape[-1]) < jnp.expand_dims(s, -1)
    return jnp.where(below, lower, upper) if right else jnp.where(below, upper, lower)


def _switch_points(lower, upper, z, method: str, limit: int):
    """Switch points of ``y_l`` and ``y_r`` for sets ``(..., G)`` on grids ``z``
    (broadcastable to them), with the iterations each took.

    ``y_r`` is ``-y_l`` of the mirrored set (grid ``-z`` reversed), so one loop,
    vmapped over every row of both, finds all of them. The gradient is stopped.
    """
    lower, upper, z = jax.lax.stop_gradient((lower, upper, z))
    z = jnp.broadcast_to(z, lower.shape)
    G = lower.shape[-1]
    batch = lower.shape[:-1]

    def rows(a, b):
        return jnp.stack([a, b]).reshape(-1, G)

    s, it = jax.vmap(partial(_SWITCH[method], limit=limit))(
        rows(z, -z[..., ::-1]),
        rows(lower, lower[..., ::-1]),
        rows(upper, upper[..., ::-1]),
    )
    s, it = s.reshape(2, *batch), it.reshape(2, *batch)
    # Mirrored: the first s samples (from the right) take the upper degree.
    return s[0], G - s[1], it[0], it[1]


@partial(jax.jit, static_argnames=("method", "max_iterations"))
def interval_centroid(
    lower, upper, z, default=0.0, method: str = "km", max_iterations=None
) -> TypeReduced:
    """Centroid of an interval type-2 set sampled on an increasing grid.

    The interval ``[y_l, y_r]`` spanned by the centroids of every embedded type-1
    set ``w`` with ``lower <= w <= upper``.

    Args:
        lower: lower membership degrees, shape ``(..., G)``.
        upper: upper membership degrees (``>= lower``), same shape.
        z: the increasing sample points, shape ``(G,)``.
        default: the value of both ends where the set is empty.
        method: ``"km"``, ``"eiasc"`` or ``"exhaustive"``.
        max_iterations: bound on the iterations (default ``G + 2``).

    Returns:
        ``TypeReduced`` with fields of shape ``(...)``.
    """
    op.check_method("type_reduction", method, TYPE_REDUCTIONS)
    lower, upper = jnp.broadcast_arrays(jnp.asarray(lower), jnp.asarray(upper))
    if not jnp.issubdtype(lower.dtype, jnp.floating):
        lower = lower.astype(jnp.result_type(float))
        upper = upper.astype(lower.dtype)
    z = jnp.asarray(z, lower.dtype)
    if z.ndim != 1 or z.shape[0] != lower.shape[-1]:
        raise ValueError(
            f"z must have shape ({lower.shape[-1]},) to match the sets, got {z.shape}"
        )
    limit = z.shape[0] + 2 if max_iterations is None else max_iterations
    s_left, s_right, it_left, it_right = _switch_points(lower, upper, z, method, limit)
    default = jnp.asarray(default, lower.dtype)
    return TypeReduced(
        dz.centroid(_weights(lower, upper, s_left), z, default),
        dz.centroid(_weights(lower, upper, s_right, right=True), z, default),
        it_left,
        it_right,
    )
