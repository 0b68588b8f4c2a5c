"""The paper's decisions as ``tuning.SearchSpace`` instances (Section 3.1).

- ``flc_space``: the FLC's nine peaks in the paper's order ``(a0, a1, a2, a3, a4,
  b1, b2, b3, b4)``: the e_theta peaks of ZA, PA, VPA, NA, VNA in ``[-180, 180]``
  deg and the e_d peaks of SD, MD, LD, VLD in ``[0, 100]`` mm (ZD stays at 0).
  The partitions are kept ordered by *repair*, not by a re-parametrisation: the
  optimisers search the paper's own numbers, and ``order_vector`` sorts each
  partition's peaks (``a4 <= a3 <= a0 <= a1 <= a2``, ``b1 <= ... <= b4``) after
  every PSO move and refinement step; decoding sorts too, so a permuted vector is
  the same controller (sorting is piecewise a permutation: gradients pass).
- ``smc_space``: the fuzzy sliding-mode controller's seven gains in log space,
  ``x_i = log10(g_i / g_i^default)`` in ``[-1, 1]`` (every gain between a tenth of
  and ten times its default), in the order of ``sliding_mode.GAIN_NAMES``.
- ``type2_space``: the nine peaks (as the FLC's) and ``100 f``, one footprint
  ``f`` in ``[0, 0.5]`` shared by every variable, in percent so that a refinement
  step moves it as little as it moves a peak.

Reference points: ``"default"`` (evenly spaced peaks; the SMC's default gains;
type-2 with footprint 0.1) and, for the FLC and type-2, ``"published"`` (the
paper's PSO optimum; type-2 with footprint 0.1). Each space's data is the base
controller parameters that its decoder fills in, so the spaces are pytrees.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np

import fuzzyjax as fj
from dynamics import controllers as ctl
from dynamics import fuzzy_type2, sliding_mode

from ..space import SearchSpace

# --- the FLC's nine peaks -------------------------------------------------------

PAPER_LOWER = (-180.0,) * 5 + (0.0,) * 4
PAPER_UPPER = (180.0,) * 5 + (100.0,) * 4
PUBLISHED_VECTOR = fj.presets.PUBLISHED_VECTOR
DEFAULT_VECTOR = fj.presets.DEFAULT_VECTOR
VECTOR_NAMES = fj.presets.VECTOR_NAMES

# Paper order (a0, a1, a2, a3, a4) -> increasing peaks (a4, a3, a0, a1, a2).
_HEADING_ORDER = np.array([4, 3, 0, 1, 2])
_HEADING_BACK = np.argsort(_HEADING_ORDER)


def order_vector(vector):
    """Repair the order of the paper's nine numbers: ``(9,)`` in paper order, the
    e_theta ones sorted so that ``a4 <= a3 <= a0 <= a1 <= a2`` and the e_d ones
    ``b1 <= b2 <= b3 <= b4``."""
    vector = jnp.asarray(vector)
    heading = jnp.sort(vector[_HEADING_ORDER])[_HEADING_BACK]
    distance = jnp.sort(vector[5:])
    return jnp.concatenate([heading, distance])


def project_vector(vector):
    """Clip the nine numbers into ``[PAPER_LOWER, PAPER_UPPER]``, then order them."""
    lo = jnp.asarray(PAPER_LOWER, jnp.asarray(vector).dtype)
    hi = jnp.asarray(PAPER_UPPER, jnp.asarray(vector).dtype)
    return order_vector(jnp.clip(vector, lo, hi))


def paper_bounds(dtype=None):
    """``(lower, upper)`` of the nine numbers as arrays."""
    return jnp.asarray(PAPER_LOWER, dtype), jnp.asarray(PAPER_UPPER, dtype)


@jax.tree_util.register_dataclass
@dataclass(frozen=True, eq=False)
class VectorDecoder:
    """``vector (9,) -> FuzzyParams``: order repair, then the paper's mapping."""

    base: ctl.FuzzyParams

    def __call__(self, vector):
        vector = jnp.asarray(vector, self.base.distance_scale.dtype)
        return ctl.params_from_vector(order_vector(vector), self.base)


def flc_vector(params: ctl.FuzzyParams):
    """The nine peaks of ``params`` (the inverse of ``VectorDecoder``)."""
    return fj.presets.params_to_vector(params.fuzzy)


# --- the fuzzy sliding-mode controller's gains ----------------------------------

SMC_NAMES = sliding_mode.GAIN_NAMES
SMC_DEFAULT_GAINS = np.array([sliding_mode.DEFAULT_GAINS[k] for k in SMC_NAMES])
SMC_DECADES = 1.0  # every gain in [10^-1, 10^1] times its default
SMC_LOWER = (-SMC_DECADES,) * len(SMC_NAMES)
SMC_UPPER = (SMC_DECADES,) * len(SMC_NAMES)
SMC_DEFAULT_VECTOR = (0.0,) * len(SMC_NAMES)


def smc_project(vector):
    """Clip the SMC decision into ``[SMC_LOWER, SMC_UPPER]``."""
    return jnp.clip(jnp.asarray(vector), -SMC_DECADES, SMC_DECADES)


@jax.tree_util.register_dataclass
@dataclass(frozen=True, eq=False)
class SMCDecoder:
    """``vector (7,) -> SlidingModeParams``: ``g_i = g_i^default 10^{x_i}``."""

    base: sliding_mode.SlidingModeParams

    def __call__(self, vector):
        dtype = self.base.k_along.dtype
        vector = smc_project(jnp.asarray(vector, dtype))
        gains = jnp.asarray(SMC_DEFAULT_GAINS, dtype) * 10.0**vector
        return self.base._replace(
            **{name: gains[i] for i, name in enumerate(SMC_NAMES)}
        )


def smc_vector(params: sliding_mode.SlidingModeParams):
    """The decision of ``params``' gains (the inverse of ``SMCDecoder``)."""
    gains = jnp.stack([jnp.asarray(getattr(params, k)) for k in SMC_NAMES])
    return jnp.log10(gains / jnp.asarray(SMC_DEFAULT_GAINS, gains.dtype))


# --- the interval type-2 FLC's peaks and footprint ------------------------------

TYPE2_NAMES = (*VECTOR_NAMES, "footprint_percent")
TYPE2_MAX_FOOTPRINT = 0.5
TYPE2_DEFAULT_FOOTPRINT = 0.1
# The type reduction of the tuned and evaluated type-2 FLC: every switch point at
# once, the same interval as Karnik-Mendel (the smallest and the largest centroid
# over the switch points) without a data-dependent loop, which under vmap runs
# until the slowest row has converged (2.2x the swarm's time, measured).
TYPE2_REDUCTION = "exhaustive"
TYPE2_LOWER = (*PAPER_LOWER, 0.0)
TYPE2_UPPER = (*PAPER_UPPER, 100.0 * TYPE2_MAX_FOOTPRINT)
TYPE2_DEFAULT_VECTOR = (*DEFAULT_VECTOR, 100.0 * TYPE2_DEFAULT_FOOTPRINT)
TYPE2_PUBLISHED_VECTOR = (*PUBLISHED_VECTOR, 100.0 * TYPE2_DEFAULT_FOOTPRINT)


def type2_project(vector):
    """Clip and order the nine peaks (``project_vector``), clip the footprint."""
    vector = jnp.asarray(vector)
    peaks = project_vector(vector[:9])
    footprint = jnp.clip(vector[9:], 0.0, 100.0 * TYPE2_MAX_FOOTPRINT)
    return jnp.concatenate([peaks, footprint])


@jax.tree_util.register_dataclass
@dataclass(frozen=True, eq=False)
class Type2Decoder:
    """``vector (10,) -> Type2FuzzyParams``: peaks (order repaired) into the base
    system, ``vector[9] / 100`` as every variable's footprint."""

    base: fuzzy_type2.Type2FuzzyParams

    def __call__(self, vector):
        vector = jnp.asarray(vector, self.base.distance_scale.dtype)
        peaks = order_vector(vector[:9])
        f = jnp.clip(vector[9], 0.0, 100.0 * TYPE2_MAX_FOOTPRINT) / 100.0
        fuzzy = self.base.fuzzy
        base = fj.presets.vector_to_params(peaks, fuzzy.base)
        footprint = {k: f for k in fuzzy.footprint}
        return self.base._replace(fuzzy=fuzzy._replace(base=base, footprint=footprint))


def type2_vector(params: fuzzy_type2.Type2FuzzyParams):
    """The decision of ``params`` (the inverse of ``Type2Decoder`` for ordered peaks
    and a footprint shared by every variable)."""
    peaks = fj.presets.params_to_vector(params.fuzzy.base)
    footprint = jnp.asarray(list(params.fuzzy.footprint.values()))
    return jnp.concatenate([peaks, 100.0 * footprint[:1].astype(peaks.dtype)])


# --- the spaces -----------------------------------------------------------------


@dataclass(frozen=True)
class DecoderLayout:
    """A ``SearchSpace`` layout whose data is the base controller parameters.

    Attributes:
        decoder: ``decoder(base)(vector) -> params`` (a decoder class above).
        encode_fn: ``params -> vector``.
        names: the coordinates' names.
        repair: ``vector -> vector`` into the box (clip, and order the peaks).
    """

    decoder: type
    encode_fn: Callable
    names: tuple[str, ...]
    repair: Callable

    def decode(self, base, vector):
        return self.decoder(base)(vector)

    def encode(self, base, params):
        del base
        return self.encode_fn(params)


_FLC = DecoderLayout(VectorDecoder, flc_vector, VECTOR_NAMES, project_vector)
_SMC = DecoderLayout(SMCDecoder, smc_vector, SMC_NAMES, smc_project)
_TYPE2 = DecoderLayout(Type2Decoder, type2_vector, TYPE2_NAMES, type2_project)


def _space(layout, lower, upper, base, points, dtype):
    points = {k: jnp.asarray(v, dtype) for k, v in points.items()}
    lower, upper = jnp.asarray(lower, dtype), jnp.asarray(upper, dtype)
    return SearchSpace(lower, upper, layout, base, points)


def flc_space(base: ctl.FuzzyParams, dtype=None) -> SearchSpace:
    """The FLC's nine peaks over ``base`` (``ctl.paper_fuzzy``'s parameters)."""
    points = {"default": DEFAULT_VECTOR, "published": PUBLISHED_VECTOR}
    return _space(_FLC, PAPER_LOWER, PAPER_UPPER, base, points, dtype)


def smc_space(base: sliding_mode.SlidingModeParams, dtype=None) -> SearchSpace:
    """The sliding-mode gains over ``base`` (``fuzzy_sliding_mode``'s parameters)."""
    points = {"default": SMC_DEFAULT_VECTOR}
    return _space(_SMC, SMC_LOWER, SMC_UPPER, base, points, dtype)


def type2_space(base: fuzzy_type2.Type2FuzzyParams, dtype=None) -> SearchSpace:
    """The type-2 FLC's peaks and footprint over ``base``
    (``paper_fuzzy_type2``'s parameters)."""
    points = {"default": TYPE2_DEFAULT_VECTOR, "published": TYPE2_PUBLISHED_VECTOR}
    return _space(_TYPE2, TYPE2_LOWER, TYPE2_UPPER, base, points, dtype)
