"""Firing intervals: the lower and upper strength of every rule, and the lower and
upper aggregated output sets on the grid."""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from .. import defuzzify as dz
from .. import firing
from ..inference import aggregate_sets
from ..system import FuzzySystem
from .footprint import _sample_bounds
from .system import Type2Params, Type2System


def _firing_rows(system: Type2System, params: Type2Params, x):
    """Lower and upper weighted strength of every rule, ``(B, R)`` each."""
    base = system.base
    tables = base.tables
    lo_and = lo_or = hi_and = hi_or = None
    for i, var in enumerate(base.inputs):
        # A NaN input matches nothing, not even a negated term (as in type-1); it is
        # replaced before sampling so that no NaN reaches the gradient.
        missing = jnp.isnan(x[:, i : i + 1])
        lo, hi = _sample_bounds(
            var,
            params.base.inputs[var.name],
            params.footprint[var.name],
            system.blur,
            jnp.where(missing[:, 0], 0.0, x[:, i]),
        )
        used = tables.antecedent[:, i] >= 0
        index = np.maximum(tables.antecedent[:, i], 0)
        negated = tables.negated[:, i]
        lo, hi = _columns(lo, index), _columns(hi, index)
        clause_lo = jnp.where(negated, 1.0 - hi, lo)
        clause_hi = jnp.where(negated, 1.0 - lo, hi)
        clause_lo = jnp.where(missing, 0.0, clause_lo)
        clause_hi = jnp.where(missing, 0.0, clause_hi)
        # Where the rule does not test this input: the connective's neutral element.
        neutral = jnp.asarray(np.where(tables.is_or, 0.0, 1.0), clause_lo.dtype)
        clause_lo = jnp.where(used, clause_lo, neutral)
        clause_hi = jnp.where(used, clause_hi, neutral)
        if lo_and is None:
            lo_and = lo_or = clause_lo
            hi_and = hi_or = clause_hi
        else:
            lo_and = firing._and(base, lo_and, clause_lo)
            hi_and = firing._and(base, hi_and, clause_hi)
            lo_or = firing._or(base, lo_or, clause_lo)
            hi_or = firing._or(base, hi_or, clause_hi)
    weights = jnp.clip(params.base.rule_weights, 0.0, 1.0)
    lower = jnp.where(tables.is_or, lo_or, lo_and) * weights
    upper = jnp.where(tables.is_or, hi_or, hi_and) * weights
    return lower, upper


def _columns(a, index: np.ndarray):
    """``a[:, index]`` for a static ``index``, as slices joined: XLA's gather by a
    constant index ran slower under the tuner's nested ``vmap``."""
    if not len(index):  # (a system without rules)
        return a[:, :0]
    return jnp.concatenate([a[:, k : k + 1] for k in index], axis=1)


def _item_activations(system: FuzzySystem, strength, o: int):
    """Activation of each item of output ``o`` (``firing.items``), ``(B, n_items)``.

    The same numbers as the type-1 forward pass: a masked max is exact in any
    order; a sum is taken rule by rule in the same order.
    """
    plan = firing.items(system, o)
    if not plan:
        return strength[:, :0]
    if not firing.preaggregates(system):
        return strength[:, np.array([rules[0] for _, rules in plan])]
    if system.aggregation == "max":
        mask = np.zeros((len(plan), system.n_rules), dtype=bool)
        for p, (_, rules) in enumerate(plan):
            mask[p, list(rules)] = True
        return jnp.max(jnp.where(mask, strength[:, None, :], 0.0), axis=-1)
    acts = []
    for _, rules in plan:
        a = strength[:, rules[0]]
        for r in rules[1:]:
            a = firing._combine(system, a, strength[:, r])
        acts.append(a)
    return jnp.stack(acts, axis=-1)


def sample_output_bounds(system: Type2System, params: Type2Params, o: int, z):
    """Lower and upper degrees of output ``o``'s terms on grid ``z``, ``(G, J)``
    each, in term order."""
    var = system.base.outputs[o]
    return _sample_bounds(
        var,
        params.base.outputs[var.name],
        params.footprint[var.name],
        system.blur,
        z,
    )


def _output_bounds(system, params, lower, upper, o, z, sampled=None):
    """Lower and upper aggregated sets of output ``o`` on grid ``z``, ``(B, G)``
    (``sampled``: ``sample_output_bounds``, or ``None`` to sample them here)."""
    base = system.base
    plan = firing.items(base, o)
    if not plan:
        empty = jnp.zeros((lower.shape[0], z.shape[0]), z.dtype)
        return empty, empty
    if sampled is None:
        sampled = sample_output_bounds(system, params, o, z)
    lo, hi = sampled
    pick = np.array([k for k, _ in plan])
    return (
        aggregate_sets(base, _item_activations(base, lower, o), lo.T[pick]),
        aggregate_sets(base, _item_activations(base, upper, o), hi.T[pick]),
    )


def _grid(system: FuzzySystem, o: int, dtype):
    var = system.outputs[o]
    return dz.grid(var.universe, system.resolution, system.grid).astype(dtype)
