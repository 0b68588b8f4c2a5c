"""The traced parameters of a fuzzy system: their structure, their values at
construction (``FuzzySystem.init_params``) and the check of a given tree
(``FuzzySystem.check_params``)."""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np


class Params(NamedTuple):
    """Traced parameters of a system.

    Attributes:
        inputs: ``{variable: {term: parameter vector}}`` for the inputs.
        outputs: the same for the outputs.
        rule_weights: one weight per rule, shape ``(n_rules,)``.
    """

    inputs: dict
    outputs: dict
    rule_weights: jax.Array


def initial(system, dtype=None) -> Params:
    """The parameters ``system``'s terms and rules were built with, in ``dtype``."""
    dt = jnp.dtype(dtype) if dtype is not None else jnp.result_type(float)
    if not jnp.issubdtype(dt, jnp.floating):
        raise ValueError(f"dtype must be a floating type, got {dt}")

    def fitted(values, label):
        with np.errstate(over="ignore"):
            cast = np.asarray(values, dt)
        wide = np.asarray(values, np.float64)
        bad = np.isfinite(wide) & ~np.isfinite(cast)
        if bad.any():
            raise ValueError(
                f"{label}: {float(wide[bad][0]):g} does not fit {dt.name} "
                f"(largest {float(np.finfo(dt).max):g}); use float64 "
                "(jax.config.update('jax_enable_x64', True), init_params(float64))"
            )
        return cast

    def block(kind, variables):
        return {
            v.name: {
                t.name: fitted(t.parameters, f"{kind} {v.name!r} term {t.name!r}")
                for t in v.terms
            }
            for v in variables
        }

    weights = fitted([r.weight for r in system.rules], "rule weights")
    # one transfer of the whole tree (a large system has thousands of terms)
    return jax.device_put(
        Params(block("input", system.inputs), block("output", system.outputs), weights)
    )


def check(system, params: Params) -> None:
    """Raise a ``ValueError`` naming the first parameter of the wrong structure."""
    if not isinstance(params, Params):
        raise ValueError(f"params must be fuzzyjax Params, got {type(params).__name__}")
    for label, variables, block in (
        ("input", system.inputs, params.inputs),
        ("output", system.outputs, params.outputs),
    ):
        if set(block) != {v.name for v in variables}:
            raise ValueError(
                f"params.{label}s has variables {sorted(block)}, expected "
                f"{[v.name for v in variables]}"
            )
        for v in variables:
            if set(block[v.name]) != set(v.term_names):
                raise ValueError(
                    f"params for {label} {v.name!r} name terms "
                    f"{sorted(block[v.name])}, expected {list(v.term_names)}"
                )
            for t in v.terms:
                shape = jnp.shape(block[v.name][t.name])
                if shape != (len(t.parameters),):
                    raise ValueError(
                        f"params for {label} {v.name!r}, term {t.name!r} "
                        f"({t.shape}): shape {shape}, expected "
                        f"({len(t.parameters)},)"
                    )
    shape = jnp.shape(params.rule_weights)
    if shape != (system.n_rules,):
        raise ValueError(f"rule_weights: shape {shape}, expected ({system.n_rules},)")
