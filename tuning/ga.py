"""A genetic algorithm over binary chromosomes (Section 3.2's rule-base search).

Generic: a chromosome is a vector of ``L`` bits and the GA sees only a cost of a
population of them (lower is better); ``tuning.rulebase`` gives the bits their
meaning (which consequents each candidate rule keeps). ``ga(...)`` returns a
``tuning.strategy.Strategy``, so the whole search is one ``lax.scan`` (or jitted
chunks) of vmapped evaluations::

    strategy = ga(64, L, seed=initial_bits)
    state, history = tuning.strategy.run(strategy, cost, key, generations)

One generation (``ask``) builds the next population from the last one evaluated:

- elitism: the ``elitism`` best members are copied unchanged (so the best cost
  never increases);
- tournament selection: each parent is the best of ``tournament_size`` members
  drawn uniformly with replacement;
- uniform crossover of two parents with probability ``crossover_rate`` (otherwise
  the first parent is copied);
- bit-flip mutation of every gene with probability ``mutation_rate``
  (default ``1 / L``).

The first population is ``seed`` and mutants of it (each gene flipped with
probability ``seed_flip``) when a seed is given, and uniform random bits otherwise.
NaN or infinite costs become ``+inf``: they lose every tournament and never become
the best.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import jax
import jax.numpy as jnp

from .strategy import Strategy, finite_or_inf


class GAHyper(NamedTuple):
    """Traced hyper-parameters of the GA.

    Attributes:
        crossover_rate: probability that a child mixes two parents.
        mutation_rate: per-gene flip probability; ``None`` means ``1 / L``.
    """

    crossover_rate: Any = 0.9
    mutation_rate: Any = None


class GAState(NamedTuple):
    """State of a population of ``n`` chromosomes of ``L`` bits.

    Attributes:
        population: the last population handed out, ``(n, L)`` bool.
        cost: its costs, ``(n,)`` (``+inf`` before the first ``tell``).
        best: the best chromosome so far, ``(L,)`` bool.
        best_cost: its cost.
        iteration: generations evaluated so far (int32 scalar).
    """

    population: jax.Array
    cost: jax.Array
    best: jax.Array
    best_cost: jax.Array
    iteration: jax.Array


def ga(
    population_size: int,
    num_genes: int,
    *,
    tournament_size: int = 3,
    elitism: int = 2,
    seed=None,
    seed_flip: float = 0.05,
    dtype=jnp.float32,
) -> Strategy:
    """Build a GA over ``num_genes``-bit chromosomes.

    Args:
        population_size: ``n >= 2`` (static).
        num_genes: ``L >= 1`` (static).
        tournament_size: members per tournament, ``>= 1``.
        elitism: members copied unchanged to the next generation, ``0 <= e < n``.
        seed: optional ``(L,)`` chromosome the first population is built around
            (it is member 0).
        seed_flip: per-gene flip probability of the seed's mutants.
        dtype: the float dtype of costs.

    Returns:
        A ``Strategy`` whose populations are ``(n, L)`` bool arrays.

    Raises:
        ValueError: a bad size, tournament, elitism or seed.
    """
    for name, value, least in (
        ("population_size", population_size, 2),
        ("num_genes", num_genes, 1),
        ("tournament_size", tournament_size, 1),
        ("elitism", elitism, 0),
    ):
        if isinstance(value, bool) or not isinstance(value, int) or value < least:
            raise ValueError(f"{name} must be an integer >= {least}, got {value!r}")
    if elitism >= population_size:
        raise ValueError(
            f"elitism ({elitism}) must be smaller than the population "
            f"({population_size})"
        )
    if seed is not None:
        seed = jnp.asarray(seed).astype(bool).reshape(-1)
        if seed.shape != (num_genes,):
            raise ValueError(
                f"the seed chromosome has {seed.shape[0]} genes, expected {num_genes}"
            )
    if not 0.0 <= seed_flip <= 1.0:
        raise ValueError(f"seed_flip must be in [0, 1], got {seed_flip}")
    n, L = population_size, num_genes

    def init(key) -> GAState:
        if seed is None:
            population = jax.random.bernoulli(key, 0.5, (n, L))
        else:
            flips = jax.random.bernoulli(key, seed_flip, (n, L))
            flips = flips.at[0].set(False)
            population = seed[None, :] ^ flips
        return GAState(
            population=population,
            cost=jnp.full((n,), jnp.inf, dtype),
            best=population[0],
            best_cost=jnp.asarray(jnp.inf, dtype),
            iteration=jnp.zeros((), jnp.int32),
        )

    def _tournament(key, cost):
        entrants = jax.random.randint(key, (n, tournament_size), 0, n)
        winner = jnp.argmin(cost[entrants], axis=-1)
        return jnp.take_along_axis(entrants, winner[:, None], axis=-1)[:, 0]

    def _breed(key, state: GAState, hyper: GAHyper):
        k_a, k_b, k_cross, k_mix, k_mut = jax.random.split(key, 5)
        pop, cost = state.population, state.cost
        mother = pop[_tournament(k_a, cost)]
        father = pop[_tournament(k_b, cost)]
        crosses = jax.random.bernoulli(k_cross, hyper.crossover_rate, (n, 1))
        mix = jax.random.bernoulli(k_mix, 0.5, (n, L))
        child = jnp.where(crosses & mix, father, mother)
        rate = 1.0 / L if hyper.mutation_rate is None else hyper.mutation_rate
        child = child ^ jax.random.bernoulli(k_mut, rate, (n, L))
        if elitism:
            elite = jnp.argsort(cost, stable=True)[:elitism]
            child = child.at[:elitism].set(pop[elite])
        return child

    def ask(key, state: GAState, hyper: GAHyper | None = None):
        """The next population (the first one at generation 0)."""
        hyper = GAHyper() if hyper is None else hyper
        child = _breed(key, state, hyper)
        population = jnp.where(state.iteration == 0, state.population, child)
        return population, state._replace(population=population)

    def tell(state: GAState, population, cost, hyper: GAHyper | None = None):
        """Record the costs of ``population``."""
        cost = finite_or_inf(jnp.reshape(cost, (n,))).astype(dtype)
        i = jnp.argmin(cost)
        better = cost[i] < state.best_cost
        return GAState(
            population=population,
            cost=cost,
            best=jnp.where(better, population[i], state.best),
            best_cost=jnp.where(better, cost[i], state.best_cost),
            iteration=state.iteration + 1,
        )

    def best(state: GAState):
        return state.best, state.best_cost

    return Strategy(init, ask, tell, best, n, L, ("population", "cost"), GAHyper())
