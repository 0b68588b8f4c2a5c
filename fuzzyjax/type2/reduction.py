"""Centroid type reduction: the interval ``[y_l, y_r]`` of the centroids of every
embedded type-1 set, by Karnik-Mendel, EIASC or every switch point at once."""

from __future__ import annotations

import math
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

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


def _blocks(G: int):
    """Block size ``n`` (about ``sqrt(G)``), block count ``m`` (``m * n >= G``) and
    the switch points at the blocks' starts and the end, ``(m + 1,)``."""
    n = max(math.isqrt(max(G - 1, 0)) + 1, 2)
    m = -(-G // n)
    return n, m, np.minimum(np.arange(m + 1) * n, G)


def _within(a, n: int, m: int, block):
    """Block ``block`` (an index array of the batch shape) of ``a`` ``(..., m * n)``:
    shape ``(..., n)``."""
    blocks = a.reshape(*a.shape[:-1], m, n)
    return jnp.take_along_axis(blocks, block[..., None, None], axis=-2)[..., 0, :]


def _exhaustive_switch_points(lower, upper, z):
    """The switch points of the smallest and the largest centroid over every
    switch point, found in two levels from sums of the gap ``upper - lower``.

    With ``y(s)`` the centroid of the embedded set whose samples below ``s`` take
    their upper degree, ``y(s + 1)`` lies between ``y(s)`` and ``z_s``, so Karnik
    and Mendel's condition ``z_s >= y(s)`` is false below the minimum's switch
    point and true from it on; for ``y_r`` (the samples from ``s`` on take the
    upper degree) ``z_(s-1) <= y(s)`` is true up to the maximum's switch point and
    false after it. Each condition is evaluated at the blocks' starts (from the
    blocks' sums), which places the switch point in one block of about
    ``sqrt(G)`` samples, and then at every sample of that block: where it changes
    is the minimum (maximum) over all switch points, with no loop and no scan.
    ``z`` is broadcast to the sets' shape.
    """
    G = lower.shape[-1]
    n, m, starts = _blocks(G)
    gap = upper - lower
    pad = [(0, 0)] * (gap.ndim - 1) + [(0, m * n - G)]
    g0, g1 = jnp.pad(gap, pad), jnp.pad(z * gap, pad)
    exact = jax.lax.Precision.HIGHEST
    sums = jnp.stack([g0, g1]).reshape(2, *gap.shape[:-1], m, n).sum(-1)
    # Sums of the blocks before each start and from it on (sums of non-negative
    # terms: no cancellation, so an empty tail is exactly 0).
    order = np.arange(m)[:, None] < np.arange(m + 1)[None, :]
    p0, p1 = jnp.matmul(sums, order.astype(gap.dtype), precision=exact)
    r0, r1 = jnp.matmul(sums, (~order).astype(gap.dtype), precision=exact)
    # Each set's total and first moment: one product with [1, z] (the sum of z * lower,
    # fused by XLA with the consumers that broadcast it, took 40 % of the tuner's step).
    moments = jnp.stack([jnp.ones_like(z), z], -1)  # (..., G, 2)
    totals = jnp.matmul(lower[..., None, :], moments, precision=exact)[..., 0, :]
    den0, num0 = totals[..., :1], totals[..., 1:]
    t = np.arange(n)
    before_t = (t[:, None] < t[None, :]).astype(gap.dtype)  # sample i before s

    def stage(block, tail: bool):
        """Sums of the samples before ``s = start + t`` (``tail``: from ``s`` on),
        ``t < n``, in block ``block``, and ``s``."""
        if tail:
            sums, inner = (r0, r1), 1.0 - before_t
            block_sums = [
                jnp.take_along_axis(r, block[..., None] + 1, -1) for r in sums
            ]
        else:
            sums, inner = (p0, p1), before_t
            block_sums = [jnp.take_along_axis(p, block[..., None], -1) for p in sums]
        q0, q1 = (
            q + jnp.matmul(_within(g, n, m, block), inner, precision=exact)
            for q, g in zip(block_sums, (g0, g1), strict=True)
        )
        return q0, q1, (block * n)[..., None] + t

    def point(s):  # z at the samples s (clipped to the grid)
        return jnp.take_along_axis(z, jnp.clip(s, 0, G - 1), -1)

    def low(q0, q1, s):  # z_s >= y(s), for y_l
        s = jnp.broadcast_to(s, q0.shape)
        den, num = den0 + q0, num0 + q1
        return (s >= G) | ((den > dz.EMPTY) & (num <= point(s) * den))

    def high(q0, q1, s):  # z_(s-1) <= y(s), for y_r
        s = jnp.broadcast_to(s, q0.shape)
        den, num = den0 + q0, num0 + q1
        holds = (den > dz.EMPTY) & (point(s - 1) * den <= num)
        return (s <= 0) | ((s <= G) & holds)

    # y_l: the first start where the condition holds closes the block before it.
    before = jnp.sum(~low(p0, p1, starts), -1, dtype=jnp.int32)
    block = jnp.maximum(before - 1, 0)
    left = jnp.sum(~low(*stage(block, False)), -1, dtype=jnp.int32)
    left = jnp.where(before > 0, block * n + left, 0)
    # y_r: the last start where the condition holds opens the switch point's block.
    upto = jnp.sum(high(r0, r1, starts), -1, dtype=jnp.int32)
    block = jnp.minimum(upto - 1, m - 1)
    right = jnp.sum(high(*stage(block, True)), -1, dtype=jnp.int32) - 1
    right = jnp.where(upto > m, G, block * n + right)
    return left.astype(jnp.int32), right.astype(jnp.int32)


_SWITCH = {"km": _km_switch, "eiasc": _eiasc_switch}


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
    if method == "exhaustive":
        s_left, s_right = _exhaustive_switch_points(lower, upper, z)
        count = jnp.full(batch, G + 1, jnp.int32)
        return s_left, s_right, count, count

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
