"""Objectives joining the optimisers to the robot: the paper's cost (eq. 3.1c).

The cost of a controller on one path is the RMS position error of a closed-loop
rollout, ``sqrt(mean_k e_xy(t_k)^2)`` (eq. 3.1c, ``dynamics.rollout_cost``); over a
set of paths (default: the paper's four) it is the mean of the per-path costs.

The robust variant puts localisation noise (Section 4.2, ``U(-0.01, 0.01)`` m by
default) inside the cost: every path is run with ``S`` fixed noise seeds (the same
seeds at every evaluation, so the cost is a deterministic, differentiable function
of the decision) and the per-path cost is the mean, or a high quantile, over the
seeds, all vmapped.

The decision of ``paper_objective`` is the paper's nine numbers in the paper's order
(Section 3.1); its bounds, order repair and decoder are ``tuning.paper.spaces``'
(re-exported here). ``IDENTITY`` as the ``params_fn`` gives the cost of controller
parameters, which ``tuning.tune`` composes with a space's ``decode``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import jax
import jax.numpy as jnp

import dynamics as dyn
from dynamics import controllers as ctl

from .spaces import DEFAULT_VECTOR as DEFAULT_VECTOR
from .spaces import PAPER_LOWER as PAPER_LOWER
from .spaces import PAPER_UPPER as PAPER_UPPER
from .spaces import PUBLISHED_VECTOR as PUBLISHED_VECTOR
from .spaces import VECTOR_NAMES as VECTOR_NAMES
from .spaces import VectorDecoder as VectorDecoder
from .spaces import order_vector as order_vector
from .spaces import paper_bounds as paper_bounds
from .spaces import project_vector as project_vector

PATH_NAMES = dyn.paths.PATH_NAMES
REDUCTIONS = ("mean", "quantile")


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class Identity:
    """``params -> params``: the ``params_fn`` of a cost of controller parameters."""

    def __call__(self, params):
        return params


IDENTITY = Identity()


@jax.tree_util.register_pytree_node_class
@dataclass(frozen=True, eq=False)
class TrackingObjective:
    """The tracking cost of a controller parametrised by a decision.

    A pytree: the paths, the noise keys and amplitude and the decoder's arrays are
    its leaves, the controller, path names and reduction its static structure; so
    an objective is an ordinary argument of jitted code (``batch_cost`` and the
    other functions below), compiled once per structure, never per instance. It
    is also hashable by identity, so that its methods can be static arguments.

    Attributes:
        controller: a ``dynamics`` controller (static).
        params_fn: ``decision -> controller params`` (differentiable).
        paths: the stacked paths (leading axis: one per name).
        path_names: their names.
        noise: the noise inside the cost, or ``None`` for the plain cost.
        keys: the fixed noise keys, ``(S, ...)`` (unused without noise).
        reduce: ``"mean"`` or ``"quantile"`` over the noise seeds.
        quantile: the quantile for ``reduce="quantile"``.
        truncate: truncated back-propagation every ``truncate`` steps (gradients
            only; the values are unchanged).
    """

    controller: object
    params_fn: Callable
    paths: dyn.Path
    path_names: tuple[str, ...]
    noise: dyn.noise.Noise | None = None
    keys: jax.Array | None = None
    reduce: str = "mean"
    quantile: float = 0.9
    truncate: int | None = None
    _jitted: dict = field(default_factory=dict, repr=False)

    def tree_flatten(self):
        children = (self.params_fn, self.paths, self.noise, self.keys)
        aux = (self.controller, self.path_names, self.reduce, self.quantile)
        return children, (*aux, self.truncate)

    @classmethod
    def tree_unflatten(cls, aux, children):
        controller, names, reduce, quantile, truncate = aux
        params_fn, paths, noise, keys = children
        return cls(
            controller, params_fn, paths, names, noise, keys, reduce, quantile, truncate
        )

    @property
    def num_paths(self) -> int:
        """Number of paths."""
        return len(self.path_names)

    @property
    def num_seeds(self) -> int:
        """Number of noise seeds inside the cost (0 for the plain cost)."""
        return 0 if self.noise is None else int(self.keys.shape[0])

    def params(self, decision):
        """The controller parameters of ``decision``."""
        return self.params_fn(decision)

    def _one(self, params, path, key):
        return dyn.rollout_cost(
            self.controller,
            params,
            path,
            noise=self.noise,
            key=key,
            truncate=self.truncate,
        )

    def path_costs(self, decision):
        """Per-path cost, ``(num_paths,)`` (m)."""
        params = self.params_fn(decision)
        if self.noise is None:
            return jax.vmap(lambda p: self._one(params, p, None))(self.paths)
        per_seed = jax.vmap(
            lambda p: jax.vmap(lambda k: self._one(params, p, k))(self.keys)
        )(self.paths)  # (num_paths, S)
        if self.reduce == "mean":
            return jnp.mean(per_seed, axis=-1)
        return jnp.quantile(per_seed, self.quantile, axis=-1)

    def __call__(self, decision):
        """The cost: the mean over paths of ``path_costs`` (a scalar, m)."""
        return jnp.mean(self.path_costs(decision))

    def batch_cost(self, population):
        """Costs of a population (leading axis), ``(n,)``."""
        return self.population_cost(population)

    def batch_path_costs(self, population, decode=None):
        """Per-path costs of a population, ``(n, num_paths)``: ``path_costs`` of
        each member (of ``decode(member)``, where given).

        The population is the innermost batch of the rollouts: XLA vectorises the
        minor axis of every array, and the population is the widest (twice as
        fast at 64 controllers x 4 paths as the paths innermost)."""

        def cost(d, path, key):
            d = d if decode is None else decode(d)
            return self._one(self.params_fn(d), path, key)

        def members(path, key):  # (n,)
            return jax.vmap(lambda d: cost(d, path, key))(population)

        if self.noise is None:
            return jax.vmap(lambda p: members(p, None))(self.paths).T
        per_seed = jax.vmap(lambda p: jax.vmap(lambda k: members(p, k))(self.keys))(
            self.paths
        )  # (num_paths, S, n)
        if self.reduce == "mean":
            return jnp.mean(per_seed, axis=1).T
        return jnp.quantile(per_seed, self.quantile, axis=1).T

    def population_cost(self, population, decode=None):
        """``batch_cost`` of ``decode(member)`` for each member (``SpaceCost.batch``
        calls it with its space's decoder)."""
        return jnp.mean(self.batch_path_costs(population, decode), axis=-1)

    def jitted(self, name: str):
        """A jitted method (``"cost"``, ``"path_costs"``, ``"batch_cost"``,
        ``"batch_path_costs"``, ``"value_and_grad"``), compiled once per objective."""
        if name not in self._jitted:
            fns = {
                "cost": self.__call__,
                "path_costs": self.path_costs,
                "batch_cost": self.batch_cost,
                "batch_path_costs": self.batch_path_costs,
                "value_and_grad": jax.value_and_grad(self.__call__),
            }
            self._jitted[name] = jax.jit(fns[name])
        return self._jitted[name]


def _path_list(paths, duration, dtype):
    if isinstance(paths, str):
        paths = (paths,)
    names = tuple(paths)
    if not names:
        raise ValueError("at least one path is needed")
    for name in names:
        if name not in PATH_NAMES:
            raise ValueError(
                f"unknown path {name!r}; choose from {', '.join(PATH_NAMES)}"
            )
    if len(set(names)) != len(names):
        raise ValueError(f"a path is named twice in {', '.join(names)}")
    built = {n: dyn.paths.path(n, duration=duration, dtype=dtype) for n in names}
    return names, dyn.paths.stack(built)


def noise_keys(seed: int, num_seeds: int):
    """The fixed noise keys of a robust cost: ``num_seeds`` keys from ``seed``."""
    return jax.random.split(jax.random.key(seed), num_seeds)


def tracking_objective(
    controller,
    params_fn: Callable,
    paths: Sequence[str] = PATH_NAMES,
    *,
    duration: float = dyn.paths.DURATION,
    noise_seeds: int = 0,
    noise: dyn.noise.Noise | None = None,
    seed: int = 0,
    reduce: str = "mean",
    quantile: float = 0.9,
    truncate: int | None = None,
    dtype=None,
) -> TrackingObjective:
    """The eq. (3.1c) cost of any controller over named paths, plain or robust.

    Args:
        controller: a ``dynamics`` controller.
        params_fn: ``decision -> controller params``.
        paths: names from ``PATH_NAMES``.
        duration: the length of every path (s); the paper's is 30.
        noise_seeds: ``0`` for the plain cost; ``S > 0`` for the robust cost over
            ``S`` fixed noise seeds.
        noise: the noise of the robust cost; default the paper's ``U(-0.01, 0.01)``.
        seed: the seed of the noise keys.
        reduce: ``"mean"`` or ``"quantile"`` over the seeds.
        quantile: the quantile for ``reduce="quantile"``, in ``(0, 1]``.
        truncate: truncated back-propagation every ``truncate`` steps.
        dtype: the paths' dtype.

    Raises:
        ValueError: an unknown or repeated path, a bad seed count or reduction.
    """
    names, stacked = _path_list(paths, duration, dtype)
    if isinstance(noise_seeds, bool) or not isinstance(noise_seeds, int):
        raise ValueError(f"noise_seeds must be an integer, got {noise_seeds!r}")
    if noise_seeds < 0:
        raise ValueError(f"noise_seeds must be 0 or more, got {noise_seeds}")
    if reduce not in REDUCTIONS:
        raise ValueError(
            f"unknown reduction {reduce!r}; choose one of {', '.join(REDUCTIONS)}"
        )
    if not 0.0 < quantile <= 1.0:
        raise ValueError(f"quantile must be in (0, 1], got {quantile}")
    if noise_seeds == 0:
        noise, keys = None, None
    else:
        noise = dyn.noise.paper_noise() if noise is None else noise
        keys = noise_keys(seed, noise_seeds)
    return TrackingObjective(
        controller,
        params_fn,
        stacked,
        names,
        noise,
        keys,
        reduce,
        float(quantile),
        truncate,
    )


def paper_objective(
    paths: Sequence[str] = PATH_NAMES,
    *,
    distance_scale: float = ctl.MM,
    dtype=None,
    **kwargs,
) -> TrackingObjective:
    """The paper's PSO objective over the nine peaks (Section 3.1, eq. 3.1c).

    Args:
        paths: names from ``PATH_NAMES`` (default: all four).
        distance_scale: metres -> e_d unit (``ctl.MM``, the pinned reading).
        dtype: parameter and path dtype.
        **kwargs: as for ``tracking_objective`` (``duration``, ``noise_seeds``,
            ``seed``, ``reduce``, ``quantile``, ``truncate``).

    Returns:
        A ``TrackingObjective`` whose decision is the nine-vector in paper order.
    """
    controller, base = ctl.paper_fuzzy(distance_scale=distance_scale, dtype=dtype)
    return tracking_objective(
        controller, VectorDecoder(base), paths, dtype=dtype, **kwargs
    )


def with_truncation(objective: TrackingObjective, truncate: int | None):
    """The same objective with truncated back-propagation every ``truncate`` steps."""
    return TrackingObjective(
        objective.controller,
        objective.params_fn,
        objective.paths,
        objective.path_names,
        objective.noise,
        objective.keys,
        objective.reduce,
        objective.quantile,
        truncate,
    )


# Jitted entry points taking the objective as an argument: one compilation per
# objective structure (controller, path names and shapes), shared by every instance.


@jax.jit
def batch_path_costs(objective, population):
    """``objective.batch_path_costs(population)``, jitted."""
    return objective.batch_path_costs(population)


@jax.jit
def path_costs(objective, decision):
    """``objective.path_costs(decision)``, jitted."""
    return objective.path_costs(decision)


@jax.jit
def trajectories(objective, params):
    """Poses ``(num_paths, N, 3)`` of the controller with ``params`` on the paths,
    jitted (one compilation for every ``params`` of one structure)."""
    return jax.vmap(lambda p: dyn.rollout(objective.controller, params, p).pose)(
        objective.paths
    )
