"""Rule firing for large rule bases (Section 3.2): matrix products and segment
reductions instead of operations written out rule by rule.

``firing.activations`` writes every rule's clauses out (fast to run, but its program
grows with the rule count: a 2,401-rule file took minutes to compile). From
``LARGE`` rules on, ``fj.evaluate`` takes the same function in matrix form: per
input, an exact one-hot product picks each rule's clause (``firing.rule_strengths``:
``d``, ``1 - d`` for NOT, or the connective's neutral element); per output, one
segment reduction combines the rules that share a consequent set. The program's
size then depends on the number of inputs and outputs only, and the values are those
of the unrolled form (the same operations on the same numbers). (Mamdani systems
whose rules are not combined per consequent set before implication, min
implication with sum or probor aggregation, still imply each rule on the grid one
by one.)
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from .activation import activate
from .firing import _concluded, items, preaggregates, rule_strengths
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


def activations(system: FuzzySystem, inputs: dict, weights, x):
    """``firing.activations`` for large rule bases (same arguments and values)."""
    strength = activate(system.activation, rule_strengths(system, inputs, weights, x))
    return tuple(
        combine(system, o, _concluded(system, o, strength))
        if items(system, o)
        else x[:, :0]
        for o in range(len(system.outputs))
    )
