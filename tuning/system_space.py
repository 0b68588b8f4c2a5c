"""The search space of any ``fuzzyjax.FuzzySystem``: every parameter, ordered.

``search_space(system, params)`` searches the membership parameters of the chosen
variables (inputs, outputs), the rule weights (in [0, 1]) and Sugeno coefficients.
Every vector of the box decodes to a valid system:

- each term is written in *natural coordinates*: its location (a triangle's peak,
  the middle of a trapezoid's core, a Gaussian's mean, a sigmoid's centre, ...)
  and non-negative gaps or spreads (a triangle's ``b - a`` and ``c - b``, a
  Gaussian's sigma, ...), so that each term's own parameter order is kept
  (``a <= b <= c``) and the sign of a slope or of a ramp's direction never flips;
- with ``keep_order=True`` the locations of a variable's terms keep the order they
  have in ``params``: the coordinate of the ``j``-th of ``m`` ordered locations is
  ``u`` in [0, 1], and the location is ``prev + (H - prev) (1 - (1 - u)^(1/m'))``
  with ``m' = m - j`` terms left (the order statistics of uniform samples, so a
  uniform vector spreads the terms evenly over the universe);
- frozen terms keep their parameters, and split the order chain at their location.

Bounds come from the universe (widths and gaps up to the span) and always contain
the initial parameters, which are the space's ``"initial"`` point. Non-finite
parameters (an open shoulder's ``-inf``) are kept as they are.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import jax.numpy as jnp
import numpy as np

import fuzzyjax as fj
from fuzzyjax.membership import SHAPES

from . import natural
from .natural import from_natural, power, root, to_natural
from .space import SearchSpace

VARY = ("inputs", "outputs", "weights")


@dataclass(frozen=True)
class _Term:
    block: str  # "inputs" or "outputs"
    variable: str
    term: str
    shape: str
    finite: tuple[int, ...]  # indices of the searched parameters
    signs: tuple[float, ...]  # sign of each extra (a slope's direction, ...)
    has_location: bool
    offset: int  # first coordinate in the vector
    size: int


@dataclass(frozen=True)
class _Run:
    lo: float
    hi: float
    keys: tuple[tuple[str, str, str], ...]  # ordered (block, variable, term)


@dataclass(frozen=True)
class SystemLayout:
    """The static map between vectors and a system's parameters."""

    terms: tuple[_Term, ...]
    runs: tuple[_Run, ...]  # ordered location chains (keep_order)
    keep_order: bool
    weights_offset: int  # -1 when the weights are not searched
    num_rules: int
    names: tuple[str, ...]

    def decode(self, base, vector) -> fj.Params:
        locations = self._locations(vector)
        blocks = {"inputs": dict(base.inputs), "outputs": dict(base.outputs)}
        for t in self.terms:
            start = t.offset + (1 if t.has_location else 0)
            extras = [vector[i] for i in range(start, t.offset + t.size)]
            location = locations.get((t.block, t.variable, t.term))
            values = from_natural(t, location, extras, len(t.finite))
            p = jnp.asarray(base._asdict()[t.block][t.variable][t.term])
            p = p.at[jnp.asarray(t.finite)].set(jnp.stack(values).astype(p.dtype))
            variable = dict(blocks[t.block][t.variable])
            variable[t.term] = p
            blocks[t.block][t.variable] = variable
        weights = base.rule_weights
        if self.weights_offset >= 0:
            w = vector[self.weights_offset : self.weights_offset + self.num_rules]
            weights = w.astype(jnp.asarray(weights).dtype)
        return fj.Params(blocks["inputs"], blocks["outputs"], weights)

    def _locations(self, vector) -> dict:
        index = {
            (t.block, t.variable, t.term): t.offset
            for t in self.terms
            if t.has_location
        }
        out = {}
        if not self.keep_order:
            return {k: vector[i] for k, i in index.items()}
        for run in self.runs:
            prev, hi, m = jnp.asarray(run.lo, vector.dtype), run.hi, len(run.keys)
            for j, key in enumerate(run.keys):
                r = root(1.0 - vector[index[key]], m - j)
                prev = hi - (hi - prev) * r
                out[key] = prev
        return out

    def encode(self, base, params) -> jnp.ndarray:
        del base
        blocks = {"inputs": params.inputs, "outputs": params.outputs}
        parts = [None] * len(self.names)
        natural = {}
        for t in self.terms:
            p = jnp.asarray(blocks[t.block][t.variable][t.term])
            nat = to_natural(t, [p[i] for i in t.finite])
            natural[(t.block, t.variable, t.term)] = nat[0] if t.has_location else None
            start = t.offset + (1 if t.has_location else 0)
            for k, value in enumerate(nat[1:] if t.has_location else nat):
                parts[start + k] = value
            if t.has_location and not self.keep_order:
                parts[t.offset] = nat[0]
        if self.keep_order:
            index = {(t.block, t.variable, t.term): t.offset for t in self.terms}
            for run in self.runs:
                prev, m = jnp.asarray(run.lo), len(run.keys)
                for j, key in enumerate(run.keys):
                    loc = natural[key]
                    room = run.hi - prev
                    safe = jnp.where(room > 0, room, 1.0)
                    r = jnp.clip(jnp.where(room > 0, (run.hi - loc) / safe, 1.0), 0, 1)
                    parts[index[key]] = 1.0 - power(r, m - j)
                    prev = loc
        if self.weights_offset >= 0:
            w = jnp.asarray(params.rule_weights)
            for r in range(self.num_rules):
                parts[self.weights_offset + r] = w[r]
        return jnp.stack([jnp.asarray(p) for p in parts])


def _selected(names, system, kind):
    """Freeze names as (variable, term or None), each checked against the system."""
    variables = {v.name: v for v in (*system.inputs, *system.outputs)}
    out = set()
    for name in names:
        var, _, term = str(name).partition(".")
        if var not in variables:
            raise ValueError(
                f"{kind} {name!r}: no variable {var!r} (variables: "
                f"{', '.join(variables)})"
            )
        if term and term not in variables[var].term_names:
            raise ValueError(
                f"{kind} {name!r}: variable {var!r} has no term {term!r} (terms: "
                f"{', '.join(variables[var].term_names)})"
            )
        out.add((var, term or None))
    return out


def search_space(
    system: fj.FuzzySystem,
    params: fj.Params | None = None,
    *,
    vary=VARY,
    keep_order: bool = True,
    freeze=(),
) -> SearchSpace:
    """The search space of a system's parameters.

    Args:
        system: any ``fuzzyjax.FuzzySystem`` (built, or loaded from a file).
        params: the starting parameters (default ``system.init_params()``), the
            space's ``"initial"`` point.
        vary: which of ``"inputs"``, ``"outputs"`` (membership functions or Sugeno
            coefficients) and ``"weights"`` (rule weights in [0, 1]) to search.
        keep_order: keep the order of the terms' locations in each variable.
        freeze: variables (``"e_d"``) or terms (``"e_d.ZD"``) to keep as they are.

    Returns:
        A ``SearchSpace`` whose ``decode`` gives ``fuzzyjax.Params``.

    Raises:
        ValueError: an unknown ``vary`` entry or frozen name, or nothing to search.
    """
    params = system.init_params() if params is None else params
    system.check_params(params)
    vary = (vary,) if isinstance(vary, str) else tuple(vary)
    unknown = [v for v in vary if v not in VARY]
    if unknown or not vary:
        raise ValueError(f"vary {unknown or vary!r}: choose from {', '.join(VARY)}")
    frozen = _selected(freeze, system, "freeze")
    in_spans = [v.universe[1] - v.universe[0] for v in system.inputs]
    terms, runs, names, lower, upper = [], [], [], [], []
    for block, variables in (("inputs", system.inputs), ("outputs", system.outputs)):
        if block not in vary:
            continue
        for v in variables:
            runs += _variable(
                block,
                v,
                params,
                frozen,
                keep_order,
                in_spans,
                terms,
                names,
                lower,
                upper,
            )
    weights_offset = -1
    if "weights" in vary:
        weights_offset = len(names)
        for r in range(system.n_rules):
            names.append(f"rule{r + 1}.weight")
            lower.append(0.0)
            upper.append(1.0)
    if not names:
        raise ValueError("nothing to search: every parameter is frozen or left out")
    layout = SystemLayout(
        tuple(terms),
        tuple(runs),
        keep_order,
        weights_offset,
        system.n_rules,
        tuple(names),
    )
    dtype = jnp.asarray(params.rule_weights).dtype
    space = SearchSpace(
        jnp.asarray(lower, dtype), jnp.asarray(upper, dtype), layout, params
    )
    initial = space.project(layout.encode(params, params).astype(dtype))
    space.points["initial"] = initial
    return space


def _variable(block, v, params, frozen, keep_order, in_spans, terms, names, lo, hi):
    """Append one variable's terms to the layout; return its order chains."""
    values = params._asdict()[block][v.name]
    span = v.universe[1] - v.universe[0]
    located = []  # (location, key, frozen)
    for term in v.terms:
        q_all = [float(x) for x in np.asarray(values[term.name], dtype=float)]
        finite = tuple(i for i, x in enumerate(q_all) if math.isfinite(x))
        is_frozen = (v.name, None) in frozen or (v.name, term.name) in frozen
        ordered = SHAPES.get(term.shape) is not None and SHAPES[term.shape].ordered
        if not ordered and len(finite) != len(q_all):
            is_frozen = True  # a non-finite spread or slope: kept as it is
        if not finite:
            continue
        q = [q_all[i] for i in finite]
        key = (block, v.name, term.name)
        signs, extras = natural.extras(term.shape, q, span, in_spans)
        has_location = term.shape != "linear"
        probe = _Term(
            block, v.name, term.name, term.shape, finite, signs, has_location, 0, 0
        )
        nat = to_natural(probe, q)
        if has_location:
            located.append((float(nat[0]), key, is_frozen))
        if is_frozen:
            continue
        offset = len(names)
        size = len(extras) + (1 if has_location else 0)
        terms.append(
            _Term(
                block,
                v.name,
                term.name,
                term.shape,
                finite,
                signs,
                has_location,
                offset,
                size,
            )
        )
        if has_location:
            names.append(f"{v.name}.{term.name}.location")
            lo.append(None)
            hi.append(None)
        for k, (a, b) in enumerate(extras):
            names.append(f"{v.name}.{term.name}.{k + 1}")
            lo.append(a)
            hi.append(b)
    if not located:
        return []
    low = min(v.universe[0], *(loc for loc, _, _ in located))
    high = max(v.universe[1], *(loc for loc, _, _ in located))
    index = {(t.block, t.variable, t.term): t.offset for t in terms}
    if not keep_order:
        for _, key, is_frozen in located:
            if not is_frozen:
                lo[index[key]], hi[index[key]] = low, high
        return []
    runs, keys, start = [], [], low
    for loc, key, is_frozen in sorted(located, key=lambda e: e[0]):
        if is_frozen:
            if keys:
                runs.append(_Run(start, loc, tuple(keys)))
            keys, start = [], loc
        else:
            keys.append(key)
            lo[index[key]], hi[index[key]] = 0.0, 1.0
    if keys:
        runs.append(_Run(start, high, tuple(keys)))
    return runs
