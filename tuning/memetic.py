"""A memetic PSO: a few refinement steps on the swarm's best every ``every``
iterations, the refined point handed back to the swarm.

The swarm explores; local refinement (``tuning.smoothing.smoothed_refine`` or any
``x -> RefineResult`` map) polishes its best member while the swarm still moves,
so later iterations are drawn to the polished point. After each chunk of
``every`` iterations the global best is refined; if the refined point's exact cost
is lower, it replaces the personal best of the particle that held the global best
and becomes the global best (``inject``). The swarm's state keeps its meaning,
and keep-best holds: the swarm's best never gets worse.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from . import strategy as strategy_
from .pso import PSOState


class MemeticResult(NamedTuple):
    """The outcome of ``memetic_pso``.

    Attributes:
        state: the swarm's final state.
        best_cost: the swarm's best cost after each iteration, ``(iterations,)``.
        refine_gain: the cost each refinement removed from the swarm's best, one
            per refinement (m).
    """

    state: PSOState
    best_cost: jax.Array
    refine_gain: jax.Array


def inject(state: PSOState, x, cost) -> PSOState:
    """``state`` with ``x`` (exact cost ``cost``) as the global best, if lower.

    ``x`` replaces the personal best of the particle holding the global best.
    """
    i = jnp.argmin(state.best_cost)
    better = cost < state.global_best_cost
    best_position = state.best_position.at[i].set(
        jnp.where(better, x, state.best_position[i])
    )
    best_cost = state.best_cost.at[i].set(jnp.where(better, cost, state.best_cost[i]))
    return state._replace(
        best_position=best_position,
        best_cost=best_cost,
        global_best_position=jnp.where(better, x, state.global_best_position),
        global_best_cost=jnp.where(better, cost, state.global_best_cost),
    )


def memetic_pso(
    swarm,
    batch_cost,
    key,
    iterations: int,
    every: int,
    refine_fn,
) -> MemeticResult:
    """Run ``swarm`` for ``iterations``, refining its best every ``every`` of them.

    Args:
        swarm: a PSO ``Strategy`` (``tuning.pso.pso``).
        batch_cost: population -> costs (static).
        key: the run's key; the iterations are those of
            ``tuning.strategy.run(swarm, batch_cost, key, iterations)``, so with a
            refinement that never gains the run equals plain PSO.
        iterations: PSO iterations.
        every: iterations between refinements (the last chunk may be shorter; the
            swarm's best is refined after every chunk but the last, whose best is
            the caller's to refine).
        refine_fn: jitted ``(x, key) -> RefineResult`` (``x`` the flat best).

    Returns:
        A ``MemeticResult``.
    """
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ValueError(f"every must be a positive integer, got {every!r}")
    if isinstance(iterations, bool) or not isinstance(iterations, int):
        raise ValueError(f"iterations must be an integer, got {iterations!r}")
    state = strategy_.jit_init_state(swarm, key, None)
    run_key = strategy_.run_key(key)
    best, gains = [], []
    done = 0
    while done < iterations:
        n = min(every, iterations - done)
        state, history = strategy_.jit_run_chunk(
            swarm, batch_cost, run_key, state, n, None, None
        )
        best.append(history.best_cost)
        done += n
        if done < iterations:
            before = state.global_best_cost
            result = refine_fn(
                state.global_best_position, jax.random.fold_in(key, done)
            )
            state = _jit_inject(state, result.params, result.cost)
            gains.append(before - state.global_best_cost)
    gains = jnp.stack(gains) if gains else jnp.zeros((0,))
    return MemeticResult(state, jnp.concatenate(best), gains)


_jit_inject = jax.jit(inject)
