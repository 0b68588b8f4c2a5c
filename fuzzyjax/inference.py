"""Inference: fuzzification, rule firing, implication, aggregation, defuzzification.

``evaluate(system, params, x)`` maps crisp inputs ``x[..., n_inputs]`` to crisp outputs
``y[..., n_outputs]`` over any leading batch shape. It is jitted (the system is static),
works under ``jax.vmap`` and ``jax.grad`` with respect to every parameter, and never
returns NaN for finite inputs.

For Mamdani systems with ``max`` aggregation (any implication) or ``sum`` aggregation
with ``product`` implication, the firing strengths are first aggregated per consequent
set, which is exact and replaces the rules by the (usually far fewer) output terms
before anything touches the output grid. Large batches run in chunks that stay in
cache.

NaN inputs: a NaN input matches no term, not even a negated one, so rules that test it
do not fire (with ``or``, its other clauses still can); where no rule fires the output
is the default. The outputs are therefore never NaN.
"""

from __future__ import annotations

from functools import partial
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from . import defuzzify as dz
from . import operators as op
from .membership import membership
from .system import FuzzySystem, Params

# Rows per chunk for large batches: the (chunk, terms, grid) work stays in cache.
CHUNK = 2048


def _check_input(system: FuzzySystem, x):
    x = jnp.asarray(x)
    n = len(system.inputs)
    if x.ndim == 0 or x.shape[-1] != n:
        raise ValueError(
            f"x must have shape (..., {n}) with x[..., i] = "
            f"{', '.join(system.input_names)}; got shape {x.shape}"
        )
    if not jnp.issubdtype(x.dtype, jnp.floating):
        x = x.astype(jnp.result_type(float))
    return x


def _degree_columns(system: FuzzySystem, params: Params, x):
    """Per input, per term, the degrees as ``(B,)`` columns (fused elementwise work)."""
    return [
        [membership(t.shape, x[:, i], params.inputs[v.name][t.name]) for t in v.terms]
        for i, v in enumerate(system.inputs)
    ]


def fuzzify(system: FuzzySystem, params: Params, x):
    """Degrees of each input in each of its terms.

    Args:
        x: crisp inputs, shape ``(B, n_inputs)``.

    Returns:
        A tuple with one array per input, shape ``(B, n_terms)``.
    """
    return tuple(jnp.stack(c, axis=-1) for c in _degree_columns(system, params, x))


def _strength_columns(system: FuzzySystem, params: Params, x):
    """Weighted firing strength of every rule, as ``R`` columns of shape ``(B,)``.

    Columns rather than a ``(B, R)`` array: every rule's clauses are static slices, so
    the whole computation is one fused elementwise pass with no gathers.
    """
    tables = system.tables
    degrees = _degree_columns(system, params, x)
    missing = [jnp.isnan(x[:, i]) for i in range(len(system.inputs))]
    weights = jnp.clip(params.rule_weights, 0.0, 1.0)
    columns = []
    for r in range(system.n_rules):
        is_or = bool(tables.is_or[r])
        strength = None
        for i, k in enumerate(tables.antecedent[r]):
            if k < 0:
                continue  # don't care
            m = degrees[i][k]
            if tables.negated[r, i]:
                m = 1.0 - m
            m = jnp.where(missing[i], 0.0, m)
            if strength is None:
                strength = m
            elif is_or:
                strength = (
                    jnp.maximum(strength, m)
                    if system.or_method == "max"
                    else strength + m - strength * m
                )
            else:
                strength = (
                    jnp.minimum(strength, m)
                    if system.and_method == "min"
                    else strength * m
                )
        columns.append(strength * weights[r])
    return columns


def _rule_strengths(system: FuzzySystem, params: Params, x):
    """Weighted firing strength of every rule, shape ``(B, R)``."""
    return jnp.stack(_strength_columns(system, params, x), axis=-1)


def _output_grid(system: FuzzySystem, o: int, dtype):
    var = system.outputs[o]
    return dz.grid(var.universe, system.resolution, system.grid).astype(dtype)


def _term_grid(system: FuzzySystem, params: Params, o: int, z):
    """Every term of output ``o`` sampled on its grid, shape ``(J, G)``."""
    var = system.outputs[o]
    return jnp.stack(
        [membership(t.shape, z, params.outputs[var.name][t.name]) for t in var.terms]
    )


def _preaggregates(system: FuzzySystem) -> bool:
    return system.aggregation == "max" or (
        system.aggregation == "sum" and system.implication == "product"
    )


def _aggregated_set(system: FuzzySystem, params: Params, strength, o: int, z):
    """The aggregated output set of output ``o`` on its grid, shape ``(B, G)``.

    Args:
        strength: the rules' strength columns (``_strength_columns``).

    A static loop of elementwise operations on ``(B, G)`` arrays, which XLA fuses into
    one pass over the grid.
    """
    consequent = system.tables.consequent[:, o]
    sets = _term_grid(system, params, o, z)  # (J, G)
    if _preaggregates(system):
        # One strength per consequent set: the max (or sum) over the rules naming it.
        pairs = []
        for j in range(sets.shape[0]):
            rules = np.flatnonzero(consequent == j)
            if rules.size:
                alpha = strength[rules[0]]
                for r in rules[1:]:
                    alpha = (
                        jnp.maximum(alpha, strength[r])
                        if system.aggregation == "max"
                        else alpha + strength[r]
                    )
                pairs.append((alpha, sets[j]))
    else:
        pairs = [
            (strength[r], sets[consequent[r]]) for r in np.flatnonzero(consequent >= 0)
        ]
    if not pairs:
        return jnp.zeros((strength[0].shape[0], z.shape[0]), z.dtype)
    # Materialise the strengths and the sampled sets before the grid loop: without
    # the barrier XLA fuses the rule evaluation and the membership functions into it
    # and recomputes them at every (input, grid point).
    alphas, sets_used = zip(*pairs, strict=True)
    alphas, sets_used = jax.lax.optimization_barrier(
        (jnp.stack(alphas, axis=-1), jnp.stack(sets_used))
    )
    pairs = [(alphas[:, k], sets_used[k]) for k in range(len(pairs))]
    agg = None
    for a, mu in pairs:
        implied = op.implication(system.implication, a[:, None], mu[None, :])
        if agg is None:
            agg = implied
        elif system.aggregation == "max":
            agg = jnp.maximum(agg, implied)
        elif system.aggregation == "sum":
            agg = agg + implied
        else:
            agg = agg + implied - agg * implied
    return agg


def _sugeno_output(system: FuzzySystem, params: Params, x, strength, o: int):
    var = system.outputs[o]
    consequent = system.tables.consequent[:, o]
    used = np.flatnonzero(consequent >= 0)
    x_safe = jnp.where(jnp.isnan(x), 0.0, x)
    values = []
    for t in var.terms:
        p = params.outputs[var.name][t.name]
        values.append(
            jnp.broadcast_to(p[0], x.shape[:1])
            if t.shape == "constant"
            else x_safe @ p[:-1] + p[-1]
        )
    values = jnp.stack([values[consequent[r]] for r in used], axis=-1)  # (B, R_o)
    weights = jnp.stack([strength[r] for r in used], axis=-1)
    default = system.default_values()[o]
    return dz.SUGENO[system.defuzzifier](weights, values, default)


def _evaluate_rows(system: FuzzySystem, params: Params, x):
    strength = _strength_columns(system, params, x)
    outputs = []
    for o in range(len(system.outputs)):
        if system.kind == "sugeno":
            outputs.append(_sugeno_output(system, params, x, strength, o))
            continue
        z = _output_grid(system, o, x.dtype)
        agg = _aggregated_set(system, params, strength, o, z)
        default = system.default_values()[o]
        outputs.append(dz.MAMDANI[system.defuzzifier](agg, z, default))
    return jnp.stack(outputs, axis=-1)


def _chunked(fn, x, chunk: int = CHUNK):
    """Apply a row-wise ``fn`` to ``x`` of shape ``(B, n)`` in chunks of ``chunk``."""
    B = x.shape[0]
    if B <= chunk:
        return fn(x)
    n_chunks = -(-B // chunk)
    padded = jnp.concatenate(
        [x, jnp.zeros((n_chunks * chunk - B, x.shape[1]), x.dtype)]
    )
    out = jax.lax.map(fn, padded.reshape(n_chunks, chunk, x.shape[1]))
    return out.reshape(n_chunks * chunk, *out.shape[2:])[:B]


@jax.jit
def evaluate(system: FuzzySystem, params: Params, x):
    """Crisp outputs of ``system`` with ``params`` at inputs ``x``.

    Args:
        system: the static system.
        params: its parameters (``system.init_params()`` or tuned ones).
        x: inputs, shape ``(..., n_inputs)``, in the order of ``system.inputs``.

    Returns:
        Outputs, shape ``(..., n_outputs)``, in the order of ``system.outputs``.
    """
    system.check_params(params)
    x = _check_input(system, x)
    batch = x.shape[:-1]
    rows = x.reshape(-1, x.shape[-1])
    y = _chunked(partial(_evaluate_rows, system, params), rows)
    return y.reshape(*batch, len(system.outputs))


@jax.jit
def firing_strengths(system: FuzzySystem, params: Params, x):
    """Each rule's weighted firing strength, shape ``(..., n_rules)``.

    The antecedent degree (t-norm or s-norm of its clauses) times the rule's weight:
    the value that clips (or scales) the rule's consequent sets.
    """
    system.check_params(params)
    x = _check_input(system, x)
    rows = x.reshape(-1, x.shape[-1])
    s = _rule_strengths(system, params, rows)
    return s.reshape(*x.shape[:-1], system.n_rules)


class OutputSets(NamedTuple):
    """Aggregated output sets sampled on their grids.

    Attributes:
        grid: sample points, shape ``(n_outputs, resolution)``.
        membership: aggregated degrees, shape ``(..., n_outputs, resolution)``.
    """

    grid: jax.Array
    membership: jax.Array


@jax.jit
def aggregated_output(system: FuzzySystem, params: Params, x) -> OutputSets:
    """The aggregated (implied and combined) output set of each output (Mamdani)."""
    if system.kind != "mamdani":
        raise ValueError("aggregated_output needs a Mamdani system")
    system.check_params(params)
    x = _check_input(system, x)
    rows = x.reshape(-1, x.shape[-1])
    strength = _strength_columns(system, params, rows)
    grids, sets = [], []
    for o in range(len(system.outputs)):
        z = _output_grid(system, o, rows.dtype)
        grids.append(z)
        sets.append(_aggregated_set(system, params, strength, o, z))
    membership_ = jnp.stack(sets, axis=1)
    return OutputSets(
        jnp.stack(grids), membership_.reshape(*x.shape[:-1], *membership_.shape[1:])
    )
