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
firing where one of its degrees is exactly 0 (or its weight is), or where its
strength is below the smallest positive double (``FLOOR``, ``exp(-744.4)``), as in
MATLAB's and fuzzylite's doubles, in float32 and float64 alike. Gradients
stay finite: a log's derivative is bounded at the dtype's largest value, and the
largest log is held constant (exact, by the invariance).
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np

from . import gathered
from . import side_by_side as table
from .firing import clipped_weights, items, preaggregates
from .gathered import LARGE, combine, rule_strengths, side_by_side
from .system import FuzzySystem

# The log of the smallest positive double (a subnormal number): a rule that fires
# below it fires with strength 0 in MATLAB's doubles, and here.
FLOOR = math.log(math.ulp(0.0))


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


def log_strengths(
    system: FuzzySystem, inputs: dict, weights, x, conjunction: str = "product"
):
    """``(log strength, fired)`` of every rule, each shape ``(B, R)``.

    For AND rules the sum (``conjunction="min"``: the minimum) of the logs of the
    clauses' degrees (``1 - d`` for NOT), plus the log of the weight, each rule's
    clauses gathered from ``gathered.side_by_side``; for OR rules with ``max`` OR
    the largest of their clauses' logs (Gaussians' exact, as in AND rules), for
    other OR rules the log of ``gathered.rule_strengths``. ``fired`` is false where
    a degree (or the weight) is 0 or the rule tests a NaN input (whose degrees,
    negated or not, are 0), where no clause of an OR rule has a degree, or where
    the strength is below ``FLOOR``; there the log means nothing.
    """
    tables = system.tables
    values, columns = side_by_side(system, inputs, x)
    logs, positive = _with_gaussian_logs(
        system, inputs, x, safe_log(values), values > 0
    )
    or_max = tables.is_or.any() and system.or_method == "max"
    low = jnp.asarray(-jnp.finfo(logs.dtype).max, logs.dtype)
    total = fired = largest = some = None
    for c in range(columns.shape[1]):
        column = jnp.asarray(columns[:, c])
        term, hit = jnp.take(logs, column, axis=1), jnp.take(positive, column, axis=1)
        if total is None:
            total, fired = term, hit
        else:
            total = jnp.minimum(total, term) if conjunction == "min" else total + term
            fired = fired & hit
        if or_max:  # (an OR rule's padding is a column of zeros: never a hit)
            term = jnp.where(hit, term, low)
            largest = term if largest is None else jnp.maximum(largest, term)
            some = hit if some is None else some | hit
    if or_max:
        total = jnp.where(tables.is_or, largest, total)
        fired = jnp.where(tables.is_or, some, fired)
    w = clipped_weights(weights)
    if not or_max and tables.is_or.any():  # (the weight is added below)
        strength = rule_strengths(system, inputs, jnp.ones_like(w), x)
        total = jnp.where(tables.is_or, safe_log(strength), total)
        fired = jnp.where(tables.is_or, strength > 0, fired)
    total, fired = total + safe_log(w), fired & (w > 0)
    return total, fired & (total > FLOOR)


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


def _with_gaussian_logs(system, inputs, x, logs, positive):
    """``logs`` and ``positive`` ``(B, N)`` of the side-by-side degrees, with the
    Gaussian columns' exact logs (``side_by_side.gaussian_logs``) wherever they are
    defined: a Gaussian degree below the dtype's range still has its log."""
    for first, log, near in table.gaussian_logs(system, inputs, x):
        cols = slice(first, first + log.shape[1])
        logs = logs.at[:, cols].set(jnp.where(near, log, logs[:, cols]))
        positive = positive.at[:, cols].set(near | positive[:, cols])
    return logs, positive


def _log_or_minus_inf(v):
    """``log(v)``, ``-inf`` where ``v <= 0`` (degrees are at most 1: a sum of such
    logs is never NaN); finite gradients (``safe_log``'s)."""
    return jnp.where(v > 0, safe_log(v), -jnp.inf)


def _relative(total, peak=None):
    """``exp(L - max L)`` along axis 0 (0 where ``L`` is ``-inf``), the largest log
    held constant; ``peak``: that largest, if known."""
    if peak is None:
        peak = jnp.max(total, axis=0, keepdims=True)
    peak = jax.lax.stop_gradient(jnp.where(jnp.isfinite(peak), peak, 0.0))
    # exp(-inf) = 0, with derivative 0: no NaN where a rule does not fire
    return jnp.exp(jnp.minimum(total - peak, 0.0))


def _relative_by_rows(system: FuzzySystem, inputs: dict, weights, x):
    """``relative_activations`` of a large rule base, batch innermost
    (``gathered.in_row_blocks``): the degrees' logs (``-inf`` for 0) taken once,
    then per block of rows the sums of the logs along the clause table (rules sorted
    by item), each output's largest and the segment reduction to its items, on
    ``(R, ROWS)`` arrays that stay in cache. The same operations on the same numbers
    as the ``(B, R)`` form (``relative_by_batch``), except that a rule that does not
    fire has the log ``-inf`` (hence relative strength 0) rather than a flag, and the
    order of a sum over an item's rules may differ."""
    plan = gathered.sorted_plan(system)
    log_w = _log_or_minus_inf(clipped_weights(weights)[jnp.asarray(plan.order)])
    log_w = log_w[:, None]
    concluding = [
        None if (segment < n).all() else (segment < n)[:, None]
        for segment, n in zip(plan.segments, plan.sizes, strict=True)
    ]
    degrees = table.degrees(system, inputs, x)
    # (the logs outside the loop: inside, XLA would fuse the log into every gather)
    logs, positive = _with_gaussian_logs(
        system, inputs, x, _log_or_minus_inf(degrees), degrees > 0
    )
    arrays = (jnp.where(positive, logs, -jnp.inf),)
    if system.tables.is_or.any():
        arrays += (degrees,)
        w = clipped_weights(weights)[jnp.asarray(plan.order)][:, None]

    def totals(arrays):  # (N, rows) each -> every rule's log strength (R, rows)
        logs = arrays[0]
        total = None
        for c in range(plan.columns.shape[1]):
            term = jnp.take(logs, jnp.asarray(plan.columns[:, c]), axis=0)
            total = term if total is None else total + term
        total = total + log_w  # -inf: a degree (or the weight) is 0
        total = jnp.where(total > FLOOR, total, -jnp.inf)  # below a double's range
        if len(arrays) > 1:  # OR rules: the log of their strength
            strength = gathered.fold(
                system,
                plan.columns,
                plan.is_or,
                lambda column: jnp.take(arrays[1], column, axis=0),
            )
            total = jnp.where(plan.is_or, _log_or_minus_inf(strength * w), total)
        return total

    def block(arrays):  # (N, rows) each -> per output with items (n_items, rows)
        # Two passes over the clause table, each of gathers fused into one segment
        # reduction: the items' largest logs (their largest the output's), then the
        # sums of exp(L - largest). (With the logs held in one (R, rows) array for
        # both, XLA materialises every clause's gather instead.)
        peaks = [
            jnp.max(
                jax.ops.segment_max(
                    totals(arrays),
                    jnp.asarray(segment),
                    n + 1,
                    indices_are_sorted=o == 0,
                )[:n],
                axis=0,
                keepdims=True,
            )
            for o, (segment, n) in enumerate(
                zip(plan.segments, plan.sizes, strict=True)
            )
            if n
        ]
        total = totals(jax.lax.optimization_barrier(arrays))
        out = []
        for o, n in enumerate(plan.sizes):
            if n:
                live = concluding[o]
                relative = _relative(
                    total if live is None else jnp.where(live, total, -jnp.inf),
                    peak=peaks[len(out)],
                )
                out.append(gathered.reduce_sorted(system, plan, o, relative))
        return tuple(out)

    return gathered.in_row_blocks(system, arrays, x, block)


def relative_activations(system: FuzzySystem, inputs: dict, weights, x):
    """Per output, its items' activations relative to the largest rule's strength
    (``applies`` must hold), shape ``(B, n_items)``: 0 where no rule fires.

    Args:
        inputs: ``params.inputs``.
        weights: ``params.rule_weights``.
        x: crisp inputs, shape ``(B, n_inputs)``.
    """
    if system.n_rules >= LARGE:
        return _relative_by_rows(system, inputs, weights, x)
    return relative_by_batch(system, inputs, weights, x)


def relative_by_batch(system: FuzzySystem, inputs: dict, weights, x):
    """``relative_activations`` with the batch outermost: ``log_strengths``'
    ``(B, R)`` arrays (the form of small rule bases, and the reference of the
    batch-innermost one)."""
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
        relative = _relative(jnp.where(live, total, -jnp.inf).T).T
        result.append(_combine(system, o, relative))
    return tuple(result)
