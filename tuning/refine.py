"""Gradient refinement with optax, from the PSO best (after Section 3.1).

The PSO of the paper stops at the best of a finite swarm; the controller is
differentiable, so a few gradient steps polish that point. ``refine`` minimises any
differentiable scalar cost over a pytree (or flat vector) with an optax optimiser:

- Adam by default (``optimizer="adam"``), or optax's L-BFGS with its zoom line search
  (``optimizer="lbfgs"``), or any ``optax.GradientTransformation``.
- Non-finite gradients are zeroed (``optax.zero_nans``) and the gradient is clipped
  to a global norm of ``clip_norm`` before the optimiser sees it, so a spike of a
  chattering loop cannot throw the point away. For the tracking cost, truncated
  back-propagation (``dynamics.rollout_cost(..., truncate=k)``, set on the objective)
  keeps the gradients of long rollouts bounded in the first place.
- ``project`` maps every new point back to the feasible set (for the paper's peaks:
  clip to the bounds and repair the order).
- Keep-best: every point evaluated (the start, each iterate, the last point) is
  compared with the best so far, NaN and infinite costs never win, and the best is
  returned, so refinement never returns something worse than it was given.
- Early stop (``patience=k``): once the best cost has not moved by more than
  ``tolerance`` (relative) for ``k`` updates, the remaining steps are skipped
  (``lax.cond``: no rollout runs for them; their ``history`` entries are ``+inf``).
- The result reports what the run did: the updates taken, the global norm of the
  gradient at the start (before zeroing and clipping), and, with ``report``, the
  gain and the wall time, for a run's ``best.json`` and summary.

The whole run is one ``lax.scan``; jit ``refine`` with ``cost_fn``, ``steps`` and
``optimizer`` static, or call it inside jitted code.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import optax

OPTIMIZERS = ("adam", "lbfgs")


class RefineResult(NamedTuple):
    """The outcome of ``refine``.

    Attributes:
        params: the best point evaluated (the start if nothing was better).
        cost: its cost.
        start_cost: the cost of the start.
        history: the cost of each point evaluated, ``(steps + 1,)`` (``+inf`` where
            it was not finite).
        best_step: the index in ``history`` of the best point.
        steps_taken: the optimiser updates made (``steps`` unless it stopped
            early; ``None`` from a refiner that does not count them).
        start_grad_norm: the global norm of the gradient at the start, before
            zeroing and clipping (``+inf`` if it was not finite, ``0`` when
            ``steps`` is 0; ``None`` from a refiner that does not compute it).
    """

    params: Any
    cost: jax.Array
    start_cost: jax.Array
    history: jax.Array
    best_step: jax.Array
    steps_taken: Any = None
    start_grad_norm: Any = None

    @property
    def gain(self):
        """The relative gain ``1 - cost / start_cost`` (``>= 0``; 0 for an
        infinite start)."""
        ratio = jnp.where(jnp.isfinite(self.start_cost), self.cost / self.start_cost, 1)
        return 1 - jnp.where(jnp.isfinite(ratio), ratio, 1)


def report(result: RefineResult, seconds: float | None = None) -> dict:
    """What a run records of its refinement (``best.json``, the summary).

    Args:
        result: a ``RefineResult``.
        seconds: the refinement's wall time, if measured.

    Returns:
        A JSON-ready dict: ``start_cost``, ``cost``, ``gain`` (relative) and
        ``gain_percent``, ``steps_taken``, ``best_step``, ``start_grad_norm``
        and ``seconds`` (``None`` where unknown).
    """

    def number(x):
        return None if x is None else float(x)

    gain = float(result.gain)
    return {
        "start_cost": float(result.start_cost),
        "cost": float(result.cost),
        "gain": gain,
        "gain_percent": 100.0 * gain,
        "steps_taken": None if result.steps_taken is None else int(result.steps_taken),
        "best_step": int(result.best_step),
        "start_grad_norm": number(result.start_grad_norm),
        "seconds": number(seconds),
    }


def make_optimizer(
    optimizer: str | optax.GradientTransformation = "adam",
    learning_rate: float = 0.5,
    clip_norm: float | None = 1e-2,
):
    """The optax chain used by ``refine``: zero NaNs, clip, then the optimiser.

    Args:
        optimizer: ``"adam"``, ``"lbfgs"`` or an ``optax.GradientTransformation``.
        learning_rate: Adam's step size (in the decision's units); for L-BFGS the
            line search picks the step and this is ignored.
        clip_norm: the global gradient norm clip, or ``None`` for none.

    Returns:
        ``(transformation, needs_value_fn)``: L-BFGS needs the cost function at
        every update (for its line search).

    Raises:
        ValueError: an unknown optimiser name or a bad rate or clip.
    """
    if isinstance(optimizer, str):
        if optimizer not in OPTIMIZERS:
            raise ValueError(
                f"unknown optimizer {optimizer!r}; choose one of "
                f"{', '.join(OPTIMIZERS)}"
            )
        if optimizer == "adam" and not learning_rate > 0:
            raise ValueError(f"learning_rate must be positive, got {learning_rate}")
    if clip_norm is not None and not clip_norm > 0:
        raise ValueError(f"clip_norm must be positive or None, got {clip_norm}")
    parts = [optax.zero_nans()]
    if clip_norm is not None:
        parts.append(optax.clip_by_global_norm(clip_norm))
    if optimizer == "adam":
        parts.append(optax.adam(learning_rate))
    elif optimizer == "lbfgs":
        parts.append(optax.lbfgs())
    else:
        parts.append(optimizer)
    return optax.chain(*parts), optimizer == "lbfgs"


def _finite(x):
    return jnp.where(jnp.isfinite(x), x, jnp.inf)


def refine(
    cost_fn,
    params,
    *,
    steps: int = 100,
    optimizer: str | optax.GradientTransformation = "adam",
    learning_rate: float = 0.5,
    clip_norm: float | None = 1e-2,
    project=None,
    patience: int | None = None,
    tolerance: float = 1e-6,
) -> RefineResult:
    """Minimise ``cost_fn`` from ``params`` by gradient steps, keeping the best.

    Args:
        cost_fn: differentiable ``params -> scalar`` cost (static under jit).
        params: the start (a pytree or an array).
        steps: number of optimiser updates (static); ``0`` returns the start.
        optimizer: ``"adam"`` (default), ``"lbfgs"`` or a transformation.
        learning_rate: Adam's step size.
        clip_norm: global norm to clip gradients to (``None``: no clipping).
        project: optional ``params -> params`` map onto the feasible set, applied
            after every update.
        patience: stop after this many updates without the best cost moving by
            more than ``tolerance`` (static); ``None``: run every step.
        tolerance: the relative change of the best cost that counts as a move.

    Returns:
        A ``RefineResult``; ``result.cost <= cost_fn(params)`` whenever the start's
        cost is finite.
    """
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
        raise ValueError(f"steps must be a non-negative integer, got {steps!r}")
    if patience is not None and (
        isinstance(patience, bool) or not isinstance(patience, int) or patience < 1
    ):
        raise ValueError(f"patience must be None or a positive integer: {patience!r}")
    if not tolerance >= 0:
        raise ValueError(f"tolerance must be 0 or more, got {tolerance}")
    tx, needs_value_fn = make_optimizer(optimizer, learning_rate, clip_norm)
    project = (lambda p: p) if project is None else project
    value_and_grad = jax.value_and_grad(cost_fn)

    def select(flag, a, b):
        return jax.tree.map(lambda x, y: jnp.where(flag, x, y), a, b)

    def evaluate(carry):
        """Evaluate the point ``index`` (keep-best), then update it unless this was
        the last step or the best has been idle for ``patience`` updates."""
        p, opt_state, best_p, best_cost, index, best_index, grad_norm, idle = carry
        value, grad = value_and_grad(p)
        value = _finite(value)
        grad_norm = jnp.where(
            index == 0, _finite(optax.global_norm(grad)).astype(dtype), grad_norm
        )
        step = index < steps
        if patience is not None:
            step = step & (idle < patience)
        moved = value < best_cost * (1 - tolerance)
        idle = jnp.where(moved, 0, idle + 1)
        better = value < best_cost
        best_p = select(better, p, best_p)
        best_cost = jnp.where(better, value, best_cost)
        best_index = jnp.where(better, index, best_index)
        if needs_value_fn:
            updates, new_state = tx.update(
                grad, opt_state, p, value=value, grad=grad, value_fn=cost_fn
            )
        else:
            updates, new_state = tx.update(grad, opt_state, p)
        p = select(step, project(optax.apply_updates(p, updates)), p)
        opt_state = select(step, new_state, opt_state)
        done = ~step
        carry = (p, opt_state, best_p, best_cost, index + step, best_index, grad_norm)
        return (*carry, idle), (value, done)

    def body(state, _):
        carry, done = state  # (the last point too: no cost program of its own)
        carry, (value, now_done) = jax.lax.cond(
            done, lambda c: (c, (inf, True)), evaluate, carry
        )
        return (carry, done | now_done), value

    dtype = jnp.result_type(*jax.tree.leaves(params))
    inf = jnp.asarray(jnp.inf, dtype)
    zero = jnp.zeros((), jnp.int32)
    norm0 = jnp.zeros((), dtype)
    if steps == 0:  # the start's cost alone
        cost = _finite(cost_fn(params)).astype(dtype)
        return RefineResult(params, cost, cost, cost[None], zero, zero, norm0)
    carry = (params, tx.init(params), params, inf, zero, zero, norm0, zero)
    state = (carry, jnp.asarray(False))
    (carry, _), history = jax.lax.scan(body, state, None, length=steps + 1)
    _, _, best_p, best_cost, index, best_index, norm0, _ = carry
    history = history.astype(dtype)
    start = history[0]
    return RefineResult(best_p, best_cost, start, history, best_index, index, norm0)
