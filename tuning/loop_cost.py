"""Closed-loop costs: a fuzzy system's parameters -> the RMS error of any plant's loop.

``loop_cost(plant, system)`` wraps ``dynamics.closed_loop_cost`` for the search
spaces of ``tuning.search_space``: the cost takes ``fuzzyjax.Params`` of ``system``,
puts them into the controller that ``plant.fuzzy_controller(system)`` builds (its
scalings kept) and runs the plant's default closed loop (its reference, initial
state and step). With ``noise_seeds=S`` it is the robust cost: the mean over ``S``
measurement-noise keys of the plant's noise model (``dynamics.noise``).

The cost is a pytree: the controller's other parameters and the noise keys are
leaves, the plant and controller static, so jitted code compiles once per shape.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import jax
import jax.numpy as jnp

import dynamics as dyn
import fuzzyjax as fj


@dataclass(frozen=True)
class LoopCost:
    """The closed-loop cost of a fuzzy system on a plant.

    Attributes:
        plant: a plant of ``dynamics.plants`` (static).
        system: the fuzzy system (static).
        controller: ``plant.fuzzy_controller(system)``'s controller (static).
        base: that controller's parameters; ``fuzzy`` is replaced by the tuned ones.
        noise: ``None`` or a ``dynamics.noise.Noise`` (static).
        keys: the noise keys, ``(S,)`` (``None`` without noise).
        truncate: truncated back-propagation every ``truncate`` steps (static).
    """

    plant: Any
    system: fj.FuzzySystem
    controller: Any
    base: Any
    noise: Any = None
    keys: Any = None
    truncate: int | None = None

    def controller_params(self, params):
        return self.base._replace(fuzzy=params)

    def _loop(self, fn, params, key, **options):
        """``fn`` (``dynamics.closed_loop`` or ``closed_loop_cost``) with ``params``,
        and this cost's noise where ``key`` is given."""
        noise = None if key is None else self.noise
        p = self.controller_params(params)
        return fn(self.plant, self.controller, p, noise=noise, key=key, **options)

    def run(self, params, key=None):
        """The closed loop's traces (``dynamics.Run``) with ``params``."""
        return self._loop(dyn.closed_loop, params, key)

    def _one(self, params, key):
        return self._loop(dyn.closed_loop_cost, params, key, truncate=self.truncate)

    def __call__(self, params):
        if self.keys is None:
            return self._one(params, None)
        return jnp.mean(jax.vmap(lambda k: self._one(params, k))(self.keys))

    def population_cost(self, population, decode=None):
        """The cost of ``decode(member)`` for each member, ``(n,)`` (``SpaceCost.batch``
        calls it with its space's decoder). The population is the innermost batch
        of the loops, the noise keys outside it: XLA vectorises the minor axis."""

        def members(key):  # (n,)
            def cost(member):
                return self._one(member if decode is None else decode(member), key)

            return jax.vmap(cost)(population)

        if self.keys is None:
            return members(None)
        return jnp.mean(jax.vmap(members)(self.keys), axis=0)

    def with_system(self, system: fj.FuzzySystem) -> LoopCost:
        """The same loop with another system of the same variables (the GA's)."""
        controller, base = self.plant.fuzzy_controller(system)
        base = self.base._replace(fuzzy=base.fuzzy)
        return replace(self, system=system, controller=controller, base=base)


jax.tree_util.register_pytree_node(
    LoopCost,
    lambda c: (
        (c.base, c.keys),
        (c.plant, c.system, c.controller, c.noise, c.truncate),
    ),
    lambda aux, leaves: LoopCost(
        aux[0], aux[1], aux[2], leaves[0], aux[3], leaves[1], aux[4]
    ),
)


def loop_cost(
    plant,
    system: fj.FuzzySystem,
    *,
    noise_seeds: int = 0,
    noise=None,
    seed: int = 0,
    truncate: int | None = None,
    dtype=None,
) -> LoopCost:
    """The closed-loop cost of ``system`` as ``plant``'s controller.

    Args:
        plant: a plant (``dynamics.plants.make(name, options)``).
        system: a ``fuzzyjax.FuzzySystem`` whose inputs and outputs fit the
            plant's fuzzy controller.
        noise_seeds: ``S >= 1`` for the robust cost over ``S`` noise keys.
        noise: the noise model (default ``dynamics.noise.paper_noise()``).
        seed: the seed the noise keys are drawn from.
        truncate: truncated back-propagation (see ``dynamics.closed_loop_cost``).
        dtype: the controller parameters' dtype.

    Raises:
        ValueError: a negative ``noise_seeds``, or a system the plant's controller
            refuses.
    """
    if isinstance(noise_seeds, bool) or not isinstance(noise_seeds, int):
        raise ValueError(f"noise_seeds must be an integer, got {noise_seeds!r}")
    if noise_seeds < 0:
        raise ValueError(f"noise_seeds must be 0 or more, got {noise_seeds}")
    controller, base = plant.fuzzy_controller(system, dtype=dtype)
    keys = None
    if noise_seeds:
        noise = dyn.noise.paper_noise() if noise is None else noise
        keys = jax.random.split(jax.random.key(seed), noise_seeds)
    return LoopCost(
        plant,
        system,
        controller,
        base,
        noise if keys is not None else None,
        keys,
        truncate,
    )
