"""The exact continuous centroid ``integral(z mu) / integral(mu)`` of each output's
aggregated set over its universe: the same tents as the sampled centroid's closed
form, integrated instead of summed over the grid (no resolution at all).

Where a ``max``-aggregated output's traced parameters leave the neighbour order, the
integral is that of the piecewise-linear interpolation of the set sampled on the grid
(scikit-fuzzy's centroid), the nearest the grid can come.
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp

from .. import defuzzify as dz
from .. import firing
from ..inference import _aggregated_set, _check_input, _chunked, _output_grid
from ..system import FuzzySystem, Params
from . import envelope, series


def _interpolated(system: FuzzySystem, params: Params, activation, o: int, default):
    """Centroid of the piecewise-linear interpolation of the sampled set."""
    z = _output_grid(system, o, activation.dtype)
    mu = _aggregated_set(system, params, activation, o, z)
    ref = 0.5 * (z[0] + z[-1])
    h = z[1:] - z[:-1]
    left, right, u = mu[:, :-1], mu[:, 1:], z[:-1] - ref
    area = jnp.sum(h * 0.5 * (left + right), -1)
    moment = jnp.sum(h * (left * (u + h / 2) + (right - left) * (u / 2 + h / 3)), -1)
    empty = dz.is_empty(area)
    value = jnp.clip(ref + moment / jnp.where(empty, 1.0, area), z[0], z[-1])
    return jnp.where(empty, default, value)


def _rows(system: FuzzySystem, params: Params, x, closed: bool):
    acts = firing.activations(system, params.inputs, params.rule_weights, x)
    outputs = []
    for o in range(len(system.outputs)):
        default = system.default_values()[o]
        if closed:
            outputs.append(
                envelope.centroid(
                    system, params, acts[o], o, default, series.integral_sums
                )
            )
        else:
            outputs.append(_interpolated(system, params, acts[o], o, default))
    return jnp.stack(outputs, axis=-1)


@jax.jit
def continuous_centroid(system: FuzzySystem, params: Params, x):
    """Exact centroids of the aggregated output sets, shape ``(..., n_outputs)``.

    Args:
        system: a Mamdani system whose every output is in the closed form's reach
            (``envelope.reach``): triangles, trapezoids, rectangles or shoulders,
            ``min`` or ``product`` implication, ``max`` or ``sum`` aggregation.
        params: its parameters.
        x: inputs, shape ``(..., n_inputs)``.

    Raises:
        ValueError: naming the first output outside the closed form's reach.
    """
    for o, var in enumerate(system.outputs):
        if not envelope.reach(system, o):
            raise ValueError(
                f"output {var.name!r}: its aggregated set is not a sum of tents "
                "(needs triangle, trapezoid or rectangle terms, min or product "
                "implication, max or sum aggregation, the centroid defuzzifier "
                "and, with max, terms overlapping only their neighbours)"
            )
    system.check_params(params)
    x = _check_input(system, x)
    rows = x.reshape(-1, x.shape[-1])

    def run(closed: bool):
        return _chunked(partial(_rows, system, params, closed=closed), rows)

    guard = envelope.guard(system, params)
    if guard is None:
        y = run(True)
    else:
        y = jax.lax.cond(guard, lambda: run(True), lambda: run(False))
    return y.reshape(*x.shape[:-1], len(system.outputs))
