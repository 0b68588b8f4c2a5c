"""The population axis spread over every device with ``jax.sharding``.

A swarm of ``n`` particles (or a GA population) is one vmapped, jitted evaluation;
on several devices the leading (population) axis is split over a one-dimensional
``Mesh`` named ``"population"`` and XLA partitions the vmapped rollouts, each device
simulating its share. Reductions over the population (the global best) are exact,
and JAX's partitionable random numbers do not depend on the layout, so a sharded run
gives the same numbers as an unsharded one.

On a CPU, several host devices are made with
``XLA_FLAGS=--xla_force_host_platform_device_count=N`` set before JAX is imported.

    sharding = population_sharding()          # all of jax.devices()
    state, history = pso.run(strategy, cost, key, 100, sharding=sharding)
"""

from __future__ import annotations

import jax
import numpy as np
from jax.sharding import Mesh, NamedSharding, PartitionSpec

AXIS = "population"


def population_mesh(devices=None) -> Mesh:
    """A one-dimensional mesh over ``devices`` (default: ``jax.devices()``)."""
    devices = jax.devices() if devices is None else list(devices)
    if not devices:
        raise ValueError("no devices to shard over")
    return Mesh(np.asarray(devices), (AXIS,))


def population_sharding(devices=None) -> NamedSharding:
    """Split the leading axis of every leaf over ``devices``; the rest replicated."""
    return NamedSharding(population_mesh(devices), PartitionSpec(AXIS))


def replicated_like(sharding: NamedSharding) -> NamedSharding:
    """The fully replicated sharding on the same mesh."""
    return NamedSharding(sharding.mesh, PartitionSpec())


def fits(num_members: int, sharding: NamedSharding | None) -> bool:
    """Whether a population of ``num_members`` splits evenly over the mesh."""
    return sharding is None or num_members % sharding.mesh.size == 0


def check_population(num_members: int, sharding: NamedSharding | None) -> None:
    """Refuse a population that does not split evenly over the devices.

    Raises:
        ValueError: naming the population size and the number of devices.
    """
    if not fits(num_members, sharding):
        raise ValueError(
            f"a population of {num_members} does not split evenly over "
            f"{sharding.mesh.size} devices; choose a multiple of {sharding.mesh.size}"
        )


def shard(tree, sharding: NamedSharding):
    """Place ``tree`` (leading population axis on every leaf) on the mesh."""
    return jax.device_put(tree, sharding)
