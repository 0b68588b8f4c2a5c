"""Water-level control of a tank, in the spirit of MATLAB's water-tank example
(``sltank``, whose fuzzy controller is ``tank.fis``).

Model: a tank of cross-section ``A`` filled through a valve of opening ``v`` in
``[0, 1]`` and drained through an orifice, ``A h' = b v - a sqrt(h)`` (the outflow is
proportional to the square root of the level ``h``, in m). The command ``u`` in
``[-1, 1]`` is the valve's rate, ``v' = valve_rate * u``, and the opening stays in
``[0, 1]``. State ``(h, v)``; over one step the command is held, the opening moves
linearly to ``clip(v + dt valve_rate u, 0, 1)`` and the level integrates by one
classic Runge-Kutta step along it.

Observation: ``(r - h, h')``, the level error against the reference ``r`` and the
level's rate (the inputs ``level`` and ``rate`` of ``tank.fis``, whose output
``valve`` is ``u``). Reference: a stepped level, ``levels`` each held for an equal
share of the run. Error: ``|r - h|`` (m), so the closed-loop cost is the RMS level
error.

Defined behaviour at the edges: the level never goes below zero (a step that
would empty the tank leaves it at 0, where the outflow stops); below 1 mm the
outflow is linear in the level instead of ``sqrt`` (so that the step stays stable
and the gradients finite at an empty tank); the opening saturates at 0 and 1.
With the valve fully open the level settles at ``(b / a)^2`` (6.25 m by default):
the tank does not overflow.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from .. import noise as noise_
from ..controllers import ScaledFuzzyController
from ..paths import num_steps

# Below this level (m) the outflow is linear in the level: Torricelli's sqrt has an
# infinite slope at an empty tank, which makes the step unstable and the gradients
# infinite; 1 mm keeps the slope a / (A sqrt(1e-3)) = 3.2 1/s by default.
LINEAR_BELOW = 1e-3


class TankParams(NamedTuple):
    """Physical parameters (traced).

    Attributes:
        area: cross-section ``A`` (m^2).
        inflow_gain: ``b``, the inflow at full opening (m^3/s).
        outflow_gain: ``a`` of the outflow ``a sqrt(h)`` (m^2.5/s).
        valve_rate: the opening's rate at ``u = 1`` (1/s).
    """

    area: jax.Array
    inflow_gain: jax.Array
    outflow_gain: jax.Array
    valve_rate: jax.Array


def root(level):
    """``sqrt(level)`` for ``level >= LINEAR_BELOW``, linear below (0 at or under
    0), with finite gradients everywhere."""
    small = level < LINEAR_BELOW
    safe = jnp.where(small, LINEAR_BELOW, level)
    linear = jnp.maximum(level, 0.0) / np.sqrt(LINEAR_BELOW)
    return jnp.where(small, linear, jnp.sqrt(safe))


def level_rate(params: TankParams, level, opening):
    """``h' = (b v - a sqrt(h)) / A`` (m/s)."""
    inflow = params.inflow_gain * opening
    return (inflow - params.outflow_gain * root(level)) / params.area


@dataclass(frozen=True)
class Tank:
    """The water tank (see the module docstring).

    Args:
        duration: length of the run (s).
        dt: step length (s).
        levels: the reference levels (m), each held for ``duration / len(levels)``.
        initial_level: the level at ``t = 0`` (m); the valve starts at the opening
            that holds it.
        area: ``A`` (m^2).
        inflow_gain: ``b`` (m^3/s).
        outflow_gain: ``a`` (m^2.5/s).
        valve_rate: ``v'`` at full command (1/s).
    """

    duration: float = 120.0
    dt: float = 0.1
    levels: tuple[float, ...] = (1.5, 0.75, 1.25)
    initial_level: float = 1.0
    area: float = 20.0
    inflow_gain: float = 5.0
    outflow_gain: float = 2.0
    valve_rate: float = 1.0

    name = "tank"
    command_shape = (1,)
    error_unit = "m"

    def __post_init__(self):
        n = num_steps(self.duration, self.dt)
        levels = tuple(self.levels)
        object.__setattr__(self, "levels", levels)
        if not levels or len(levels) > n:
            raise ValueError(
                f"levels needs between 1 and {n} reference levels, got {len(levels)}"
            )
        positive = ("area", "inflow_gain", "outflow_gain", "valve_rate")
        for name in positive:
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"tank {name} must be positive, got {value!r}")
        for name, value in [("initial_level", self.initial_level)] + [
            ("levels", v) for v in levels
        ]:
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"tank {name} must be >= 0 and finite, got {value!r}")

    @property
    def num_steps(self) -> int:
        return num_steps(self.duration, self.dt)

    def init_params(self, dtype=None) -> TankParams:
        dtype = jnp.result_type(float) if dtype is None else dtype
        return TankParams(
            *(
                jnp.asarray(getattr(self, k), dtype)
                for k in ("area", "inflow_gain", "outflow_gain", "valve_rate")
            )
        )

    def initial_state(self, dtype=None):
        """``(h0, v0)`` with ``v0 = a sqrt(h0) / b`` (clipped to ``[0, 1]``)."""
        dtype = jnp.result_type(float) if dtype is None else dtype
        opening = min(
            1.0, self.outflow_gain * np.sqrt(self.initial_level) / self.inflow_gain
        )
        return jnp.asarray((self.initial_level, opening), dtype)

    def reference(self, dtype=None):
        """The reference level at every step, ``(N,)``."""
        dtype = jnp.result_type(float) if dtype is None else dtype
        n = self.num_steps
        segment = np.minimum(np.arange(n) * len(self.levels) // n, len(self.levels) - 1)
        return jnp.asarray(np.asarray(self.levels)[segment], dtype)

    def error(self, params, state, reference):
        return jnp.abs(reference - state[0])

    def measure(self, params, state, noise: noise_.Noise, key):
        """The level with measurement noise."""
        return state.at[0].add(noise_.draw(noise, key, (), state.dtype))

    def observe(self, params, state, reference):
        """``(r - h, h')``."""
        rate = level_rate(params, state[0], state[1])
        return jnp.stack([reference - state[0], rate])

    def actuate(self, params, command):
        return jnp.clip(command, -1.0, 1.0)

    def step(self, params, state, command, dt):
        level, opening = state[0], state[1]
        new_opening = jnp.clip(opening + dt * params.valve_rate * command[0], 0.0, 1.0)
        slope = (new_opening - opening) / dt

        def f(t, h):
            return level_rate(params, h, opening + slope * t)

        k1 = f(0.0, level)
        k2 = f(0.5 * dt, level + 0.5 * dt * k1)
        k3 = f(0.5 * dt, level + 0.5 * dt * k2)
        k4 = f(dt, level + dt * k3)
        new_level = level + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        return jnp.stack([jnp.maximum(new_level, 0.0), new_opening])

    def fuzzy_controller(self, system, fuzzy_params=None, dtype=None):
        """``system`` (inputs: level error in m, level rate in m/s; output: the
        valve rate in ``[-1, 1]``, as ``tank.fis``) as this plant's controller.

        Returns:
            ``(controller, params)``.

        Raises:
            ValueError: a system without 2 inputs and 1 output.
        """
        controller = ScaledFuzzyController(system)
        if (controller.num_inputs, controller.num_outputs) != (2, 1):
            raise ValueError(
                "the tank's controller needs 2 inputs (level error, level rate) and "
                f"1 output (valve rate); system {controller.base.name!r} has "
                f"{controller.num_inputs} and {controller.num_outputs}"
            )
        return controller, controller.init_params(fuzzy_params, dtype=dtype)


jax.tree_util.register_static(Tank)
