"""Natural coordinates of a term: a location and non-negative gaps or spreads.

A term's parameters are read as its location (a triangle's peak, the middle of a
trapezoid's core, a Gaussian's mean, a sigmoid's centre, ...) and extras (gaps
between ordered parameters, spreads, slope magnitudes) whose bounds keep the term
valid: ``to_natural`` and ``from_natural`` are inverse, and ``extras`` gives each
extra's sign and bounds. ``root`` and ``power`` are the order-statistics map used to
keep the order of a variable's locations (see ``tuning.system_space``).
"""

from __future__ import annotations

import jax.numpy as jnp

from fuzzyjax.membership import SHAPES
from fuzzyjax.unordered import UNORDERED

EPS = 1e-6  # below this, (1 - u)^(1/m) is continued linearly (finite gradients)
_PAIRS = ("sigmoid_difference", "sigmoid_product")
# Vertices in any order: the peak (or the core's middle) and each other vertex's
# signed offset from it.
_UNORDERED = tuple(UNORDERED.values())


def root(t, m: int):
    """``t^(1/m)`` on [0, 1], continued linearly below ``EPS`` (finite slope)."""
    if m == 1:
        return t
    edge = EPS ** (1.0 / m)
    big = t > EPS
    safe = jnp.where(big, t, 1.0)
    return jnp.where(big, safe ** (1.0 / m), t * (edge / EPS))


def power(r, m: int):
    """The inverse of ``root``."""
    if m == 1:
        return r
    edge = EPS ** (1.0 / m)
    return jnp.where(r > edge, r**m, r * (EPS / edge))


def to_natural(t, q):
    """A term's searched parameters as (location?, extras...)."""
    s = t.signs
    if SHAPES.get(t.shape) is not None and SHAPES[t.shape].ordered:
        return _chain_to(q)
    if t.shape == "discrete":  # the points' x as a chain, then their y
        return [*_chain_to(q[0::2]), *q[1::2]]
    if t.shape in _UNORDERED:
        return _offsets(q)
    if t.shape == "binary":
        return [q[0], s[0] * (q[1] - q[0])]
    if t.shape in ("gaussian", "cosine", "spike"):
        return [q[0], s[0] * q[1]]
    if t.shape == "bell":
        return [q[2], s[0] * q[0], q[1]]
    if t.shape == "sigmoid":
        return [q[1], s[0] * q[0]]
    if t.shape == "gaussian2":
        return [0.5 * (q[0] + q[2]), 0.5 * (q[2] - q[0]), s[1] * q[1], s[2] * q[3]]
    if t.shape in _PAIRS:
        return [0.5 * (q[1] + q[3]), 0.5 * (q[3] - q[1]), s[1] * q[0], s[2] * q[2]]
    if t.shape == "ramp":
        return [0.5 * (q[0] + q[1]), s[0] * 0.5 * (q[1] - q[0])]
    if t.shape == "concave":
        return [q[1], s[0] * (q[1] - q[0])]
    return list(q)  # constant (its location) and linear (no location)


def from_natural(t, loc, x, k: int):
    """The inverse of ``to_natural``; ordered shapes are built outwards from the
    location, so the order holds in floating point too."""
    s = t.signs
    if SHAPES.get(t.shape) is not None and SHAPES[t.shape].ordered:
        return _chain_from(loc, x, k)
    if t.shape == "discrete":
        n = k // 2
        xs, ys = _chain_from(loc, x[: n - 1], n), x[n - 1 :]
        return [v for pair in zip(xs, ys, strict=True) for v in pair]
    if t.shape in _UNORDERED:
        if k == 3:
            return [loc + x[0], loc, loc + x[1]]
        return [loc + x[0], loc - x[1], loc + x[1], loc + x[2]]
    if t.shape == "binary":
        return [loc, loc + s[0] * x[0]]
    if t.shape in ("gaussian", "cosine", "spike"):
        return [loc, s[0] * x[0]]
    if t.shape == "bell":
        return [s[0] * x[0], x[1], loc]
    if t.shape == "sigmoid":
        return [s[0] * x[0], loc]
    if t.shape == "gaussian2":
        return [loc - x[0], s[1] * x[1], loc + x[0], s[2] * x[2]]
    if t.shape in _PAIRS:
        return [s[1] * x[1], loc - x[0], s[2] * x[2], loc + x[0]]
    if t.shape == "ramp":
        return [loc - s[0] * x[0], loc + s[0] * x[0]]
    if t.shape == "concave":
        return [loc - s[0] * x[0], loc]
    if t.shape == "constant":
        return [loc]
    return list(x)


def _offsets(q):
    """Unordered vertices as the peak (or the core's middle) and the others' signed
    offsets from it (the core's half width for the trapezoid's shoulders)."""
    if len(q) == 3:
        return [q[1], q[0] - q[1], q[2] - q[1]]
    loc = 0.5 * (q[1] + q[2])
    return [loc, q[0] - loc, 0.5 * (q[2] - q[1]), q[3] - loc]


def _chain_to(q):
    """Ordered values as their middle and the gaps between neighbours."""
    k = len(q)
    m = k // 2
    loc = q[m] if k % 2 else 0.5 * (q[m - 1] + q[m])
    return [loc, *(q[i + 1] - q[i] for i in range(k - 1))]


def _chain_from(loc, x, k: int):
    """The inverse of ``_chain_to``, built outwards from the middle."""
    m = k // 2
    q = [None] * k
    if k % 2:
        q[m] = loc
    else:
        q[m - 1] = loc - 0.5 * x[m - 1]
        q[m] = q[m - 1] + x[m - 1]
    for i in range(m + 1, k):
        q[i] = q[i - 1] + x[i - 1]
    for i in range(m - 2 if k % 2 == 0 else m - 1, -1, -1):
        q[i] = q[i + 1] - x[i]
    return q


def _sign(value: float) -> float:
    return -1.0 if value < 0 else 1.0


def extras(shape, q, span, io_spans):
    """Signs and ``(lower, upper)`` bounds of a term's extras, containing ``q``."""

    def width(x):  # a positive spread
        return (min(x, 1e-3 * span), max(x, span))

    def slope(x):  # a slope's magnitude
        return (0.0, max(2 * x, 20.0 / span))

    def half(x):  # half a distance between two centres, may be negative
        return (min(x, 0.0), max(x, 0.5 * span))

    def gaps(xs):
        return [(0.0, max(xs[i + 1] - xs[i], span)) for i in range(len(xs) - 1)]

    if SHAPES.get(shape) is not None and SHAPES[shape].ordered:
        return (), gaps(q)
    if shape == "discrete":  # the gaps between the points' x, then each y
        return (), gaps(q[0::2]) + [(min(y, 0.0), max(y, 1.0)) for y in q[1::2]]
    if shape in _UNORDERED:  # signed offsets from the location
        return (), [(min(x, -span), max(x, span)) for x in _offsets(q)[1:]]
    if shape == "binary":  # the side is kept; the distance does not matter
        return (_sign(q[1] - q[0]),), [width(abs(q[1] - q[0]))]
    if shape in ("gaussian", "cosine", "spike"):
        return (_sign(q[1]),), [width(abs(q[1]))]
    if shape == "bell":
        return (_sign(q[0]),), [width(abs(q[0])), (min(q[1], 0.5), max(2 * q[1], 10))]
    if shape == "sigmoid":
        return (_sign(q[0]),), [slope(abs(q[0]))]
    if shape == "gaussian2":
        h = 0.5 * (q[2] - q[0])
        return (1.0, _sign(q[1]), _sign(q[3])), [
            half(h),
            width(abs(q[1])),
            width(abs(q[3])),
        ]
    if shape in _PAIRS:
        h = 0.5 * (q[3] - q[1])
        return (1.0, _sign(q[0]), _sign(q[2])), [
            half(h),
            slope(abs(q[0])),
            slope(abs(q[2])),
        ]
    if shape == "ramp":
        return (_sign(q[1] - q[0]),), [(0.0, max(0.5 * abs(q[1] - q[0]), 0.5 * span))]
    if shape == "concave":
        return (_sign(q[1] - q[0]),), [width(abs(q[1] - q[0]))]
    if shape == "constant":
        return (), []
    # linear: k_1 .. k_n, c
    bounds = []
    for k, in_span in zip(q[:-1], io_spans, strict=True):
        b = max(2 * abs(k), 2 * span / in_span)
        bounds.append((-b, b))
    c = q[-1]
    bounds.append((min(c, -span) - span, max(c, span) + span))
    return (), bounds
