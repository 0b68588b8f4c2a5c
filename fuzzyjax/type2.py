"""Interval type-2 Mamdani inference: the higher-type fuzzy controller beside which
the paper's Table VI sets its optimised FLC (a type-3 FLC there, ref. [31]; interval
type-2 here). Type reduction after Karnik and Mendel, "Centroid of a type-2 fuzzy
set", Information Sciences 132, 2001, and Wu and Nie, "Comparison and practical
implementation of type-reduction algorithms for type-2 fuzzy sets and systems",
FUZZ-IEEE 2011 (EIASC).

An interval type-2 term is a pair of type-1 membership functions, a lower and an
upper one, with the term's own (principal) function between them; the area between
the two is the footprint of uncertainty. Here the footprint is derived from a type-1
system's terms by one traced number per variable, ``f`` in [0, 1]:

- ``blur="support"`` (default): a triangle or trapezoid keeps its peak (or top) and
  moves each foot outwards by ``f`` times its flank's width for the upper function and
  inwards by as much for the lower one (a blurred support); a Gaussian's, bell's or
  two-sided Gaussian's width is ``sigma (1 +- f)`` (an uncertain width). Any other
  shape takes the height blur below.
- ``blur="height"``: the upper function is the term's own, the lower one the same
  scaled by ``1 - f``.

``f = 0`` makes the lower and upper functions equal to the term's, and the system
computes exactly what ``fuzzyjax.evaluate`` computes with the type-1 system.

Inference: every rule fires over an interval ``[lower, upper]`` (the t-norm or s-norm
of its clauses' lower and upper degrees; a negated clause swaps them); implication
and aggregation, as in the type-1 system, give a lower and an upper aggregated set
sampled on the output grid; centroid type reduction gives the interval ``[y_l, y_r]``
of centroids of all embedded type-1 sets; the crisp output is its midpoint.

Type reduction finds, for ``y_l``, the switch point ``s`` below which the samples
take their upper degree and from which their lower one (the reverse for ``y_r``):

- ``"km"``: Karnik-Mendel iterations from the centroid of the mid-degrees until the
  switch point repeats (a handful of iterations);
- ``"eiasc"``: the enhanced iterative algorithm with stop condition, which moves the
  switch point one sample at a time from the end and stops at the first fixed point;
- ``"exhaustive"``: every switch point at once from cumulative sums (no loop).

On the paper controller's 201-point grids Karnik-Mendel takes 3 to 5 iterations and
EIASC about 90 (EIASC is at its best with a few points, such as rule centroids);
all three give the same interval.

The loops (``jax.lax.while_loop``) only *find* the switch point, on values with the
gradient stopped; the centroid is then recomputed from it outside the loop. The
result is the same number, and reverse-mode differentiation never enters a loop (the
switch point is piecewise constant, so this is the exact derivative wherever it is
defined). Where nothing fires the output is the type-1 system's default (the
universe's midpoint unless set), never NaN.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import partial
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from . import defuzzify as dz
from . import firing
from . import operators as op
from .inference import _check_input, _chunked, aggregate_sets
from .membership import membership
from .system import FuzzySystem, Params

TYPE_REDUCTIONS = ("km", "eiasc", "exhaustive")
BLURS = ("support", "height")

# Shapes whose support (or width) the "support" blur widens and narrows.
_FLANKED = ("triangle", "trapezoid")
_WIDTHS = {"gaussian": (1,), "bell": (0,), "gaussian2": (1, 3)}


class Type2Params(NamedTuple):
    """Traced parameters of an interval type-2 system.

    Attributes:
        base: the principal (type-1) parameters, ``fuzzyjax.Params`` of the base
            system: membership parameters and rule weights.
        footprint: ``{variable name: f}`` for every input and output, each a scalar
            in [0, 1] (values outside are clipped): the width of the footprint of
            uncertainty of that variable's terms.
    """

    base: Params
    footprint: dict


class TypeReduced(NamedTuple):
    """The type-reduced interval of each output.

    Attributes:
        left: ``y_l``, shape ``(..., n_outputs)``.
        right: ``y_r``, same shape.
        left_iterations: iterations the algorithm took for ``y_l`` (int32).
        right_iterations: the same for ``y_r``.
    """

    left: jax.Array
    right: jax.Array
    left_iterations: jax.Array
    right_iterations: jax.Array


class Type2OutputSets(NamedTuple):
    """Lower and upper aggregated output sets sampled on their grids.

    Attributes:
        grid: sample points, shape ``(n_outputs, resolution)``.
        lower: lower aggregated degrees, shape ``(..., n_outputs, resolution)``.
        upper: upper aggregated degrees, same shape.
    """

    grid: jax.Array
    lower: jax.Array
    upper: jax.Array


@dataclass(frozen=True)
class Type2System:
    """An interval type-2 Mamdani system built on a type-1 system's structure.

    Args:
        base: a Mamdani ``fuzzyjax.FuzzySystem`` with the centroid defuzzifier: its
            variables, terms (the principal membership functions), rules, operators,
            grid and defaults are used as they are.
        type_reduction: ``"km"`` (Karnik-Mendel), ``"eiasc"`` or ``"exhaustive"``.
        blur: how the footprint parameter widens the terms, ``"support"`` or
            ``"height"`` (see the module's docstring).
        max_iterations: bound on the type-reduction iterations; default: the grid's
            resolution plus 2, which neither algorithm can need.
    """

    base: FuzzySystem
    type_reduction: str = "km"
    blur: str = "support"
    max_iterations: int | None = None

    def __post_init__(self):
        if not isinstance(self.base, FuzzySystem):
            raise ValueError(
                f"base must be a fuzzyjax.FuzzySystem, got {type(self.base).__name__}"
            )
        if self.base.kind != "mamdani":
            raise ValueError(
                f"system {self.base.name!r} is {self.base.kind}: interval type-2 "
                "inference here is Mamdani"
            )
        if self.base.defuzzifier != "centroid":
            raise ValueError(
                f"system {self.base.name!r} defuzzifies by {self.base.defuzzifier!r}; "
                "type reduction is a centroid, so the base system needs 'centroid'"
            )
        op.check_method("type_reduction", self.type_reduction, TYPE_REDUCTIONS)
        op.check_method("blur", self.blur, BLURS)
        if self.max_iterations is not None and (
            isinstance(self.max_iterations, bool)
            or not isinstance(self.max_iterations, int)
            or self.max_iterations < 1
        ):
            raise ValueError(
                "max_iterations must be a positive integer, got "
                f"{self.max_iterations!r}"
            )

    @property
    def variable_names(self) -> tuple[str, ...]:
        """Inputs then outputs: the keys of ``Type2Params.footprint``."""
        return self.base.input_names + self.base.output_names

    @property
    def iteration_limit(self) -> int:
        if self.max_iterations is not None:
            return self.max_iterations
        return self.base.resolution + 2

    def init_params(self, base: Params | None = None, footprint=0.0, dtype=None):
        """Parameters with a footprint.

        Args:
            base: the principal parameters; default: ``self.base.init_params()``.
            footprint: one number for every variable, or ``{variable: f}`` for some
                of them (the others get 0).
            dtype: dtype of the footprint (default: that of ``base``'s weights).

        Returns:
            ``Type2Params``.
        """
        base = self.base.init_params(dtype) if base is None else base
        dtype = base.rule_weights.dtype if dtype is None else dtype
        names = self.variable_names
        if isinstance(footprint, Mapping):
            unknown = sorted(set(footprint) - set(names))
            if unknown:
                raise ValueError(
                    f"footprint for {unknown[0]!r}: no such variable "
                    f"(variables: {', '.join(names)})"
                )
            values = {n: footprint.get(n, 0.0) for n in names}
        else:
            values = dict.fromkeys(names, footprint)
        return Type2Params(base, {n: jnp.asarray(v, dtype) for n, v in values.items()})

    def check_params(self, params: Type2Params) -> None:
        """Raise a ``ValueError`` naming the first parameter of the wrong structure."""
        if not isinstance(params, Type2Params):
            raise ValueError(
                f"params must be fuzzyjax Type2Params, got {type(params).__name__}"
            )
        self.base.check_params(params.base)
        if set(params.footprint) != set(self.variable_names):
            raise ValueError(
                f"params.footprint has variables {sorted(params.footprint)}, expected "
                f"{list(self.variable_names)}"
            )
        for name, f in params.footprint.items():
            if jnp.shape(f) != ():
                raise ValueError(
                    f"footprint of {name!r}: shape {jnp.shape(f)}, expected ()"
                )


jax.tree_util.register_pytree_node(Type2System, lambda s: ((), s), lambda s, _: s)


# ------------------------------------------------------------------ footprints


def _blurred(shape: str, blur: str) -> str:
    """How a term of ``shape`` is blurred: "flanks", "width" or "height"."""
    if blur == "support":
        if shape in _FLANKED:
            return "flanks"
        if shape in _WIDTHS:
            return "width"
    return "height"


def _flank(foot, top):
    """Distance from a foot to the peak or shoulder it rises to; 0 for an open end."""
    finite = jnp.isfinite(foot) & jnp.isfinite(top)
    return jnp.abs(jnp.where(finite, top, 0.0) - jnp.where(finite, foot, 0.0))


def term_bounds(shape: str, p, footprint, blur: str = "support"):
    """Lower and upper parameters of a term with footprint ``footprint``.

    Args:
        shape: the term's membership shape.
        p: its principal parameters, shape ``(n_parameters,)`` (or
            ``(n_parameters, n)`` for ``n`` terms of the same shape at once).
        footprint: ``f`` (clipped to [0, 1]).
        blur: ``"support"`` or ``"height"``.

    Returns:
        ``(lower parameters, upper parameters, lower height)``: the lower function
        is ``lower height * shape(lower parameters)``, the upper one
        ``shape(upper parameters)``.
    """
    f = jnp.clip(footprint, 0.0, 1.0)
    how = _blurred(shape, blur)
    one = jnp.ones((), jnp.result_type(p, f))
    if how == "height":
        return p, p, one - f
    if how == "width":
        k = np.zeros(p.shape[0], bool)
        k[list(_WIDTHS[shape])] = True
        k = k.reshape(-1, *(1,) * (p.ndim - 1))
        return jnp.where(k, p * (1.0 - f), p), jnp.where(k, p * (1.0 + f), p), one
    left = f * _flank(p[0], p[1])
    right = f * _flank(p[-1], p[-2])
    mid = p[1:-1]
    lower = jnp.concatenate([(p[0] + left)[None], mid, (p[-1] - right)[None]])
    upper = jnp.concatenate([(p[0] - left)[None], mid, (p[-1] + right)[None]])
    return lower, upper, one


def _sample_bounds(variable, block: dict, footprint, blur: str, values):
    """Lower and upper degrees of ``values`` (``(N,)``) in every term, ``(N, T)``
    each, in term order. Terms of one shape are blurred and sampled together."""
    groups: dict[str, list[int]] = {}
    for k, t in enumerate(variable.terms):
        groups.setdefault(t.shape, []).append(k)
    los, his, order = [], [], []
    for shape, members in groups.items():
        stacked = jnp.stack([block[variable.terms[k].name] for k in members], -1)
        lower, upper, height = term_bounds(shape, stacked, footprint, blur)
        los.append(membership(shape, values[:, None], lower) * height)
        his.append(membership(shape, values[:, None], upper))
        order += members
    back = np.argsort(order)
    lo = los[0] if len(los) == 1 else jnp.concatenate(los, axis=-1)
    hi = his[0] if len(his) == 1 else jnp.concatenate(his, axis=-1)
    return lo[:, back], hi[:, back]


# ------------------------------------------------------------------ rule firing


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
        lo, hi = lo[:, index], hi[:, index]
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


def _output_bounds(system: Type2System, params: Type2Params, lower, upper, o, z):
    """Lower and upper aggregated sets of output ``o`` on grid ``z``, ``(B, G)``."""
    base = system.base
    plan = firing.items(base, o)
    if not plan:
        empty = jnp.zeros((lower.shape[0], z.shape[0]), z.dtype)
        return empty, empty
    var = base.outputs[o]
    lo, hi = _sample_bounds(
        var,
        params.base.outputs[var.name],
        params.footprint[var.name],
        system.blur,
        z,
    )  # (G, J) each, term order
    pick = np.array([k for k, _ in plan])
    return (
        aggregate_sets(base, _item_activations(base, lower, o), lo.T[pick]),
        aggregate_sets(base, _item_activations(base, upper, o), hi.T[pick]),
    )


def _grid(system: FuzzySystem, o: int, dtype):
    var = system.outputs[o]
    return dz.grid(var.universe, system.resolution, system.grid).astype(dtype)


# ------------------------------------------------------------------ type reduction


def _safe_mean(w, z):
    den = jnp.sum(w)
    ok = den > dz.EMPTY
    return jnp.where(ok, jnp.sum(w * z) / jnp.where(ok, den, 1.0), 0.0)


def _km_switch(z, lower, upper, limit: int):
    """Karnik-Mendel for ``y_l``: from the centroid of the mid-degrees, put the
    samples at or below the current centroid on the upper bound and the rest on the
    lower one, recompute the centroid, and repeat while the switch point changes and
    the centroid decreases (in exact arithmetic it does whenever the switch point
    changes, so the second test only ends rounding ties). One row: ``(G,)`` arrays.
    """

    def switch(y):
        return jnp.sum(z <= y).astype(jnp.int32)

    def centroid(s):
        w = _weights(lower, upper, s)
        den = jnp.sum(w)
        ok = den > dz.EMPTY
        return jnp.where(ok, jnp.sum(w * z) / jnp.where(ok, den, 1.0), jnp.inf)

    def cond(carry):
        return ~carry[3] & (carry[2] < limit)

    def body(carry):
        s, y, it, _ = carry
        s_new = switch(y)
        y_new = centroid(s_new)
        better = (s_new != s) & (y_new < y)
        s, y = jnp.where(better, s_new, s), jnp.where(better, y_new, y)
        return s, y, it + 1, ~better

    s0 = switch(_safe_mean(0.5 * (lower + upper), z))
    init = (s0, centroid(s0), jnp.int32(1), jnp.asarray(False))
    s, _, it, _ = jax.lax.while_loop(cond, body, init)
    return s, it


def _eiasc_switch(z, lower, upper, limit: int):
    """EIASC for ``y_l``: from the all-lower set, move the switch point one sample at
    a time from the left, updating the centroid's numerator and denominator, until
    the centroid is at or below the next sample. One row: ``(G,)`` arrays."""
    G = z.shape[0]
    gap = upper - lower

    def cond(carry):
        return ~carry[3] & (carry[4] < limit)

    def body(carry):
        s, a, b, _, it = carry
        a = a + z[s] * gap[s]
        b = b + gap[s]
        s = s + 1
        stop = (s >= G) | ((b > dz.EMPTY) & (a <= z[jnp.minimum(s, G - 1)] * b))
        return s, a, b, stop, it + 1

    empty = jnp.sum(upper) <= dz.EMPTY
    init = (jnp.int32(0), jnp.sum(z * lower), jnp.sum(lower), empty, jnp.int32(0))
    s, _, _, _, it = jax.lax.while_loop(cond, body, init)
    return s, it


def _exhaustive_switch(z, lower, upper, limit: int):
    """Every switch point at once: cumulative sums give the centroid of each
    embedded set of the family, and the smallest is taken. One row."""
    del limit
    zero = jnp.zeros((1,), z.dtype)

    def prefix(a):
        return jnp.concatenate([zero, jnp.cumsum(a)])

    # Samples below s on the upper bound, from s on the lower one, s = 0..G.
    num = prefix(z * upper) + jnp.sum(z * lower) - prefix(z * lower)
    den = prefix(upper) + jnp.sum(lower) - prefix(lower)
    ok = den > dz.EMPTY
    y = jnp.where(ok, num / jnp.where(ok, den, 1.0), jnp.inf)
    return jnp.argmin(y).astype(jnp.int32), jnp.int32(z.shape[0] + 1)


_SWITCH = {"km": _km_switch, "eiasc": _eiasc_switch, "exhaustive": _exhaustive_switch}


def _weights(lower, upper, s, right: bool = False):
    """Embedded set of switch point ``s``: for ``y_l`` the samples below ``s`` take
    their upper degree and the others their lower one; the reverse for ``y_r``."""
    below = jnp.arange(lower.shape[-1]) < jnp.expand_dims(s, -1)
    return jnp.where(below, lower, upper) if right else jnp.where(below, upper, lower)


def _switch_points(lower, upper, z, method: str, limit: int):
    """Switch points of ``y_l`` and ``y_r`` for sets ``(..., G)`` on grids ``z``
    (broadcastable to them), with the iterations each took.

    ``y_r`` is ``-y_l`` of the mirrored set (grid ``-z`` reversed), so one loop,
    vmapped over every row of both, finds all of them. The gradient is stopped.
    """
    lower, upper, z = jax.lax.stop_gradient((lower, upper, z))
    z = jnp.broadcast_to(z, lower.shape)
    G = lower.shape[-1]
    batch = lower.shape[:-1]

    def rows(a, b):
        return jnp.stack([a, b]).reshape(-1, G)

    s, it = jax.vmap(partial(_SWITCH[method], limit=limit))(
        rows(z, -z[..., ::-1]),
        rows(lower, lower[..., ::-1]),
        rows(upper, upper[..., ::-1]),
    )
    s, it = s.reshape(2, *batch), it.reshape(2, *batch)
    # Mirrored: the first s samples (from the right) take the upper degree.
    return s[0], G - s[1], it[0], it[1]


@partial(jax.jit, static_argnames=("method", "max_iterations"))
def interval_centroid(
    lower, upper, z, default=0.0, method: str = "km", max_iterations=None
) -> TypeReduced:
    """Centroid of an interval type-2 set sampled on an increasing grid.

    The interval ``[y_l, y_r]`` spanned by the centroids of every embedded type-1
    set ``w`` with ``lower <= w <= upper``.

    Args:
        lower: lower membership degrees, shape ``(..., G)``.
        upper: upper membership degrees (``>= lower``), same shape.
        z: the increasing sample points, shape ``(G,)``.
        default: the value of both ends where the set is empty.
        method: ``"km"``, ``"eiasc"`` or ``"exhaustive"``.
        max_iterations: bound on the iterations (default ``G + 2``).

    Returns:
        ``TypeReduced`` with fields of shape ``(...)``.
    """
    op.check_method("type_reduction", method, TYPE_REDUCTIONS)
    lower, upper = jnp.broadcast_arrays(jnp.asarray(lower), jnp.asarray(upper))
    if not jnp.issubdtype(lower.dtype, jnp.floating):
        lower = lower.astype(jnp.result_type(float))
        upper = upper.astype(lower.dtype)
    z = jnp.asarray(z, lower.dtype)
    if z.ndim != 1 or z.shape[0] != lower.shape[-1]:
        raise ValueError(
            f"z must have shape ({lower.shape[-1]},) to match the sets, got {z.shape}"
        )
    limit = z.shape[0] + 2 if max_iterations is None else max_iterations
    s_left, s_right, it_left, it_right = _switch_points(lower, upper, z, method, limit)
    default = jnp.asarray(default, lower.dtype)
    return TypeReduced(
        dz.centroid(_weights(lower, upper, s_left), z, default),
        dz.centroid(_weights(lower, upper, s_right, right=True), z, default),
        it_left,
        it_right,
    )


# ------------------------------------------------------------------ inference


def _rows(system: Type2System, params: Type2Params, x):
    """Type-reduced intervals of rows ``x`` ``(B, n_inputs)``: four ``(B, n_out)``."""
    base = system.base
    lower, upper = _firing_rows(system, params, x)
    zs, los, his = [], [], []
    for o in range(len(base.outputs)):
        zs.append(_grid(base, o, x.dtype))
        lo, hi = _output_bounds(system, params, lower, upper, o, zs[-1])
        los.append(lo)
        his.append(hi)
    # One loop for every output and both ends.
    s_left, s_right, it_left, it_right = _switch_points(
        jnp.stack(los, 1),
        jnp.stack(his, 1),
        jnp.stack(zs),
        system.type_reduction,
        system.iteration_limit,
    )
    left, right = [], []
    for o, (z, lo, hi) in enumerate(zip(zs, los, his, strict=True)):
        default = jnp.asarray(base.default_values()[o], x.dtype)
        left.append(dz.centroid(_weights(lo, hi, s_left[:, o]), z, default))
        right.append(
            dz.centroid(_weights(lo, hi, s_right[:, o], right=True), z, default)
        )
    return jnp.stack(left, -1), jnp.stack(right, -1), it_left, it_right


def _prepare(system: Type2System, params: Type2Params, x):
    if not isinstance(system, Type2System):
        raise ValueError(
            f"system must be a fuzzyjax Type2System, got {type(system).__name__}"
        )
    system.check_params(params)
    x = _check_input(system.base, x)
    return x, x.reshape(-1, x.shape[-1])


@jax.jit
def type_reduce(system: Type2System, params: Type2Params, x) -> TypeReduced:
    """The type-reduced interval ``[y_l, y_r]`` of every output at inputs ``x``.

    Args:
        system: the static type-2 system.
        params: its ``Type2Params``.
        x: inputs, shape ``(..., n_inputs)``.

    Returns:
        ``TypeReduced``, fields of shape ``(..., n_outputs)``.
    """
    x, rows = _prepare(system, params, x)
    out = _chunked(lambda r: jnp.stack(_rows(system, params, r), axis=-1), rows)
    shape = (*x.shape[:-1], len(system.base.outputs))
    return TypeReduced(
        *(out[..., k].reshape(shape) for k in range(2)),
        *(out[..., k].astype(jnp.int32).reshape(shape) for k in range(2, 4)),
    )


def evaluate_type2(system: Type2System, params: Type2Params, x):
    """Crisp outputs of an interval type-2 system: the midpoint of each output's
    type-reduced interval (``type_reduce``, whose compiled program it shares).

    Args:
        system: the static type-2 system.
        params: its ``Type2Params``.
        x: inputs, shape ``(..., n_inputs)``, in the order of the base's inputs.

    Returns:
        Outputs, shape ``(..., n_outputs)``. With every footprint 0 this is
        ``fuzzyjax.evaluate(system.base, params.base, x)`` (bit for bit for
        piecewise-linear terms such as the paper controller's).
    """
    interval = type_reduce(system, params, x)
    return 0.5 * (interval.left + interval.right)


@jax.jit
def firing_intervals(system: Type2System, params: Type2Params, x):
    """Each rule's lower and upper weighted firing strength.

    Returns:
        ``(lower, upper)``, each of shape ``(..., n_rules)``.
    """
    x, rows = _prepare(system, params, x)
    lower, upper = _firing_rows(system, params, rows)
    shape = (*x.shape[:-1], system.base.n_rules)
    return lower.reshape(shape), upper.reshape(shape)


@jax.jit
def output_sets_type2(system: Type2System, params: Type2Params, x):
    """The lower and upper aggregated output sets (for plots and checks).

    Returns:
        ``Type2OutputSets``.
    """
    x, rows = _prepare(system, params, x)
    base = system.base
    lower, upper = _firing_rows(system, params, rows)
    grids, los, his = [], [], []
    for o in range(len(base.outputs)):
        z = _grid(base, o, rows.dtype)
        lo, hi = _output_bounds(system, params, lower, upper, o, z)
        grids.append(z)
        los.append(lo)
        his.append(hi)
    shape = (*x.shape[:-1], len(base.outputs), base.resolution)
    return Type2OutputSets(
        jnp.stack(grids),
        jnp.stack(los, axis=1).reshape(shape),
        jnp.stack(his, axis=1).reshape(shape),
    )


# ------------------------------------------------------------------ the paper's


def paper_controller_type2(
    footprint=0.1,
    optimised: bool = True,
    type_reduction: str = "km",
    blur: str = "support",
    dtype=None,
):
    """The paper's controller (``fuzzyjax.presets.paper_controller``) as an interval
    type-2 system: the same sets, rules and operators, each term blurred by the
    footprint of its variable.

    Args:
        footprint: one number for every variable, or ``{variable: f}``; 0 gives the
            type-1 controller exactly.
        optimised: the published PSO optimum or the evenly spaced default peaks.
        type_reduction: ``"km"``, ``"eiasc"`` or ``"exhaustive"``.
        blur: ``"support"`` or ``"height"``.
        dtype: parameter dtype.

    Returns:
        ``(system, params)``; the nine-number PSO vector still maps into
        ``params.base`` with ``fuzzyjax.presets.vector_to_params``.
    """
    from .presets import paper_controller

    base, base_params = paper_controller(optimised=optimised, dtype=dtype)
    system = Type2System(base, type_reduction=type_reduction, blur=blur)
    return system, system.init_params(base_params, footprint, dtype)
