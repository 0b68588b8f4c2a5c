"""The operations of fuzzylite's Function terms in JAX (``fuzzyjax.expression``
parses them): a static tree evaluated as guarded, differentiable operations.

Guarded values (fuzzylite computes these as NaN or infinity; fuzzyjax never does): a
division or ``%`` / ``fmod`` by 0 gives 0; ``log``, ``log10`` and ``log1p`` below their
domain give the logarithm of the smallest normal number; ``sqrt`` of a negative number
gives 0; ``asin``, ``acos``, ``acosh`` and ``atanh`` take their argument clamped into
their domain; a negative number to a non-integer power gives 0; every node's value
is clamped to the largest finite number of its dtype, and a NaN input counts as 0.
Derivatives are those of the guarded functions (0 where an argument is clamped or
guarded), clamped to the largest finite number over 2^32 (so that a name read in many
places still sums to a finite derivative). ``%`` is C's ``fmod`` (the sign of the
dividend), ``round`` rounds halves away from zero, as fuzzylite's C++ library.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp

from .expression import Name, Number


def _finite(v):
    big = jnp.finfo(v.dtype).max
    return jnp.where(jnp.isnan(v), 0.0, jnp.clip(v, -big, big))


def _bounded(v):
    """``_finite`` with a bound 2^32 times smaller: a derivative, so that the sum of
    a name's contributions from many places in the tree stays finite."""
    big = jnp.finfo(v.dtype).max * 2.0**-32
    return jnp.where(jnp.isnan(v), 0.0, jnp.clip(v, -big, big))


def _guarded(primal, partials):
    """An operation whose value and derivatives are made finite (``_finite``)."""

    @jax.custom_vjp
    def op(*args):
        return _finite(primal(*args))

    def fwd(*args):
        return op(*args), args

    def bwd(args, g):
        return tuple(
            jnp.broadcast_to(_bounded(_bounded(d) * g).astype(a.dtype), jnp.shape(a))
            for d, a in zip(partials(*args), args, strict=True)
        )

    op.defvjp(fwd, bwd)
    return op


def _tiny(x):
    return jnp.finfo(x.dtype).tiny


def _safe(condition, x, fallback=1.0):
    return jnp.where(condition, x, fallback)


def _pow_ok(a, b):
    return (a > 0) | ((a == 0) & (b >= 0)) | ((a < 0) & (b == jnp.round(b)))


def _pow(a, b):
    ok = _pow_ok(a, b)
    return jnp.where(ok, jnp.power(_safe(ok, a), _safe(ok, b)), 0.0)


def _pow_partials(a, b):
    ok = _pow_ok(a, b) & (a != 0)
    sa, sb = _safe(ok, a), _safe(ok, b)
    da = jnp.where(ok, sb * jnp.power(sa, sb - 1.0), 0.0)
    db = jnp.where(
        a > 0, jnp.power(_safe(a > 0, a), sb) * jnp.log(_safe(a > 0, a)), 0.0
    )
    return da, db


def _div(a, b):
    return jnp.where(b == 0, 0.0, a / _safe(b != 0, b))


def _fmod(a, b):
    return jnp.where(b == 0, 0.0, jnp.fmod(a, _safe(b != 0, b)))


def _round(a):
    return jnp.where(a > 0, jnp.floor(a + 0.5), jnp.ceil(a - 0.5))


def _zero(*args):
    return tuple(jnp.zeros_like(a) for a in args)


def _clamp(x, lo, hi):
    return jnp.clip(x, lo, hi)


def _inside(x, lo, hi):
    return jnp.where((x > lo) & (x < hi), 1.0, 0.0)


def _atanh_bound(x):
    return 1.0 - jnp.finfo(x.dtype).epsneg


def _compare(f):
    return _guarded(lambda a, b: jnp.where(f(a, b), 1.0, 0.0), _zero)


_OPS = {
    "add": _guarded(
        lambda a, b: a + b, lambda a, b: (jnp.ones_like(a), jnp.ones_like(b))
    ),
    "sub": _guarded(
        lambda a, b: a - b, lambda a, b: (jnp.ones_like(a), -jnp.ones_like(b))
    ),
    "mul": _guarded(lambda a, b: a * b, lambda a, b: (b, a)),
    "div": _guarded(
        _div,
        lambda a, b: (
            _div(jnp.ones_like(a), b),
            jnp.where(b == 0, 0.0, -_div(_div(a, b), b)),
        ),
    ),
    "fmod": _guarded(
        _fmod,
        lambda a, b: (
            jnp.where(b == 0, 0.0, 1.0),
            jnp.where(b == 0, 0.0, -jnp.trunc(_div(a, b))),
        ),
    ),
    "pow": _guarded(_pow, _pow_partials),
    "neg": _guarded(lambda a: -a, lambda a: (-jnp.ones_like(a),)),
    "abs": _guarded(jnp.abs, lambda a: (jnp.sign(a),)),
    "sin": _guarded(jnp.sin, lambda a: (jnp.cos(a),)),
    "cos": _guarded(jnp.cos, lambda a: (-jnp.sin(a),)),
    "tan": _guarded(jnp.tan, lambda a: (1.0 + jnp.tan(a) ** 2,)),
    "asin": _guarded(
        lambda a: jnp.arcsin(_clamp(a, -1.0, 1.0)),
        lambda a: (
            _inside(a, -1, 1) * jax.lax.rsqrt(_safe(jnp.abs(a) < 1, 1 - a * a)),
        ),
    ),
    "acos": _guarded(
        lambda a: jnp.arccos(_clamp(a, -1.0, 1.0)),
        lambda a: (
            -_inside(a, -1, 1) * jax.lax.rsqrt(_safe(jnp.abs(a) < 1, 1 - a * a)),
        ),
    ),
    "atan": _guarded(jnp.arctan, lambda a: (1.0 / (1.0 + a * a),)),
    "atan2": _guarded(
        jnp.arctan2,
        lambda a, b: (
            _div(b, a * a + b * b),
            _div(-a, a * a + b * b),
        ),
    ),
    "sinh": _guarded(jnp.sinh, lambda a: (jnp.cosh(a),)),
    "cosh": _guarded(jnp.cosh, lambda a: (jnp.sinh(a),)),
    "tanh": _guarded(jnp.tanh, lambda a: (1.0 - jnp.tanh(a) ** 2,)),
    "asinh": _guarded(jnp.arcsinh, lambda a: (jax.lax.rsqrt(1.0 + a * a),)),
    "acosh": _guarded(
        lambda a: jnp.arccosh(jnp.maximum(a, 1.0)),
        lambda a: (jnp.where(a > 1, jax.lax.rsqrt(_safe(a > 1, a * a - 1.0)), 0.0),),
    ),
    "atanh": _guarded(
        lambda a: jnp.arctanh(_clamp(a, -_atanh_bound(a), _atanh_bound(a))),
        lambda a: (_inside(a, -1, 1) / _safe(jnp.abs(a) < 1, 1.0 - a * a),),
    ),
    "exp": _guarded(jnp.exp, lambda a: (jnp.exp(a),)),
    "log": _guarded(
        lambda a: jnp.log(jnp.maximum(a, _tiny(a))),
        lambda a: (jnp.where(a > _tiny(a), 1.0 / _safe(a > _tiny(a), a), 0.0),),
    ),
    "log10": _guarded(
        lambda a: jnp.log10(jnp.maximum(a, _tiny(a))),
        lambda a: (
            jnp.where(a > _tiny(a), 1.0 / (_safe(a > _tiny(a), a) * math.log(10)), 0.0),
        ),
    ),
    "log1p": _guarded(
        lambda a: jnp.where(
            a > -1.0 + _tiny(a),
            jnp.log1p(_safe(a > -1.0 + _tiny(a), a, 0.0)),
            jnp.log(_tiny(a)),
        ),
        lambda a: (
            jnp.where(
                a > -1.0 + _tiny(a), 1.0 / _safe(a > -1.0 + _tiny(a), 1.0 + a), 0.0
            ),
        ),
    ),
    "sqrt": _guarded(
        lambda a: jnp.sqrt(jnp.maximum(a, 0.0)),
        lambda a: (jnp.where(a > 0, 0.5 * jax.lax.rsqrt(_safe(a > 0, a)), 0.0),),
    ),
    "floor": _guarded(jnp.floor, _zero),
    "ceil": _guarded(jnp.ceil, _zero),
    "round": _guarded(_round, _zero),
    "min": _guarded(
        jnp.minimum,
        lambda a, b: (jnp.where(a <= b, 1.0, 0.0), jnp.where(a <= b, 0.0, 1.0)),
    ),
    "max": _guarded(
        jnp.maximum,
        lambda a, b: (jnp.where(a >= b, 1.0, 0.0), jnp.where(a >= b, 0.0, 1.0)),
    ),
    "eq": _compare(jnp.equal),
    "neq": _compare(jnp.not_equal),
    "gt": _compare(jnp.greater),
    "ge": _compare(jnp.greater_equal),
    "lt": _compare(jnp.less),
    "le": _compare(jnp.less_equal),
}
_OPS["fabs"] = _OPS["abs"]


def evaluate(tree, numbers, values: dict, like):
    """The tree's value in JAX.

    Args:
        tree: ``parse(text).tree``.
        numbers: the expression's parameters, shape ``(n_numbers,)``.
        values: ``{name: array}`` for every name the tree reads.
        like: an array whose shape and dtype the result takes.
    """
    like = jnp.asarray(like)

    def ev(node):
        if isinstance(node, Number):
            return jnp.broadcast_to(
                _finite(numbers[node.index].astype(like.dtype)), like.shape
            )
        if isinstance(node, Name):
            return jnp.broadcast_to(
                _finite(jnp.asarray(values[node.name], like.dtype)), like.shape
            )
        if node.function == "pi":
            return jnp.full(like.shape, math.pi, like.dtype)
        return _OPS[node.function](*(ev(a) for a in node.arguments))

    return ev(tree)
