"""Search spaces: a box of decision vectors and a differentiable map to parameters.

A ``SearchSpace`` is what every optimiser of ``tuning`` sees: the box ``[lower,
upper]`` of flat decision vectors, ``decode(vector) -> params`` (differentiable, so
the same space serves PSO, the GA and gradient refinement), its inverse ``encode``,
a projection onto the box (a clip, or the layout's own ``repair``: an order
repair, say) and named reference points (``"initial"``, ...).

``SearchSpace`` is a pytree: the bounds, the points and the data that ``decode``
needs (the parameters that are not searched, say) are leaves; the layout (how a
vector maps to parameters) is static. Jitted functions that take a space as an
argument therefore compile once per layout, whatever its numbers.

``tuning.search_space(system, params)`` (``tuning.system_space``) builds one for any
``fuzzyjax.FuzzySystem``; ``SearchSpace.from_functions`` wraps any other
decode/encode pair (a controller's gains, the paper's nine peaks).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import jax
import jax.numpy as jnp


@dataclass(frozen=True)
class FunctionLayout:
    """A layout given by functions (compared by identity, so keep them global).

    Attributes:
        decode_fn: ``(data, vector) -> params``.
        encode_fn: ``(data, params) -> vector``.
        names: a name for every coordinate of the vector.
        repair: ``vector -> vector`` into the box, or ``None`` (a clip).
    """

    decode_fn: Any
    encode_fn: Any
    names: tuple[str, ...]
    repair: Any = None

    def decode(self, data, vector):
        return self.decode_fn(data, vector)

    def encode(self, data, params):
        return self.encode_fn(data, params)


class SearchSpace:
    """A box of flat decision vectors and its differentiable map to parameters.

    Attributes:
        lower: lower bounds, ``(d,)``.
        upper: upper bounds, ``(d,)``.
        layout: static, hashable object with ``decode(data, vector)``,
            ``encode(data, params)``, ``names`` (one per coordinate) and
            optionally ``repair`` (a static ``vector -> vector`` map into the
            box that ``project`` applies instead of a clip; ``None``: a clip).
        data: a pytree of arrays that ``layout`` needs (traced).
        points: named reference vectors ``{name: (d,)}``, e.g. ``"initial"``.
    """

    def __init__(self, lower, upper, layout, data=None, points=None):
        self.lower = jnp.asarray(lower)
        self.upper = jnp.asarray(upper)
        self.layout = layout
        self.data = data
        self.points = dict(points or {})

    @classmethod
    def from_functions(
        cls, lower, upper, decode, encode, *, names=None, points=None, repair=None
    ):
        """A space from ``decode(vector) -> params`` and ``encode(params) -> vector``.

        The functions (and ``repair``, a ``vector -> vector`` map into the box
        used instead of a clip) are static, compared by identity; the bounds and
        points are leaves.

        Raises:
            ValueError: bounds of different shapes, not finite, or not ordered.
        """
        lower, upper = _check_bounds(lower, upper)
        names = tuple(names or (f"x{i}" for i in range(lower.shape[0])))
        if len(names) != lower.shape[0]:
            raise ValueError(f"{len(names)} names for {lower.shape[0]} coordinates")
        layout = FunctionLayout(_drop_data(decode), _drop_data(encode), names, repair)
        return cls(lower, upper, layout, None, points)

    @property
    def num_dims(self) -> int:
        return int(self.lower.shape[0])

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.layout.names)

    def decode(self, vector):
        """The parameters of a vector of the box (differentiable)."""
        return self.layout.decode(self.data, jnp.asarray(vector))

    def encode(self, params):
        """The vector of parameters that ``decode`` can produce."""
        return self.layout.encode(self.data, params)

    @property
    def repair(self):
        """The layout's static map into the box, or ``None`` (``project`` clips)."""
        return getattr(self.layout, "repair", None)

    def project(self, vector):
        """The vector of the box for ``vector``: the layout's ``repair`` where it
        has one, else the nearest (every vector of the box decodes validly)."""
        if self.repair is not None:
            return self.repair(vector)
        return jnp.clip(vector, self.lower, self.upper)

    def point(self, name: str):
        """A named reference vector.

        Raises:
            ValueError: naming the point and the ones there are.
        """
        if name not in self.points:
            known = ", ".join(sorted(self.points)) or "none"
            raise ValueError(f"no reference point {name!r} (points: {known})")
        return self.points[name]

    def contains(self, vector) -> bool:
        """Whether ``vector`` has the space's size and lies in the box."""
        v = jnp.asarray(vector)
        return bool(
            v.shape == self.lower.shape
            and jnp.all(jnp.isfinite(v))
            and jnp.all((v >= self.lower) & (v <= self.upper))
        )

    def __repr__(self) -> str:
        return f"SearchSpace({self.num_dims} dimensions, points={sorted(self.points)})"


def _flatten(space):
    names = tuple(sorted(space.points))
    children = (space.lower, space.upper, space.data, [space.points[n] for n in names])
    return children, (space.layout, names)


def _unflatten(aux, children):
    layout, names = aux
    lower, upper, data, points = children
    space = object.__new__(SearchSpace)
    space.lower, space.upper, space.layout, space.data = lower, upper, layout, data
    space.points = dict(zip(names, points, strict=True))
    return space


jax.tree_util.register_pytree_node(SearchSpace, _flatten, _unflatten)


@dataclass(frozen=True)
class _DropData:
    fn: Any

    def __call__(self, data, value):
        return self.fn(value)


def _drop_data(fn):
    return _DropData(fn)


def _check_bounds(lower, upper):
    import numpy as np

    lo = np.asarray(lower, dtype=float)
    hi = np.asarray(upper, dtype=float)
    if lo.ndim != 1 or lo.shape != hi.shape or lo.size == 0:
        raise ValueError(
            f"lower and upper must be vectors of one size, got shapes {lo.shape} "
            f"and {hi.shape}"
        )
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError("bounds must be finite")
    bad = np.flatnonzero(~(hi > lo))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"coordinate {i}: upper bound {hi[i]} must exceed {lo[i]}")
    return jnp.asarray(lower), jnp.asarray(upper)
