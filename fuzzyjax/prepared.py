"""Parameters prepared for many evaluations: every Mamdani output's terms sampled on
its grid once.

A closed loop evaluates the same system with the same parameters at every step.
Sampled inside the step, the consequent sets are computed again at every step, and
reverse-mode differentiation carries their derivative back to the parameters at
every step. ``prepare`` samples them once, before the loop (``dynamics`` does this for
its fuzzy controllers), and ``fuzzyjax.evaluate`` takes the result in place of the
parameters: the same outputs and gradient, to rounding. Bit for bit where the sets
are piecewise linear (triangles, trapezoids, ...); a set with an exponential
(gaussian, bell, sigmoid) sampled in another compiled program may differ in its last
bit, and the output by as much (6e-8 of the range in float32 was seen).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from . import defuzzify as dz
from . import firing
from .saturate import saturated
from .system import FuzzySystem, Params


class Prepared(NamedTuple):
    """Parameters with their output sets sampled.

    Attributes:
        params: the system's ``Params``.
        degrees: per output, its terms' degrees on its grid, ``(G, n_terms)`` in
            ``firing.term_order``; ``None`` for a Sugeno output.
    """

    params: Params
    degrees: tuple


def output_points(system: FuzzySystem, o: int, dtype):
    """Output ``o``'s grid in ``dtype``, as ``evaluate`` samples it."""
    var = system.outputs[o]
    return dz.grid(var.universe, system.resolution_of(o), system.grid).astype(dtype)


def sample_output(system: FuzzySystem, params: Params, o: int, dtype):
    """Output ``o``'s terms on its grid, ``(G, n_terms)`` in ``firing.term_order``."""
    var = system.outputs[o]
    z = output_points(system, o, dtype)
    return firing.sample_terms(var, params.outputs[var.name], z)[0]


def prepare(system: FuzzySystem, params: Params, dtype=None) -> Prepared:
    """``params`` with every Mamdani output's terms sampled on its grid.

    Args:
        system: the static system (or a ``fuzzyjax.Type2System``: its lower and
            upper output sets are sampled).
        params: its parameters.
        dtype: the dtype of the inputs it will be evaluated at (default: the
            parameters'); ``evaluate`` at inputs of another dtype samples again.

    Returns:
        ``Prepared`` (``fuzzyjax.type2.Type2Prepared``), which ``fuzzyjax.evaluate``
        (``evaluate_type2``) takes in place of ``params``.
    """
    from .type2 import Type2System, prepare_type2

    if isinstance(system, Type2System):
        return prepare_type2(system, params, dtype)
    system.check_params(params)
    if dtype is None:
        dtype = jnp.result_type(*jax.tree.leaves(params.outputs), float)
    params = saturated(params)  # as evaluate: gradients never overflow
    mamdani = system.kind == "mamdani"
    return Prepared(
        params,
        tuple(
            sample_output(system, params, o, dtype) if mamdani else None
            for o in range(len(system.outputs))
        ),
    )


def split(params, dtype, kind=Prepared):
    """``(params, sampled)``: the sets of a ``kind`` (``Prepared``, or
    ``fuzzyjax.type2.Type2Prepared``) where they were sampled in ``dtype``, else
    ``None``."""
    if not isinstance(params, kind):
        return params, None
    base, sampled = params
    same = all(leaf.dtype == dtype for leaf in jax.tree.leaves(sampled))
    return base, sampled if same else None
