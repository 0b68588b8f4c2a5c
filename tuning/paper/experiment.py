"""The paper's experiment (Section 4): every controller on the four paths, without and
with localisation noise.

Controllers of the same kind (the FLC with default, published and tuned parameters,
say) run together: one vmapped call over their parameters and the four stacked
paths gives the noise-free traces and one noisy example (the noise scale is a traced
leaf, so 0 and 0.01 m are the same program), and one more gives the Monte Carlo over
many seeds, reduced to metrics inside the call so that no per-seed trace is kept.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from functools import partial
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

import dynamics as dyn

from ..ahead import in_callers_setting


class Entry(NamedTuple):
    """A controller of the experiment: a key, a label for tables, and the pair."""

    key: str
    label: str
    controller: object
    params: object


class Result(NamedTuple):
    """One controller's results on the stacked paths (host arrays).

    Attributes:
        trajectory: noise-free ``dyn.Trajectory``, leading axis the paths.
        metrics: noise-free ``dyn.Metrics``, fields ``(n_paths,)``.
        example: a noisy ``dyn.Trajectory`` (the first seed), leading axis the paths.
        noise: Monte Carlo ``dyn.Metrics``, fields ``(n_seeds, n_paths)``.
    """

    trajectory: dyn.Trajectory
    metrics: dyn.Metrics
    example: dyn.Trajectory
    noise: dyn.Metrics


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


def _programs(controller, pose0):
    noise = dyn.noise.paper_noise()

    def traces(params, paths, key, scale):
        def one(path):
            return dyn.rollout(
                controller,
                params,
                path,
                pose0,
                noise=dyn.noise.Noise(noise.kind, scale),
                key=key,
            )

        return jax.vmap(one)(paths)

    @partial(jax.jit, static_argnums=3)
    def clean_and_noisy(batch, paths, key, size):
        scales = jnp.asarray([0.0, noise.scale], paths.samples.position.dtype)
        per_scale = jax.vmap(traces, in_axes=(None, None, None, 0))
        trajectory = jax.vmap(per_scale, in_axes=(0, None, None, None), axis_size=size)(
            batch, paths, key, scales
        )
        return trajectory, dyn.metrics(trajectory)

    @partial(jax.jit, static_argnums=3)
    def monte_carlo(batch, paths, keys, size):
        def metrics(params, path, key):
            traj = dyn.rollout(controller, params, path, pose0, noise=noise, key=key)
            return dyn.metrics(traj)

        per_path = jax.vmap(metrics, in_axes=(None, 0, None))
        per_seed = jax.vmap(per_path, in_axes=(None, None, 0))
        return jax.vmap(per_seed, in_axes=(0, None, None), axis_size=size)(
            batch, paths, keys
        )

    return clean_and_noisy, monte_carlo


def _run_group(controller, members, paths, keys, pose0):
    """The noise-free traces, one noisy example and the Monte Carlo of the entries
    ``members`` of one controller, their parameters stacked (host arrays)."""
    clean_and_noisy, monte_carlo = _programs(controller, pose0)
    batch = jax.tree.map(lambda *x: jnp.stack(x), *[m.params for m in members])
    trajectory, metrics = clean_and_noisy(batch, paths, keys[0], len(members))
    noise = monte_carlo(batch, paths, keys, len(members))
    return jax.tree.map(np.asarray, (trajectory, metrics, noise))


def run_all(entries, paths, key, seeds: int, pose0=dyn.INITIAL_POSE, progress=None):
    """Every entry without noise, one noisy example, and the noise Monte Carlo.

    Entries with the same controller run in one call, their parameters stacked;
    on a machine of more than one core two controllers run at a time (one
    compiles while the other runs; the results do not depend on it).

    Args:
        entries: the ``Entry`` list.
        paths: the stacked paths (``dyn.paths.stack``).
        key: PRNG key; the Monte Carlo uses ``seeds`` keys split from it, the
            example the first of them.
        seeds: Monte Carlo size.
        progress: optional callable wrapping an iterable (a progress bar).

    Returns:
        ``{entry.key: Result}`` (numpy arrays).
    """
    groups: dict = {}
    for e in entries:
        groups.setdefault(e.controller, []).append(e)
    keys = jax.random.split(key, seeds)
    items = list(groups.items())
    run = in_callers_setting(lambda item: _run_group(*item, paths, keys, pose0))
    results = {}
    with ThreadPoolExecutor(2 if (os.cpu_count() or 1) > 1 else 1) as pool:
        hosts = pool.map(run, items)  # in order, each as it is done
        shown = progress(items) if progress else items
        for (_, members), host in zip(shown, hosts, strict=True):
            for i, m in enumerate(members):
                t, mt, n = jax.tree.map(lambda x, i=i: x[i], host)
                results[m.key] = Result(
                    trajectory=jax.tree.map(lambda x: x[0], t),
                    metrics=jax.tree.map(lambda x: x[0], mt),
                    example=jax.tree.map(lambda x: x[1], t),
                    noise=n,
                )
    return results


def entries(records: dict):
    """Every controller of the experiment, in table order (``records``: the
    best.json of each run of ``tune``)."""
    import fuzzyjax as fj

    from .. import rulebase
    from .spaces import TYPE2_REDUCTION, type2_space

    record = records["tuning"]
    rows = baseline_entries()
    system, default = fj.presets.paper_controller(optimised=False)
    _, published = fj.presets.paper_controller(optimised=True)
    tuned = fj.presets.vector_to_params(
        jnp.asarray(record["vector"], jnp.float32), published
    )
    rows += [
        fuzzy_entry("flc_default", "FLC without optimisation", system, default),
        fuzzy_entry("flc_published", "FLC, published PSO optimum", system, published),
        fuzzy_entry("flc_tuned", "FLC, tuned here", system, tuned),
    ]
    rows += [
        Entry(
            "fuzzy_smc",
            "Fuzzy sliding-mode controller",
            *dyn.controllers.make("sliding_mode"),
        ),
        Entry(
            "type2_flc",
            "Interval type-2 FLC (published peaks, footprint 0.1)",
            *dyn.controllers.make(
                "fuzzy_type2", footprint=0.1, type_reduction=TYPE2_REDUCTION
            ),
        ),
    ]
    if "tuning_robust" in records:
        robust = fj.presets.vector_to_params(
            jnp.asarray(records["tuning_robust"]["vector"], jnp.float32), published
        )
        seeds = records["tuning_robust"]["config"]["noise_seeds"]
        label = f"FLC, tuned on the robust cost ({seeds} noise seeds)"
        rows.append(fuzzy_entry("flc_robust", label, system, robust))
    if "tuning_type2" in records:
        controller, base = dyn.controllers.make(
            "fuzzy_type2", footprint=0.1, type_reduction=TYPE2_REDUCTION
        )
        vector = jnp.asarray(records["tuning_type2"]["vector"], jnp.float32)
        tuned_type2 = type2_space(base).decode(vector)
        label = (
            "Interval type-2 FLC, peaks and footprint tuned "
            f"(footprint {float(vector[9]) / 100:.3g})"
        )
        rows.append(Entry("type2_tuned", label, controller, tuned_type2))
    ga = record.get("ga")
    if ga:
        reduced, reduced_params = rulebase.candidates(system).reduced_system(
            jnp.asarray(ga["chromosome"]), tuned, name="tuned_reduced"
        )
        label = f"FLC, tuned + GA ({len(reduced.rules)} rules)"
        rows.append(fuzzy_entry("flc_reduced", label, reduced, reduced_params))
    return rows, system, {"default": default, "published": published, "tuned": tuned}
