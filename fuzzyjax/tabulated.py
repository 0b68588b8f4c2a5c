"""The sampled centroid of a large min / sum rule base from tabulated set sums
(Section 3.2).

With ``min`` implication and ``sum`` aggregation the sampled centroid's two sums are
sums over the rules: rule ``r`` with activation ``a_r`` concluding set ``t`` adds

    F_t(a_r) = sum_k min(a_r, mu_t(z_k)),
    U_t(a_r) = sum_k (z_k - z_0) min(a_r, mu_t(z_k))

to ``sum(mu)`` and ``sum((z - z_0) mu)``. Both are nondecreasing in ``a_r`` (``z_k >=
z_0``), so they commute with the ``min`` (AND) and ``max`` (OR) of the rule's clauses:
``F_t(min_c d_c) = min_c F_t(d_c)``. Per batch row, ``F_t`` and ``U_t`` are tabulated
at every column of the side-by-side degrees (``fuzzyjax.side_by_side``: a few per
input term), in closed form for triangles, trapezoids and rectangles
(``closed_form.series``) and on the grid for the other shapes; each rule then costs
what its firing costs, a gather per clause and a ``min`` (``gathered.fold`` over the
tables instead of the degrees), and nothing per grid point.

The sums are the grid's to rounding where every rule weight is 0 or 1 (then
``a_r = w_r min_c d_c`` and ``F_t(0) = 0``); elsewhere, a traced condition, the
output is taken on the grid (``fallback``). Differentiated, the grid gives the value
and its derivative (the same function).
"""

from __future__ import annotations

from functools import lru_cache

import jax
import jax.numpy as jnp
import numpy as np

from . import aggregation, firing, gathered
from . import defuzzify as dz
from . import side_by_side as table
from .closed_form import envelope, series
from .system import FuzzySystem, Params

# Grid points summed per step of the tabulation on the grid (shapes with no closed
# form): a longer grid runs as a loop of such steps.
UNROLL = 16


@lru_cache(maxsize=256)
def applies(system: FuzzySystem, o: int) -> bool:
    """Whether output ``o``'s centroid is taken from tabulated sums (static)."""
    tables = system.tables
    concluding = tables.consequent[:, o] >= 0
    return bool(
        system.kind == "mamdani"
        and system.implication == "min"
        and system.aggregation == "sum"
        and system.defuzzifier_of(o) == "centroid"
        and not system.is_chained
        and not system.has_complements(o)
        and gathered.by_rows(system)
        and concluding.sum() >= aggregation.LARGE
        and (system.and_method == "min" or tables.is_or[concluding].all())
        and (system.or_method == "max" or not tables.is_or[concluding].any())
    )


@lru_cache(maxsize=64)
def _plan(system: FuzzySystem, o: int):
    """Static: the concluded terms, and the rules concluding ``o`` in groups of one
    clause count (so that no rule gathers its padding): per group the rules, their
    clause columns into the stacked tables and whether each is an OR."""
    consequent = system.tables.consequent[:, o]
    rules = np.flatnonzero(consequent >= 0)
    # The concluded terms, those with closed-form tables (tents) first: ``_tabulate``
    # builds all of theirs in one computation.
    terms = tuple(int(k) for k in np.unique(consequent[rules]))
    var = system.outputs[o]
    terms = tuple(
        sorted(terms, key=lambda k: var.terms[k].shape not in envelope.SHAPES)
    )
    position = {k: p for p, k in enumerate(terms)}
    width = table.layout(system)[3] + 2
    clauses = (system.tables.antecedent[rules] >= 0).sum(1)
    groups = []
    for n in np.unique(clauses):
        group = rules[clauses == n]
        group = group[np.argsort(consequent[group], kind="stable")]
        offset = np.array([position[int(k)] * width for k in consequent[group]])
        columns = table.clause_columns(system)[group][:, : max(int(n), 1)]
        groups.append(
            (
                group.astype(np.int32),
                (columns + offset[:, None]).astype(np.int32),
                system.tables.is_or[group][:, None],
            )
        )
    return terms, tuple(groups)


def _on_grid(m, z, z0, d):
    """``(F, U)`` of the sampled sets ``m`` (``(J, G)``, on grid ``z``) at degrees
    ``d`` ``(N, rows)``, each ``(J, N, rows)``: a sum over the grid points,
    ``UNROLL`` at a time."""
    u = jnp.maximum(z - z0, 0.0)
    J, G = m.shape
    steps = -(-G // UNROLL)
    size = -(-G // steps)
    pad = steps * size - G  # (padded points: a set of 0 adds 0)
    m = jnp.pad(m, ((0, 0), (0, pad))).reshape(J, steps, size).transpose(1, 2, 0)
    u = jnp.pad(u, (0, pad)).reshape(steps, size)

    def step(carry, mu):
        f, s = carry
        for k in range(size):
            clipped = jnp.minimum(d[None], mu[0][k][:, None, None])
            f, s = f + clipped, s + clipped * mu[1][k]
        return (f, s), None

    zero = jnp.zeros((J, *d.shape), d.dtype)
    return jax.lax.scan(step, (zero, zero), (m, u))[0]


def _tabulate(system, grid, block, var, terms, sampled, z, d):
    """Per concluded term, ``F`` and ``U`` at the degrees ``d`` ``(N, rows)``: two
    arrays ``(len(terms) * N, rows)``."""
    tents = [p for p, k in enumerate(terms) if var.terms[k].shape in envelope.SHAPES]
    rest = [p for p in range(len(terms)) if p not in tents]
    assert tents + rest == list(range(len(terms)))  # (``_plan``: tents first)
    F, U = [], []
    if tents:
        # Every tent at once: its flanks stacked on a leading axis, ``(T, N, rows)``.
        edges = []
        for p in tents:
            t = var.terms[terms[p]]
            edges.append(envelope.flanks(grid, t.shape, block[t.name]))
        rise, fall = jax.tree.map(lambda *e: jnp.stack(e)[:, None, None], *edges)
        s0, s1 = series.grid_sums(grid, envelope.tent(system, rise, fall, d[None]))
        F.append(s0.reshape(-1, d.shape[-1]))
        U.append((s1 + (grid.ref - grid.z0) * s0).reshape(-1, d.shape[-1]))
    if rest:
        f, u = _on_grid(jnp.take(sampled, np.array(rest), axis=0), z, grid.z0, d)
        F.append(f.reshape(-1, d.shape[-1]))
        U.append(u.reshape(-1, d.shape[-1]))
    return jnp.concatenate(F), jnp.concatenate(U)


def sums(system: FuzzySystem, params: Params, x, o: int, degrees=None):
    """``(sum mu, sum (z - z_0) mu)`` of output ``o``'s aggregated set over its grid,
    each ``(B,)``, and ``z_0`` (``applies`` must hold; exact where every rule weight
    is 0 or 1).

    Args:
        degrees: the output's terms sampled on the grid, ``(G, J)`` in
            ``firing.term_order`` (``fuzzyjax.prepare``; ``None``: sampled here).
    """
    var = system.outputs[o]
    terms, groups = _plan(system, o)
    grid = series.Grid(var.universe, system.resolution_of(o), system.grid, x.dtype)
    z = grid.points()
    block = params.outputs[var.name]
    if degrees is None:
        degrees = firing.sample_terms(var, block, z)[0]
    order = firing.term_order(var)
    picks = np.array([order.index(k) for k in terms], np.int32)
    sampled = jnp.clip(jnp.take(degrees.T, picks, axis=0), 0.0, 1.0)
    w = firing.clipped_weights(params.rule_weights)
    weights = [jnp.take(w, rules)[:, None] for rules, _, _ in groups]

    def blocked(values):  # (N, rows) -> (2, rows)
        (values,) = values
        F, U = _tabulate(
            system, grid, block, var, terms, sampled, z, jnp.clip(values, 0.0, 1.0)
        )
        out = []
        for tabulated in (F, U):
            total = 0.0
            for (_, columns, is_or), weight in zip(groups, weights, strict=True):
                s = gathered.fold(
                    system,
                    columns,
                    is_or,
                    lambda column, t=tabulated: jnp.take(t, column, axis=0),
                )
                # (one segment: XLA sums a block's rules faster than with jnp.sum)
                zero = np.zeros(len(columns), np.int32)
                total = total + jax.ops.segment_sum(s * weight, zero, 1, True)[0]
            out.append(total)
        return (jnp.stack(out),)

    flat = table.degrees(system, params.inputs, x)
    (s,) = gathered.row_blocks((flat,), blocked)
    return s[:, 0], s[:, 1], grid.z0


def binary_weights(params: Params):
    """Whether every rule weight is 0 or 1 (after clipping; traced), one boolean for
    a whole ``jax.vmap``ped batch of parameters (``envelope.everywhere``)."""
    w = firing.clipped_weights(params.rule_weights)
    ok = jnp.all((w == 0.0) | (w == 1.0))
    return envelope.everywhere(jax.lax.stop_gradient(ok))


def centroid(system, params, x, o: int, default, fallback, degrees=None):
    """Output ``o``'s sampled centroid, shape ``(B,)`` (``applies`` must hold).

    Args:
        fallback: ``(params, x) -> centroid`` on the grid, taken where a rule weight
            is neither 0 nor 1.
        degrees: as ``sums``.
    """
    var = system.outputs[o]
    z = dz.grid_points(var.universe, system.resolution_of(o), system.grid)
    bounds = tuple(float(e) for e in z[[0, -1]].astype(x.dtype))

    def tabulated(params, x):
        return envelope.ratio(*sums(system, params, x, o, degrees), default, bounds)

    def value(params, x):
        return jax.lax.cond(binary_weights(params), tabulated, fallback, params, x)

    # (the grid's derivative: the tables' own compiles slowly)
    return envelope.differentiated_as(value, fallback)(params, x)
