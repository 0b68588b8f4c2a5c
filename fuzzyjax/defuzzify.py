"""Defuzzification (Section 3.2.1): a crisp value from an aggregated output set.

The primary method is the centre of gravity sampled on a grid over the output
universe (``grid``); bisector and mean / smallest / largest of maximum use the same
samples. The grid is computed in float64 from the static universe and rounded once
to the evaluation dtype (so that ``[0, 10]`` at 101 points holds 8, not 7.9999995).

Smallest and largest of maximum come in two meanings, each by its own name: MATLAB's
``som`` / ``lom`` take the maximum point of smallest / largest *absolute value* (ties:
the lower point), fuzzylite's ``leftmost_maximum`` / ``rightmost_maximum`` the
leftmost / rightmost maximum point. ``.fis`` files load with the first, ``.fll`` with
the second. The mean of maximum too: MATLAB's ``mom`` averages every maximum point,
fuzzylite's MeanOfMaximum (``middle_of_first_maximum``) takes the middle of the first
run of them. Each returns ``default`` where the set is empty (no rule fired), never NaN,
and its gradients are finite there too.

A set (or a Sugeno rule base) is empty only where its total is below the dtype's
smallest normal number (``is_empty``): a weight of ``exp(-32)`` still decides the
output, as in MATLAB. Ratios are computed on weights rescaled to a peak of 1 and on
values relative to their range (offset and scale), so no sum overflows or underflows,
and grid results are clamped to the samples' range (inside the universe).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from .membership import bounded_ratio

MAMDANI_DEFUZZIFIERS = (
    "centroid",
    "bisector",
    "mom",
    "som",
    "lom",
    "leftmost_maximum",
    "rightmost_maximum",
    "middle_of_first_maximum",
)
SUGENO_DEFUZZIFIERS = ("weighted_average", "weighted_sum")

# The type-2 reduction's cut-off for an empty set (type-1 sets use ``is_empty``).
EMPTY = 1e-12


def is_empty(total):
    """Whether a total membership (or total firing strength) counts as no firing:
    exactly zero, or below the dtype's smallest normal number."""
    return ~(total >= jnp.finfo(total.dtype).tiny)


def _peak(weights):
    m = jnp.max(weights, axis=-1, keepdims=True, initial=0.0)  # (no rules: 0)
    return jnp.where(m >= jnp.finfo(weights.dtype).tiny, m, 1.0)


@jax.custom_vjp
def relative(weights):
    """``weights`` (non-negative) divided by their maximum along the last axis.

    For the scale-invariant ratios below: the maximum is held constant in the
    gradient (exact, as the ratio does not depend on it), and a cotangent that the
    division by a tiny maximum would overflow is clamped to the largest finite value.
    """
    return bounded_ratio(weights, _peak(weights))


def _relative_fwd(weights):
    peak = _peak(weights)
    return bounded_ratio(weights, peak), peak


def _relative_bwd(peak, cotangent):
    big = jnp.finfo(cotangent.dtype).max
    return (jnp.clip(cotangent / peak, -big, big),)


relative.defvjp(_relative_fwd, _relative_bwd)


def grid(universe: tuple[float, float], resolution: int, rule: str = "endpoints"):
    """Sample points over ``universe``.

    ``"endpoints"``: ``resolution`` points from lo to hi inclusive (MATLAB, simpful).
    ``"midpoints"``: the centres of ``resolution`` equal cells (fuzzylite's centroid).
    """
    return jnp.asarray(grid_points(universe, resolution, rule))  # rounded once


def grid_points(universe, resolution: int, rule: str = "endpoints") -> np.ndarray:
    """``grid``'s points in float64 (numpy), before rounding to the evaluation dtype."""
    lo, hi = (float(u) for u in universe)
    k = np.arange(resolution, dtype=np.float64)
    if rule == "midpoints":
        z = lo + (hi - lo) * (k + 0.5) / resolution
    else:
        z = lo + (hi - lo) * k / (resolution - 1)
        z[-1] = hi
    return z


def _span(z):
    """``(mid, half)`` of the samples' range, computed without overflow."""
    lo, hi = z[0], z[-1]
    return 0.5 * lo + 0.5 * hi, 0.5 * hi - 0.5 * lo


def centroid(membership, z, default):
    """Sampled centre of gravity ``sum(mu z) / sum(mu)`` over the last axis.

    Computed relative to the grid's range (``z`` ascending): positions ``u`` in
    [-1, 1] and weights rescaled to a peak of 1, then ``mid + half * u`` clamped to
    ``[z[0], z[-1]]``.
    """
    mid, half = _span(z)
    u = bounded_ratio(z - mid, half)
    w = relative(membership)
    moments = w @ jnp.stack([u, jnp.ones_like(u)], axis=-1)  # one pass
    empty = is_empty(jnp.sum(membership, axis=-1))
    ratio = moments[..., 0] / jnp.where(empty, 1.0, moments[..., 1])
    value = jnp.clip(mid + half * jnp.clip(ratio, -1.0, 1.0), z[0], z[-1])
    return jnp.where(empty, default, value)


def bisector(membership, z, default):
    """First sample at which the cumulated area reaches half of the total."""
    area = jnp.cumsum(relative(membership), axis=-1)
    total = area[..., -1:]
    index = jnp.argmax(area >= 0.5 * total, axis=-1)
    empty = is_empty(jnp.sum(membership, axis=-1))
    return jnp.where(empty, default, z[index])


# Samples at the maximum: MATLAB's defuzz takes those equal to it (mf == max(mf));
# fuzzylite's maximum defuzzifiers compare within its macheps, an absolute 1e-6
# (Op::isEq), here against the set's maximum.
FUZZYLITE_MACHEPS = 1e-6
MATLAB_MAXIMA = ("mom", "som", "lom")  # the others: fuzzylite's, within its macheps


def _maxima(membership, slack=0.0):
    peak = jnp.max(membership, axis=-1, keepdims=True)
    at_peak = membership >= peak - slack
    return is_empty(jnp.sum(membership, axis=-1)), at_peak


def mean_of_maximum(membership, z, default):
    """Mean of the samples where the set reaches its maximum."""
    empty, at_peak = _maxima(membership)
    mid, half = _span(z)
    count = jnp.sum(at_peak, axis=-1)
    u = jnp.sum(jnp.where(at_peak, bounded_ratio(z - mid, half), 0.0), axis=-1)
    mean = mid + half * jnp.clip(u / jnp.maximum(count, 1), -1.0, 1.0)
    return jnp.where(empty, default, jnp.clip(mean, z[0], z[-1]))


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
    empty, at_peak = _maxima(membership, FUZZYLITE_MACHEPS)
    return jnp.where(empty, default, z[jnp.argmax(at_peak, axis=-1)])


def rightmost_maximum(membership, z, default):
    """fuzzylite's LargestOfMaximum: the rightmost maximum point."""
    empty, at_peak = _maxima(membership, FUZZYLITE_MACHEPS)
    last = z.shape[0] - 1 - jnp.argmax(at_peak[..., ::-1], axis=-1)
    return jnp.where(empty, default, z[last])


def middle_of_first_maximum(membership, z, default):
    """fuzzylite's MeanOfMaximum: the middle of the first run of maximum points
    (MATLAB's ``mom`` is the mean of all of them: the two differ where separate
    plateaus tie)."""
    empty, at_peak = _maxima(membership, FUZZYLITE_MACHEPS)
    first = jnp.argmax(at_peak, axis=-1)
    k = jnp.arange(z.shape[0])
    gap = ~at_peak & (k > first[..., None])  # below the peak after the first run
    end = jnp.where(gap.any(axis=-1), jnp.argmax(gap, axis=-1) - 1, z.shape[0] - 1)
    value = jnp.clip(0.5 * z[first] + 0.5 * z[end], z[0], z[-1])  # (no overflow)
    return jnp.where(empty, default, value)


MAMDANI = {
    "centroid": centroid,
    "bisector": bisector,
    "mom": mean_of_maximum,
    "som": smallest_of_maximum,
    "lom": largest_of_maximum,
    "leftmost_maximum": leftmost_maximum,
    "rightmost_maximum": rightmost_maximum,
    "middle_of_first_maximum": middle_of_first_maximum,
}


def _largest(value):
    m = jnp.max(jnp.abs(value), axis=-1, keepdims=True, initial=0.0)
    return jax.lax.stop_gradient(jnp.where(m >= jnp.finfo(value.dtype).tiny, m, 1.0))


def weighted_average(strength, value, default):
    """Sugeno: ``sum(w z) / sum(w)`` over the last (rule) axis.

    Scale-invariant in ``w``: computed on rescaled weights and on values divided by
    their largest magnitude (held constant in the gradient, which is exact), so the
    result lies between the smallest and largest value and never overflows.
    """
    w = relative(strength)
    scale = _largest(value)
    empty = is_empty(jnp.sum(strength, -1))
    total = jnp.sum(w * bounded_ratio(value, scale), -1)
    ratio = total / jnp.where(empty, 1.0, jnp.sum(w, -1))
    return jnp.where(empty, default, scale[..., 0] * jnp.clip(ratio, -1.0, 1.0))


def weighted_sum(strength, value, default):
    """Sugeno: ``sum(w z)``; ``default`` when no rule fires. Clamped to the finite
    range of the dtype."""
    big = jnp.finfo(value.dtype).max
    scale = _largest(value)
    total = scale[..., 0] * jnp.sum(strength * bounded_ratio(value, scale), axis=-1)
    empty = is_empty(jnp.sum(strength, axis=-1))
    return jnp.where(empty, default, jnp.clip(total, -big, big))


SUGENO = {"weighted_average": weighted_average, "weighted_sum": weighted_sum}
