"""The GA stage of ``tune``: which rules to keep (Section 3.2, for a Mamdani or a
Takagi-Sugeno system with constant consequents; ``tuning.rulebase.unreducible``).

``RuleSearch`` holds the GA's settings; for a cost that knows its system (a
``tuning.DataCost``, or any cost with ``system`` and ``with_system``) it builds the
penalised fitness of ``tuning.rulebase``: the cost of the candidate rule base that a
chromosome selects, with the tuned membership functions, plus ``penalty`` per kept
rule. The search starts around the system's own rule base where that is a set of
candidate rules (every input tested once, with AND).
"""

from __future__ import annotations

import functools
from dataclasses import asdict, dataclass
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from . import ga as ga_
from . import rulebase


class RuleResult(NamedTuple):
    """The GA's outcome.

    Attributes:
        chromosome: the best chromosome, ``(L,)`` bool.
        fitness: its penalised cost.
        cost: the cost of the reduced rule base (without the penalty).
        system: the reduced ``fuzzyjax.FuzzySystem``.
        params: its parameters.
        seed_fitness: the penalised cost of the starting rule base (``None`` when
            the system's rules are not candidate rules).
        holes: the cells of the input term grid where the reduced rule base fires
            no rule for some output (``rulebase.holes``).
    """

    chromosome: Any
    fitness: float
    cost: float
    system: Any
    params: Any
    seed_fitness: float | None
    holes: tuple = ()


@dataclass(frozen=True)
class PenalisedRules:
    """The fitness of a chromosome: ``cost`` of its rule base + ``penalty`` per rule."""

    cost: Any  # the cost on the candidate system (a pytree)
    candidates: rulebase.RuleCandidates
    params: Any  # the tuned parameters of the variables
    penalty: Any

    def __call__(self, chromosome):
        p = self.candidates.candidate_params(chromosome, self.params)
        rules = self.candidates.num_active(chromosome)
        return self.cost(p) + self.penalty * rules

    def batch(self, population):
        return jax.vmap(self)(population)


jax.tree_util.register_pytree_node(
    PenalisedRules,
    lambda f: ((f.cost, f.params, f.penalty), f.candidates),
    lambda cands, leaves: PenalisedRules(leaves[0], cands, leaves[1], leaves[2]),
)


@functools.lru_cache(maxsize=8)
def _strategy(population, genes, bits, seed_flip, dtype):
    # one strategy per setting, so that repeated runs reuse the compiled chunks
    seed = None if bits is None else np.asarray(bits, bool)
    return ga_.ga(population, genes, seed=seed, seed_flip=seed_flip, dtype=dtype)


@dataclass(frozen=True)
class RuleSearch:
    """Settings of the GA stage of ``tune``.

    Attributes:
        population: chromosomes per generation.
        generations: number of generations.
        penalty: cost added per kept rule.
        seed_flip: flip probability of the first population around the seed.
    """

    population: int = 32
    generations: int = 20
    penalty: float = 1e-3
    seed_flip: float = 0.05

    def __post_init__(self):
        for name in ("population", "generations"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValueError(f"GA {name} must be an integer >= 0, got {value!r}")
        if self.population < 2:
            raise ValueError(f"GA population must be at least 2, got {self.population}")
        if not (np.isfinite(self.penalty) and self.penalty >= 0):
            raise ValueError(f"GA penalty must be finite and >= 0, got {self.penalty}")

    def config(self) -> dict:
        return {
            k: float(v) if isinstance(v, float) else v for k, v in asdict(self).items()
        }

    def check(self, cost):
        """Raise the ``ValueError`` that ``problem`` would raise for ``cost`` (called
        before the stages before it, so that they are not run for nothing)."""
        system = getattr(cost, "system", None)
        if system is None or not hasattr(cost, "with_system"):
            raise ValueError("the GA stage needs a cost with system and with_system")
        reason = rulebase.unreducible(system)
        if reason is not None:
            raise ValueError(f"rule-base reduction: {reason}")
        return system

    def problem(self, cost, params):
        """``(fitness, seed chromosome or None)`` for ``cost`` at ``params``.

        Raises:
            ValueError: a cost without a system, or a system whose rule base the
                GA cannot reduce exactly (``rulebase.unreducible``).
        """
        system = self.check(cost)
        cands = rulebase.candidates(system)
        try:
            seed = cands.chromosome_of(system)
        except ValueError:
            seed = None
        dtype = jnp.asarray(params.rule_weights).dtype
        fitness = PenalisedRules(
            cost.with_system(cands.system),
            cands,
            params,
            jnp.asarray(self.penalty, dtype),
        )
        return fitness, seed

    def strategy(self, fitness, seed, dtype):
        bits = None if seed is None else tuple(bool(b) for b in np.asarray(seed))
        genes = fitness.candidates.num_genes
        return _strategy(self.population, genes, bits, self.seed_flip, str(dtype))

    def result(self, fitness, chromosome, seed, params, base_cost) -> RuleResult:
        chromosome = np.asarray(chromosome, bool)
        score = jax.jit(lambda f, c: f(c))
        cands = fitness.candidates
        try:
            system, reduced = cands.reduced_system(chromosome, params)
        except ValueError:
            system, reduced = cands.base, params
        cost = float(jax.jit(lambda c, p: c(p))(base_cost.with_system(system), reduced))
        return RuleResult(
            chromosome,
            float(score(fitness, jnp.asarray(chromosome))),
            cost,
            system,
            reduced,
            None if seed is None else float(score(fitness, jnp.asarray(seed))),
            rulebase.holes(system, reduced),
        )
