"""Membership functions (paper Section 3.1: fuzzification).

Every function maps an input array ``x`` and its parameters (scalars or arrays that
broadcast against ``x``) to degrees in [0, 1]. They are pure, jittable and vmappable,
and they are written so that values *and gradients* stay finite everywhere: at the
kinks, for zero-width sets (a step or a spike) and for inputs far off the universe.

Parameter conventions (the order in which a term stores its parameters):

================== ========================== ======================================
shape              parameters                 meaning
================== ========================== ======================================
triangle           ``(a, b, c)``              feet ``a``, ``c``, peak ``b``
trapezoid          ``(a, b, c, d)``           feet ``a``, ``d``, shoulders ``b``,
                                              ``c``; ``a = b = -inf`` or
                                              ``c = d = inf`` make open shoulders
                                              (flat at 1 beyond ``b`` or ``c``)
gaussian           ``(mean, sigma)``          ``exp(-(x - mean)^2 / (2 sigma^2))``
bell               ``(a, b, c)``              ``1 / (1 + |(x - c) / a|^(2 b))``
                                              (MATLAB gbellmf)
sigmoid            ``(slope, center)``        ``1 / (1 + exp(-slope (x - center)))``
gaussian2          ``(mean1, sigma1,          a Gaussian's left flank below
                   mean2, sigma2)``           ``mean1``, another's right flank above
                                              ``mean2``, 1 between (MATLAB gauss2mf,
                                              fuzzylite GaussianProduct)
sshape             ``(a, b)``                 spline from 0 at ``a`` to 1 at ``b``
                                              (MATLAB smf); ``a == b`` is a step
zshape             ``(a, b)``                 spline from 1 at ``a`` to 0 at ``b``
                                              (MATLAB zmf)
pishape            ``(a, b, c, d)``           ``sshape(a, b) * zshape(c, d)``
                                              (MATLAB pimf)
rectangle          ``(a, b)``                 1 on ``[a, b]``, 0 elsewhere
sigmoid_difference ``(slope1, center1,        ``|sigmoid(slope1, center1) -
                   slope2, center2)``         sigmoid(slope2, center2)|`` (MATLAB
                                              dsigmf, fuzzylite SigmoidDifference)
sigmoid_product    ``(slope1, center1,        ``sigmoid(slope1, center1) *
                   slope2, center2)``         sigmoid(slope2, center2)`` (psigmf)
ramp               ``(start, end)``           linear from 0 at ``start`` to 1 at
                                              ``end``, either direction; 0 when
                                              ``start == end`` (fuzzylite Ramp)
cosine             ``(center, width)``        ``(1 + cos(2 pi (x - center) / width))
                                              / 2`` within ``width / 2`` of
                                              ``center``, else 0 (fuzzylite Cosine)
spike              ``(center, width)``        ``exp(-|10 (x - center) / width|)``
                                              (fuzzylite Spike)
concave            ``(inflection, end)``      ``(e - i) / (2 e - i - x)`` below
                                              ``end``, 1 from it; mirrored when
                                              ``inflection > end`` (fuzzylite)
discrete           ``(x1, y1, ..., xn, yn)``  linear between the points (``x``
                                              non-decreasing), ``y1`` below ``x1``,
                                              ``yn`` above ``xn`` (fuzzylite
                                              Discrete)
binary             ``(start, direction)``     1 from ``start`` on towards
                                              ``direction`` (either side), else 0
                                              (fuzzylite Binary)
unordered_triangle ``(a, b, c)``, any order   fuzzylite's Triangle, branch by
unordered_trapezoid ``(a, b, c, d)``          branch (``fuzzyjax.unordered``)
constant           ``(c,)``                   Sugeno consequent ``c``
linear             ``(k_1, ..., k_n, c)``     Sugeno consequent ``k . x + c``
================== ========================== ======================================
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import jax
import jax.numpy as jnp

from .bounds import bounded_ratio as bounded_ratio
from .bounds import gaussian_reach as gaussian_reach
from .bounds import max_exponent as max_exponent
from .bounds import min_width as min_width
from .unordered import unordered_trapezoid, unordered_triangle

# Bound on the bell's exponent b: far beyond any useful value, and 2 b log|t| stays
# finite for every finite t.
_MAX_BELL_POWER = 1e30


def _unit(d, width):
    """``clip(d / width, 0, 1)`` for ``width > 0``, exactly 1 at ``d == width``, with
    finite gradients for any ``d`` (also +-inf: the double-``where`` rule)."""
    inside = (d > 0) & (d < width)
    t = bounded_ratio(jnp.where(inside, d, 0.0), width)
    return jnp.where(d >= width, 1.0, jnp.where(inside, t, 0.0))


def _flank(x, a, b, curve):
    """0 below ``a``, 1 from ``b`` on, ``curve(t)`` between, ``t = (x - a) / (b - a)``.

    ``a == -inf`` is an open shoulder (1 everywhere); a width below ``min_width`` (or
    ``a == b``, or an infinite ``b``) is a step at ``b``.
    """
    x, a, b = jnp.asarray(x), jnp.asarray(a), jnp.asarray(b)  # b - a in x's dtype
    width = b - a
    sloped = (width > min_width(x, a, b)) & jnp.isfinite(width)
    safe_width = jnp.where(sloped, width, 1.0)
    safe_a = jnp.where(jnp.isfinite(a), a, 0.0)
    t = _unit(x - safe_a, safe_width)
    step = jnp.where(x >= b, 1.0, 0.0)
    return jnp.where(jnp.isneginf(a), 1.0, jnp.where(sloped, curve(t), step))


def _rise(x, a, b):
    """Left flank: 0 below ``a``, 1 from ``b`` on, linear between (exactly 1 at ``b``).

    ``a == -inf`` is an open shoulder (1 everywhere); ``a == b`` is a step at ``b``.
    """
    return _flank(x, a, b, lambda t: t)


def _fall(x, c, d):
    """Right flank: 1 up to ``c``, 0 from ``d`` on, linear between (mirror of _rise)."""
    return _rise(-x, -d, -c)


def triangle(x, a, b, c):
    """Triangle with feet ``a``, ``c`` and peak ``b`` (``a <= b <= c``)."""
    return jnp.minimum(_rise(x, a, b), _fall(x, b, c))


def trapezoid(x, a, b, c, d):
    """Trapezoid with feet ``a``, ``d`` and top ``[b, c]``; infinite ends are open."""
    return jnp.minimum(_rise(x, a, b), _fall(x, c, d))


def _spread(x, width):
    """``(|width|, whether it is wider than min_width, a safe divisor)``."""
    span = jnp.abs(width)
    positive = span > min_width(x, width)
    return span, positive, jnp.where(positive, span, 1.0)


def gaussian(x, mean, sigma):
    """Gaussian bell; ``sigma == 0`` (or below ``min_width``) is a spike (1 at
    ``mean``, 0 elsewhere)."""
    _, positive, safe = _spread(x, sigma)
    d = x - mean
    reach = gaussian_reach(jnp.result_type(d, 0.0))
    near = jnp.abs(d) < reach * safe  # false for infinite d
    t = bounded_ratio(jnp.where(near, d, 0.0) / reach, safe)
    value = jnp.where(near, jnp.exp(-0.5 * jnp.square(reach * t)), 0.0)
    return jnp.where(positive, value, jnp.where(x == mean, 1.0, 0.0))


def bell(x, a, b, c):
    """Generalised bell ``1 / (1 + |(x - c) / a|^(2 b))``. At ``x == c`` it is 1 for
    ``b > 0``, 1/2 for ``b == 0`` and 0 for ``b < 0`` (an inverted bell), as MATLAB's
    ``gbellmf`` and fuzzylite's Bell compute ``0^(2b)``; ``a == 0`` is its limit,
    that value at ``c`` and the other (``1 - `` it) elsewhere: a spike for ``b > 0``."""
    _, positive, safe = _spread(x, a)
    d = jnp.abs(x - c)
    nonzero = d > 0
    # log|t| = log|x - c| - log|a| never overflows; an infinite |x - c| counts as the
    # largest finite one (the exponent is clipped long before).
    big = jnp.finfo(jnp.result_type(d, 0.0)).max
    finite_d = jnp.where(jnp.isfinite(d), d, big)
    log_t = jnp.log(jnp.where(nonzero, finite_d, 1.0)) - jnp.log(safe)
    power = jnp.clip(b, -_MAX_BELL_POWER, _MAX_BELL_POWER)
    bound = max_exponent(jnp.result_type(d, 0.0))
    exponent = jnp.clip(2.0 * power * log_t, -bound, bound)
    at_c = jnp.where(power > 0, 1.0, jnp.where(power < 0, 0.0, 0.5))
    value = jnp.where(nonzero, 1.0 / (1.0 + jnp.exp(exponent)), at_c)
    value = jnp.where(nonzero & (exponent >= bound), 0.0, value)
    return jnp.where(positive, value, jnp.where(x == c, at_c, 1.0 - at_c))


def sigmoid(x, slope, center):
    """Logistic ``1 / (1 + exp(-slope (x - center)))``."""
    d = x - center
    finite = jnp.isfinite(d)
    bound = max_exponent(jnp.result_type(d, slope, 0.0))
    # an infinite distance gives the limit: 0 or 1 (0.5 for a zero slope)
    z = jnp.where(
        finite,
        slope * jnp.where(finite, d, 0.0),
        jnp.sign(slope) * jnp.sign(d) * bound,
    )
    z = jnp.clip(z, -bound, bound)
    value = 1.0 / (1.0 + jnp.exp(-z))
    return jnp.where(z <= -bound, 0.0, jnp.where(z >= bound, 1.0, value))


def _spline_rise(x, a, b):
    """S-spline flank: 0 up to ``a``, 1 from ``b`` on, ``2 t^2`` then ``1 - 2 (1-t)^2``.

    ``a == -inf`` is 1 everywhere; ``a == b`` is a step at ``b`` (as MATLAB's smf).
    """
    return _flank(
        x, a, b, lambda t: jnp.where(t <= 0.5, 2.0 * t * t, 1.0 - 2.0 * (1.0 - t) ** 2)
    )


def gaussian2(x, mean1, sigma1, mean2, sigma2):
    """Two-sided Gaussian: ``gaussian(mean1, sigma1)`` below ``mean1``, 1 between the
    means, ``gaussian(mean2, sigma2)`` above ``mean2`` (the product of the flanks)."""
    left = jnp.where(x < mean1, gaussian(x, mean1, sigma1), 1.0)
    right = jnp.where(x > mean2, gaussian(x, mean2, sigma2), 1.0)
    return left * right


def sshape(x, a, b):
    """S-shaped spline rising from 0 at ``a`` to 1 at ``b`` (MATLAB smf)."""
    return _spline_rise(x, a, b)


def zshape(x, a, b):
    """Z-shaped spline falling from 1 at ``a`` to 0 at ``b`` (MATLAB zmf)."""
    return _spline_rise(-x, -b, -a)


def pishape(x, a, b, c, d):
    """Pi-shaped spline: rises on ``[a, b]``, 1 on ``[b, c]``, falls on ``[c, d]``."""
    return _spline_rise(x, a, b) * _spline_rise(-x, -d, -c)


def rectangle(x, a, b):
    """1 on the closed interval ``[a, b]``, 0 elsewhere."""
    return jnp.where((x >= a) & (x <= b), 1.0, 0.0)


def sigmoid_difference(x, slope1, center1, slope2, center2):
    """``|sigmoid(slope1, center1) - sigmoid(slope2, center2)|`` (MATLAB dsigmf)."""
    return jnp.abs(sigmoid(x, slope1, center1) - sigmoid(x, slope2, center2))


def sigmoid_product(x, slope1, center1, slope2, center2):
    """``sigmoid(slope1, center1) * sigmoid(slope2, center2)`` (MATLAB psigmf)."""
    return sigmoid(x, slope1, center1) * sigmoid(x, slope2, center2)


def ramp(x, start, end):
    """Linear from 0 at ``start`` to 1 at ``end`` (falling when ``end < start``).

    As fuzzylite's Ramp: 1 beyond ``end``, 0 beyond ``start``, and 0 everywhere when
    ``start == end``.
    """
    rising = _rise(x, start, end)
    falling = _fall(x, end, start)
    return jnp.where(start < end, rising, jnp.where(start > end, falling, 0.0))


def cosine(x, center, width):
    """Raised cosine of total width ``width`` around ``center``; 0 outside it.

    ``width == 0`` (or below ``min_width``) is a spike (1 at ``center``, 0 elsewhere).
    """
    _, positive, safe = _spread(x, width)
    d = x - center
    inside = jnp.abs(d) <= 0.5 * safe  # false for infinite d
    t = bounded_ratio(jnp.where(inside, d, 0.0), safe)
    value = jnp.where(inside, 0.5 * (1.0 + jnp.cos(2.0 * jnp.pi * t)), 0.0)
    return jnp.where(positive, value, jnp.where(x == center, 1.0, 0.0))


def spike(x, center, width):
    """``exp(-|10 (x - center) / width|)``; ``width == 0`` is 1 at ``center`` only.

    Exactly 0 where the exponent passes ``max_exponent``.
    """
    _, positive, safe = _spread(x, width)
    d = x - center
    bound = max_exponent(jnp.result_type(d, 0.0))
    near = jnp.abs(d) < (bound / 10.0) * safe  # false for infinite d
    t = bounded_ratio(jnp.where(near, d, 0.0) * (10.0 / bound), safe)
    value = jnp.where(near, jnp.exp(-bound * jnp.abs(t)), 0.0)
    return jnp.where(positive, value, jnp.where(x == center, 1.0, 0.0))


def concave(x, inflection, end):
    """fuzzylite's Concave: ``(e - i) / (2 e - i - x)`` below ``end`` and 1 from it
    when ``inflection <= end``; mirrored (``(i - e) / (i - 2 e + x)`` above ``end``)
    when ``inflection > end``. The value is 0.5 at the inflection point."""
    increasing = inflection <= end
    below = jnp.where(increasing, x < end, x > end)
    gap = jnp.abs(end - inflection)
    distance = jnp.where(below, jnp.abs(end - x), 1.0)
    return jnp.where(below, gap / (gap + distance), 1.0)


class Shape(NamedTuple):
    """A membership shape: its function and the names of its parameters in order."""

    function: Callable
    parameters: tuple[str, ...]
    ordered: bool  # whether the parameters must be non-decreasing (piecewise-linear)
    # Whether a term takes any positive multiple of ``parameters`` (``discrete``'s
    # points); such a shape's function takes the parameter vector whole.
    variadic: bool = False


SHAPES: dict[str, Shape] = {
    "triangle": Shape(triangle, ("a", "b", "c"), True),
    "trapezoid": Shape(trapezoid, ("a", "b", "c", "d"), True),
    "gaussian": Shape(gaussian, ("mean", "sigma"), False),
    "bell": Shape(bell, ("a", "b", "c"), False),
    "sigmoid": Shape(sigmoid, ("slope", "center"), False),
    "gaussian2": Shape(gaussian2, ("mean1", "sigma1", "mean2", "sigma2"), False),
    "sshape": Shape(sshape, ("a", "b"), True),
    "zshape": Shape(zshape, ("a", "b"), True),
    "pishape": Shape(pishape, ("a", "b", "c", "d"), True),
    "rectangle": Shape(rectangle, ("a", "b"), True),
    "sigmoid_difference": Shape(
        sigmoid_difference, ("slope1", "center1", "slope2", "center2"), False
    ),
    "sigmoid_product": Shape(
        sigmoid_product, ("slope1", "center1", "slope2", "center2"), False
    ),
    "ramp": Shape(ramp, ("start", "end"), False),
    "cosine": Shape(cosine, ("center", "width"), False),
    "spike": Shape(spike, ("center", "width"), False),
    "concave": Shape(concave, ("inflection", "end"), False),
    "unordered_triangle": Shape(unordered_triangle, ("a", "b", "c"), False),
    "unordered_trapezoid": Shape(unordered_trapezoid, ("a", "b", "c", "d"), False),
}

# Sugeno consequents: functions of the crisp inputs, not membership functions.
SUGENO_SHAPES = ("constant", "linear")
# fuzzylite's Function term (``Term.formula``): a membership function of ``x`` or a
# Sugeno consequent; evaluated from its formula (``fuzzyjax.expression_ops``).
FUNCTION = "function"


def membership(shape: str, x, params):
    """Degree of ``x`` in a term of the given shape with a parameter vector ``params``.

    Args:
        shape: a key of ``SHAPES``.
        x: inputs, any shape.
        params: the term's parameters, shape ``(n_parameters,)``.

    Returns:
        Degrees with the shape of ``x``.
    """
    if shape == FUNCTION:
        raise ValueError(
            "a function term is evaluated from its formula (fuzzyjax.firing."
            "sample_terms), not by membership()"
        )
    spec = SHAPES[shape]
    params = jnp.asarray(params)
    if spec.variadic:
        return spec.function(x, params)
    return spec.function(x, *(params[i] for i in range(len(spec.parameters))))


# ``membership`` compiled once per shape and argument shapes: sampling terms on a grid
# outside a traced program (plots, the C export's tables) in one call, not op by op.
compiled_membership = jax.jit(membership, static_argnums=0)


def discrete(x, points):
    """fuzzylite's Discrete: linear interpolation between the points ``(x_k, y_k)``
    of ``points = (x1, y1, ..., xn, yn)`` (``x_k`` non-decreasing), ``y1`` up to
    ``x1`` and ``yn`` from ``xn`` on; two points at one ``x`` make a step there.

    Written as ``y1`` plus one rising flank per segment, scaled by the segment's
    rise, so that every value and gradient is finite (a step has no slope).
    """
    xs, ys = points[0::2], points[1::2]  # the point index first (terms stacked last)
    # Outside the points the value is constant: a finite stand-in for x there (an
    # infinite one would give 0 * inf in the flanks' derivatives).
    x = jnp.clip(x, xs[0] - 1.0, xs[-1] + 1.0)
    value = jnp.zeros(jnp.broadcast_shapes(jnp.shape(x), ys[0].shape), ys.dtype)
    value = value + ys[0]
    for k in range(xs.shape[0] - 1):
        value = value + (ys[k + 1] - ys[k]) * _rise(x, xs[k], xs[k + 1])
    return value


SHAPES["discrete"] = Shape(discrete, ("x", "y"), False, variadic=True)


def binary(x, start, direction):
    """fuzzylite's Binary: 1 on ``[start, inf)`` when ``direction > start``, on
    ``(-inf, start]`` when ``direction < start``; 0 elsewhere (and everywhere when
    ``direction == start``). A step: its derivatives are 0."""
    up = (direction > start) & (x >= start)
    down = (direction < start) & (x <= start)
    return jnp.where(up | down, 1.0, 0.0)


SHAPES["binary"] = Shape(binary, ("start", "direction"), False)
