"""Defuzzification (Section 3.2.1): a crisp value from an aggregated output set.

The primary method is the centre of gravity sampled on a grid over the output
universe (``grid``); bisector and mean / smallest / largest of maximum use the same
samples. The grid is computed in float64 from the static universe and rounded once
to the evaluation dtype (so that ``[0, 10]`` at 101 points holds 8, not 7.9999995).

Smallest and largest of maximum come in two meanings, each by its own name: MATLAB's
``som`` / ``lom`` take the maximum point of smallest / largest *absolute value* (ties:
the lower point), fuzzylite's ``leftmost_maximum`` / ``rightmost_maximum`` the
leftmost / rightmost maximum point. ``.fis`` files load with the first, ``.fll`` with
the second. Each returns ``default`` where the set is empty (no rule fired), never NaN,
and its gradients are finite there too.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

MAMDANI_DEFUZZIFIERS = (
    "centroid",
    "bisector",
    "mom",
    "som",
    "lom",
    "leftmost_maximum",
    "rightmost_maximum",
)
SUGENO_DEFUZZIFIERS = ("weighted_average", "weighted_sum")

# Below this total membership an aggregated set counts as empty.
EMPTY = 1e-12


def grid(universe: tuple[float, float], resolution: int, rule: str = "endpoints"):
    """Sample points over ``universe``.

    ``"endpoints"``: ``resolution`` points from lo to hi inclusive (MATLAB, simpful).
    ``"midpoints"``: the centres of ``resolution`` equal cells (fuzzylite's centroid).
    """
    lo, hi = (float(u) for u in universe)
    k = np.arange(resolution, dtype=np.float64)
    if rule == "midpoints":
        z = lo + (hi - lo) * (k + 0.5) / resolution
    else:
        z = lo + (hi - lo) * k / (resolution - 1)
        z[-1] = hi
    return jnp.asarray(z)  # float64 rounded once to JAX's default float


def _safe_ratio(num, den, default):
    empty = den <= EMPTY
    return jnp.where(empty, default, num / jnp.where(empty, 1.0, den))


def centroid(membership, z, default):
    """Sampled centre of gravity ``sum(mu z) / sum(mu)`` over the last axis."""
    moments = membership @ jnp.stack([z, jnp.ones_like(z)], axis=-1)  # one pass
    return _safe_ratio(moments[..., 0], moments[..., 1], default)


def bisector(membership, z, default):
    """First sample at which the cumulated area reaches half of the total."""
    area = jnp.cumsum(membership, axis=-1)
    total = area[..., -1:]
    index = jnp.argmax(area >= 0.5 * total, axis=-1)
    return jnp.where(total[..., 0] <= EMPTY, default, z[index])


def _maxima(membership):
    peak = jnp.max(membership, axis=-1, keepdims=True)
    at_peak = membership >= peak * (1.0 - 1e-6)
    return peak[..., 0] <= EMPTY, at_peak


def mean_of_maximum(membership, z, default):
    """Mean of the samples where the set reaches its maximum."""
    empty, at_peak = _maxima(membership)
    count = jnp.sum(at_peak, axis=-1)
    mean = jnp.sum(jnp.where(at_peak, z, 0.0), axis=-1) / jnp.maximum(count, 1)
    return jnp.where(empty, default, mean)


def smallest_of_maximum(membership, z, default):
    """MATLAB's ``som``: the maximum point of smallest absolute value."""
    empty, at_peak = _maxima(membership)
    key = jnp.where(at_peak, jnp.abs(z), jnp.inf)
    return jnp.where(empty, default, z[jnp.argmin(key, axis=-1)])


def largest_of_maximum(membership, z, default):
    """MATLAB's ``lom``: the maximum point of largest absolute value."""
    empty, at_peak = _maxima(membership)
    key = jnp.where(at_peak, jnp.abs(z), -1.0)
    return jnp.where(empty, default, z[jnp.argmax(key, axis=-1)])


def leftmost_maximum(membership, z, default):
    """fuzzylite's SmallestOfMaximum: the leftmost maximum point."""
    empty, at_peak = _maxima(membership)
    return jnp.where(empty, default, z[jnp.argmax(at_peak, axis=-1)])


def rightmost_maximum(membership, z, default):
    """fuzzylite's LargestOfMaximum: the rightmost maximum point."""
    empty, at_peak = _maxima(membership)
    last = z.shape[0] - 1 - jnp.argmax(at_peak[..., ::-1], axis=-1)
    return jnp.where(empty, default, z[last])


MAMDANI = {
    "centroid": centroid,
    "bisector": bisector,
    "mom": mean_of_maximum,
    "som": smallest_of_maximum,
    "lom": largest_of_maximum,
    "leftmost_maximum": leftmost_maximum,
    "rightmost_maximum": rightmost_maximum,
}


def weighted_average(strength, value, default):
    """Sugeno: ``sum(w z) / sum(w)`` over the last (rule) axis."""
    return _safe_ratio(jnp.sum(strength * value, -1), jnp.sum(strength, -1), default)


def weighted_sum(strength, value, default):
    """Sugeno: ``sum(w z)``; ``default`` when no rule fires."""
    total = jnp.sum(strength, axis=-1)
    return jnp.where(total <= EMPTY, default, jnp.sum(strength * value, axis=-1))


SUGENO = {"weighted_average": weighted_average, "weighted_sum": weighted_sum}
