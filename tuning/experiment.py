"""The paper's experiment (Section 4): every controller on the four paths, without and
with localisation noise.

Each controller runs on the four stacked paths in one vmapped call; the noise rows
are a Monte Carlo over many seeds, again one vmapped call per controller, reduced to
metrics inside the call so that no per-seed trace is kept.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import numpy as np

import dynamics as dyn


class Entry(NamedTuple):
    """A controller of the experiment: a key, a label for tables, and the pair."""

    key: str
    label: str
    controller: object
    params: object


class Run(NamedTuple):
    """Noise-free results of one controller on the stacked paths.

    Attributes:
        trajectory: ``dyn.Trajectory`` with a leading path axis.
        metrics: ``dyn.Metrics``, each field of shape ``(n_paths,)``.
    """

    trajectory: dyn.Trajectory
    metrics: dyn.Metrics


class NoiseRun(NamedTuple):
    """Monte Carlo results: ``dyn.Metrics`` with fields ``(n_seeds, n_paths)``, and
    one noisy trajectory per path (the first seed) for the figures."""

    metrics: dyn.Metrics
    example: dyn.Trajectory


def baseline_entries(dtype=None) -> list[Entry]:
    """MNS, CLIK, Jacobian transpose and Kanayama with the pinned gains."""
    labels = {
        "mns": "MNS",
        "clik": "CLIK",
        "jacobian_transpose": "Jacobian transpose",
        "kanayama": "Kanayama",
    }
    return [
        Entry(key, label, *dyn.controllers.make(key, dtype=dtype))
        for key, label in labels.items()
    ]


def fuzzy_entry(key, label, system, fuzzy_params, distance_scale=None) -> Entry:
    """A fuzzy tracking controller around ``system`` with ``fuzzy_params``.

    Args:
        distance_scale: metres -> the e_d unit; default mm (``dyn.controllers.MM``).
    """
    controller = dyn.controllers.FuzzyController(system)
    scale = dyn.controllers.MM if distance_scale is None else distance_scale
    dtype = fuzzy_params.rule_weights.dtype
    return Entry(
        key, label, controller, controller.init_params(fuzzy_params, scale, dtype)
    )


def run(entry: Entry, paths: dyn.Path, pose0=dyn.INITIAL_POSE) -> Run:
    """All stacked ``paths`` in one vmapped call, without noise."""

    @jax.jit
    def go(params, paths):
        traj = jax.vmap(lambda p: dyn.rollout(entry.controller, params, p, pose0))(
            paths
        )
        return traj, dyn.metrics(traj)

    trajectory, metrics = go(entry.params, paths)
    return Run(trajectory, metrics)


def run_noise(entry: Entry, paths: dyn.Path, key, seeds: int, pose0=dyn.INITIAL_POSE):
    """A Monte Carlo over ``seeds`` noise keys on every stacked path, one call."""
    noise = dyn.noise.paper_noise()
    keys = jax.random.split(key, seeds)

    def one(params, path, k):
        traj = dyn.rollout(entry.controller, params, path, pose0, noise=noise, key=k)
        return dyn.metrics(traj)

    @jax.jit
    def go(params, paths, keys):
        per_path = jax.vmap(one, in_axes=(None, 0, None))
        return jax.vmap(per_path, in_axes=(None, None, 0))(params, paths, keys)

    @jax.jit
    def example(params, paths, k):
        return jax.vmap(
            lambda p: dyn.rollout(
                entry.controller, params, p, pose0, noise=noise, key=k
            )
        )(paths)

    return NoiseRun(
        go(entry.params, paths, keys), example(entry.params, paths, keys[0])
    )


def to_numpy(tree):
    return jax.tree.map(np.asarray, tree)
