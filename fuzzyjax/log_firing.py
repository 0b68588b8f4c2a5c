"""Product-AND firing strengths in log space (Section 3.2), where a product of many
degrees underflows.

With ``and_method="product"`` a rule of ``n`` clauses fires with the product of ``n``
degrees: twenty degrees of 1e-3 make 1e-60, which float32 flushes to 0, and every
rule of a many-input model (ANFIS) would count as not firing. Where the output's
computation does not depend on a common scale of its activations (``applies``: a
Sugeno weighted average, or a Mamdani system with product implication and max or sum
aggregation, whose defuzzifiers are all invariant to it), each output's activations
are taken relative to the largest one, from the sums of the degrees' logs:
``exp(L_r - max L)``, which no number of clauses underflows. A rule counts as not
firing only where one of its degrees is exactly 0 (or its weight is). Gradients
stay finite: a log's derivative is bounded at the dtype's largest value, and the
largest log is held constant (exact, by the invariance).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from .firing import clipped_weights, items, preaggregates
from .gathered import LARGE, combine, rule_strengths, side_by_side
from .system import FuzzySystem


def applies(system: FuzzySystem) -> bool:
    """Whether ``evaluate`` takes the activations relative to each output's largest."""
    if system.and_method != "product" or system.is_chained:
        return False
    if system.activation.method != "general" or any(
        r.hedges or r.consequent_hedges for r in system.rules
    ):
        return False  # hedges and activation methods act on the strengths themselves
    if system.kind == "sugeno":
        return system.defuzzifier == "weighted_average"  # (one for all outputs)
    return system.implication == "product" and system.aggregation in ("max", "sum")


@jax.custom_vjp
def safe_log(v):
    """``log(v)`` for ``v > 0`` and 0 elsewhere; the derivative ``1 / v`` times the
    cotangent is clamped to the dtype's finite range (0 where ``v <= 0``)."""
    return jnp.log(jnp.where(v > 0, v, 1.0))


def _safe_log_fwd(v):
    return safe_log(v), v


def _safe_log_bwd(v, cotangent):
    big = jnp.finfo(cotangent.dtype).max
    positive = v > 0
    ratio = cotangent / jnp.where(positive, v, 1.0)
    return (jnp.where(positive, jnp.clip(ratio, -big, big), 0.0),)


safe_log.defvjp(_safe_log_fwd, _safe_log_bwd)


def log_strengths(system: FuzzySystem, inputs: dict, weights, x):
    """``(log strength, fired)`` of every rule, each shape ``(B, R)``.

    For AND rules the sum of the logs of the clauses' degrees (``1 - d`` for NOT) and
    of the weight, each rule's clauses gathered from ``gathered.side_by_side``; for OR
    rules the log of ``gathered.rule_strengths``. ``fired`` is false where a degree
    (or the weight) is 0 or the rule tests a NaN input (whose degrees, negated or
    not, are 0); there the log is 0 and means nothing.
    """
    tables = system.tables
    values, columns = side_by_side(system, inputs, x)
    logs, positive = safe_log(values), values > 0
    total = fired = None
    for c in range(columns.shape[1]):
        column = jnp.asarray(columns[:, c])
        term, hit = jnp.take(logs, column, axis=1), jnp.take(positive, column, axis=1)
        total = term if total is None else total + term
        fired = hit if fired is None else fired & hit
    w = clipped_weights(weights)
    total, fired = total + safe_log(w), fired & (w > 0)
    if tables.is_or.any():
        strength = rule_strengths(system, inputs, weights, x)
        total = jnp.where(tables.is_or, safe_log(strength), total)
        fired = jnp.where(tables.is_or, strength > 0, fired)
    return total, fired


def _combine(system: FuzzySystem, o: int, relative):
    """The items' activations of output ``o`` from its rules' ``(B, R)`` values."""
    if system.n_rules >= LARGE:
        return combine(system, o, relative)
    plan = items(system, o)
    if not preaggregates(system):
        return relative[:, np.array([rules[0] for _, rules in plan])]
    mask = np.zeros((len(plan), system.n_rules), dtype=bool)
    for p, (_, rules) in enumerate(plan):
        mask[p, list(rules)] = True
    if system.aggregation == "max":
        return jnp.max(jnp.where(mask, relative[:, None, :], 0.0), -1)
    return relative @ jnp.asarray(mask.T, relative.dtype)


def relative_activations(system: FuzzySystem, inputs: dict, weights, x):
    """Per output, its items' activations relative to the largest rule's strength
    (``applies`` must hold), shape ``(B, n_items)``: 0 where no rule fires.

    Args:
        inputs: ``params.inputs``.
        weights: ``params.rule_weights``.
        x: crisp inputs, shape ``(B, n_inputs)``.
    """
    total, fired = log_strengths(system, inputs, weights, x)
    result = []
    for o in range(len(system.outputs)):
        plan = items(system, o)
        if not plan:
            result.append(x[:, :0])
            continue
        rules = np.zeros(system.n_rules, dtype=bool)
        for _, members in plan:
            rules[list(members)] = True
        live = fired & rules
        peak = jnp.max(jnp.where(live, total, -jnp.inf), axis=-1, keepdims=True)
        peak = jax.lax.stop_gradient(jnp.where(jnp.isfinite(peak), peak, 0.0))
        exponent = jnp.where(live, total - peak, 0.0)
        relative = jnp.where(live, jnp.exp(jnp.minimum(exponent, 0.0)), 0.0)
        result.append(_combine(system, o, relative))
    return tuple(result)
