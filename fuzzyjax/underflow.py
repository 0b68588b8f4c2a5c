"""Mamdani outputs where every rule fires below the dtype's range, in log space.

Far from every centre of narrow Gaussian sets each degree is far below the smallest
normal number (``exp(-87)`` in float32): with ``min`` AND a rule of two such clauses
fires at, say, ``1e-77``, which float32 flushes to 0. Where every rule of an output
does, its aggregated set is 0 and the output becomes its default, where MATLAB's
doubles still give the centroid of the sets clipped at those tiny levels.

For such a row, the aggregated set is taken in log space: each rule's log strength
(the minimum or the sum of its clauses' log degrees, Gaussians' exactly:
``-((x - mean) / sigma)^2 / 2``; for an OR rule the largest of them), the
implied sets' logs (``min(log a, log mu)`` for ``min`` implication, ``log a + log
mu`` for ``product``), their maximum (``max`` aggregation) or log-sum-exp (the
s-norms that add tiny degrees: ``sum``, ``probor``, the bounded, normalised,
Einstein and Hamacher sums), and the set relative to its largest sample, ``exp(L -
max L)``. Every Mamdani defuzzifier is invariant to that common scale, so the
output is the one the exact set gives.

It applies (``applies``, static) to Mamdani outputs with a rule that may fire below
that range on the inputs' universes (a Gaussian clause narrow for its universe),
``min`` or ``product`` AND and implication, general activation, no
hedges, complements or chained rules and at most ``MAX_ITEMS`` sets to imply, whose
activations are neither taken relative to their largest already
(``fuzzyjax.log_firing``) nor tabulated. The rows it replaces are those whose
largest activation is below ``THRESHOLD`` times the smallest normal number (where
nothing fires at all it gives the default too). As in MATLAB's doubles, a rule
whose strength is below the smallest positive double (``exp(-744.4)``, ``FLOOR``)
does not fire, in float32 and float64 alike. It runs in a ``jax.lax.cond`` branch,
only for a batch where such a row exists (one predicate for the batch, also under
``jax.vmap``); elsewhere the results are those of the output's own path, bit for
bit.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np
from jax.scipy.special import logsumexp

from . import defuzzify as dz
from . import firing, log_firing, prepared, tabulated
from .closed_form.envelope import everywhere
from .system import FuzzySystem, Params

MAX_LIKE = ("max", "nilpotent_maximum")
SUM_LIKE = (
    "sum",
    "probor",
    "bounded_sum",
    "normalized_sum",
    "einstein_sum",
    "hamacher_sum",
)
# A row whose largest activation is below THRESHOLD times the dtype's smallest
# normal number is taken in log space: above it every clipped level is a normal
# number with 24 bits to spare.
THRESHOLD = 2.0**24
# At most this many items (sets to imply; one per rule where the rules of a set are
# not combined first): the branch holds every item's implied set on the grid.
MAX_ITEMS = 256
FLOOR = log_firing.FLOOR  # a rule below the smallest positive double does not fire


def applies(system: FuzzySystem, o: int, dtype=np.float32) -> bool:
    """Whether output ``o``'s rows may be taken in log space (static), in ``dtype``."""
    if (
        system.kind != "mamdani"
        or system.is_chained
        or system.activation.method != "general"
        or system.and_method not in ("min", "product")
        or system.implication not in ("min", "product")
        or system.aggregation not in MAX_LIKE + SUM_LIKE
        or system.has_complements(o)
        or any(r.hedges or r.consequent_hedges for r in system.rules)
        or (system.tables.is_or.any() and system.or_method != "max")
        or log_firing.applies(system)
        or tabulated.applies(system, o)
        or not 0 < len(firing.items(system, o)) <= MAX_ITEMS
    ):
        return False
    return _can_underflow(system, o, dtype)


def _lowest_log(term, universe) -> float:
    """The lowest log of ``term``'s degree on ``universe`` (0 but for a Gaussian,
    whose degree alone falls below the dtype's range)."""
    if term.shape != "gaussian":
        return 0.0
    mean, sigma = term.parameters
    reach = max(abs(universe[0] - mean), abs(universe[1] - mean))
    return -0.5 * (reach / sigma) ** 2 if sigma > 0 else 0.0


def _can_underflow(system: FuzzySystem, o: int, dtype) -> bool:
    """Whether a rule of output ``o`` may fire below ``THRESHOLD`` times the smallest
    normal number of ``dtype`` for inputs in their universes (decided from the
    system's own parameters: a tuning that narrows the Gaussians far enough is not
    covered)."""
    bound = math.log(float(np.finfo(dtype).tiny) * THRESHOLD)
    lowest = {
        (v.name, t.name): _lowest_log(t, v.universe)
        for v in system.inputs
        for t in v.terms
    }
    rules = {r for _, rs in firing.items(system, o) for r in rs}
    for r in rules:
        rule = system.rules[r]
        # (NOT of a degree, 1 - d, is that small only next to a Gaussian's mean)
        logs = [0.0 if no else lowest[(v, t)] for v, t, no in rule.antecedent]
        if rule.connective == "or":
            worst = max(logs)  # (the maximum of the degrees is above each one)
        elif system.and_method == "min":
            worst = min(logs)
        else:
            worst = sum(logs)
        if worst < bound:
            return True
    return False


def _negative(dtype):
    """A log below every log of a degree that matters, finite (no ``inf - inf``)."""
    return jnp.asarray(-1e30, dtype)


def _log_sets(system: FuzzySystem, params: Params, o: int, z):
    """The logs of output ``o``'s items' sets on the grid, ``(n_items, G)``
    (Gaussians exactly; ``_negative`` where a set is 0)."""
    var = system.outputs[o]
    plan = firing.items(system, o)
    block = params.outputs[var.name]
    degrees = firing.sample_terms(var, block, z)[0]
    sets = firing.concluded_sets(var, degrees, plan)
    neg = _negative(z.dtype)
    logs = jnp.where(sets > 0, log_firing.safe_log(sets), neg)
    rows = []
    for p, (k, _) in enumerate(plan):
        term = var.terms[k]
        if term.shape == "gaussian":
            mean, sigma = block[term.name][0], jnp.abs(block[term.name][1])
            ok = sigma > 0
            t = (z - mean) / jnp.where(ok, sigma, 1.0)
            rows.append(jnp.where(ok, -0.5 * t * t, logs[p]))
        else:
            rows.append(logs[p])
    return jnp.stack(rows)


def _combine(values, axis, add: bool):
    """Max or log-sum-exp of logs along ``axis`` (``_negative`` stays far below)."""
    return logsumexp(values, axis=axis) if add else jnp.max(values, axis=axis)


def log_space_output(system: FuzzySystem, params: Params, x, o: int):
    """Output ``o`` of rows ``x`` ``(B, n_inputs)`` from its aggregated set in log
    space (see the module docstring), shape ``(B,)``."""
    dtype = x.dtype
    neg = _negative(dtype)
    strength, fired = log_firing.log_strengths(
        system, params.inputs, params.rule_weights, x, system.and_method
    )
    # (fired is false below FLOOR: as in MATLAB's doubles)
    strength = jnp.where(fired, strength, neg)  # (B, R)
    plan = firing.items(system, o)
    add = system.aggregation in SUM_LIKE
    # Rules sharing an item (firing.preaggregates): their maximum, or their sum
    # where the implication is the product and the aggregation the sum.
    summed = system.aggregation == "sum" and system.implication == "product"
    activation = jnp.stack(
        [_combine(strength[:, np.array(rules)], -1, summed) for _, rules in plan],
        axis=-1,
    )  # (B, n_items)
    z = prepared.output_points(system, o, dtype)
    sets = _log_sets(system, params, o, z)  # (n_items, G)
    a = activation[:, :, None]
    implied = jnp.minimum(a, sets) if system.implication == "min" else a + sets
    log_set = _combine(jnp.maximum(implied, neg), 1, add)  # (B, G)
    peak = jax.lax.stop_gradient(jnp.max(log_set, axis=-1, keepdims=True))
    fires = peak[:, 0] > 0.5 * neg
    relative = jnp.exp(jnp.minimum(log_set - peak, 0.0))
    default = system.default_values()[o]
    value = dz.MAMDANI[system.defuzzifier_of(o)](relative, z, default)
    return jnp.where(fires, value, jnp.asarray(default, dtype))


def where_underflowed(
    system: FuzzySystem, params: Params, x, o: int, activation, value
):
    """``value`` ``(B,)``, with the rows whose largest activation (``activation``,
    ``(B, n_items)``) is below the threshold taken in log space."""
    tiny = jnp.finfo(x.dtype).tiny * THRESHOLD
    low = jnp.max(activation, axis=-1) < tiny
    none = everywhere(jax.lax.stop_gradient(~jnp.any(low)))

    def in_log_space(value):
        return jnp.where(low, log_space_output(system, params, x, o), value)

    return jax.lax.cond(none, lambda value: value, in_log_space, value)
