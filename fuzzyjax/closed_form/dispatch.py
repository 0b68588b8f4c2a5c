"""The choice between the closed-form centroid and the grid pass, made on the whole
batch, also under ``jax.vmap``.

``fuzzyjax.evaluate`` takes the closed form from a number of rows on. A caller that
vmaps it (a rollout vmapped over controllers and paths evaluates one row per step)
hands ``evaluate``'s own code one row; here ``jax.custom_batching.custom_vmap`` gives
the choice every vmapped axis, so it counts the rows of the whole batch, and the
traced guard of ``max`` aggregation (``envelope.guard``) is reduced with ``all`` over
the batch: one ``jax.lax.cond`` runs, where the plain vmap of a ``cond`` on a batched
predicate would run both branches. Either branch gives the grid's numbers (the closed
form to rounding).

Reverse mode goes through ``jax.custom_vjp``, whose forward pass is the choice made
on the rows as the caller wrote them (one row under vmap: the grid pass): values and
gradients under ``jax.grad`` are those of ``evaluate`` without this module.
"""

from __future__ import annotations

import math
from functools import lru_cache, partial

import jax
import jax.numpy as jnp

from ..system import FuzzySystem
from .envelope import guard, guarded


def outputs(system: FuzzySystem, params, rows, run, min_rows: tuple):
    """``run(system, params, rows, closed)`` with ``closed`` chosen on the batch.

    Args:
        system: the static system.
        params: its parameters.
        rows: inputs, shape ``(B, n_inputs)``.
        run: ``(system, params, rows, closed) -> outputs (B, n_outputs)``, the grid
            pass (``closed=False``) or the closed form where it applies (static,
            hashable).
        min_rows: ``(plain, vmapped)``: the batch from which the closed form is
            taken, outside any vmap and under vmap (every vmapped axis counted).
    """
    return _differentiable(system, run, min_rows)(params, rows)


def _choose(system, run, min_rows: tuple, levels: tuple, params, x):
    """The outputs of ``x`` under the vmapped axes ``levels``.

    ``levels``: per vmapped axis, outermost first, ``(size, treedef, params'
    batched leaves, x batched)``; ``x`` has shape ``(*batched axes, B, n_inputs)``.
    """

    def nested(fn, with_x: bool = True):
        for _, treedef, leaves, x_batched in reversed(levels):  # innermost first
            if not (with_x and x_batched) and not any(leaves):
                continue  # (the guard: nothing of it varies along this axis)
            axes = jax.tree.unflatten(treedef, [0 if b else None for b in leaves])
            fn = jax.vmap(
                fn, in_axes=(axes, 0 if x_batched else None) if with_x else (axes,)
            )
        return fn

    def branch(closed: bool):
        return nested(lambda p, r: run(system, p, r, closed))(params, x)

    batch = math.prod(size for size, *_ in levels) * x.shape[-2]
    if batch < min_rows[1 if levels else 0]:
        return branch(False)
    if not guarded(system):
        return branch(True)
    ok = jnp.all(nested(partial(guard, system), with_x=False)(params))
    return jax.lax.cond(ok, lambda: branch(True), lambda: branch(False))


@lru_cache(maxsize=256)
def _batched(system, run, min_rows: tuple, levels: tuple):
    """``_choose`` under ``levels``, whose batching rule adds the new vmapped axis
    to the batch it counts."""

    @jax.custom_batching.custom_vmap
    def choice(params, x):
        return _choose(system, run, min_rows, levels, params, x)

    @choice.def_vmap
    def rule(axis_size, in_batched, params, x):
        leaves, treedef = jax.tree.flatten(in_batched[0])
        level = (axis_size, treedef, tuple(leaves), bool(in_batched[1]))
        outer = _batched(system, run, min_rows, (level, *levels))
        return outer(params, x), True

    return choice


@lru_cache(maxsize=256)
def _differentiable(system, run, min_rows: tuple):
    """``_batched`` outside any vmap, differentiated as the choice on the given rows."""
    plain = partial(_choose, system, run, min_rows, ())

    @jax.custom_vjp
    def choice(params, rows):
        return _batched(system, run, min_rows, ())(params, rows)

    def forward(params, rows):
        return jax.vjp(plain, params, rows)

    def backward(pullback, cotangent):
        return pullback(cotangent)

    choice.defvjp(forward, backward)
    return choice
