"""Particle swarm optimisation with bounds (Section 3.1, eqs. 3.1d and 3.1e).

Generic: the swarm sees only a cost over a flat vector or a pytree; it knows nothing
of robots. ``pso(...)`` is a factory that closes over the static configuration
(swarm size, bounds, topology, boundary rule) and returns a ``Strategy`` of three
pure functions::

    strategy = pso(50, lower, upper)
    state = strategy.init(key)
    x, state = strategy.ask(key, state, hyper)   # positions to evaluate, (n, ...)
    state = strategy.tell(state, x, cost(x), hyper)

or the whole run under ``lax.scan`` with ``tuning.strategy.run(strategy, cost, key,
iterations)`` (``run_chunk`` continues a state for a few iterations, for progress
bars and checkpoints; chunks give bit-identical results to one scan).

The velocity and position updates are the paper's
``v <- w v + c1 r1 (p_best - x) + c2 r2 (g_best - x)`` and ``x <- x + v``, with
``r1, r2 ~ U(0, 1)`` drawn per particle and dimension. ``g_best`` is the best
position of the whole swarm (``topology="global"``) or of each particle's ring
neighbourhood of ``2 k + 1`` particles (``topology="ring"``, local best). The
inertia ``w``, coefficients ``c1``, ``c2`` and the velocity clamp are traced
hyper-parameters (``PSOHyper``), so they can be vmapped or scheduled without
recompiling.

Bounds: every coordinate stays in ``[lower, upper]``.

- Velocity clamping: each velocity component is clipped to
  ``+-max_velocity * (upper - lower)``.
- Boundary rule ``"reflect"`` (default): a coordinate that leaves the box is
  mirrored back in at the bound it crossed and its velocity component reversed;
  a final clip guards against a mirror that overshoots the opposite bound.
  ``"clip"``: the coordinate is set on the bound and its velocity component to 0.
- ``repair``: an optional function applied to every new position (after the
  boundary rule), e.g. to keep a partition's peaks ordered; it must map the box
  into itself.

NaN and infinite costs are replaced by ``+inf`` before any comparison, so they can
never become a personal or global best; a particle whose every cost was NaN keeps
its initial position as its best, with cost ``+inf``.

Keys are explicit and split by the caller (``run`` folds the iteration number into
its key, so a chunked run equals one scan).

The paper's setting (50 particles, nine numbers) and swarms of 10^3 to 10^5
particles are the same code: the swarm is a batch, its cost one vmapped call.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
from jax.flatten_util import ravel_pytree

from .strategy import Strategy, finite_or_inf

TOPOLOGIES = ("global", "ring")
BOUNDARY_RULES = ("reflect", "clip")


class PSOHyper(NamedTuple):
    """Traced hyper-parameters of the swarm.

    Defaults are Clerc and Kennedy's constriction values (the paper gives none).

    Attributes:
        inertia: ``w`` of eq. (3.1d).
        cognitive: ``c1``, the pull towards the particle's own best.
        social: ``c2``, the pull towards the global (or neighbourhood) best.
        max_velocity: velocity clamp as a fraction of ``upper - lower``.
    """

    inertia: Any = 0.7298
    cognitive: Any = 1.49618
    social: Any = 1.49618
    max_velocity: Any = 0.2


class PSOState(NamedTuple):
    """State of a swarm of ``n`` particles in ``d`` (flattened) dimensions.

    Attributes:
        position: current positions, ``(n, d)``; the ones ``ask`` hands out next
            at iteration 0, the last ones evaluated after.
        velocity: ``(n, d)``.
        best_position: each particle's best position so far, ``(n, d)``.
        best_cost: each particle's best cost so far, ``(n,)`` (``+inf`` at first).
        global_best_position: the swarm's best position, ``(d,)``.
        global_best_cost: its cost, a scalar.
        iteration: number of ``tell`` calls so far (int32 scalar).
    """

    position: jax.Array
    velocity: jax.Array
    best_position: jax.Array
    best_cost: jax.Array
    global_best_position: jax.Array
    global_best_cost: jax.Array
    iteration: jax.Array


def _flat_bounds(lower, upper):
    flat_lower, unravel = ravel_pytree(lower)
    flat_upper, _ = ravel_pytree(upper)
    if flat_lower.shape != flat_upper.shape:
        raise ValueError(
            f"lower and upper bounds differ in size: {flat_lower.shape[0]} and "
            f"{flat_upper.shape[0]}"
        )
    if flat_lower.size == 0:
        raise ValueError("the decision has no dimensions")
    lo = jnp.asarray(flat_lower)
    hi = jnp.asarray(flat_upper)
    if not bool(jnp.all(jnp.isfinite(lo)) & jnp.all(jnp.isfinite(hi))):
        raise ValueError("bounds must be finite")
    if not bool(jnp.all(hi > lo)):
        i = int(jnp.argmax(~(hi > lo)))
        raise ValueError(
            f"every upper bound must exceed its lower bound; coordinate {i} has "
            f"[{float(lo[i])}, {float(hi[i])}]"
        )
    return lo, hi, unravel


def _ring_best(best_position, best_cost, k: int):
    """Best position among each particle's ring neighbours ``i-k .. i+k``."""
    shifts = range(-k, k + 1)
    costs = jnp.stack([jnp.roll(best_cost, s) for s in shifts])  # (2k+1, n)
    which = jnp.argmin(costs, axis=0)  # (n,), ties: the first shift (-k)
    shift = jnp.asarray(tuple(shifts))[which]
    index = (jnp.arange(best_cost.shape[0]) - shift) % best_cost.shape[0]
    return best_position[index]


def pso(
    num_particles: int,
    lower,
    upper,
    *,
    topology: str = "global",
    neighbours: int = 1,
    boundary: str = "reflect",
    repair=None,
) -> Strategy:
    """Build a bounded particle swarm.

    Args:
        num_particles: swarm size ``n >= 1`` (static).
        lower: lower bounds, a flat vector or a pytree (the decision's structure).
        upper: upper bounds, the same structure as ``lower``.
        topology: ``"global"`` (global best) or ``"ring"`` (local best).
        neighbours: ``k`` of the ring topology: each particle sees ``2 k + 1``.
        boundary: ``"reflect"`` or ``"clip"`` (see the module docstring).
        repair: optional ``(d,) -> (d,)`` map applied to every new flat position
            (initial ones included), e.g. an order repair; must keep the bounds.

    Returns:
        A ``Strategy``. Populations handed out by ``ask`` have the decision's
        structure with a leading axis of ``n``.

    Raises:
        ValueError: a bad size, bound, topology or boundary rule.
    """
    if isinstance(num_particles, bool) or not isinstance(num_particles, int):
        raise ValueError(f"num_particles must be an integer, got {num_particles!r}")
    if num_particles < 1:
        raise ValueError(f"num_particles must be at least 1, got {num_particles}")
    if topology not in TOPOLOGIES:
        raise ValueError(
            f"unknown topology {topology!r}; choose one of {', '.join(TOPOLOGIES)}"
        )
    if boundary not in BOUNDARY_RULES:
        raise ValueError(
            f"unknown boundary rule {boundary!r}; choose one of "
            f"{', '.join(BOUNDARY_RULES)}"
        )
    if topology == "ring" and not (isinstance(neighbours, int) and neighbours >= 1):
        raise ValueError(f"neighbours must be a positive integer, got {neighbours!r}")
    lo, hi, unravel = _flat_bounds(lower, upper)
    d = lo.shape[0]
    n = num_particles
    fix = (lambda x: x) if repair is None else jax.vmap(repair)
    unravel_batch = jax.vmap(unravel)

    def init(key) -> PSOState:
        k_pos, k_vel = jax.random.split(key)
        span = hi - lo
        position = fix(lo + span * jax.random.uniform(k_pos, (n, d), lo.dtype))
        velocity = span * jax.random.uniform(k_vel, (n, d), lo.dtype, -0.1, 0.1)
        inf = jnp.full((n,), jnp.inf, lo.dtype)
        return PSOState(
            position=position,
            velocity=velocity,
            best_position=position,
            best_cost=inf,
            global_best_position=position[0],
            global_best_cost=jnp.asarray(jnp.inf, lo.dtype),
            iteration=jnp.zeros((), jnp.int32),
        )

    def _move(key, state: PSOState, hyper: PSOHyper):
        k1, k2 = jax.random.split(key)
        x = state.position
        r1 = jax.random.uniform(k1, (n, d), x.dtype)
        r2 = jax.random.uniform(k2, (n, d), x.dtype)
        if topology == "global":
            leader = state.global_best_position[None, :]
        else:
            leader = _ring_best(state.best_position, state.best_cost, neighbours)
        v = (
            hyper.inertia * state.velocity
            + hyper.cognitive * r1 * (state.best_position - x)
            + hyper.social * r2 * (leader - x)
        )
        v_max = hyper.max_velocity * (hi - lo)
        v = jnp.clip(v, -v_max, v_max)
        x = x + v
        if boundary == "reflect":
            above, below = x > hi, x < lo
            x = jnp.where(above, 2 * hi - x, jnp.where(below, 2 * lo - x, x))
            v = jnp.where(above | below, -v, v)
            x = jnp.clip(x, lo, hi)
        else:
            out = (x > hi) | (x < lo)
            x = jnp.clip(x, lo, hi)
            v = jnp.where(out, 0.0, v)
        return fix(x), v

    def ask(key, state: PSOState, hyper: PSOHyper | None = None):
        """The positions to evaluate next (the initial ones at iteration 0)."""
        hyper = PSOHyper() if hyper is None else hyper
        x, v = _move(key, state, hyper)
        first = state.iteration == 0
        x = jnp.where(first, state.position, x)
        v = jnp.where(first, state.velocity, v)
        return unravel_batch(x), state._replace(position=x, velocity=v)

    def tell(state: PSOState, population, cost, hyper: PSOHyper | None = None):
        """Record the costs of ``population`` (as handed out by ``ask``)."""
        x = jax.vmap(lambda p: ravel_pytree(p)[0])(population)
        cost = finite_or_inf(jnp.reshape(cost, (n,))).astype(state.best_cost.dtype)
        better = cost < state.best_cost
        best_position = jnp.where(better[:, None], x, state.best_position)
        best_cost = jnp.where(better, cost, state.best_cost)
        i = jnp.argmin(best_cost)
        improved = best_cost[i] < state.global_best_cost
        return state._replace(
            position=x,
            best_position=best_position,
            best_cost=best_cost,
            global_best_position=jnp.where(
                improved, best_position[i], state.global_best_position
            ),
            global_best_cost=jnp.where(improved, best_cost[i], state.global_best_cost),
            iteration=state.iteration + 1,
        )

    def best_member(state: PSOState):
        return unravel(state.global_best_position), state.global_best_cost

    return Strategy(
        init,
        ask,
        tell,
        best_member,
        n,
        d,
        ("position", "velocity", "best_position", "best_cost"),
        PSOHyper(),
    )


def best(state: PSOState):
    """The swarm's best flat position and its cost."""
    return state.global_best_position, state.global_best_cost
