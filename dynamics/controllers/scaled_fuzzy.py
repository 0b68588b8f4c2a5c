"""A fuzzy controller for any plant: a fuzzyjax system between input and output
scalings.

``command = output_gain * F(input_gain * observation + input_offset) +
output_offset``, with ``F`` any ``fuzzyjax.FuzzySystem`` (built in Python or loaded
from ``.fis`` / ``.fll``) or ``fuzzyjax.Type2System``: the plant's observation,
scaled into the system's universes, in; the system's outputs, scaled into the
plant's command, out. Gains and offsets are traced parameters beside the system's
own, so a tuner may move them too. ``plant.fuzzy_controller(system)`` builds one
with the scalings that plant's observation needs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

import fuzzyjax as fj


class ScaledFuzzyParams(NamedTuple):
    """Parameters of a ``ScaledFuzzyController``.

    Attributes:
        fuzzy: the system's ``fuzzyjax.Params`` (or ``Type2Params``).
        input_gain: per input, ``(n_inputs,)``.
        input_offset: per input, ``(n_inputs,)``, added after the gain.
        output_gain: per output, ``(n_outputs,)``.
        output_offset: per output, ``(n_outputs,)``, added after the gain.
    """

    fuzzy: object
    input_gain: jax.Array
    input_offset: jax.Array
    output_gain: jax.Array
    output_offset: jax.Array


def _vector(value, size: int, what: str, dtype):
    dtype = jnp.result_type(float) if dtype is None else dtype
    v = np.asarray(value, dtype=float)
    if v.shape not in ((), (size,)):
        raise ValueError(f"{what} must be one number or {size}, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{what} must be finite, got {value!r}")
    return jnp.asarray(np.broadcast_to(v, (size,)), dtype)


@dataclass(frozen=True)
class ScaledFuzzyController:
    """Any fuzzyjax system as a controller ``(params, plant_params, observation,
    reference) -> command`` (see the module docstring).

    Args:
        system: a ``fuzzyjax.FuzzySystem`` or ``fuzzyjax.Type2System``; its inputs
            take the observation's entries in order, its outputs give the
            command's.
    """

    system: fj.FuzzySystem | fj.Type2System

    name = "scaled_fuzzy"

    def __post_init__(self):
        if not isinstance(self.system, fj.FuzzySystem | fj.Type2System):
            raise ValueError(
                "system must be a fuzzyjax.FuzzySystem or Type2System, got "
                f"{type(self.system).__name__}"
            )

    @property
    def base(self) -> fj.FuzzySystem:
        """The type-1 system (the system itself, or a type-2 system's base)."""
        if isinstance(self.system, fj.Type2System):
            return self.system.base
        return self.system

    @property
    def num_inputs(self) -> int:
        return len(self.base.inputs)

    @property
    def num_outputs(self) -> int:
        return len(self.base.outputs)

    def init_params(
        self,
        fuzzy=None,
        input_gain=1.0,
        input_offset=0.0,
        output_gain=1.0,
        output_offset=0.0,
        dtype=None,
    ) -> ScaledFuzzyParams:
        """The system's parameters (its own, or ``fuzzy``) and the scalings (one
        number for all, or one per input / output).

        Raises:
            ValueError: a scaling of the wrong length, or not finite.
        """
        if fuzzy is None:
            fuzzy = (
                self.system.init_params(dtype=dtype)
                if isinstance(self.system, fj.Type2System)
                else self.system.init_params(dtype)
            )
        n_in, n_out = self.num_inputs, self.num_outputs
        return ScaledFuzzyParams(
            fuzzy,
            _vector(input_gain, n_in, "input_gain", dtype),
            _vector(input_offset, n_in, "input_offset", dtype),
            _vector(output_gain, n_out, "output_gain", dtype),
            _vector(output_offset, n_out, "output_offset", dtype),
        )

    def prepare(self, params: ScaledFuzzyParams) -> ScaledFuzzyParams:
        """``params`` with the output sets sampled (``fuzzyjax.prepare``): the closed
        loop calls it once, before its steps."""
        return params._replace(fuzzy=fj.prepare(self.system, params.fuzzy))

    def __call__(self, params: ScaledFuzzyParams, plant_params, observation, reference):
        if jnp.shape(observation)[-1:] != (self.num_inputs,):
            raise ValueError(
                f"system {self.base.name!r} has {self.num_inputs} inputs "
                f"({', '.join(v.name for v in self.base.inputs)}); the plant's "
                f"observation has shape {jnp.shape(observation)}"
            )
        x = params.input_gain * observation + params.input_offset
        if isinstance(self.system, fj.Type2System):
            y = fj.evaluate_type2(self.system, params.fuzzy, x)
        else:
            y = fj.evaluate(self.system, params.fuzzy, x, closed_form=True)
        return params.output_gain * y + params.output_offset


jax.tree_util.register_static(ScaledFuzzyController)
