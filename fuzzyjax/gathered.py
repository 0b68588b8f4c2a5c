"""Rule firing for large rule bases (Section 3.2): gathers from a static clause
table and segment reductions instead of operations written out rule by rule.

``firing.activations`` writes every rule's clauses out (fast to run, but its program
grows with the rule count: a 2,401-rule file took minutes to compile). From
``LARGE`` rules on, ``fj.evaluate`` takes the same function in gathered form: the
degrees of all inputs (and ``1 - d`` where a rule negates one) side by side in one
``(B, N)`` array, and per rule a static table of its clauses' columns, padded with
a column of the connective's neutral element (``clause_columns``); the strengths are
a fold over the table's columns, each a gather of ``(B, R)``, so a rule costs what
its clauses cost, not the number of inputs. Per output, one segment reduction
combines the rules that share a consequent set. The program's size then depends on
the number of inputs and outputs only, and the values are those of the unrolled form
(the same operations on the same numbers, in the same order; the padding is an exact
neutral element for min, max, product and probor, and one to rounding for the other
norms).
"""

from __future__ import annotations

from functools import lru_cache

import jax
import jax.numpy as jnp
import numpy as np

from . import operators as op
from .activation import activate
from .firing import (
    _and,
    _concluded,
    _degrees,
    _or,
    clause_keys,
    clipped_weights,
    items,
    preaggregates,
)
from .system import FuzzySystem

# From this many rules on, the firing is in matrix form rather than written out.
LARGE = 64


def combine(system: FuzzySystem, o: int, strength):
    """Output ``o``'s item activations (``firing.items``) from the rules' values
    ``(B, R)``: a gather, or one segment max / sum over the rules of each item."""
    plan = items(system, o)
    if not preaggregates(system):
        return jnp.take(strength, jnp.asarray([rules[0] for _, rules in plan]), axis=1)
    segment = np.full(system.n_rules, len(plan), dtype=np.int32)  # the rest: dropped
    for p, (_, rules) in enumerate(plan):
        segment[list(rules)] = p
    reduce = jax.ops.segment_max if system.aggregation == "max" else jax.ops.segment_sum
    out = reduce(strength.T, jnp.asarray(segment), num_segments=len(plan) + 1)
    return out[:-1].T


@lru_cache(maxsize=16)
def clause_columns(system: FuzzySystem, orders: tuple) -> tuple[np.ndarray, tuple]:
    """Static ``(columns, negates)``: ``columns[r, c]``, the column of rule ``r``'s
    ``c``-th clause (in input order) in the side-by-side degrees, padded with the
    neutral column of the rule's connective (the last two: ones for AND, zeros for
    OR); ``negates[i]``, whether a ``1 - d`` block of input ``i`` follows its degrees.

    Args:
        orders: per input, the column order of its degrees (``firing._degrees``).
    """
    tables = system.tables
    clauses = clause_keys(system)[0]
    negates = tuple(bool(tables.negated[:, i].any()) for i in range(len(orders)))
    start, offsets = 0, []
    for order, negated in zip(orders, negates, strict=True):
        offsets.append(start)
        start += len(order) * (2 if negated else 1)
    ones, zeros = start, start + 1
    rows = [{k: p for p, k in enumerate(order)} for order in orders]
    tested = tables.antecedent >= 0
    width = max(1, int(tested.sum(1).max()) if system.n_rules else 1)
    columns = np.where(tables.is_or[:, None], zeros, ones).astype(np.int32)
    columns = np.repeat(columns, width, axis=1)
    for r in range(system.n_rules):
        for c, i in enumerate(np.flatnonzero(tested[r])):
            p = rows[i][clauses.get((r, int(i)), int(tables.antecedent[r, i]))]
            if tables.negated[r, i]:
                p += len(orders[i])
            columns[r, c] = offsets[i] + p
    return columns, negates


def side_by_side(system: FuzzySystem, inputs: dict, x):
    """``(values, columns)``: every input's degrees (and ``1 - d`` where a rule
    negates it), then a column of ones and one of zeros, shape ``(B, N)``; and the
    static clause table (``clause_columns``) into them."""
    degrees = _degrees(system, inputs, x)
    columns, negates = clause_columns(system, tuple(order for _, order in degrees))
    blocks = []
    for i, ((d, _), negated) in enumerate(zip(degrees, negates, strict=True)):
        blocks.append(d)
        if negated:  # (NOT of a NaN input is 0, as the input itself)
            blocks.append(jnp.where(jnp.isnan(x[:, i : i + 1]), 0.0, 1.0 - d))
    B = x.shape[0]
    blocks += [jnp.ones((B, 1), x.dtype), jnp.zeros((B, 1), x.dtype)]
    return jnp.concatenate(blocks, axis=1), columns


def rule_strengths(system: FuzzySystem, inputs: dict, weights, x):
    """Weighted firing strength of every rule, shape ``(B, R)`` (gathered form; the
    values of ``firing.rule_strengths``)."""
    flat, columns = side_by_side(system, inputs, x)
    is_or = system.tables.is_or
    strength = None
    for c in range(columns.shape[1]):
        m = jnp.take(flat, jnp.asarray(columns[:, c]), axis=1)
        if strength is None:
            strength = m
            continue
        both = [
            f(system, strength, m, g)
            for f, g, used in (
                (_and, op.select_min, not is_or.all()),
                (_or, op.select_max, is_or.any()),
            )
            if used
        ]
        strength = both[0] if len(both) == 1 else jnp.where(is_or, both[1], both[0])
    return strength * clipped_weights(weights)


def activations(system: FuzzySystem, inputs: dict, weights, x):
    """``firing.activations`` for large rule bases (same arguments and values)."""
    strength = activate(system.activation, rule_strengths(system, inputs, weights, x))
    return tuple(
        combine(system, o, _concluded(system, o, strength))
        if items(system, o)
        else x[:, :0]
        for o in range(len(system.outputs))
    )
