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
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from . import operators as op
from . import side_by_side as table
from .activation import activate
from .firing import (
    _and,
    _concluded,
    _or,
    clause_keys,
    clipped_weights,
    items,
    preaggregates,
)
from .system import FuzzySystem

# From this many rules on, the firing is in matrix form rather than written out.
LARGE = 64
# Batch rows per block of the batch-innermost firing: a block's (rules, rows)
# strengths stay in cache.
ROWS = 128


def items_of(system: FuzzySystem, o: int) -> tuple[tuple[int, tuple[int, ...]], ...]:
    """Output ``o``'s items as ``evaluate`` combines them: ``firing.items``, except for
    large Sugeno rule bases, whose rules sharing a consequent term form one item (the
    sum of their strengths: exact for both Sugeno defuzzifiers, which are linear in
    the strengths of rules with one value, ``sum_r w_r z_k(r) = sum_k W_k z_k``)."""
    if system.kind != "sugeno" or system.n_rules < LARGE or system.is_chained:
        return items(system, o)
    consequent = system.tables.consequent[:, o]
    return tuple(
        (k, tuple(int(r) for r in np.flatnonzero(consequent == k)))
        for k in range(len(system.outputs[o].terms))
        if (consequent == k).any()
    )


def _reduces(system: FuzzySystem) -> bool:
    """Whether an item combines several rules (``items_of``)."""
    return preaggregates(system) or (
        system.kind == "sugeno" and system.n_rules >= LARGE and not system.is_chained
    )


@lru_cache(maxsize=64)
def _segments(system: FuzzySystem, o: int) -> np.ndarray:
    """Static: per rule, its item of output ``o`` (``items_of``); the number of items
    for the rules that conclude nothing there."""
    plan = items_of(system, o)
    segment = np.full(system.n_rules, len(plan), dtype=np.int32)
    for p, (_, rules) in enumerate(plan):
        segment[list(rules)] = p
    return segment


def _reduce(system: FuzzySystem, values, segment, sorted_=False):
    """One segment max (``max`` aggregation) or sum per item over axis 0."""
    if system.kind == "mamdani" and system.aggregation == "max":
        reduce = jax.ops.segment_max
    else:
        reduce = jax.ops.segment_sum
    n = int(segment.max()) + 1
    return reduce(values, jnp.asarray(segment), n, indices_are_sorted=sorted_)


def combine(system: FuzzySystem, o: int, strength):
    """Output ``o``'s item activations (``items_of``) from the rules' values
    ``(B, R)``: a gather, or one segment max / sum over the rules of each item."""
    plan = items_of(system, o)
    if not _reduces(system):
        return jnp.take(strength, jnp.asarray([rules[0] for _, rules in plan]), axis=1)
    out = _reduce(system, strength.T, _segments(system, o))
    return out[: len(plan)].T


def side_by_side(system: FuzzySystem, inputs: dict, x):
    """``(values, columns)``: every input's degrees side by side, shape ``(B, N)``
    (``side_by_side.degrees``), and the static clause table into them
    (``side_by_side.clause_columns``)."""
    return table.degrees(system, inputs, x), table.clause_columns(system)


def fold(system: FuzzySystem, columns: np.ndarray, is_or: np.ndarray, take):
    """Every rule's (unweighted) strength: the fold of the clause table's columns,
    ``take(c)`` gathering column ``c``; ``is_or`` broadcasts against it."""
    strength = None
    for c in range(columns.shape[1]):
        m = take(jnp.asarray(columns[:, c]))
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
    return strength


def rule_strengths(system: FuzzySystem, inputs: dict, weights, x):
    """Weighted firing strength of every rule, shape ``(B, R)`` (gathered form; the
    values of ``firing.rule_strengths``)."""
    flat, columns = side_by_side(system, inputs, x)
    strength = fold(
        system,
        columns,
        system.tables.is_or,
        lambda column: jnp.take(flat, column, axis=1),
    )
    return strength * clipped_weights(weights)


def by_rows(system: FuzzySystem) -> bool:
    """Whether ``activations`` runs batch-innermost (``_activations_by_rows``): the
    activation is ``general`` and no consequent has hedges (those act on the rules'
    strengths one batch row at a time)."""
    return system.activation.method == "general" and not any(clause_keys(system)[1])


@lru_cache(maxsize=64)
def _rule_order(system: FuzzySystem) -> np.ndarray:
    """Static: the rules sorted by their item of the first output (stable)."""
    if not system.outputs:
        return np.arange(system.n_rules, dtype=np.int32)
    return np.argsort(_segments(system, 0), kind="stable").astype(np.int32)


class Sorted(NamedTuple):
    """Static plan of the batch-innermost firing (``sorted_plan``): the rules sorted
    by their item of the first output."""

    order: np.ndarray  # sorted position -> rule
    columns: np.ndarray  # the clause table, rows in that order
    is_or: np.ndarray  # (R, 1)
    segments: tuple  # per output, each sorted rule's item
    sizes: tuple  # per output, its number of items
    picks: tuple  # per output, the sorted positions of its items' (first) rules


@lru_cache(maxsize=64)
def sorted_plan(system: FuzzySystem) -> Sorted:
    """The static tables of ``in_row_blocks``'s block functions."""
    order = _rule_order(system)
    position = np.argsort(order)  # rule -> its row in the sorted strengths
    outputs = range(len(system.outputs))
    return Sorted(
        order,
        table.clause_columns(system)[order],
        system.tables.is_or[order][:, None],
        tuple(_segments(system, o)[order] for o in outputs),
        tuple(len(items_of(system, o)) for o in outputs),
        tuple(
            position[[rules[0] for _, rules in items_of(system, o)]] for o in outputs
        ),
    )


def reduce_sorted(system: FuzzySystem, plan: Sorted, o: int, values):
    """Output ``o``'s items' ``(n_items, rows)`` from the sorted rules' ``(R, rows)``
    values: a gather (each rule its own item) or one segment max / sum per item."""
    if not _reduces(system):
        p = plan.picks[o]
        if np.array_equal(p, np.arange(len(plan.order))):
            return values
        return jnp.take(values, jnp.asarray(p), axis=0)
    segment = plan.segments[o]
    return _reduce(system, values, segment, sorted_=o == 0)[: plan.sizes[o]]


def row_blocks(arrays: tuple, block):
    """``block`` run on blocks of ``ROWS`` rows of each of ``arrays`` (each
    ``(B, N_i)``) transposed to ``(N_i, ROWS)``, so that a gather of a column takes
    whole rows and the arithmetic runs along the batch. ``block`` returns a tuple of
    ``(n_j, ROWS)`` arrays; the result is the tuple of their ``(B, n_j)``."""
    B = arrays[0].shape[0]
    rows = max(1, min(ROWS, B))  # (no rows: no blocks)
    n_blocks = -(-B // rows)

    def blocked(flat):
        flat = jnp.pad(flat, ((0, n_blocks * rows - B), (0, 0)))
        return flat.reshape(n_blocks, rows, flat.shape[1]).transpose(0, 2, 1)

    out = jax.lax.map(block, tuple(blocked(a) for a in arrays))
    return tuple(
        v.transpose(0, 2, 1).reshape(n_blocks * rows, v.shape[1])[:B] for v in out
    )


def in_row_blocks(system: FuzzySystem, arrays: tuple, x, block):
    """Per output, its items' ``(B, n_items)`` from ``block`` (``row_blocks``: the
    side-by-side degrees, or values computed from them outside the loop). ``block``
    returns a tuple with the ``(n_items, ROWS)`` of each output that has items."""
    out = iter(row_blocks(arrays, block))
    return tuple(next(out) if n else x[:, :0] for n in sorted_plan(system).sizes)


def _activations_by_rows(system: FuzzySystem, inputs: dict, weights, x):
    """``activations`` with the batch innermost (``in_row_blocks``): per block the
    rules' strengths ``(R, ROWS)`` (rules sorted by item) stay in cache and reduce at
    once to the items' ``(n_items, ROWS)`` (where each rule is its own item, those
    are the strengths)."""
    plan = sorted_plan(system)
    w = clipped_weights(weights)[jnp.asarray(plan.order)][:, None]

    def block(values):  # ((N, rows),) -> per output (n_items, rows)
        (values,) = values
        strength = fold(
            system,
            plan.columns,
            plan.is_or,
            lambda column: jnp.take(values, column, axis=0),
        )
        strength = strength * w
        return tuple(
            reduce_sorted(system, plan, o, strength)
            for o, n in enumerate(plan.sizes)
            if n
        )

    return in_row_blocks(system, (table.degrees(system, inputs, x),), x, block)


def activations(system: FuzzySystem, inputs: dict, weights, x):
    """``firing.activations`` for large rule bases (same arguments; the values of
    ``items_of``'s items)."""
    if by_rows(system):
        return _activations_by_rows(system, inputs, weights, x)
    strength = activate(system.activation, rule_strengths(system, inputs, weights, x))
    return tuple(
        combine(system, o, _concluded(system, o, strength))
        if items_of(system, o)
        else x[:, :0]
        for o in range(len(system.outputs))
    )
