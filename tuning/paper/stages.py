"""The stages of the paper's tuning run: PSO, refinement, GA, with checkpoints.

``Run(args)()`` runs what ``tuning.paper.command`` parsed: PSO over the decision of
``--controller`` (Section 3.1), gradient refinement from the PSO best, the GA
rule-base reduction with ``--ga`` (Section 3.2), a checkpoint after every chunk,
and ``--resume`` from the last one to the same result (the same chunks, the same
keys). Nothing is cached between runs: objectives are pytrees (their arrays are
leaves) and the strategies are rebuilt inside the jitted chunk from hashable
settings (``Swarm``, ``Genetic``), so jit compiles once per configuration.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from .. import ga, pso, strategy
from .. import refine as refine_module
from ..options import UsageError
from . import objectives, rules
from .command import CHECKPOINT, GA_ELITISM, OPTION_BEFORE, RESULT_OPTIONS, config_of
from .controllers import spec


def controller_objective(controller: str, paths, **kwargs):
    """The eq. (3.1c) objective of ``controller`` (``tuning.paper.controllers``)."""
    return spec(controller).build(paths, **kwargs)


@dataclass(frozen=True)
class Swarm:
    """The PSO of a controller's decision (hashable: a static jit argument)."""

    controller: str
    particles: int
    topology: str
    dtype: str

    def __call__(self):
        s = spec(self.controller)
        lower, upper = s.bounds(self.dtype)
        return pso.pso(
            self.particles, lower, upper, topology=self.topology, repair=s.project
        )


@dataclass(frozen=True)
class Genetic:
    """The GA over rule bases seeded with ``seed`` (hashable: a static argument)."""

    population: int
    genes: int
    seed: tuple
    dtype: str

    def __call__(self):
        return ga.ga(
            self.population,
            self.genes,
            elitism=GA_ELITISM,
            seed=np.asarray(self.seed, bool),
            dtype=self.dtype,
        )


def _built(build):
    """The strategy of the settings ``build``, built inside a jitted function: its
    checks of the bounds run on concrete values, the bounds become constants."""
    with jax.ensure_compile_time_eval():
        return build()


@partial(jax.jit, static_argnums=(0, 2))
def init_state(build, key, sharding):
    """``tuning.strategy.init_state`` of the strategy ``build()``."""
    return strategy.init_state(_built(build), key, sharding)


@partial(jax.jit, static_argnums=(1, 4, 5))
def run_chunk(cost, build, key, state, num_iterations, sharding):
    """``num_iterations`` of the strategy ``build()`` on the pytree ``cost``
    (``cost.batch_cost`` of a population)."""
    return strategy.run_chunk(
        _built(build), cost.batch_cost, key, state, num_iterations, None, sharding
    )


@partial(
    jax.jit,
    static_argnames=(
        "steps",
        "optimizer",
        "learning_rate",
        "clip_norm",
        "project",
        "patience",
    ),
)
def refine(objective, x0, **settings):
    """``tuning.refine.refine`` of the pytree ``objective`` from ``x0``, jitted."""
    return refine_module.refine(objective, x0, **settings)


def seeded(state, controller, dtype):
    """``state`` with the reference decisions of ``controller`` as its first
    particles (as many as there are particles)."""
    refs = jnp.asarray(list(spec(controller).references.values()), dtype)
    refs = refs[: state.position.shape[0]]
    position = state.position.at[: refs.shape[0]].set(refs)
    return state._replace(position=position, best_position=position)


def _progress(total, initial, desc, disable):
    from tqdm import tqdm

    return tqdm(
        total=total,
        initial=initial,
        desc=desc,
        disable=disable,
        unit="it",
        dynamic_ncols=True,
        file=sys.stderr,
    )


class Run:
    """One tuning run: stages, checkpoints and outputs."""

    def __init__(self, args, on_checkpoint=None):
        self.args = args
        self.out = Path(args.out)
        self.ckpt = self.out / CHECKPOINT
        self.on_checkpoint = on_checkpoint
        self.config = config_of(args)
        self.paths = tuple(args.paths.split(","))
        self.dtype = args.dtype
        self.key = jax.random.key(args.seed)
        self.arrays: dict = {}
        self.timings: dict = {}

    # -- checkpoints
    def save(self, stage: str, **counters) -> None:
        from .. import checkpoint

        header = {"config": self.config, "stage": stage, **counters}
        checkpoint.save(self.ckpt, self.arrays, header)
        if self.on_checkpoint is not None:
            self.on_checkpoint(stage, counters)

    def load(self) -> dict:
        from .. import checkpoint

        arrays, header = checkpoint.load(self.ckpt)
        saved = header.get("config")
        if not isinstance(saved, dict):
            raise checkpoint.CheckpointError(f"{self.ckpt} has no configuration")
        changed = [
            f"--{k.replace('_', '-')} (checkpoint: "
            f"{saved.get(k, OPTION_BEFORE.get(k))!r}, now: "
            f"{self.config[k]!r})"
            for k in RESULT_OPTIONS
            if saved.get(k, OPTION_BEFORE.get(k)) != self.config[k]
        ]
        if changed:
            raise UsageError(
                "--resume with other options than the checkpoint's: "
                + "; ".join(changed)
            )
        self.arrays = arrays
        return header

    # -- stages
    def pso_stage(self, header):
        from .. import checkpoint, pso, sharding

        a = self.args
        objective = controller_objective(
            a.controller,
            self.paths,
            duration=a.duration,
            noise_seeds=a.noise_seeds,
            seed=a.seed,
            reduce=a.robust_reduce,
            quantile=a.robust_quantile,
            dtype=self.dtype,
        )
        swarm = Swarm(a.controller, a.particles, a.topology, self.dtype)
        shard = None
        if jax.device_count() > 1 and a.particles % jax.device_count() == 0:
            shard = sharding.population_sharding()
        if header is not None and "pso.iteration" in self.arrays:
            state = pso.PSOState(
                *(
                    jnp.asarray(v)
                    for v in checkpoint.unpack(
                        "pso", self.arrays, pso.PSOState, self.ckpt
                    )
                )
            )
            best = list(self.arrays["pso_history.best"])
            mean = list(self.arrays["pso_history.mean"])
        else:
            state = init_state(swarm, self.key, shard)
            if a.controller != "fuzzy":
                state = seeded(state, a.controller, self.dtype)
            best, mean = [], []
        done = int(state.iteration)
        start = time.perf_counter()
        key = strategy.run_key(self.key)
        with _progress(a.iterations, done, "PSO", a.no_progress) as bar:
            if done:
                bar.set_postfix(best=f"{float(state.global_best_cost):.5f}")
            while done < a.iterations:
                n = min(a.chunk, a.iterations - done)
                state, hist = run_chunk(objective, swarm, key, state, n, shard)
                best += list(np.asarray(hist.best_cost))
                mean += list(np.asarray(hist.mean_cost))
                done = int(state.iteration)
                bar.update(n)
                bar.set_postfix(best=f"{float(state.global_best_cost):.5f}")
                self.arrays.update(checkpoint.pack("pso", state))
                self.arrays["pso_history.best"] = np.asarray(best)
                self.arrays["pso_history.mean"] = np.asarray(mean)
                self.save("pso", iteration=done)
        self.timings["pso"] = time.perf_counter() - start
        return objective, state

    def refine_stage(self, objective, x0):
        a = self.args
        if "refine.params" in self.arrays:
            taken = self.arrays.get("refine.steps_taken")
            norm = self.arrays.get("refine.start_grad_norm")
            self.refine_steps_taken = None if taken is None else int(taken)
            norm = None if norm is None else float(norm)
            self.refine_grad_norm = norm if norm is None or np.isfinite(norm) else None
            return (
                self.arrays["refine.params"],
                float(self.arrays["refine.cost"]),
                self.arrays["refine.history"],
            )
        start = time.perf_counter()
        self.refine_steps_taken, self.refine_grad_norm = 0, None
        if a.refine_steps == 0:
            cost = float(objectives.cost(objective, x0))
            params, history = np.asarray(x0), np.asarray([cost])
        else:
            grad_objective = objectives.with_truncation(objective, a.truncate or None)
            with _progress(1, 0, "refine", a.no_progress) as bar:
                result = refine(
                    grad_objective,
                    x0,
                    steps=a.refine_steps,
                    optimizer=a.optimizer,
                    learning_rate=a.learning_rate,
                    clip_norm=a.clip_norm,
                    project=spec(a.controller).project,
                    patience=a.refine_patience or None,
                )
                params, cost = np.asarray(result.params), float(result.cost)
                history = np.asarray(result.history)
                self.refine_steps_taken = int(result.steps_taken)
                norm = float(result.start_grad_norm)
                self.refine_grad_norm = norm if np.isfinite(norm) else None
                bar.update(1)
                bar.set_postfix(best=f"{cost:.5f}")
        self.arrays["refine.params"] = params
        self.arrays["refine.cost"] = np.asarray(cost)
        self.arrays["refine.history"] = history
        self.arrays["refine.steps_taken"] = np.asarray(self.refine_steps_taken)
        self.arrays["refine.start_grad_norm"] = np.asarray(
            np.nan if self.refine_grad_norm is None else self.refine_grad_norm
        )
        self.save("refine")
        self.timings["refine"] = time.perf_counter() - start
        return params, cost, history

    def ga_stage(self, tuned_params):
        from .. import checkpoint, ga

        a = self.args
        fitness, cands = rules.rule_objective(
            tuned_params,
            self.paths,
            duration=a.duration,
            noise_seeds=a.noise_seeds,
            seed=a.seed,
            penalty=a.ga_penalty,
            dtype=self.dtype,
        )
        import fuzzyjax as fj

        seed = cands.chromosome_of(fj.presets.paper_system())
        bits = tuple(bool(b) for b in np.asarray(seed))
        gen = Genetic(a.ga_population, cands.num_genes, bits, self.dtype)
        key = jax.random.key(a.seed + 1)
        if "ga.iteration" in self.arrays:
            state = ga.GAState(
                *(
                    jnp.asarray(v)
                    for v in checkpoint.unpack("ga", self.arrays, ga.GAState, self.ckpt)
                )
            )
            best = list(self.arrays["ga_history.best"])
            mean = list(self.arrays["ga_history.mean"])
        else:
            state = init_state(gen, key, None)
            best, mean = [], []
        done = int(state.iteration)
        start = time.perf_counter()
        with _progress(a.ga_generations, done, "GA", a.no_progress) as bar:
            while done < a.ga_generations:
                n = min(a.chunk, a.ga_generations - done)
                state, hist = run_chunk(
                    fitness, gen, strategy.run_key(key), state, n, None
                )
                best += list(np.asarray(hist.best_cost))
                mean += list(np.asarray(hist.mean_cost))
                done = int(state.iteration)
                bar.update(n)
                bar.set_postfix(best=f"{float(state.best_cost):.5f}")
                self.arrays.update(checkpoint.pack("ga", state))
                self.arrays["ga_history.best"] = np.asarray(best)
                self.arrays["ga_history.mean"] = np.asarray(mean)
                self.save("ga", generation=done)
        self.timings["ga"] = time.perf_counter() - start
        chromosome = state.best if done else seed
        return fitness, cands, seed, np.asarray(chromosome), best, mean

    # -- the whole run
    def __call__(self) -> dict:
        from . import outputs

        header = self.load() if self.args.resume else None
        a = self.args
        objective, state = self.pso_stage(header)
        x_pso = np.asarray(state.global_best_position)
        pso_cost = float(state.global_best_cost)
        x_tuned, tuned_cost, refine_history = self.refine_stage(
            objective, jnp.asarray(x_pso)
        )
        if not tuned_cost <= pso_cost:
            # Keep-best over the stages: the refinement evaluates one controller at
            # a time, the swarm a vmapped population, and the two can round apart;
            # the run never ends worse than the swarm's best as the swarm saw it.
            x_tuned, tuned_cost = x_pso, pso_cost
        tuned_params = objective.params(jnp.asarray(x_tuned))
        ga_result = self.ga_stage(tuned_params) if a.ga else None
        self.save("done")
        rows = [
            ("pso", i, b, m)
            for i, (b, m) in enumerate(
                zip(
                    self.arrays["pso_history.best"],
                    self.arrays["pso_history.mean"],
                    strict=True,
                )
            )
        ]
        run_best = np.minimum.accumulate(np.asarray(refine_history, dtype=float))
        rows += [
            ("refine", i, b, c)
            for i, (b, c) in enumerate(zip(run_best, refine_history, strict=True))
        ]
        if ga_result is not None:
            rows += [
                ("ga", i, b, m)
                for i, (b, m) in enumerate(zip(*ga_result[4:], strict=True))
            ]
        if a.controller != "fuzzy":
            return outputs.write_controller_outputs(
                self,
                objective,
                spec(a.controller).project(jnp.asarray(x_tuned)),
                tuned_cost,
                pso_cost,
                rows,
            )
        return outputs.write_outputs(
            self,
            objective,
            objectives.order_vector(jnp.asarray(x_tuned)),
            tuned_cost,
            pso_cost,
            rows,
            ga_result,
        )
