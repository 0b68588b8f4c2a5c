"""Rule-base reduction as the paper does it with its GA (Section 3.2).

The candidate rules are every combination of one term per input (``r = h_1 x h_2 x
...``, 25 for the paper's controller). A chromosome gives every candidate rule a
weight ``w_m^i`` in ``{0, 1}`` for each term ``m`` of each output: which consequents
the rule keeps. Per rule and output:

- no weight set: the rule gives that output nothing;
- one: that consequent is kept;
- two or more: they are merged into one, the paper's rule: the mean ``V_N`` of the
  kept consequents' centres (``term_centres``: a triangle's peak) is taken and
  the output term with the highest membership at ``V_N`` is chosen, which for the
  evenly spaced triangles of the paper is the term whose centre is nearest
  ``V_N`` (``merge_index``; ties go to the first term). The paper writes
  ``V_N = 1/2 sum Z_Ci``, the mean for two consequents; the mean is used for any
  number.

A rule with no consequent on any output is removed; the others are *active*.

To evaluate a whole population of chromosomes in one vmapped call, the candidate
system (``RuleCandidates.system``) has one single-output rule per candidate rule,
output and term, and a chromosome becomes 0/1 rule weights (the merged consequent
of each rule and output gets weight 1). A rule of weight 0 adds nothing (for any
implication and aggregation, and in a Takagi-Sugeno weighted average), so this
system gives exactly the same outputs as the reduced rule base
(``reduced_system``), which is an ordinary, smaller ``fuzzyjax.FuzzySystem``
(``unreducible`` names the systems where that fails: activations that pick rules by
rank or divide by the strengths' sum, Takagi-Sugeno consequents other than
constants, whose values are their centres).

``holes`` lists the cells of the input term grid where a rule base fires no rule for
an output (there the output is its default): what a reduction selected on some
paths leaves uncovered elsewhere.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace
from typing import NamedTuple

import jax.numpy as jnp
import numpy as np

import fuzzyjax as fj
from fuzzyjax.firing import sample_terms

from .reducible import unreducible as unreducible


def term_centres(variable, block: dict, samples: int = 2001):
    """The centre of every term of an output variable: the middle of its core.

    A triangle's centre is its peak, a trapezoid's the middle of its plateau
    (clipped to the universe, for shoulders); any other shape's is the middle of
    the points of highest membership on a grid of the universe.

    Args:
        variable: a ``fuzzyjax.Variable``.
        block: its parameters ``{term: vector}`` (traced or not).
        samples: grid points on the universe, for the other shapes.

    Returns:
        ``(n_terms,)`` centres.
    """
    lo, hi = variable.universe
    z = jnp.linspace(lo, hi, samples)
    out = []
    sampled = None  # every term's degrees on z (any shape, fuzzylite's functions too)
    for k, t in enumerate(variable.terms):
        p = jnp.asarray(block[t.name])
        if t.shape == "triangle":
            c = p[1]
        elif t.shape == "constant":  # (a Takagi-Sugeno consequent)
            c = p[0]
        elif t.shape == "trapezoid":
            c = 0.5 * (jnp.clip(p[1], lo, hi) + jnp.clip(p[2], lo, hi))
        else:
            if sampled is None:
                degrees, order = sample_terms(variable, block, z)
                sampled = degrees[:, np.argsort(order)]
            mu = sampled[:, k]
            core = mu >= jnp.max(mu) - 1e-6
            c = 0.5 * (
                jnp.min(jnp.where(core, z, hi)) + jnp.max(jnp.where(core, z, lo))
            )
        out.append(c)
    return jnp.stack(out)


def merge_index(kept, centres):
    """The consequent a rule keeps on one output (the paper's merge rule).

    Args:
        kept: ``(..., T)`` booleans, the consequents the rule keeps.
        centres: ``(T,)`` the terms' centres.

    Returns:
        ``(...)`` int32: ``-1`` when nothing is kept, the term itself when one is,
        otherwise the term whose centre is nearest the mean of the kept centres
        (the first such term on a tie).
    """
    kept = jnp.asarray(kept, bool)
    centres = jnp.asarray(centres)
    count = jnp.sum(kept, axis=-1)
    mean = jnp.sum(jnp.where(kept, centres, 0.0), axis=-1) / jnp.maximum(count, 1)
    nearest = jnp.argmin(jnp.abs(centres - mean[..., None]), axis=-1)
    return jnp.where(count > 0, nearest, -1).astype(jnp.int32)


@dataclass(frozen=True)
class RuleCandidates:
    """The candidate rules of a system's inputs and outputs (static).

    Attributes:
        base: the system whose variables and operators are used.
        antecedents: per candidate rule, one term name per input.
        system: the candidate system: for each candidate rule, output and term, a
            single-output rule, in that order (weights from ``rule_weights``).
    """

    base: fj.FuzzySystem
    antecedents: tuple[tuple[str, ...], ...]
    system: fj.FuzzySystem

    @property
    def num_rules(self) -> int:
        """Number of candidate rules ``r``."""
        return len(self.antecedents)

    @property
    def term_counts(self) -> tuple[int, ...]:
        """Terms per output."""
        return tuple(len(v.terms) for v in self.base.outputs)

    @property
    def num_genes(self) -> int:
        """Chromosome length: ``r`` times the total number of output terms."""
        return self.num_rules * sum(self.term_counts)

    def split(self, chromosome):
        """Per output, the ``(..., r, T_o)`` block of a ``(..., L)`` chromosome."""
        c = jnp.asarray(chromosome)
        rows = c.reshape(*c.shape[:-1], self.num_rules, sum(self.term_counts))
        edges = np.cumsum((0, *self.term_counts))
        return [rows[..., a:b] for a, b in itertools.pairwise(edges)]

    def centres(self, params: fj.Params):
        """Per output, the centres of its terms under ``params``."""
        return [term_centres(v, params.outputs[v.name]) for v in self.base.outputs]

    def table(self, chromosome, params: fj.Params):
        """The merged consequent of every rule and output, ``(..., r, n_outputs)``
        int32 (``-1``: none)."""
        return jnp.stack(
            [
                merge_index(block, c)
                for block, c in zip(
                    self.split(chromosome), self.centres(params), strict=True
                )
            ],
            axis=-1,
        )

    def rule_weights(self, chromosome, params: fj.Params):
        """The candidate system's 0/1 rule weights for a chromosome, ``(..., L)``."""
        table = self.table(chromosome, params)
        parts = [
            table[..., o, None] == jnp.arange(t) for o, t in enumerate(self.term_counts)
        ]
        weights = jnp.concatenate(parts, axis=-1)  # (..., r, sum T)
        dtype = params.rule_weights.dtype
        return weights.reshape(*weights.shape[:-2], -1).astype(dtype)

    def candidate_params(self, chromosome, params: fj.Params) -> fj.Params:
        """Parameters of ``system`` for a chromosome (variables from ``params``)."""
        return fj.Params(
            params.inputs, params.outputs, self.rule_weights(chromosome, params)
        )

    def active(self, chromosome):
        """Whether each candidate rule keeps any consequent, ``(..., r)``."""
        return jnp.any(
            jnp.concatenate(self.split(chromosome), axis=-1).astype(bool), axis=-1
        )

    def num_active(self, chromosome):
        """Number of rules that are not removed, ``(...)``."""
        return jnp.sum(self.active(chromosome), axis=-1)

    def chromosome_of(self, system: fj.FuzzySystem):
        """The chromosome of an existing rule base of the same variables.

        Every rule must test every input once, without negation, with AND.

        Raises:
            ValueError: naming a rule that is not a candidate rule.
        """
        index = {a: i for i, a in enumerate(self.antecedents)}
        offsets = np.cumsum((0, *self.term_counts))
        outputs = {v.name: o for o, v in enumerate(self.base.outputs)}
        genes = np.zeros((self.num_rules, offsets[-1]), bool)
        inputs = self.base.input_names
        for k, rule in enumerate(system.rules):
            terms = {v: t for v, t, neg in rule.antecedent if not neg}
            key = tuple(terms.get(v) for v in inputs)
            if (
                rule.connective != "and"
                or len(rule.antecedent) != len(inputs)
                or key not in index
                or rule.complemented
            ):
                raise ValueError(
                    f"rule {k + 1} ({rule}) is not a candidate rule: it must test "
                    f"every input ({', '.join(inputs)}) with 'and' and no 'not', and "
                    "conclude sets, not their complements"
                )
            for var, term in rule.consequent:
                o = outputs[var]
                t = self.base.outputs[o].term_index(term)
                genes[index[key], offsets[o] + t] = True
        return jnp.asarray(genes.reshape(-1))

    def reduced_system(self, chromosome, params: fj.Params, name=None):
        """The reduced rule base as a ``fuzzyjax.FuzzySystem`` and its parameters.

        Args:
            chromosome: ``(L,)`` bits (concrete).
            params: the variables' parameters (a ``base``-shaped ``Params``).
            name: the new system's name (default: the base's with ``_reduced``).

        Returns:
            ``(system, params)``: one rule per active candidate rule, its
            consequents merged; ``params`` has ``params``' variables and weight 1
            for every rule.

        Raises:
            ValueError: when no rule is active (a system needs one rule).
        """
        table = np.asarray(self.table(jnp.asarray(chromosome), params))
        rules = []
        for a, row in zip(self.antecedents, table, strict=True):
            consequent = tuple(
                (v.name, v.terms[int(k)].name)
                for v, k in zip(self.base.outputs, row, strict=True)
                if k >= 0
            )
            if consequent:
                antecedent = tuple(
                    (v.name, t, False) for v, t in zip(self.base.inputs, a, strict=True)
                )
                rules.append(fj.Rule(antecedent, consequent))
        if not rules:
            raise ValueError("the chromosome removes every rule")
        system = replace(
            self.base,
            rules=tuple(rules),
            name=name or f"{self.base.name}_reduced",
        )
        weights = jnp.ones((len(rules),), params.rule_weights.dtype)
        return system, fj.Params(params.inputs, params.outputs, weights)


def candidates(system: fj.FuzzySystem) -> RuleCandidates:
    """The candidate rules of ``system``'s variables (all input term combinations).

    Raises:
        ValueError: for a system whose reduced rule bases 0/1 weights of
            single-output rules would not reproduce exactly (``unreducible``).
    """
    reason = unreducible(system)
    if reason is not None:
        raise ValueError(f"rule-base reduction: {reason}")
    antecedents = tuple(itertools.product(*(v.term_names for v in system.inputs)))
    rules = []
    for a in antecedents:
        antecedent = tuple(
            (v.name, t, False) for v, t in zip(system.inputs, a, strict=True)
        )
        for v in system.outputs:
            for t in v.term_names:
                rules.append(fj.Rule(antecedent, ((v.name, t),)))
    candidate = replace(system, rules=tuple(rules), name=f"{system.name}_candidates")
    return RuleCandidates(system, antecedents, candidate)


class Hole(NamedTuple):
    """A cell of the input term grid where no rule fires for some outputs.

    Attributes:
        terms: ``(input, term)`` for every input (the cell).
        outputs: the outputs that no rule concludes there (each takes its default
            value, ``FuzzySystem.default_values``).
    """

    terms: tuple[tuple[str, str], ...]
    outputs: tuple[str, ...]


# Cells of the input term grid that ``holes`` checks at the most.
MAX_CELLS = 100_000


def holes(system: fj.FuzzySystem, params: fj.Params) -> tuple[Hole, ...]:
    """The cells of the input term grid at whose core no rule fires for an output.

    A cell is one term per input (a candidate rule's antecedent); its core puts
    every input at the centre of its term (``term_centres``). Where no rule that
    concludes an output fires, that output is its default: a reduced rule base
    with such a hole can track the paths it was selected on and fail once the
    plant leaves them (noise, another path). Only the cores are checked; a rule
    base complete there may still leave gaps between them where its sets do not
    overlap.

    Args:
        system: any ``fuzzyjax.FuzzySystem``.
        params: its parameters.

    Returns:
        The holes in the order of the cells (the first input's terms slowest). An
        input without terms (read only by Sugeno consequents) is at its universe's
        midpoint in every cell.

    Raises:
        ValueError: when the grid has more than ``MAX_CELLS`` cells.
    """
    graded = [i for i, v in enumerate(system.inputs) if v.terms]
    counts = [len(system.inputs[i].terms) for i in graded]
    cells = int(np.prod(counts))
    if cells > MAX_CELLS:
        raise ValueError(
            f"the input term grid of {system.name!r} has {cells} cells; holes checks "
            f"at most {MAX_CELLS}"
        )
    index = np.array(list(itertools.product(*map(range, counts))), np.int64)
    index = index.reshape(cells, len(graded))
    x = np.array([[v.midpoint for v in system.inputs]] * cells).reshape(cells, -1)
    for column, i in enumerate(graded):
        v = system.inputs[i]
        x[:, i] = np.asarray(term_centres(v, params.inputs[v.name]))[index[:, column]]
    dtype = jnp.asarray(params.rule_weights).dtype
    strengths = np.asarray(fj.firing_strengths(system, params, jnp.asarray(x, dtype)))
    fired = np.zeros((cells, len(system.outputs)), bool)
    for o, v in enumerate(system.outputs):
        concluding = [
            r
            for r, rule in enumerate(system.rules)
            if any(var == v.name for var, _ in rule.consequent)
        ]
        fired[:, o] = (strengths[:, concluding] > 0).any(axis=-1)
    return tuple(
        Hole(
            tuple(
                (system.inputs[i].name, system.inputs[i].terms[k].name)
                for i, k in zip(graded, cell, strict=True)
            ),
            tuple(v.name for v, ok in zip(system.outputs, row, strict=True) if not ok),
        )
        for cell, row in zip(index, fired, strict=True)
        if not row.all()
    )


def holes_record(found) -> list[dict]:
    """``holes``' result for a JSON record: ``{"inputs": {input: term}, "outputs":
    [...]}`` per hole."""
    return [{"inputs": dict(t), "outputs": list(o)} for t, o in found]


def format_holes(found) -> str:
    """``holes``' result as the reports' sentence (without its full stop)."""
    listed = "; ".join(
        "if "
        + " and ".join(f"{v} is {t}" for v, t in terms)
        + f" ({', '.join(outputs)})"
        for terms, outputs in found
    )
    return (
        "Cells of the input term grid where the reduced rule base fires no rule (at "
        "each cell's core; there the outputs named take their defaults): "
        + (listed or "every cell of the input term grid fires a rule for every output")
    )


def format_rules(system: fj.FuzzySystem) -> str:
    """The rules of ``system``, one numbered line each."""
    return "\n".join(f"{i + 1:>3}. {r}" for i, r in enumerate(system.rules))
