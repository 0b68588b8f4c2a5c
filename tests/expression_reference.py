"""A Python evaluation of fuzzyjax.expression trees with the guards of
fuzzyjax.expression_ops (its module docstring), computed with ``math`` on floats:
the reference the expression tests compare the JAX evaluation with."""

from __future__ import annotations

import math

import numpy as np

from fuzzyjax.expression import Name, Number


def evaluate_python(tree, numbers, values: dict, big: float = 1.7976931348623157e308):
    """The same tree and guards with Python floats (``big``: the largest finite
    number of the dtype compared with)."""
    tiny = 2.2250738585072014e-308 if big > 1e300 else 1.1754943508222875e-38

    def fin(v):
        if math.isnan(v):
            return 0.0
        return max(-big, min(big, v))

    def call(f, a):
        try:
            return _python(f, a, tiny)
        except OverflowError:
            return math.copysign(math.inf, _overflow_sign(f, a))

    def ev(node):
        if isinstance(node, Number):
            return fin(float(numbers[node.index]))
        if isinstance(node, Name):
            return fin(float(values[node.name]))
        return fin(call(node.function, [ev(a) for a in node.arguments]))

    return ev(tree)


def _overflow_sign(f, a):
    if f == "pow":
        return -1.0 if a[0] < 0 and a[1] % 2 == 1 else 1.0
    if f == "sinh":
        return a[0]
    return 1.0


def _python(f, a, tiny):  # noqa: C901  (one branch per function)
    x = a[0] if a else 0.0
    y = a[1] if len(a) > 1 else 0.0
    if f == "add":
        return x + y
    if f == "sub":
        return x - y
    if f == "mul":
        return x * y
    if f == "div":
        return 0.0 if y == 0 else x / y
    if f == "fmod":
        return 0.0 if y == 0 else math.fmod(x, y)
    if f == "pow":  # (0 to a negative power: a division by 0)
        if x > 0 or (x == 0 and y >= 0) or (x < 0 and y == round(y)):
            return x**y
        return 0.0
    if f == "neg":
        return -x
    if f in ("abs", "fabs"):
        return abs(x)
    # (IEEE floor and ceil, which keep the sign of a zero: ceil(-0.5) is -0.0)
    if f == "round":
        return float(np.floor(x + 0.5)) if x > 0 else float(np.ceil(x - 0.5))
    if f == "floor":
        return float(np.floor(x))
    if f == "ceil":
        return float(np.ceil(x))
    if f == "asin":
        return math.asin(max(-1.0, min(1.0, x)))
    if f == "acos":
        return math.acos(max(-1.0, min(1.0, x)))
    if f == "acosh":
        return math.acosh(max(1.0, x))
    if f == "atanh":
        bound = 1.0 - (2.0**-53 if tiny < 1e-300 else 2.0**-24)
        return math.atanh(max(-bound, min(bound, x)))
    if f == "log":
        return math.log(max(x, tiny))
    if f == "log10":
        return math.log10(max(x, tiny))
    if f == "log1p":
        return math.log1p(x) if x > -1.0 + tiny else math.log(tiny)
    if f == "sqrt":
        return math.sqrt(max(x, 0.0))
    if f == "min":
        return min(x, y)
    if f == "max":
        return max(x, y)
    if f == "pi":
        return math.pi
    compare = {
        "eq": x == y, "neq": x != y, "gt": x > y,
        "ge": x >= y, "lt": x < y, "le": x <= y,
    }  # fmt: skip
    if f in compare:
        return 1.0 if compare[f] else 0.0
    return {
        "sin": math.sin, "cos": math.cos, "tan": math.tan, "atan": math.atan,
        "sinh": math.sinh, "cosh": math.cosh, "tanh": math.tanh, "asinh": math.asinh,
        "exp": math.exp,
    }[f](x) if f != "atan2" else math.atan2(x, y)  # fmt: skip
