"""Strong fuzzy partitions parametrised by their peaks (the paper's Section 3.1 sets).

A strong partition of ``n`` triangular sets has each peak's feet on the neighbouring
peaks, with open shoulders at both ends, so the degrees of every input sum to one. The
paper tunes exactly these peaks. ``ordered_peaks`` maps an unconstrained vector to
strictly increasing peaks, so that any optimiser step gives a valid partition.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np

from .variable import Term, Variable


def partition_term_parameters(peaks) -> list:
    """Per-term parameter vectors of the strong partition with these peaks.

    The first term is a left shoulder ``(-inf, -inf, p0, p1)``, the last a right
    shoulder ``(p_{n-2}, p_{n-1}, inf, inf)`` and the inner ones triangles
    ``(p_{i-1}, p_i, p_{i+1})``. Works on traced arrays, so gradients reach the peaks.

    Args:
        peaks: increasing peak positions, shape ``(n,)`` with ``n >= 2``.

    Returns:
        A list of ``n`` arrays: shape ``(4,)`` for the shoulders, ``(3,)`` otherwise.
    """
    peaks = jnp.asarray(peaks)
    n = peaks.shape[0]
    inf = jnp.asarray(jnp.inf, peaks.dtype)
    params = [jnp.stack([-inf, -inf, peaks[0], peaks[1]])]
    params += [peaks[i - 1 : i + 2] for i in range(1, n - 1)]
    params.append(jnp.stack([peaks[n - 2], peaks[n - 1], inf, inf]))
    return params


def strong_partition(
    name: str, universe: tuple[float, float], term_names, peaks
) -> Variable:
    """A variable whose terms form a strong partition with the given peaks.

    Args:
        name: the variable's name.
        universe: ``(lo, hi)``.
        term_names: one name per peak, in increasing peak order.
        peaks: strictly increasing peak positions (concrete numbers).

    Raises:
        ValueError: when the counts differ, fewer than two peaks, or peaks out of order.
    """
    peaks = [float(p) for p in np.asarray(peaks, dtype=float).ravel()]
    term_names = tuple(term_names)
    if len(term_names) != len(peaks):
        raise ValueError(
            f"variable {name!r}: {len(term_names)} term names for {len(peaks)} peaks"
        )
    if len(peaks) < 2:
        raise ValueError(f"variable {name!r}: a partition needs at least two peaks")
    for i, (p, q) in enumerate(zip(peaks, peaks[1:], strict=False)):
        if not q > p:
            raise ValueError(
                f"variable {name!r}: peaks must increase, but {term_names[i + 1]!r} "
                f"({q}) is not above {term_names[i]!r} ({p})"
            )
    inf = math.inf
    n = len(peaks)
    terms = [Term(term_names[0], "trapezoid", (-inf, -inf, peaks[0], peaks[1]))]
    terms += [
        Term(term_names[i], "triangle", tuple(peaks[i - 1 : i + 2]))
        for i in range(1, n - 1)
    ]
    terms.append(Term(term_names[-1], "trapezoid", (peaks[-2], peaks[-1], inf, inf)))
    return Variable(name, universe, terms)


def ordered_peaks(raw, first=None, min_gap: float = 0.0):
    """Ordered peaks from an unconstrained vector.

    ``peaks[0] = raw[0]`` (or ``first`` when given, for a fixed first peak) and each
    next peak adds the gap ``min_gap + softplus(raw[i])``. Smooth, so gradients flow.
    With ``min_gap = 0`` the peaks never decrease; a gap far below the peaks' size can
    round to zero in float32 (a degenerate but valid set), which ``min_gap > 0``
    rules out.

    Args:
        raw: unconstrained values, shape ``(n,)``, or ``(n - 1,)`` when ``first`` given.
        first: optional fixed position of the first peak.
        min_gap: smallest distance between neighbouring peaks.

    Returns:
        Peaks, shape ``(n,)``.
    """
    raw = jnp.asarray(raw)
    if first is None:
        start, gaps = raw[:1], raw[1:]
    else:
        start, gaps = jnp.asarray([first], raw.dtype), raw
    steps = min_gap + jax.nn.softplus(gaps)
    return jnp.concatenate([start, start + jnp.cumsum(steps)])


def unordered_from_peaks(peaks, first=None, min_gap: float = 0.0):
    """Inverse of ``ordered_peaks`` for peaks whose gaps exceed ``min_gap``."""
    peaks = jnp.asarray(peaks)
    gaps = jnp.diff(peaks) - min_gap
    raw_gaps = gaps + jnp.log(-jnp.expm1(-gaps))  # inverse softplus, stable
    if first is None:
        return jnp.concatenate([peaks[:1], raw_gaps])
    return raw_gaps
