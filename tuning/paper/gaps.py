"""The paper's nine-peak decode with a minimum gap between ordered peaks
(``tuning.gaps``): ``vector -> order repair -> spacing -> FuzzyParams``, the gap a
fraction of each input's universe (e_theta: 360 deg, e_d: 100 mm, with ZD fixed at
0 keeping its distance too).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import jax
import jax.numpy as jnp

from dynamics import controllers as ctl

from .. import gaps
from . import objectives, spaces


def paper_spaced(vector, fraction: float):
    """The paper's nine numbers, order-repaired, then spaced by ``fraction`` of
    each universe (``(9,)`` in paper order)."""
    vector = spaces.order_vector(jnp.asarray(vector))
    order = spaces._HEADING_ORDER
    heading = gaps.spaced(vector[order], -180.0, 180.0, 360.0 * fraction)
    heading = heading[spaces._HEADING_BACK]
    distance = gaps.spaced(vector[5:], 0.0, 100.0, 100.0 * fraction, first_fixed=True)
    return jnp.concatenate([heading, distance])


@jax.tree_util.register_dataclass
@dataclass(frozen=True, eq=False)
class GapDecoder:
    """``vector (9,) -> FuzzyParams``: order repair, spacing, the paper's mapping.

    Attributes:
        base: the paper controller's parameters.
        fraction: the minimum gap, a fraction of each input's universe, in
            ``[0, 0.2)``.
    """

    base: ctl.FuzzyParams
    fraction: float = field(metadata={"static": True})

    def __post_init__(self):
        if not 0.0 <= self.fraction < 0.2:
            raise ValueError(
                f"the minimum gap fraction must be in [0, 0.2), got {self.fraction}"
            )

    def __call__(self, vector):
        vector = jnp.asarray(vector, self.base.distance_scale.dtype)
        return ctl.params_from_vector(paper_spaced(vector, self.fraction), self.base)


def gap_objective(fraction: float, dtype=None, **kwargs):
    """The paper's objective whose decision decodes with a minimum gap.

    Args:
        fraction: the gap, a fraction of each input's universe.
        dtype: parameter and path dtype.
        **kwargs: as for ``tuning.paper.objectives.tracking_objective``.
    """
    controller, base = ctl.paper_fuzzy(dtype=dtype)
    return objectives.tracking_objective(
        controller, GapDecoder(base, float(fraction)), dtype=dtype, **kwargs
    )
