"""The degrees of all inputs side by side (Section 3.1), for the gathered firing of
large rule bases (``fuzzyjax.gathered``).

One ``(B, N)`` array holds every input's degree in every term, the hedged clauses the
rules use, ``1 - d`` for the terms of the inputs some rule negates, then a column of
ones and one of zeros (the neutral elements the clause table pads with). Terms of one
shape (and number of parameters) are evaluated together *across inputs*, each column
reading its own input, so the program has one kernel per shape, not one per input and
shape: twenty inputs of three shapes compile as three membership functions, not sixty.
The values are those of ``firing.sanitised_degrees`` per input (the same elementwise
operations on the same numbers): a NaN input has degree 0 in every term, negated or
not, and a NaN degree counts as 0.
"""

from __future__ import annotations

from functools import lru_cache

import jax.numpy as jnp
import numpy as np

from . import hedges
from .expression_ops import evaluate as evaluate_expression
from .firing import clause_keys
from .membership import FUNCTION, membership, min_width
from .system import FuzzySystem

# How many sigmas from its mean a Gaussian clause keeps a log (``gaussian_logs``):
# beyond, its degree counts as 0. Its degree exp(-t^2 / 2) is below float32's range
# from t ~ 13 (float64's from t ~ 38); its log -t^2 / 2 is not, and the gradients
# stay finite up to here.
LOG_REACH = 1e6


@lru_cache(maxsize=16)
def layout(system: FuzzySystem) -> tuple[tuple, dict, tuple, int]:
    """Static ``(groups, column, negated, width)``.

    ``groups``: per kernel ``(shape, ((input, term), ...))``, the terms evaluated
    together (a ``Function`` term alone), in column order; then the hedged clauses,
    then the negated columns. ``column[(input, key, negated)]``: the column of a
    clause, ``key`` the term index or ``(term, hedges)``. ``negated``: per input,
    whether a rule negates it. ``width``: the number of columns before the ones.
    """
    tables = system.tables
    kernels: dict[tuple, list] = {}
    for i, v in enumerate(system.inputs):
        for k, t in enumerate(v.terms):
            key = (
                (t.shape, i, k) if t.shape == FUNCTION else (t.shape, len(t.parameters))
            )
            kernels.setdefault(key, []).append((i, k))
    groups = tuple((key[0], tuple(members)) for key, members in kernels.items())
    column, n = {}, 0
    for _, members in groups:
        for i, k in members:
            column[i, k, False] = n
            n += 1
    for (_, i), key in sorted(clause_keys(system)[0].items(), key=lambda e: e[0][::-1]):
        if (i, key, False) not in column:
            column[i, key, False] = n
            n += 1
    negated = tuple(bool(tables.negated[:, i].any()) for i in range(len(system.inputs)))
    for i, key, _ in list(column):
        if negated[i]:
            column[i, key, True] = n
            n += 1
    return groups, column, negated, n


def _parameters(system: FuzzySystem, inputs: dict, members) -> list:
    """The parameter vectors of a group's ``(input, term)`` members, in order."""
    return [
        inputs[system.inputs[i].name][system.inputs[i].terms[k].name]
        for i, k in members
    ]


def degrees(system: FuzzySystem, inputs: dict, x):
    """The side-by-side degrees, shape ``(B, width + 2)`` (``layout``).

    Args:
        inputs: ``params.inputs``.
        x: crisp inputs, shape ``(B, n_inputs)``.
    """
    groups, column, _, _ = layout(system)
    missing = jnp.isnan(x)
    clean = jnp.where(missing, 0.0, x)
    parts = []
    for shape, members in groups:
        where = np.array([i for i, _ in members])
        blocks = _parameters(system, inputs, members)
        if shape == FUNCTION:
            t = system.inputs[members[0][0]].terms[members[0][1]]
            v = clean[:, where]
            d = evaluate_expression(t.expression.tree, blocks[0], {"x": v}, v)
            d = jnp.clip(d, 0.0, 1.0)
        else:
            d = membership(shape, clean[:, where], jnp.stack(blocks, axis=-1))
        parts.append(jnp.where(~missing[:, where] & ~jnp.isnan(d), d, 0.0))
    plain = parts[0] if len(parts) == 1 else jnp.concatenate(parts, axis=-1)
    extra = [
        (i, key)
        for (i, key, negated), _ in sorted(column.items(), key=lambda e: e[1])
        if not negated and not isinstance(key, int)
    ]
    if extra:  # hedged clauses (a hedge of 0 need not be 0: NaN still matches nothing)
        hedged = [hedges.apply(h, plain[:, column[i, k, False]]) for i, (k, h) in extra]
        hedged = jnp.stack(hedged, axis=-1)
        nan = missing[:, np.array([i for i, _ in extra])]
        plain = jnp.concatenate([plain, jnp.where(nan, 0.0, hedged)], axis=-1)
    negated = [
        (i, key) for (i, key, n), _ in sorted(column.items(), key=lambda e: e[1]) if n
    ]
    blocks = [plain]
    if negated:  # (NOT of a NaN input is 0, as the input itself)
        source = np.array([column[i, key, False] for i, key in negated])
        nan = missing[:, np.array([i for i, _ in negated])]
        blocks.append(jnp.where(nan, 0.0, 1.0 - plain[:, source]))
    B = x.shape[0]
    blocks += [jnp.ones((B, 1), x.dtype), jnp.zeros((B, 1), x.dtype)]
    return jnp.concatenate(blocks, axis=1)


@lru_cache(maxsize=16)
def clause_columns(system: FuzzySystem) -> np.ndarray:
    """Static ``columns[r, c]``: the column (in ``degrees``) of rule ``r``'s ``c``-th
    clause, in input order, padded with the neutral column of the rule's connective
    (ones for AND, zeros for OR)."""
    tables = system.tables
    clauses = clause_keys(system)[0]
    _, column, _, width = layout(system)
    ones, zeros = width, width + 1
    tested = tables.antecedent >= 0
    size = max(1, int(tested.sum(1).max()) if system.n_rules else 1)
    columns = np.where(tables.is_or[:, None], zeros, ones).astype(np.int32)
    columns = np.repeat(columns, size, axis=1)
    for r in range(system.n_rules):
        for c, i in enumerate(np.flatnonzero(tested[r])):
            key = clauses.get((r, int(i)), int(tables.antecedent[r, i]))
            columns[r, c] = column[int(i), key, bool(tables.negated[r, i])]
    return columns


def gaussian_logs(system: FuzzySystem, inputs: dict, x):
    """The exact logs of the Gaussian terms' degrees, ``-((x - mean) / sigma)^2 / 2``,
    for the products of degrees in log space (``fuzzyjax.log_firing``), where the
    degree itself underflows to 0: per group of Gaussian terms (``layout``),
    ``(first column, log, positive)``, the last two of shape ``(B, n)``, ``n`` its
    consecutive columns. ``positive`` is false for a NaN input, beyond ``LOG_REACH``
    sigmas (an infinite input too) and off the mean of a Gaussian narrower than
    ``min_width`` (a spike, whose degree is 0 or 1 in ``degrees``)."""
    groups, column, _, _ = layout(system)
    result = []
    for shape, members in groups:
        if shape != "gaussian":
            continue
        where = np.array([i for i, _ in members])
        p = jnp.stack(_parameters(system, inputs, members), axis=-1)
        mean, sigma = p[0], jnp.abs(p[1])
        v = x[:, where]
        missing = jnp.isnan(v)
        d = jnp.where(missing, 0.0, v) - mean
        wide = sigma > min_width(v, sigma)
        safe = jnp.where(wide, sigma, 1.0)
        near = ~missing & wide & (jnp.abs(d) < LOG_REACH * safe)  # (not for inf)
        # (the C export computes the same operations: d times the reciprocal)
        t = jnp.where(near, d, 0.0) * (1.0 / safe)
        log = -0.5 * (t * t)
        result.append((column[members[0][0], members[0][1], False], log, near))
    return result
