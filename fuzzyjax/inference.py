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


def fuzzify(system: FuzzySystem, params: Params, x):
    """Degrees of each input in each of its terms.

    Args:
        x: crisp inputs, shape ``(B, n_inputs)``.

    Returns:
        A tuple with one array per input, shape ``(B, n_terms)``.
    """
    degrees = []
    for i, var in enumerate(system.inputs):
        xi = x[:, i]
        mu = jnp.stack(
            [membership(t.shape, xi, params.inputs[var.name][t.name]) for t in var.terms],
            axis=-1,
        )
        degrees.append(mu)
    return tuple(degrees)


def _rule_strengths(system: FuzzySystem, params: Params, x):
    """Weighted firing strength of every rule, shape ``(B, R)``."""
    tables = system.tables
    degrees = fuzzify(system, params, x)
    dont_care = tables.antecedent < 0
    fill = np.where(tables.is_or[:, None], 0.0, 1.0)  # neutral element per rule
    columns = []
    for i, mu in enumerate(degrees):
        m = mu[:, np.maximum(tables.antecedent[:, i], 0)]  # (B, R)
        m = jnp.where(tables.negated[:, i], 1.0 - m, m)
        m = jnp.where(jnp.isnan(x[:, i : i + 1]), 0.0, m)
        columns.append(jnp.where(dont_care[:, i], fill[:, 0], m))
    m = jnp.stack(columns, axis=-1)  # (B, R, n_inputs)
    if tables.is_or.all():
        strength = op.disjunction(system.or_method, m)
    elif not tables.is_or.any():
        strength = op.conjunction(system.and_method, m)
    else:
        strength = jnp.where(
            tables.is_or,
            op.disjunction(system.or_method, m),
            op.conjunction(system.and_method, m),
        )
    weights = jnp.clip(params.rule_weights, 0.0, 1.0)
    return strength * weights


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
    """The aggregated output set of output ``o`` on its grid, shape ``(B, G)``."""
    consequent = system.tables.consequent[:, o]
    sets = _term_grid(system, params, o, z)  # (J, G)
    if _preaggregates(system):
        J = sets.shape[0]
        mask = consequent[None, :] == np.arange(J)[:, None]  # (J, R)
        if system.aggregation == "max":
            alpha = jnp.max(jnp.where(mask, strength[:, None, :], 0.0), axis=-1)
        else:
            alpha = strength @ mask.T.astype(strength.dtype)
        if system.aggregation == "sum":  # product implication: a linear map
            return alpha @ sets
        implied = op.implication(system.implication, alpha[:, :, None], sets[None])
        return jnp.max(implied, axis=1)
    used = np.flatnonzero(consequent >= 0)
    implied = op.implication(
        system.implication, strength[:, used, None], sets[consequent[used]][None]
    )
    return op.aggregation(system.aggregation, implied, axis=1)


def _sugeno_output(system: FuzzySystem, params: Params, x, strength, o: int):
    var = system.outputs[o]
    consequent = system.tables.consequent[:, o]
    used = np.flatnonzero(consequent >= 0)
    x_safe = jnp.where(jnp.isnan(x), 0.0, x)
    values = []
    for t in var.terms:
        p = params.outputs[var.name][t.name]
        values.append(jnp.broadcast_to(p[0], x.shape[:1]) if t.shape == "constant"
                      else x_safe @ p[:-1] + p[-1])
    values = jnp.stack(values, axis=-1)[:, consequent[used]]  # (B, R_o)
    default = system.default_values()[o]
    return dz.SUGENO[system.defuzzifier](strength[:, used], values, default)


def _evaluate_rows(system: FuzzySystem, params: Params, x):
    strength = _rule_strengths(system, params, x)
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
    padded = jnp.concatenate([x, jnp.zeros((n_chunks * chunk - B, x.shape[1]), x.dtype)])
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
    strength = _rule_strengths(system, params, rows)
    grids, sets = [], []
    for o in range(len(system.outputs)):
        z = _output_grid(system, o, rows.dtype)
        grids.append(z)
        sets.append(_aggregated_set(system, params, strength, o, z))
    membership_ = jnp.stack(sets, axis=1)
    return OutputSets(
        jnp.stack(grids), membership_.reshape(*x.shape[:-1], *membership_.shape[1:])
    )
