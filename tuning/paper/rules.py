"""The GA's objective of the paper's FLC: a rule base chosen by a chromosome
(Section 3.2), the variables fixed, the cost eq. (3.1c) plus a penalty per rule.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import partial

import jax

import fuzzyjax as fj
from dynamics import controllers as ctl

from .. import rulebase
from .objectives import PATH_NAMES, TrackingObjective, tracking_objective


@partial(
    jax.tree_util.register_dataclass, data_fields=["base"], meta_fields=["candidates"]
)
@dataclass(frozen=True, eq=False)
class RuleDecoder:
    """``chromosome -> FuzzyParams`` of the candidate system (Section 3.2)."""

    candidates: rulebase.RuleCandidates
    base: ctl.FuzzyParams

    def __call__(self, chromosome):
        fuzzy = self.candidates.candidate_params(chromosome, self.base.fuzzy)
        return self.base._replace(fuzzy=fuzzy)


@partial(
    jax.tree_util.register_dataclass,
    data_fields=["objective"],
    meta_fields=["candidates", "penalty"],
)
@dataclass(frozen=True, eq=False)
class PenalisedRules:
    """GA fitness: tracking cost plus ``penalty`` per active rule (Section 3.2).

    Attributes:
        objective: the tracking objective over chromosomes.
        candidates: the candidate rules.
        penalty: cost added per active rule (m).
    """

    objective: TrackingObjective
    candidates: rulebase.RuleCandidates
    penalty: float

    def __call__(self, chromosome):
        return self.objective(chromosome) + self.penalty * self.candidates.num_active(
            chromosome
        )

    def batch_cost(self, population):
        """Fitness of a population of chromosomes, ``(n,)``."""
        return jax.vmap(self)(population)


def rule_objective(
    params: ctl.FuzzyParams,
    paths: Sequence[str] = PATH_NAMES,
    *,
    system: fj.FuzzySystem | None = None,
    penalty: float = 1e-3,
    dtype=None,
    **kwargs,
):
    """The GA's objective: a rule base chosen by a chromosome, variables fixed.

    Args:
        params: the fuzzy controller's parameters (e.g. the tuned peaks) for
            ``system``'s variables.
        paths: names from ``PATH_NAMES``.
        system: the fuzzy system whose variables are used; default the paper's.
        penalty: cost per active rule (m), ``>= 0``.
        dtype: the paths' dtype.
        **kwargs: as for ``tracking_objective``.

    Returns:
        ``(fitness, candidates)``: a ``PenalisedRules`` and the ``RuleCandidates``
        (``candidates.chromosome_of(system)`` is the chromosome of the given rules).
    """
    if not penalty >= 0:
        raise ValueError(f"the rule penalty must be 0 or more, got {penalty}")
    system = fj.presets.paper_system() if system is None else system
    cands = rulebase.candidates(system)
    controller = ctl.FuzzyController(cands.system)
    objective = tracking_objective(
        controller, RuleDecoder(cands, params), paths, dtype=dtype, **kwargs
    )
    return PenalisedRules(objective, cands, float(penalty)), cands
