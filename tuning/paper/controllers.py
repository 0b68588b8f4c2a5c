"""The paper's controllers ``python -m tuning`` can tune, each with its decision.

Every controller is tuned on the same cost as the paper's FLC (eq. 3.1c over the
chosen paths, plain or robust: ``tuning.paper.objectives.tracking_objective``), so the
same PSO, refinement and checkpoints apply; only the decision, its bounds, its
repair and its reference points differ.

- ``"fuzzy"``: the paper's FLC, the nine peaks of ``tuning.paper.objectives`` (Section
  3.1).
- ``"sliding_mode"``: the fuzzy sliding-mode controller
  (``dynamics.sliding_mode``). The decision is its seven gains in log space,
  ``x_i = log10(g_i / g_i^default)`` in ``[-1, 1]`` (every gain between a tenth of
  and ten times its default, always positive), in the order of
  ``dynamics.sliding_mode.GAIN_NAMES``; the switching system keeps its default
  sets. ``x = 0`` is the default controller.
- ``"fuzzy_type2"``: the paper's FLC with interval type-2 sets
  (``dynamics.fuzzy_type2``). The decision is the paper's nine peaks (same order,
  bounds and order repair as the FLC) and a tenth number, ``100 f``: one footprint
  ``f`` in ``[0, 0.5]`` shared by every variable, in percent so that a refinement
  step of a few tenths moves it as little as it moves a peak (in degrees or mm).

Reference points (``ControllerSpec.references``), evaluated beside the tuned
controller in the summary and placed as the swarm's first particles:
``"default"`` (the FLC's evenly spaced peaks; the SMC's default gains; the type-2
FLC's evenly spaced peaks with footprint 0.1) and, for the FLC and the type-2 FLC,
``"published"`` (the paper's PSO optimum; for type-2 with footprint 0.1).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np

from dynamics import controllers as dc
from dynamics import fuzzy_type2, sliding_mode

from . import objectives

# --- the fuzzy sliding-mode controller ------------------------------------------

SMC_NAMES = sliding_mode.GAIN_NAMES
SMC_DEFAULT_GAINS = np.array([sliding_mode.DEFAULT_GAINS[k] for k in SMC_NAMES])
SMC_DECADES = 1.0  # every gain in [10^-1, 10^1] times its default
SMC_LOWER = (-SMC_DECADES,) * len(SMC_NAMES)
SMC_UPPER = (SMC_DECADES,) * len(SMC_NAMES)
SMC_DEFAULT_VECTOR = (0.0,) * len(SMC_NAMES)


def smc_project(vector):
    """Clip the SMC decision into ``[SMC_LOWER, SMC_UPPER]``."""
    vector = jnp.asarray(vector)
    return jnp.clip(vector, -SMC_DECADES, SMC_DECADES)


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


def sliding_mode_objective(paths=objectives.PATH_NAMES, *, dtype=None, **kwargs):
    """The eq. (3.1c) objective of the fuzzy sliding-mode controller's gains.

    Args:
        paths: names from ``PATH_NAMES``.
        dtype: parameter and path dtype.
        **kwargs: as for ``tuning.paper.objectives.tracking_objective``.

    Returns:
        A ``TrackingObjective`` whose decision is ``log10(gains / defaults)``.
    """
    controller, base = sliding_mode.fuzzy_sliding_mode(dtype=dtype)
    return objectives.tracking_objective(
        controller, SMCDecoder(base), paths, dtype=dtype, **kwargs
    )


# --- the interval type-2 FLC ----------------------------------------------------

TYPE2_NAMES = (*objectives.VECTOR_NAMES, "footprint_percent")
TYPE2_MAX_FOOTPRINT = 0.5
TYPE2_DEFAULT_FOOTPRINT = 0.1
TYPE2_LOWER = (*objectives.PAPER_LOWER, 0.0)
TYPE2_UPPER = (*objectives.PAPER_UPPER, 100.0 * TYPE2_MAX_FOOTPRINT)
TYPE2_DEFAULT_VECTOR = (
    *objectives.DEFAULT_VECTOR,
    100.0 * TYPE2_DEFAULT_FOOTPRINT,
)
TYPE2_PUBLISHED_VECTOR = (
    *objectives.PUBLISHED_VECTOR,
    100.0 * TYPE2_DEFAULT_FOOTPRINT,
)


def type2_project(vector):
    """Clip and order the nine peaks (``project_vector``), clip the footprint."""
    vector = jnp.asarray(vector)
    peaks = objectives.project_vector(vector[:9])
    footprint = jnp.clip(vector[9:], 0.0, 100.0 * TYPE2_MAX_FOOTPRINT)
    return jnp.concatenate([peaks, footprint])


@jax.tree_util.register_dataclass
@dataclass(frozen=True, eq=False)
class Type2Decoder:
    """``vector (10,) -> Type2FuzzyParams``: peaks (order repaired) into the base
    system, ``vector[9] / 100`` as every variable's footprint."""

    base: fuzzy_type2.Type2FuzzyParams

    def __call__(self, vector):
        import fuzzyjax as fj

        vector = jnp.asarray(vector, self.base.distance_scale.dtype)
        peaks = objectives.order_vector(vector[:9])
        f = jnp.clip(vector[9], 0.0, 100.0 * TYPE2_MAX_FOOTPRINT) / 100.0
        fuzzy = self.base.fuzzy
        base = fj.presets.vector_to_params(peaks, fuzzy.base)
        footprint = {k: f for k in fuzzy.footprint}
        return self.base._replace(fuzzy=fuzzy._replace(base=base, footprint=footprint))


def type2_vector(params: fuzzy_type2.Type2FuzzyParams):
    """The decision of ``params`` (the inverse of ``Type2Decoder`` for ordered peaks
    and a footprint shared by every variable)."""
    import fuzzyjax as fj

    peaks = fj.presets.params_to_vector(params.fuzzy.base)
    footprint = jnp.asarray(list(params.fuzzy.footprint.values()))
    return jnp.concatenate([peaks, 100.0 * footprint[:1].astype(peaks.dtype)])


def type2_objective(
    paths=objectives.PATH_NAMES, *, type_reduction="km", dtype=None, **kwargs
):
    """The eq. (3.1c) objective of the type-2 FLC's peaks and shared footprint.

    Args:
        paths: names from ``PATH_NAMES``.
        type_reduction: ``"km"`` (Karnik-Mendel), ``"eiasc"`` or ``"exhaustive"``.
        dtype: parameter and path dtype.
        **kwargs: as for ``tuning.paper.objectives.tracking_objective``.

    Returns:
        A ``TrackingObjective`` whose decision is the nine peaks and ``100 f``.
    """
    controller, base = fuzzy_type2.paper_fuzzy_type2(
        TYPE2_DEFAULT_FOOTPRINT, type_reduction=type_reduction, dtype=dtype
    )
    return objectives.tracking_objective(
        controller, Type2Decoder(base), paths, dtype=dtype, **kwargs
    )


# --- the table ------------------------------------------------------------------


@dataclass(frozen=True)
class ControllerSpec:
    """What the tuning script needs to know of a controller.

    Attributes:
        name: one of ``CONTROLLERS``.
        title: a human name.
        build: ``(paths, **tracking_objective kwargs) -> TrackingObjective``.
        lower: lower bounds of the decision.
        upper: upper bounds of the decision.
        project: ``(d,) -> (d,)``, into the box (and ordered, for peaks).
        names: the decision's coordinate names.
        references: ``{label: decision}`` shown beside the tuned controller.
        learning_rate: the refinement's default Adam step, in decision units.
        units: the decision's units, in words.
    """

    name: str
    title: str
    build: Callable
    lower: tuple
    upper: tuple
    project: Callable
    names: tuple
    references: dict
    learning_rate: float
    units: str

    def bounds(self, dtype=None):
        """``(lower, upper)`` as arrays."""
        return jnp.asarray(self.lower, dtype), jnp.asarray(self.upper, dtype)


SPECS = {
    "fuzzy": ControllerSpec(
        "fuzzy",
        "the paper's fuzzy controller",
        objectives.paper_objective,
        objectives.PAPER_LOWER,
        objectives.PAPER_UPPER,
        objectives.project_vector,
        objectives.VECTOR_NAMES,
        {
            "default": objectives.DEFAULT_VECTOR,
            "published": objectives.PUBLISHED_VECTOR,
        },
        0.2,
        "peaks in deg (e_theta) and mm (e_d)",
    ),
    "sliding_mode": ControllerSpec(
        "sliding_mode",
        "the fuzzy sliding-mode controller",
        sliding_mode_objective,
        SMC_LOWER,
        SMC_UPPER,
        smc_project,
        SMC_NAMES,
        {"default": SMC_DEFAULT_VECTOR},
        0.01,
        "log10 of each gain over its default",
    ),
    "fuzzy_type2": ControllerSpec(
        "fuzzy_type2",
        "the interval type-2 fuzzy controller",
        type2_objective,
        TYPE2_LOWER,
        TYPE2_UPPER,
        type2_project,
        TYPE2_NAMES,
        {"default": TYPE2_DEFAULT_VECTOR, "published": TYPE2_PUBLISHED_VECTOR},
        0.2,
        "peaks in deg (e_theta) and mm (e_d); the shared footprint in percent",
    ),
}
# The tunable controllers, in the order of the dynamics registry.
CONTROLLERS = tuple(name for name in dc.CONTROLLER_NAMES if name in SPECS)


def spec(name: str) -> ControllerSpec:
    """The ``ControllerSpec`` of ``name``; ``ValueError`` for an unknown one."""
    if name not in SPECS:
        raise ValueError(
            f"unknown controller {name!r}; choose one of {', '.join(CONTROLLERS)}"
        )
    return SPECS[name]
