"""The GA's objective of the paper's FLC: a rule base chosen by a chromosome
(Section 3.2), the variables fixed, the cost eq. (3.1c) plus a penalty per rule;
``PaperRuleSearch``, the GA stage that ``tuning.tune`` runs with it (``--ga``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from functools import lru_cache, partial

import jax
import numpy as np

import fuzzyjax as fj
from dynamics import controllers as ctl

from .. import ga, rulebase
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

    batch = batch_cost  # the name ``tuning.tune``'s population stages call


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


GA_ELITISM = 2  # the GA's elite members; the population must be larger


@lru_cache(maxsize=8)
def _genetic(population, genes, seed, dtype):
    # one strategy per setting, so that repeated runs reuse the compiled chunks
    return ga.ga(
        population,
        genes,
        elitism=GA_ELITISM,
        seed=np.asarray(seed, bool),
        dtype=dtype,
    )


@dataclass(frozen=True)
class PaperRuleSearch:
    """The GA stage of the paper's run (Section 3.2) for ``tuning.tune(ga=...)``:
    its fitness is ``rule_objective`` at the tuned peaks, over the run's paths
    and cost, and its first population is built around the paper's 25 rules.

    Attributes:
        population: chromosomes per generation (more than ``GA_ELITISM``).
        generations: number of generations.
        penalty: cost per active rule (m).
        paths: the path names.
        duration: the length of every path (s).
        noise_seeds: noise seeds inside the cost (0: the plain cost).
        seed: the seed of the noise keys.
        dtype: the costs' dtype.
    """

    population: int
    generations: int
    penalty: float
    paths: tuple[str, ...]
    duration: float
    noise_seeds: int
    seed: int
    dtype: str

    def config(self) -> dict:
        return {**asdict(self), "paths": list(self.paths)}

    def problem(self, cost, params):
        """``(fitness, seed chromosome)`` at the tuned ``params`` (``cost`` is the
        run's; the fitness is built from the same settings)."""
        del cost
        fitness, cands = rule_objective(
            params,
            self.paths,
            duration=self.duration,
            noise_seeds=self.noise_seeds,
            seed=self.seed,
            penalty=self.penalty,
            dtype=self.dtype,
        )
        return fitness, cands.chromosome_of(fj.presets.paper_system())

    def strategy(self, fitness, seed, dtype):
        del dtype  # the run's own
        bits = tuple(bool(b) for b in np.asarray(seed))
        return _genetic(self.population, fitness.candidates.num_genes, bits, self.dtype)

    def result(self, fitness, chromosome, seed, params, cost):
        """``(fitness, candidates, seed chromosome, best chromosome)``."""
        del params, cost
        return fitness, fitness.candidates, seed, np.asarray(chromosome)
