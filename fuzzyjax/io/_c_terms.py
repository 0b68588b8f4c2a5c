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

from ..membership import _MAX_BELL_POWER, gaussian_reach, max_exponent
from ..unordered import UNORDERED
from . import _c_norms, _c_unordered

# Helper functions of the generated code, emitted only when used. ``T`` and ``L(v)``
# are replaced by the C type and by the literal of ``v`` in that type; ``EXP``,
# ``LOG``, ``COS`` by the C library function of that type.
HELPERS = {
    # XLA on the CPU reads subnormal numbers as 0 (denormals-are-zero); so does this.
    "input": """static T fj_input(T x)
{
    return x < TMIN && x > -TMIN ? L(0) : x;
}""",
    # _unit: clip(d / width, 0, 1), exactly 1 from d == width on (inv = 1 / width)
    # ... and flushes a subnormal result of a product to 0 (flush-to-zero)
    "flush": """static T fj_flush(T x)
{
    return x < TMIN && x > -TMIN ? L(0) : x;
}""",
    "unit": """static T fj_unit(T d, T width, T inv)
{
    return d >= width ? L(1) : (d > L(0) ? d * inv : L(0));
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
    # gaussian: 0 from |d| = REACH sigma on (reach = REACH sigma, inv = 1 / sigma)
    "gauss": """static T fj_gauss(T d, T reach, T inv)
{
    T t;
    if (!(fj_abs(d) < reach)) {
        return L(0);
    }
    t = L(REACH) * ((d * L(INVREACH)) * inv);
    return EXP(L(-0.5) * (t * t));
}""",
    # bell: log|t| = log|x - c| - log|a| (log_a), exponent 2 b log|t|
    "bell": """static T fj_bell(T d, T log_a, T two_b)
{
    T e;
    if (!(d > L(0))) { /* 0^(2b): 1 / (1 + 0), 1 / 2 or 1 / (1 + inf) */
        return two_b > L(0) ? L(1) : two_b < L(0) ? L(0) : L(0.5);
    }
    if (d > TMAX) {
        d = TMAX;
    }
    e = two_b * (LOG(d) - log_a);
    if (e >= L(MAXEXP)) {
        return L(0);
    }
    e = e < L(-MAXEXP) ? L(-MAXEXP) : e;
    return L(1) / (L(1) + EXP(e));
}""",
    # sigmoid of slope * d; an infinite d gives the limit (0.5 for a zero slope)
    "sigmoid": """static T fj_sigmoid(T slope, T d)
{
    T z;
    if (d > TMAX || d < -TMAX) {
        z = slope == L(0) ? L(0) : ((slope > L(0)) == (d > L(0)) ? L(MAXEXP)
                                                                    : L(-MAXEXP));
    } else {
        z = slope * d;
    }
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
# Helpers that call other helpers.
NEEDS = {"gauss": ("abs",)}
# fuzzylite's norms and hedges (after the helpers they call)
HELPERS.update(_c_norms.HELPERS)
LIBM.update(_c_norms.LIBM)
NEEDS.update(_c_norms.NEEDS)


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
        code = code.replace("MAXEXP", repr(max_exponent(self.np)))
        code = code.replace("INVREACH", repr(1.0 / gaussian_reach(self.np)))
        code = code.replace("REACH", repr(gaussian_reach(self.np)))
        code = code.replace("TMAX", "FLT_MAX" if self.name == "float" else "DBL_MAX")
        code = code.replace("TMIN", "FLT_MIN" if self.name == "float" else "DBL_MIN")
        code = code.replace("RTINY", self.literal(float(np.finfo(self.np).tiny) ** 0.5))
        code = re.sub(
            r"\b(EXP|LOG|COS|SQRT)\(",
            lambda m: self.function(m[1].lower()) + "(",
            code,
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
        """The C name of ``helper``, recorded with the helpers and C library
        functions it calls."""
        if helper not in self.helpers:
            self.helpers.add(helper)
            for needed in NEEDS.get(helper, ()):
                self._use(needed)
            if helper in LIBM:
                self.libm.add(LIBM[helper])
        return f"fj_{helper}"

    use = _use

    def _exp(self) -> str:
        self.libm.add("EXP")
        return self.t.function("exp")

    def lit(self, v) -> str:
        return self.t.literal(v)

    def min_width(self):
        """``fuzzyjax.membership.min_width`` in the export's precision."""
        return self.t.value(float(np.finfo(self.t.np).tiny) ** 0.5)

    def _spread(self, width):
        """``(|width|, whether it is wider than min_width)``, as ``_spread``."""
        span = np.abs(self.t.value(width))
        return span, bool(span > self.min_width())

    # ------------------------------------------------------------ piecewise linear
    def _flank(self, d: str, width) -> str:
        """``_unit(d, width)``: 0 up to ``d == 0``, exactly 1 from ``d == width``."""
        inv = self.t.value(1) / width
        return f"{self._use('unit')}({d}, {self.lit(width)}, {self.lit(inv)})"

    def _sloped(self, a, b):
        """``b - a`` where ``_flank`` takes it as a slope, else None (a step)."""
        with np.errstate(all="ignore"):
            width = b - a
        return width if np.isfinite(width) and width > self.min_width() else None

    def rise(self, x, a, b) -> str:
        """``_rise``: 0 below ``a``, 1 from ``b``, linear between (or open, a step)."""
        a, b = self.t.value(a), self.t.value(b)
        if np.isneginf(a):
            return self.lit(1)
        width = self._sloped(a, b)
        if width is not None:
            return self._flank(f"({x} - {self.lit(a)})", width)
        return f"({x} >= {self.lit(b)} ? {self.lit(1)} : {self.lit(0)})"

    def fall(self, x, c, d) -> str:
        """``_fall``: 1 up to ``c``, 0 from ``d`` (``_rise(-x, -d, -c)``)."""
        c, d = self.t.value(c), self.t.value(d)
        if np.isposinf(d):
            return self.lit(1)
        width = self._sloped(c, d)
        if width is not None:
            return self._flank(f"({self.lit(d)} - {x})", width)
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
        width = self._sloped(a, b)
        if width is not None:
            d = f"({self.lit(b)} - {x})" if mirrored else f"({x} - {self.lit(a)})"
            return f"{self._use('spline')}({self._flank(d, width)})"
        if mirrored:
            return f"({x} <= {self.lit(a)} ? {self.lit(1)} : {self.lit(0)})"
        return f"({x} >= {self.lit(b)} ? {self.lit(1)} : {self.lit(0)})"

    # ------------------------------------------------------------ smooth shapes
    def _spike(self, x, center) -> str:
        return f"({x} == {self.lit(center)} ? {self.lit(1)} : {self.lit(0)})"

    def gaussian(self, x, mean, sigma) -> str:
        spread, positive = self._spread(sigma)
        if not positive:
            return self._spike(x, mean)
        reach = self.t.value(gaussian_reach(self.t.np)) * spread
        inv = self.t.value(1) / spread
        return (
            f"{self._use('gauss')}(({x} - {self.lit(mean)}), {self.lit(reach)}, "
            f"{self.lit(inv)})"
        )

    def bell(self, x, a, b, c) -> str:
        width, positive = self._spread(a)
        if not positive:  # (fj.membership.bell's limit)
            if b == 0:
                return self.lit(0.5)
            spike = self._spike(x, c)
            return spike if b > 0 else f"({self.lit(1)} - {spike})"
        log_a = np.log(width)
        power = np.clip(b, -_MAX_BELL_POWER, _MAX_BELL_POWER).astype(self.t.np)
        d = f"{self._use('abs')}({x} - {self.lit(c)})"
        two_b = self.lit(self.t.value(2) * power)
        return f"{self._use('bell')}({d}, {self.lit(log_a)}, {two_b})"

    def sigmoid(self, x, slope, center) -> str:
        return f"{self._use('sigmoid')}({self.lit(slope)}, ({x} - {self.lit(center)}))"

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
            return self.bell(x, p[0], p[1], p[2])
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
            return self._spike_shape(x, p[0], p[1])
        if shape == "concave":
            return self._concave(x, p[0], p[1])
        if shape == "binary":
            if p[1] > p[0]:
                return f"({x} >= {self.lit(p[0])} ? {self.lit(1)} : {self.lit(0)})"
            if p[1] < p[0]:
                return f"({x} <= {self.lit(p[0])} ? {self.lit(1)} : {self.lit(0)})"
            return self.lit(0)
        if shape in UNORDERED.values():
            return _c_unordered.expression(self, shape, p, x)
        if shape == "discrete":  # y1 plus one scaled flank per segment, in order
            xs, ys = p[0::2], p[1::2]
            terms = [self.lit(ys[0])]
            for k in range(len(xs) - 1):
                with np.errstate(all="ignore"):
                    step = ys[k + 1] - ys[k]
                terms.append(f"{self.lit(step)} * {self.rise(x, xs[k], xs[k + 1])}")
            return "(" + " + ".join(terms) + ")"
        raise ValueError(
            f"the C export does not know the membership shape {shape!r}; "
            "nothing was written"
        )

    def _cosine(self, x, center, width) -> str:
        span, positive = self._spread(width)
        if not positive:
            return self._spike(x, center)
        self.libm.add("COS")
        d = f"({x} - {self.lit(center)})"
        inv = self.t.value(1) / span
        half = self.lit(0.5)
        bound = self.lit(self.t.value(0.5) * span)
        two_pi = self.lit(2.0 * math.pi)
        return (
            f"({self._use('abs')}{d} <= {bound} ? {half} * ({self.lit(1)} + "
            f"{self.t.function('cos')}({two_pi} * ({d} * {self.lit(inv)}))) : "
            f"{self.lit(0)})"
        )

    def _spike_shape(self, x, center, width) -> str:
        span, positive = self._spread(width)
        if not positive:
            return self._spike(x, center)
        d = f"({x} - {self.lit(center)})"
        bound = max_exponent(self.t.np)
        reach = self.t.value(bound / 10.0) * span
        inv = self.t.value(1) / span
        scaled = f"({d} * {self.lit(10.0 / bound)})"
        t = f"{self._use('abs')}({scaled} * {self.lit(inv)})"
        return (
            f"({self._use('abs')}{d} < {self.lit(reach)} ? "
            f"{self._exp()}({self.lit(-bound)} * {t}) : {self.lit(0)})"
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
