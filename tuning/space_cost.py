"""The cost of a search space's vectors: ``cost(space.decode(vector))``, a pytree.

``SpaceCost`` joins a ``SearchSpace`` and a cost of parameters into the cost of
flat vectors that PSO, the GA and the refinement of ``tuning.tune`` evaluate,
optionally in coordinates scaled to the unit box; ``as_cost`` makes a plain
function a pytree without leaves, so that jitted code takes any cost as an
argument.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp


class SpaceCost:
    """``cost(space.decode(vector))``: a pytree of the space and the cost."""

    def __init__(self, space, cost, normalized=False):
        self.space, self.cost, self.normalized = space, cost, normalized

    def vector(self, z):
        if not self.normalized:
            return z
        return self.space.lower + z * (self.space.upper - self.space.lower)

    def decode(self, z):
        return self.space.decode(self.vector(z))

    def __call__(self, z):
        return self.cost(self.decode(z))

    def batch(self, population):
        """Costs of a population (leading axis), ``(n,)``: the cost's own
        ``population_cost(population, decode)`` where it has one (the tracking
        objectives, which put the population innermost in their rollouts), else
        ``jax.vmap``."""
        population_cost = getattr(self.cost, "population_cost", None)
        if population_cost is not None:
            return population_cost(population, self.decode)
        return jax.vmap(self)(population)

    def project(self, z):
        if self.normalized:
            return jnp.clip(z, 0.0, 1.0)
        return self.space.project(z)


class StaticCost:
    """A plain function as a cost: no leaves, the function itself static."""

    def __init__(self, fn):
        self.fn = fn

    def __call__(self, params):
        return self.fn(params)


jax.tree_util.register_pytree_node(
    StaticCost, lambda c: ((), c.fn), lambda fn, _: StaticCost(fn)
)


def as_cost(cost):
    """``cost`` as a pytree: a function that is a leaf becomes a ``StaticCost``."""
    if cost is not None and jax.tree_util.all_leaves([cost]) and callable(cost):
        return StaticCost(cost)
    return cost


jax.tree_util.register_pytree_node(
    SpaceCost,
    lambda c: ((c.space, c.cost), c.normalized),
    lambda normalized, leaves: SpaceCost(*leaves, normalized),
)
