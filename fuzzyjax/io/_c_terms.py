"""Membership functions of ``fuzzyjax.membership`` as C expressions.

Each shape is written with the operations of its JAX definition, in the same order
and the same precision, so that the exported code rounds as ``fj.evaluate`` does. The
parameters are known when the code is written: what depends only on them (which flank
of a trapezoid is open, whether a width is zero, a reciprocal) is decided here, in the
target precision, and the C code keeps only the branch that applies.

A shape this module does not list is refused with a ``ValueError`` naming it.
"""

from __future__ import annotations

import math
import re

import numpy as np

from ..membership import MAX_EXPONENT

# Helper functions of the generated code, emitted only when used. ``T`` and ``L(v)``
# are replaced by the C type and by the literal of ``v`` in that type; ``EXP``,
# ``LOG``, ``COS`` by the C library function of that type.
HELPERS = {
    # XLA on the CPU reads subnormal numbers as 0 (denormals-are-zero); so does this.
    "input": """static T fj_input(T x)
{
    return x < TMIN && x > -TMIN ? L(0) : x;
}""",
    "clamp01": """static T fj_clamp01(T v)
{
    return v < L(0) ? L(0) : (v > L(1) ? L(1) : v);
}""",
    "min": """static T fj_min(T a, T b)
{
    return a < b ? a : b;
}""",
    "max": """static T fj_max(T a, T b)
{
    return a > b ? a : b;
}""",
    "abs": """static T fj_abs(T v)
{
    return v < L(0) ? -v : v;
}""",
    "gauss": """static T fj_gauss(T t)
{
    T q;
    t = t < L(-1000) ? L(-1000) : (t > L(1000) ? L(1000) : t);
    q = L(0.5) * (t * t);
    return q >= L(MAXEXP) ? L(0) : EXP(-q);
}""",
    "bell": """static T fj_bell(T t, T two_b)
{
    T e;
    if (!(t > L(0))) {
        return L(1);
    }
    if (t > TMAX) {
        t = TMAX;
    }
    e = two_b * LOG(t);
    if (e >= L(MAXEXP)) {
        return L(0);
    }
    e = e < L(-MAXEXP) ? L(-MAXEXP) : e;
    return L(1) / (L(1) + EXP(e));
}""",
    "sigmoid": """static T fj_sigmoid(T z)
{
    if (z <= L(-MAXEXP)) {
        return L(0);
    }
    if (z >= L(MAXEXP)) {
        return L(1);
    }
    return L(1) / (L(1) + EXP(-z));
}""",
    "spline": """static T fj_spline(T t)
{
    t = t < L(0) ? L(0) : (t > L(1) ? L(1) : t);
    return t <= L(0.5) ? L(2) * t * t : L(1) - L(2) * ((L(1) - t) * (L(1) - t));
}""",
}
# Helpers that call the C library, and which function.
LIBM = {"gauss": "EXP", "bell": "LOG", "sigmoid": "EXP"}


class CType:
    """The C type of the export (``float`` or ``double``) and its literals."""

    def __init__(self, name: str):
        if name not in ("float", "double"):
            raise ValueError(f"dtype {name!r} is not 'float' or 'double'")
        self.name = name
        self.np = np.float32 if name == "float" else np.float64
        self.suffix = "f" if name == "float" else ""

    def value(self, v):
        """``v`` rounded to the type (a numpy scalar)."""
        return self.np(v)

    def literal(self, v) -> str:
        v = self.np(v)
        if math.isinf(v):
            huge = "HUGE_VALF" if self.name == "float" else "HUGE_VAL"
            return huge if v > 0 else f"(-{huge})"
        if math.isnan(v):
            raise ValueError("a NaN cannot be written as a C constant")
        text = str(v) if self.name == "float" else repr(float(v))
        if not any(c in text for c in ".e"):
            text += ".0"
        text += self.suffix
        return f"({text})" if text.startswith("-") else text

    def function(self, base: str) -> str:
        return base + ("f" if self.name == "float" else "")

    def expand(self, code: str) -> str:
        """A helper's template in this type (see ``HELPERS``)."""
        code = code.replace("MAXEXP", repr(float(MAX_EXPONENT)))
        code = code.replace("TMAX", "FLT_MAX" if self.name == "float" else "DBL_MAX")
        code = code.replace("TMIN", "FLT_MIN" if self.name == "float" else "DBL_MIN")
        code = re.sub(
            r"\b(EXP|LOG|COS)\(", lambda m: self.function(m[1].lower()) + "(", code
        )
        code = re.sub(r"\bL\(([-+0-9.e]+)\)", lambda m: self.literal(float(m[1])), code)
        return re.sub(r"\bT\b", self.name, code)


class TermWriter:
    """Writes membership expressions; records the helpers and C library calls used."""

    def __init__(self, ctype: CType):
        self.t = ctype
        self.helpers: set[str] = set()
        self.libm: set[str] = set()

    def _use(self, helper: str) -> str:
        self.helpers.add(helper)
        if helper in LIBM:
            self.libm.add(LIBM[helper])
        return f"fj_{helper}"

    def _exp(self) -> str:
        self.libm.add("EXP")
        return self.t.function("exp")

    def lit(self, v) -> str:
        return self.t.literal(v)

    # ------------------------------------------------------------ piecewise linear
    def rise(self, x, a, b) -> str:
        """``_rise``: 0 below ``a``, 1 from ``b``, linear between (or open, a step)."""
        a, b = self.t.value(a), self.t.value(b)
        if np.isneginf(a):
            return self.lit(1)
        with np.errstate(all="ignore"):
            width = b - a
        if width > 0 and np.isfinite(width):
            inv = self.t.value(1) / width
            return f"{self._use('clamp01')}(({x} - {self.lit(a)}) * {self.lit(inv)})"
        return f"({x} >= {self.lit(b)} ? {self.lit(1)} : {self.lit(0)})"

    def fall(self, x, c, d) -> str:
        """``_fall``: 1 up to ``c``, 0 from ``d`` (``_rise(-x, -d, -c)``)."""
        c, d = self.t.value(c), self.t.value(d)
        if np.isposinf(d):
            return self.lit(1)
        with np.errstate(all="ignore"):
            width = d - c
        if width > 0 and np.isfinite(width):
            inv = self.t.value(1) / width
            return f"{self._use('clamp01')}(({self.lit(d)} - {x}) * {self.lit(inv)})"
        return f"({x} <= {self.lit(c)} ? {self.lit(1)} : {self.lit(0)})"

    def _min(self, a, b) -> str:
        if a == self.lit(1):
            return b
        if b == self.lit(1):
            return a
        return f"{self._use('min')}({a}, {b})"

    def spline_rise(self, x, a, b, mirrored=False) -> str:
        """``_spline_rise(x, a, b)``, or ``_spline_rise(-x, -b, -a)`` when mirrored."""
        a, b = self.t.value(a), self.t.value(b)
        if np.isposinf(b) if mirrored else np.isneginf(a):
            return self.lit(1)
        with np.errstate(all="ignore"):
            width = b - a
        if width > 0 and np.isfinite(width):
            t = (
                f"({self.lit(b)} - {x}) / {self.lit(width)}"
                if mirrored
                else f"({x} - {self.lit(a)}) / {self.lit(width)}"
            )
            return f"{self._use('spline')}({t})"
        if mirrored:
            return f"({x} <= {self.lit(a)} ? {self.lit(1)} : {self.lit(0)})"
        return f"({x} >= {self.lit(b)} ? {self.lit(1)} : {self.lit(0)})"

    # ------------------------------------------------------------ smooth shapes
    def gaussian(self, x, mean, sigma) -> str:
        spread = np.abs(self.t.value(sigma))
        if not spread > 0:
            return f"({x} == {self.lit(mean)} ? {self.lit(1)} : {self.lit(0)})"
        inv = self.t.value(1) / spread
        return f"{self._use('gauss')}(({x} - {self.lit(mean)}) * {self.lit(inv)})"

    def sigmoid(self, x, slope, center) -> str:
        return f"{self._use('sigmoid')}({self.lit(slope)} * ({x} - {self.lit(center)}))"

    def expression(self, shape: str, params, x: str) -> str:
        """The degree of ``x`` in a term of ``shape`` with ``params``, as C."""
        p = [self.t.value(v) for v in np.asarray(params, dtype=np.float64)]
        if shape == "triangle":
            return self._min(self.rise(x, p[0], p[1]), self.fall(x, p[1], p[2]))
        if shape == "trapezoid":
            return self._min(self.rise(x, p[0], p[1]), self.fall(x, p[2], p[3]))
        if shape == "gaussian":
            return self.gaussian(x, p[0], p[1])
        if shape == "bell":
            width = np.abs(p[0])
            if not width > 0:
                return f"({x} == {self.lit(p[2])} ? {self.lit(1)} : {self.lit(0)})"
            inv = self.t.value(1) / width
            t = f"{self._use('abs')}(({x} - {self.lit(p[2])}) * {self.lit(inv)})"
            return f"{self._use('bell')}({t}, {self.lit(self.t.value(2) * p[1])})"
        if shape == "sigmoid":
            return self.sigmoid(x, p[0], p[1])
        if shape == "gaussian2":
            left = self.gaussian(x, p[0], p[1])
            right = self.gaussian(x, p[2], p[3])
            one = self.lit(1)
            return (
                f"(({x} < {self.lit(p[0])} ? {left} : {one}) * "
                f"({x} > {self.lit(p[2])} ? {right} : {one}))"
            )
        if shape == "sshape":
            return self.spline_rise(x, p[0], p[1])
        if shape == "zshape":
            return self.spline_rise(x, p[0], p[1], mirrored=True)
        if shape == "pishape":
            left = self.spline_rise(x, p[0], p[1])
            right = self.spline_rise(x, p[2], p[3], mirrored=True)
            return f"({left} * {right})"
        if shape == "rectangle":
            return (
                f"({x} >= {self.lit(p[0])} && {x} <= {self.lit(p[1])} ? "
                f"{self.lit(1)} : {self.lit(0)})"
            )
        if shape == "sigmoid_difference":
            first, second = self.sigmoid(x, p[0], p[1]), self.sigmoid(x, p[2], p[3])
            return f"{self._use('abs')}({first} - {second})"
        if shape == "sigmoid_product":
            first, second = self.sigmoid(x, p[0], p[1]), self.sigmoid(x, p[2], p[3])
            return f"({first} * {second})"
        if shape == "ramp":
            if p[0] < p[1]:
                return self.rise(x, p[0], p[1])
            if p[0] > p[1]:
                return self.fall(x, p[1], p[0])
            return self.lit(0)
        if shape == "cosine":
            return self._cosine(x, p[0], p[1])
        if shape == "spike":
            span = np.abs(p[1])
            if not span > 0:
                tail = self.lit(np.exp(self.t.value(-MAX_EXPONENT)))
                return f"({x} == {self.lit(p[0])} ? {self.lit(1)} : {tail})"
            t = f"({self.lit(10)} * ({x} - {self.lit(p[0])})) / {self.lit(span)}"
            t = f"{self._use('abs')}({t})"
            bound = self.lit(MAX_EXPONENT)
            return f"{self._exp()}(-({t} > {bound} ? {bound} : {t}))"
        if shape == "concave":
            return self._concave(x, p[0], p[1])
        raise ValueError(
            f"the C export does not know the membership shape {shape!r}; "
            "nothing was written"
        )

    def _cosine(self, x, center, width) -> str:
        span = np.abs(width)
        if not span > 0:
            return f"({x} == {self.lit(center)} ? {self.lit(1)} : {self.lit(0)})"
        self.libm.add("COS")
        t = f"(({x} - {self.lit(center)}) / {self.lit(span)})"
        two_pi = self.lit(2.0 * math.pi)
        half = self.lit(0.5)
        return (
            f"({self._use('abs')}{t} <= {half} ? {half} * ({self.lit(1)} + "
            f"{self.t.function('cos')}({two_pi} * {t})) : {self.lit(0)})"
        )

    def _concave(self, x, inflection, end) -> str:
        gap = np.abs(end - inflection)
        below = (
            f"{x} < {self.lit(end)}"
            if inflection <= end
            else (f"{x} > {self.lit(end)}")
        )
        distance = f"{self._use('abs')}({self.lit(end)} - {x})"
        g = self.lit(gap)
        return f"({below} ? {g} / ({g} + {distance}) : {self.lit(1)})"


def helper_code(ctype: CType, names) -> str:
    """The C definitions of the helpers ``names``, in a fixed order."""
    return "\n\n".join(ctype.expand(HELPERS[n]) for n in HELPERS if n in names)
