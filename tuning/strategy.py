"""The ask/tell interface shared by the population optimisers, and their run loop.

A ``Strategy`` (PSO of Section 3.1, the GA of Section 3.2) is a set of pure
functions with a NamedTuple state::

    state = strategy.init(key)
    population, state = strategy.ask(key, state, hyper)
    state = strategy.tell(state, population, cost, hyper)

``run`` does the whole optimisation under one ``lax.scan``; ``run_chunk`` continues
a state for a few iterations, which is what progress bars and checkpoints need.
Iteration ``t`` always uses the key ``fold_in(run_key(key), t)``, so a run in chunks
gives bit-identical results to one scan.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import jax
import jax.numpy as jnp


class Strategy(NamedTuple):
    """A population strategy: its functions and static configuration.

    Attributes:
        init: ``(key) -> state``.
        ask: ``(key, state, hyper) -> (population, state)``.
        tell: ``(state, population, cost, hyper) -> state``.
        best: ``state -> (best member as the decision pytree, its cost)``.
        num_members: population size ``n``.
        num_dims: flattened size of one member.
        per_member: names of the state fields with a leading population axis.
        default_hyper: the default (traced) hyper-parameters.
    """

    init: Any
    ask: Any
    tell: Any
    best: Any
    num_members: int
    num_dims: int
    per_member: tuple[str, ...]
    default_hyper: Any


class History(NamedTuple):
    """Per-iteration record of a run.

    Attributes:
        best_cost: the best cost so far after each iteration, ``(T,)``.
        mean_cost: the mean of the finite costs evaluated at each iteration, ``(T,)``.
    """

    best_cost: jax.Array
    mean_cost: jax.Array


def finite_or_inf(cost):
    """``cost`` with every NaN or infinite value replaced by ``+inf``."""
    cost = jnp.asarray(cost)
    return jnp.where(jnp.isfinite(cost), cost, jnp.inf)


def mean_finite(cost):
    """The mean of the finite entries of ``cost`` (``+inf`` if there is none)."""
    finite = jnp.isfinite(cost)
    total = jnp.sum(jnp.where(finite, cost, 0.0))
    count = jnp.sum(finite)
    return jnp.where(count > 0, total / jnp.maximum(count, 1), jnp.inf)


def state_sharding(strategy: Strategy, state, sharding):
    """A state-shaped tree of shardings: the per-member fields split along the
    population axis with ``sharding``, everything else replicated."""
    from .sharding import replicated_like

    replicated = replicated_like(sharding)
    return type(state)(
        *(
            sharding if name in strategy.per_member else replicated
            for name in state._fields
        )
    )


def run_key(key):
    """The key ``run`` hands to ``run_chunk`` for the iterations."""
    return jax.random.split(key)[1]


def init_state(strategy: Strategy, key, sharding=None):
    """The initial state of ``run(strategy, cost_fn, key, ...)``."""
    state = strategy.init(jax.random.split(key)[0])
    if sharding is not None:
        state = jax.lax.with_sharding_constraint(
            state, state_sharding(strategy, state, sharding)
        )
    return state


def run_chunk(
    strategy: Strategy,
    cost_fn,
    key,
    state,
    num_iterations: int,
    hyper=None,
    sharding=None,
):
    """Continue ``state`` for ``num_iterations`` ask/evaluate/tell steps (``lax.scan``).

    Args:
        strategy: a ``Strategy`` (static under jit).
        cost_fn: population -> costs ``(n,)`` (static; vmap a scalar cost).
        key: the run's iteration key (``run_key(key)`` of the key given to ``run``);
            iteration ``t`` uses ``fold_in(key, t)``.
        state: the state to continue; its ``iteration`` field counts iterations.
        num_iterations: number of iterations (static).
        hyper: traced hyper-parameters; default ``strategy.default_hyper``.
        sharding: optional population sharding (``tuning.sharding``, static); the
            results do not depend on it.

    Returns:
        ``(state, History)``.
    """
    hyper = strategy.default_hyper if hyper is None else hyper

    def body(state, _):
        step_key = jax.random.fold_in(key, state.iteration)
        population, state = strategy.ask(step_key, state, hyper)
        if sharding is not None:
            population = jax.lax.with_sharding_constraint(population, sharding)
        cost = finite_or_inf(cost_fn(population))
        state = strategy.tell(state, population, cost, hyper)
        if sharding is not None:
            state = jax.lax.with_sharding_constraint(
                state, state_sharding(strategy, state, sharding)
            )
        return state, History(strategy.best(state)[1], mean_finite(cost))

    return jax.lax.scan(body, state, None, length=num_iterations)


def run(
    strategy: Strategy, cost_fn, key, num_iterations: int, hyper=None, sharding=None
):
    """A whole run from ``init``: ``num_iterations`` evaluations of the population.

    Jit it with ``strategy``, ``cost_fn``, ``num_iterations`` and ``sharding``
    static, e.g. ``jax.jit(run, static_argnums=(0, 1, 3))``.

    Returns:
        ``(state, History)``; ``strategy.best(state)`` is the best member and cost.
    """
    state = init_state(strategy, key, sharding)
    return run_chunk(
        strategy, cost_fn, run_key(key), state, num_iterations, hyper, sharding
    )


jit_run = jax.jit(run, static_argnums=(0, 1, 3, 5))
jit_run_chunk = jax.jit(run_chunk, static_argnums=(0, 1, 4, 6))
jit_init_state = jax.jit(init_state, static_argnums=(0, 2))
