"""A minimum gap between ordered peaks: the search space without near-coincident
sets.

The swarm's optima of the paper's controller put peaks almost on top of each
other (SD and MD 0.08 mm apart), where membership slopes are steep and the closed
loop is rough. ``spaced`` maps ordered peaks in ``[lower, upper]`` to peaks at
least ``gap`` apart, affinely, keeping the order and the box::

    q_i = lower + i gap + (p_i - lower) (upper - lower - (n - 1) gap) / (upper - lower)

(``i`` the rank, ``n`` the number of peaks; a fixed first peak, e.g. ZD at 0,
counts as rank 0). The map is differentiable and onto the spaced set, so a swarm
or a refinement searches the box as before and every decision it tries decodes to
well-separated sets. ``tuning.paper.gaps`` puts it in the paper's decode.
"""

from __future__ import annotations

import jax.numpy as jnp


def spaced(peaks, lower, upper, gap, first_fixed: bool = False):
    """Ordered ``peaks`` in ``[lower, upper]`` mapped to peaks ``>= gap`` apart.

    Args:
        peaks: ``(n,)``, non-decreasing, inside the box.
        lower, upper: the box (scalars).
        gap: the minimum distance, ``0 <= gap * (n - 1 + first_fixed) <
            upper - lower``.
        first_fixed: a fixed peak sits at ``lower`` before the first one (it keeps
            its distance too).

    Returns:
        ``(n,)``: the spaced peaks, still ordered and inside the box.
    """
    peaks = jnp.asarray(peaks)
    n = peaks.shape[0]
    rank = jnp.arange(n, dtype=peaks.dtype) + (1 if first_fixed else 0)
    slots = n - 1 + (1 if first_fixed else 0)
    span = upper - lower
    return lower + rank * gap + (peaks - lower) * (span - slots * gap) / span
