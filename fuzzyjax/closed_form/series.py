"""Sums of piecewise-linear sets over the uniform output grid, in closed form.

A clipped (or scaled) triangle or trapezoid, and the overlap of two neighbouring ones,
is ``max(0, min(H, r(z), f(z)))`` with a rising line ``r`` and a falling line ``f``: a
*tent* with a rise, a flat top and a fall. Over the grid points ``z_k`` of each linear
piece, ``sum(mu)`` and ``sum((z - ref) mu)`` are arithmetic series, fixed by the number
of points in the piece and their mean. The points are counted exactly as the grid
compares them: an estimate from ``floor`` / ``ceil`` of ``(knot - z_0) / step`` is
corrected by comparing the grid points on either side, as ``defuzzify.grid`` gives
them, so a vertical edge on a grid point is counted as the grid counts it.

The same pieces give the integrals of the set over its universe (the continuous
centroid's moments): the point counts become lengths.
"""

from __future__ import annotations

from functools import partial
from typing import NamedTuple

import jax
import jax.numpy as jnp

from .. import defuzzify as dz


class Grid(NamedTuple):
    """An output variable's sample points ``z_k = z0 + k * step``, ``k < size``."""

    universe: tuple[float, float]
    size: int
    rule: str  # "endpoints" or "midpoints", as ``defuzzify.grid``
    dtype: object

    @property
    def z0(self) -> float:
        lo, hi = self.universe
        return lo + 0.5 * self.step if self.rule == "midpoints" else lo

    @property
    def step(self) -> float:
        lo, hi = self.universe
        return (hi - lo) / (self.size if self.rule == "midpoints" else self.size - 1)

    @property
    def ref(self) -> float:
        """The reference point of the first moments (the universe's midpoint)."""
        return 0.5 * (self.universe[0] + self.universe[1])

    def points(self):
        """Every grid point, exactly as ``defuzzify.grid`` gives them."""
        return dz.grid(self.universe, self.size, self.rule).astype(self.dtype)

    def point(self, k):
        """Grid point ``k`` (an integer array in ``[0, size)``)."""
        return jnp.take(self.points(), k, mode="clip")

    def outside(self):
        """A point below every grid point and one above (for open shoulders)."""
        lo, hi = self.universe
        margin = max(self.step, hi - lo)
        return lo - margin, hi + margin


def _count(grid: Grid, t, strict: bool, exact: bool = True):
    """Number of grid points ``< t`` (``strict``) or ``<= t``, as a float of the
    grid's dtype; ``exact`` corrects the estimate by comparing the grid points on
    either side (needed at vertical edges, where the set jumps; elsewhere a point on
    the knot has the same value either side, and the estimate is enough)."""
    q = jnp.clip((t - grid.z0) * (1.0 / grid.step), -1.0, grid.size + 1.0)
    k = jnp.clip(jnp.ceil(q) if strict else jnp.floor(q) + 1.0, 0.0, grid.size)
    if not exact:
        return k
    i = k.astype(jnp.int32)
    below = grid.point(jnp.maximum(i - 1, 0))
    at = grid.point(jnp.minimum(i, grid.size - 1))
    if strict:
        down, up = (k > 0) & (below >= t), (k < grid.size) & (at < t)
    else:
        down, up = (k > 0) & (below > t), (k < grid.size) & (at <= t)
    return k - down.astype(k.dtype) + up.astype(k.dtype)


def _interval(grid: Grid, p, q, value, slope):
    """``(integral mu, integral (z - ref) mu)`` of a line over ``[p, q]`` clipped to
    the universe."""
    lo, hi = grid.universe
    p, q = jnp.clip(p, lo, hi), jnp.clip(q, lo, hi)
    length = jnp.maximum(q - p, 0.0)
    mid = 0.5 * (p + q)
    v = value(mid)
    return length * v, length * ((mid - grid.ref) * v + slope * length**2 / 12.0)


def _safe_div(num, den):
    ok = den > 0
    return jnp.where(ok, num / jnp.where(ok, den, 1.0), 0.0)


class Tent(NamedTuple):
    """``max(0, min(cap, rise, fall))`` with ``rise(z) = gain_r (z - foot_r) / width_r``
    and ``fall(z) = gain_f (foot_f - z) / width_f``; a zero width is a vertical edge
    (the line is at least ``cap`` from its foot on, the foot included). A gain of the
    Python float ``1.0`` is a unit gain known statically (``min`` implication, where
    ``cap <= 1``): the knots then need no division per row."""

    foot_r: object
    width_r: object
    gain_r: object
    foot_f: object
    width_f: object
    gain_f: object
    cap: object


def _unit(gain) -> bool:
    return isinstance(gain, float) and gain == 1.0


def knots(tent: Tent):
    """``(a, b, c, d, height)``: rise on ``(a, b)``, top on ``[b, c]``, fall on
    ``(c, d)``, all ordered, and the slopes of the rise and the fall."""
    a, d = tent.foot_r, tent.foot_f
    if _unit(tent.gain_r) and _unit(tent.gain_f):
        # The lines cross at a height fixed by the parameters alone (the apex).
        width = tent.width_r + tent.width_f
        apex = jnp.where(
            width > 0, _safe_div(d - a, width), jnp.where(d >= a, jnp.inf, 0.0)
        )
        height = jnp.maximum(jnp.minimum(tent.cap, apex), 0.0)
        b = a + tent.width_r * jnp.minimum(height, 1.0)
        c = jnp.maximum(d - tent.width_f * jnp.minimum(height, 1.0), b)
        slope_r = _safe_div(1.0, tent.width_r)
        slope_f = _safe_div(1.0, tent.width_f)
        return a, b, c, d, height, slope_r, slope_f
    den = tent.gain_f * tent.width_r + tent.gain_r * tent.width_f
    num = (d - a) * tent.gain_r * tent.gain_f
    crossing = jnp.where(
        den > 0,
        jnp.minimum(tent.cap, _safe_div(num, den)),
        jnp.where(d >= a, tent.cap, 0.0),
    )
    height = jnp.maximum(jnp.minimum(crossing, tent.cap), 0.0)
    b = a + tent.width_r * jnp.minimum(_safe_div(height, tent.gain_r), 1.0)
    c = d - tent.width_f * jnp.minimum(_safe_div(height, tent.gain_f), 1.0)
    c = jnp.maximum(c, b)
    slope_r = _safe_div(tent.gain_r, tent.width_r)
    slope_f = _safe_div(tent.gain_f, tent.width_f)
    return a, b, c, d, height, slope_r, slope_f


def _lines(a, b, c, d, height, slope_r, slope_f):
    def rise(z):
        return slope_r * (jnp.clip(z, a, b) - a)

    def fall(z):
        return slope_f * (d - jnp.clip(z, c, d))

    def top(z):
        return height

    return rise, top, fall


@partial(jax.jit, static_argnums=0)
def grid_sums(grid: Grid, tent: Tent):
    """``(sum mu(z_k), sum (z_k - ref) mu(z_k))`` of the tent over the grid."""
    a, b, c, d, height, slope_r, slope_f = knots(tent)
    # The feet are parameters (exact counts, computed once per batch); the top's
    # ends move with the activations and are estimated, except at a vertical edge,
    # where they are the feet. Counts are floats (exact below 2^24 points).
    ka, kd = _count(grid, a, False), _count(grid, d, True)
    # A sloped flank's foot is 0 and never on the top, also where a tiny height
    # puts the top's end on the foot (b = a + width * height rounds to a).
    kb = jnp.where(
        tent.width_r > 0,
        jnp.maximum(_count(grid, b, True, False), ka),
        _count(grid, a, True),
    )
    kc = jnp.where(
        tent.width_f > 0,
        jnp.minimum(_count(grid, c, False, False), kd),
        _count(grid, d, False),
    )
    step, ref = grid.step, grid.ref
    n_r, n_t, n_f = (
        jnp.maximum(k1 - k0, 0.0) for k0, k1 in ((ka, kb), (kb, kc), (kc, kd))
    )
    m_r, m_t, m_f = (
        grid.z0 + step * (0.5 * (k0 + k1 - 1.0))
        for k0, k1 in ((ka, kb), (kb, kc), (kc, kd))
    )
    # Each piece's points have the mean m and the variance spread(n): the sum of a
    # line over them is n line(m), its first moment n ((m - ref) line(m) + slope
    # spread(n)). A piece's mean lies between its ends (no clipping needed).
    v_r, v_f = slope_r * (m_r - a), slope_f * (d - m_f)
    s0 = n_r * v_r + n_t * height + n_f * v_f
    s1 = (
        n_r * ((m_r - ref) * v_r + slope_r * _spread(step, n_r))
        + n_t * ((m_t - ref) * height)
        + n_f * ((m_f - ref) * v_f - slope_f * _spread(step, n_f))
    )
    return s0, s1


def _spread(step, n):
    """The variance of ``n`` consecutive grid points."""
    return step**2 * (n * n - 1.0) / 12.0


@partial(jax.jit, static_argnums=0)
def integral_sums(grid: Grid, tent: Tent):
    """``(integral mu, integral (z - ref) mu)`` of the tent over the universe."""
    a, b, c, d, height, slope_r, slope_f = knots(tent)
    rise, top, fall = _lines(a, b, c, d, height, slope_r, slope_f)
    s0, s1 = 0.0, 0.0
    for p, q, line, slope in (
        (a, b, rise, slope_r),
        (b, c, top, 0.0),
        (c, d, fall, -slope_f),
    ):
        p0, p1 = _interval(grid, p, q, line, slope)
        s0, s1 = s0 + p0, s1 + p1
    return s0, s1
