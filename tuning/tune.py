"""``tune``: PSO, then gradient refinement, then the GA, with checkpoints (Section 3).

One loop for any search space and any cost::

    space = tuning.search_space(system, params)
    result = tuning.tune(space, tuning.data_cost(system, x, y), key=key)

- PSO (``tuning.pso``) over the box of ``space``, started around its ``"initial"``
  point (``seed_points``), in jitted chunks of ``chunk`` iterations;
- refinement (``tuning.refine``, optax) from the swarm's best, with keep-best; by
  default in coordinates scaled to the unit box (``normalize``), so one learning
  rate fits every space;
- optionally the GA of Section 3.2 over the rule base (``ga=tuning.RuleSearch()``),
  through the same chunk loop as PSO.

After every chunk the state is written to ``checkpoint`` atomically, and
``resume=True`` continues from it: the chunks use ``fold_in`` keys, so a resumed run
is bit-identical to an uninterrupted one. NaN costs never become a best, and the
result is never worse than the initial point. ``progress(stage, done, total, best)``
is called after each chunk.
"""

from __future__ import annotations

import functools
import hashlib
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from . import checkpoint as ckpt
from . import pso as pso_
from . import sharding as sharding_
from . import strategy as strategy_
from .ahead import Ahead
from .space import SearchSpace
from .space_cost import SpaceCost, as_cost
from .stages import Stages, jit_cost, jit_init, jit_refine

STRATEGIES = ("pso", "none")


class TuneResult(NamedTuple):
    """What ``tune`` found.

    Attributes:
        vector: the best decision vector, ``(d,)``.
        params: ``space.decode(vector)``.
        cost: its cost.
        initial_cost: the cost of the space's ``initial`` point (``None``
            without one).
        validation_cost: the validation cost of ``vector`` (``None`` without one).
        initial_validation_cost: that of the initial point (``None`` without one).
        history: rows ``(stage, iteration, best cost, mean or current cost)``.
        times: seconds spent in each stage by this call.
        pso_cost: the swarm's best cost.
        refine_gain: ``pso_cost - refined cost`` (>= 0).
        refine_best_step: the refinement step of the best point (0: the start).
        refinement: what the refinement did (``tuning.refine.report``'s fields:
            ``start_cost``, ``cost``, ``gain`` and ``gain_percent`` relative to
            the swarm's best, ``steps_taken``, ``best_step``, ``start_grad_norm``,
            ``seconds``).
        ga: the GA's ``RuleResult`` (``None`` without a GA stage).
    """

    vector: Any
    params: Any
    cost: float
    initial_cost: float
    validation_cost: float | None
    initial_validation_cost: float | None
    history: list
    times: dict
    pso_cost: float
    refine_gain: float
    refine_best_step: int
    refinement: dict
    ga: Any


def as_key(key):
    """A JAX PRNG key from a key or an integer seed."""
    if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
        return jax.random.key(int(key))
    dtype = getattr(key, "dtype", None)
    typed = dtype is not None and jnp.issubdtype(dtype, jax.dtypes.prng_key)
    raw = dtype == jnp.uint32 and jnp.shape(key) == (2,)  # a legacy PRNGKey
    if not (typed and jnp.ndim(key) == 0) and not raw:
        shown = (
            type(key).__name__ if dtype is None else f"{dtype}{list(jnp.shape(key))}"
        )
        raise TypeError(
            f"key must be one JAX PRNG key (jax.random.key) or an integer seed, "
            f"got {shown}"
        )
    return key


def _check_scalar(name: str, problem: SpaceCost, space: SearchSpace) -> None:
    """Refuse a cost that does not return one number per parameter set."""
    # (jit_cost's own trace, which its first call then reuses)
    z = jax.ShapeDtypeStruct(space.lower.shape, space.lower.dtype)
    out = jit_cost.eval_shape(problem, z)
    if not isinstance(out, jax.ShapeDtypeStruct):
        raise ValueError(
            f"{name} must return one real number, got a {type(out).__name__}"
        )
    real = jnp.issubdtype(out.dtype, jnp.floating) or jnp.issubdtype(
        out.dtype, jnp.integer
    )
    if out.shape != () or not real:
        got = f"shape {out.shape}" if out.shape != () else f"dtype {out.dtype}"
        raise ValueError(f"{name} must return one real number, got {got}")


def _fingerprint(space: SearchSpace) -> str:
    digest = hashlib.sha256()
    digest.update(np.asarray(space.lower).tobytes())
    digest.update(np.asarray(space.upper).tobytes())
    digest.update("\n".join(space.names).encode())
    for name in sorted(space.points):
        digest.update(np.asarray(space.points[name]).tobytes())
    return digest.hexdigest()


class _Array:
    """A concrete array compared by value (a static key of a strategy)."""

    def __init__(self, a):
        self.a = np.asarray(a)

    def __hash__(self):
        return hash((self.a.shape, str(self.a.dtype), self.a.tobytes()))

    def __eq__(self, other):
        return (
            isinstance(other, _Array)
            and self.a.dtype == other.a.dtype
            and np.array_equal(self.a, other.a)
        )


@functools.lru_cache(maxsize=16)
def _swarm(particles, topology, lower, upper, repair):
    # one strategy per setting, so that repeated runs reuse the compiled chunks
    return pso_.pso(
        particles,
        jnp.asarray(lower.a),
        jnp.asarray(upper.a),
        topology=topology,
        repair=repair,
    )


def seeded_swarm(swarm, state, vectors):
    """``state`` with its first particles put on ``vectors`` (each ``(d,)``)."""
    if not vectors:
        return state
    rows = jnp.stack([jnp.asarray(v, state.position.dtype) for v in vectors])
    k = min(rows.shape[0], swarm.num_members)
    position = state.position.at[:k].set(rows[:k])
    return state._replace(position=position, best_position=position)


def tune(
    space: SearchSpace,
    cost,
    *,
    key,
    strategy: str = "pso",
    particles: int = 64,
    iterations: int = 50,
    refine_steps: int = 100,
    optimizer="adam",
    learning_rate: float = 1e-2,
    clip_norm: float | None = None,
    refine_patience: int | None = 20,
    normalize: bool = True,
    topology: str = "global",
    seed_points=("initial",),
    initial: str | None = "initial",
    refine_cost=None,
    ga=None,
    ga_key=None,
    validation=None,
    settings: dict | None = None,
    checkpoint=None,
    resume: bool = False,
    progress=None,
    chunk: int = 10,
    sharding="auto",
    compile_ahead: bool = False,
) -> TuneResult:
    """Tune the parameters of ``space`` against ``cost``.

    Args:
        space: a ``SearchSpace``.
        cost: ``params -> scalar`` (a pytree such as ``tuning.data_cost``, or any
            function), differentiable for refinement.
        key: a JAX PRNG key or an integer seed.
        strategy: ``"pso"`` or ``"none"`` (refinement from the initial point).
        particles: swarm size.
        iterations: PSO iterations.
        refine_steps: optimiser steps after PSO (``0``: none).
        optimizer: ``"adam"``, ``"lbfgs"`` or an ``optax`` transformation.
        learning_rate: Adam's step (in unit-box coordinates when ``normalize``).
        clip_norm: gradient norm clip (``None``: none).
        refine_patience: stop the refinement after this many updates without a
            gain (``None``: take every step); the result says how many it took.
        normalize: refine in coordinates scaled to the unit box.
        topology: the swarm's ``"global"`` or ``"ring"`` topology.
        seed_points: names of the space's points placed in the first swarm.
        initial: the name of the space's point that the result is never worse
            than (the start of strategy ``"none"``); ``None``: no such point
            (the swarm's best stands; ``initial_cost`` is ``None``).
        refine_cost: the cost that the refinement differentiates, with the same
            values as ``cost`` (a truncated rollout, say); default ``cost``.
        ga: ``None`` or a GA stage (``tuning.RuleSearch``, or any object with
            its ``generations``, ``config``, ``problem``, ``strategy`` and
            ``result``).
        ga_key: the GA's PRNG key or seed (default ``fold_in(key, 1)``).
        validation: an optional second cost, reported, never optimised.
        settings: the caller's own settings (JSON values), kept in the
            checkpoint's configuration: a resume with other ones is refused.
        checkpoint: a ``.npz`` path written after every chunk, or ``None``.
        resume: continue from ``checkpoint`` when it exists.
        progress: ``progress(stage, done, total, best_cost)`` or ``None``.
        chunk: iterations per jitted call (does not change the results).
        sharding: ``"auto"`` (every device, of every process after
            ``jax.distributed.initialize``, when the swarm splits evenly), ``None``
            or a ``jax.sharding.NamedSharding``.
        compile_ahead: compile the refinement's program in a background thread
            while the swarm runs (``tuning.ahead``: on a second core; the
            command-line runs switch it on). The results are the same.

    Returns:
        A ``TuneResult``.

    Raises:
        ValueError: bad settings; ``tuning.checkpoint.CheckpointError`` for a
            checkpoint that does not belong to this run or is corrupt.
    """
    _check(strategy, particles, iterations, refine_steps, chunk)
    if initial is None and strategy == "none":
        raise ValueError('strategy "none" starts from the initial point: name one')
    if refine_patience is not None:
        _check_integer("refine_patience", refine_patience, 1)
    key = as_key(key)
    cost, validation = as_cost(cost), as_cost(validation)
    refine_cost = cost if refine_cost is None else as_cost(refine_cost)
    ga_key = jax.random.fold_in(key, 1) if ga_key is None else as_key(ga_key)
    dtype = space.lower.dtype
    problem = SpaceCost(space, cost, False)
    _check_scalar("cost", problem, space)
    if validation is not None:
        _check_scalar("validation", SpaceCost(space, validation, False), space)
    ckpt.check_path(checkpoint)
    if ga is not None and hasattr(ga, "check"):
        ga.check(cost)  # (before the swarm, not after it)
    initial_name, initial, initial_cost = initial, None, None
    if initial_name is not None:
        initial = jnp.asarray(space.point(initial_name), dtype)
        initial_cost = float(strategy_.finite_or_inf(jit_cost(problem, initial)))
    config = {
        "strategy": strategy,
        "particles": particles,
        "iterations": iterations,
        "refine_steps": refine_steps,
        "optimizer": str(optimizer),
        "learning_rate": float(learning_rate),
        "clip_norm": None if clip_norm is None else float(clip_norm),
        "refine_patience": refine_patience,
        "normalize": bool(normalize),
        "topology": topology,
        "seed_points": list(seed_points),
        "initial": initial_name,
        "key": np.asarray(jax.random.key_data(key)).tolist(),
        "ga_key": np.asarray(jax.random.key_data(ga_key)).tolist(),
        "space": _fingerprint(space),
        "ga": None if ga is None else ga.config(),
        "settings": settings,
    }
    run = Stages(checkpoint, config, progress, resume, chunk)
    if sharding == "auto":
        n = jax.device_count()
        sharding = sharding_.population_sharding() if n > 1 else None
        if sharding is not None and not sharding_.fits(particles, sharding):
            sharding = None
    refine_problem = SpaceCost(space, refine_cost, normalize)
    refine_settings = (optimizer, float(learning_rate), clip_norm, refine_patience)
    ahead = None
    single = jax.process_count() == 1
    if compile_ahead and single and strategy == "pso" and run.refines(refine_steps):
        start = jax.ShapeDtypeStruct(space.lower.shape, dtype)
        ahead = Ahead(
            jit_refine, (refine_problem, start), (refine_steps, *refine_settings)
        )
    # -- PSO
    if strategy == "pso":
        swarm = _swarm(
            particles,
            topology,
            _Array(space.lower),
            _Array(space.upper),
            space.repair,
        )
        seeds = [space.point(name) for name in seed_points]
        state = seeded_swarm(
            swarm, jit_init(swarm, key), [jnp.asarray(s) for s in seeds]
        )
        state = run.population_stage(
            "pso", swarm, problem, strategy_.run_key(key), state, iterations, sharding
        )
        pso_vector, pso_cost = state.global_best_position, float(state.global_best_cost)
    else:
        pso_vector, pso_cost = initial, initial_cost
    if initial is not None and not pso_cost <= initial_cost:
        pso_vector, pso_cost = initial, initial_cost
    # -- refinement
    refined = run.refine_stage(
        refine_problem, pso_vector, pso_cost, refine_steps, refine_settings, ahead
    )
    vector, best = refined
    params = space.decode(vector)
    # -- GA
    ga_result = None
    if ga is not None:
        problem_ga, seed = ga.problem(cost, params)
        gen = ga.strategy(problem_ga, seed, dtype)
        state = jit_init(gen, ga_key)
        state = run.population_stage(
            "ga",
            gen,
            problem_ga,
            strategy_.run_key(ga_key),
            state,
            ga.generations,
            None,
        )
        chromosome = state.best if ga.generations else seed
        ga_result = ga.result(problem_ga, chromosome, seed, params, cost)
    run.save("done")
    return TuneResult(
        vector=np.asarray(vector),
        params=params,
        cost=best,
        initial_cost=initial_cost,
        validation_cost=_maybe(validation, params),
        initial_validation_cost=(
            None if initial is None else _maybe(validation, space.decode(initial))
        ),
        history=run.history,
        times=run.times,
        pso_cost=pso_cost,
        refine_gain=max(pso_cost - best, 0.0),
        refine_best_step=run.best_step,
        refinement=_refinement(run, pso_cost, best),
        ga=ga_result,
    )


def _refinement(run, pso_cost, best):
    gain = 1 - best / pso_cost if np.isfinite(pso_cost) and pso_cost > 0 else 0.0
    return {
        "start_cost": pso_cost,
        "cost": best,
        "gain": max(gain, 0.0),
        "gain_percent": 100 * max(gain, 0.0),
        "steps_taken": run.refine_steps_taken,
        "best_step": run.best_step,
        "start_grad_norm": run.refine_grad_norm,
        "seconds": run.times.get("refine"),
    }


def _maybe(cost, params):
    return None if cost is None else float(jax.jit(lambda c, p: c(p))(cost, params))


def _check(strategy, particles, iterations, refine_steps, chunk):
    if strategy not in STRATEGIES:
        raise ValueError(
            f"strategy {strategy!r}: choose one of {', '.join(STRATEGIES)}"
        )
    for name, value, least in (
        ("particles", particles, 1),
        ("iterations", iterations, 0),
        ("refine_steps", refine_steps, 0),
        ("chunk", chunk, 1),
    ):
        _check_integer(name, value, least)


def _check_integer(name, value, least):
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        raise ValueError(f"{name} must be an integer >= {least}, got {value!r}")
