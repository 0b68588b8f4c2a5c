"""``python -m tuning``: tune the paper's fuzzy controller (Sections 3.1 and 3.2).

PSO over the nine membership peaks (Section 3.1, eq. 3.1c over the chosen paths),
then gradient refinement from the PSO best, then (with ``--ga``) the GA rule-base
reduction of Section 3.2. The defaults reproduce the paper's setup: 50 particles,
100 iterations, the four paths of 30 s, the plain cost. ``--noise-seeds S`` tunes
the robust cost instead (the mean, or a quantile, over ``S`` noise seeds).

The run is done in jitted chunks of ``--chunk`` iterations with a progress bar
showing the best cost; after each chunk a checkpoint is written atomically to
``OUT/checkpoint.npz``. ``--resume`` continues a killed run from its last
checkpoint to the same result as an uninterrupted run (bit for bit: the same
chunks, the same keys).

Outputs in ``--out``: ``best.json``, ``history.csv``, ``summary.md``, the figures
(``convergence.png``, ``memberships_before.png``, ``memberships_after.png``,
``trajectories.png``) and the tuned controller as ``tuned.fis`` and ``tuned.fll``
(``reduced.fis`` and ``reduced.fll`` too when the GA ran).

``--controller sliding_mode`` or ``--controller fuzzy_type2`` tunes the fuzzy
sliding-mode controller's gains or the interval type-2 FLC's peaks and footprint
instead (``tuning.controllers``), on the same cost with the same PSO and refinement
(no GA: the rule-base reduction is the paper FLC's). Their swarm starts with the
reference decisions as its first particles. Outputs: ``best.json`` (``vector`` is
that controller's decision, ``controller`` its name), ``history.csv``,
``summary.md``, ``convergence.png`` and ``trajectories.png``; no .fis / .fll (those
formats hold neither a sliding-mode law nor interval type-2 sets).
"""

from __future__ import annotations

import argparse
import sys
import time
from functools import lru_cache
from pathlib import Path

import numpy as np

from .controllers import CONTROLLERS
from .options import (
    SEED,
    Parser,
    UsageError,
    folder,
    guarded,
    integer,
    prepare_folder,
    real,
)

DEFAULT_OUT = "runs/tuning"
CHECKPOINT = "checkpoint.npz"
# The options that change the result; a resumed run must have the same ones.
RESULT_OPTIONS = (
    "controller",
    "paths",
    "duration",
    "particles",
    "iterations",
    "topology",
    "chunk",
    "refine_steps",
    "optimizer",
    "learning_rate",
    "clip_norm",
    "truncate",
    "ga",
    "ga_penalty",
    "ga_population",
    "ga_generations",
    "noise_seeds",
    "robust_reduce",
    "robust_quantile",
    "eval_noise_seeds",
    "seed",
    "dtype",
)
# Options of checkpoints written before the option existed: their value then.
OPTION_BEFORE = {"controller": "fuzzy"}
EVAL_SEED_OFFSET = 7919  # evaluation noise seeds differ from the training ones


GA_ELITISM = 2  # the GA's elite members; the population must be larger
# Upper bounds of the sizes: beyond them a run does not fit in memory (or a day).
MAX_POPULATION = 100_000
MAX_STEPS = 1_000_000
MAX_SEEDS = 4096
MAX_DURATION = 3600.0


def build_parser() -> argparse.ArgumentParser:
    """The command line of ``python -m tuning``."""
    p = Parser(
        prog="python -m tuning",
        description=(
            "Tune the paper's fuzzy tracking controller: PSO over the nine "
            "membership peaks (Section 3.1), gradient refinement from the PSO best, "
            "and optionally the GA rule-base reduction (Section 3.2); or, with "
            "--controller, the fuzzy sliding-mode controller's gains or the interval "
            "type-2 FLC's peaks and footprint by the same PSO. Costs are the "
            "RMS position error (eq. 3.1c, m), averaged over the paths."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    a = p.add_argument
    a(
        "--controller",
        choices=CONTROLLERS,
        default="fuzzy",
        help="the controller to tune: the paper's FLC (nine peaks), the fuzzy "
        "sliding-mode controller (seven gains, log space) or the interval type-2 "
        "FLC (nine peaks and one shared footprint)",
    )
    a(
        "--paths",
        default="straight,circular,triangular,lissajous",
        help="comma-separated reference paths to tune on (straight, circular, "
        "triangular, lissajous)",
    )
    a(
        "--duration",
        type=real(0, MAX_DURATION, lo_open=True),
        default=30.0,
        help="length of every path (s)",
    )
    a("--particles", type=integer(1, MAX_POPULATION), default=50, help="PSO swarm size")
    a("--iterations", type=integer(1, MAX_STEPS), default=100, help="PSO iterations")
    a(
        "--topology",
        choices=("global", "ring"),
        default="global",
        help="PSO topology: global best, or a ring of 3 (local best)",
    )
    a(
        "--chunk",
        type=integer(1, MAX_STEPS),
        default=10,
        help="iterations per jitted chunk (progress and checkpoint after each)",
    )
    a(
        "--refine-steps",
        type=integer(0, MAX_STEPS),
        default=100,
        help="gradient refinement steps from the PSO best (0: none)",
    )
    a(
        "--optimizer",
        choices=("adam", "lbfgs"),
        default="adam",
        help="refinement optimiser (optax)",
    )
    a(
        "--learning-rate",
        type=real(0, lo_open=True),
        default=None,
        help="Adam step size in decision units (default 0.2 for the peaks in "
        "degrees / mm and the footprint in percent; 0.01 for the SMC's log10 gains)",
    )
    a(
        "--clip-norm",
        type=real(0, lo_open=True),
        default=1e-2,
        help="gradient clipping (global norm)",
    )
    a(
        "--truncate",
        type=integer(0, MAX_STEPS),
        default=100,
        help="truncated back-propagation every N steps of the rollout (0: none)",
    )
    a("--ga", action="store_true", help="run the GA rule-base reduction after")
    a(
        "--ga-penalty",
        type=real(0),
        default=2e-3,
        help="GA fitness: cost added per active rule (m); at 2e-4 the GA rewrites "
        "consequents but keeps every rule",
    )
    a(
        "--ga-population",
        type=integer(GA_ELITISM + 1, MAX_POPULATION),
        default=32,
        help="GA population size",
    )
    a("--ga-generations", type=integer(0, MAX_STEPS), default=20, help="GA generations")
    a(
        "--noise-seeds",
        type=integer(0, MAX_SEEDS),
        default=0,
        help="robust tuning: noise seeds inside the cost (0: the plain cost)",
    )
    a(
        "--robust-reduce",
        choices=("mean", "quantile"),
        default="mean",
        help="robust cost over the noise seeds: their mean or a quantile",
    )
    a(
        "--robust-quantile",
        type=real(0, 1, lo_open=True),
        default=0.9,
        help="the quantile of --robust-reduce quantile",
    )
    a(
        "--eval-noise-seeds",
        type=integer(0, MAX_SEEDS),
        default=16,
        help="noise seeds of the summary's noisy costs (other seeds than training)",
    )
    a("--seed", type=SEED, default=0, help="random seed")
    a("--out", type=folder, default=DEFAULT_OUT, help="output folder")
    a(
        "--dtype",
        choices=("float32", "float64"),
        default="float32",
        help="floating-point precision",
    )
    a("--resume", action="store_true", help="continue from OUT/checkpoint.npz")
    a("--no-progress", action="store_true", help="no progress bar")
    return p


def _check(args) -> None:
    from dynamics.paths import PATH_NAMES

    names = tuple(n.strip() for n in args.paths.split(",") if n.strip())
    if not names:
        raise UsageError("--paths names no path")
    for name in names:
        if name not in PATH_NAMES:
            raise UsageError(
                f"unknown path {name!r} in --paths; choose from {', '.join(PATH_NAMES)}"
            )
    if len(set(names)) != len(names):
        raise UsageError(f"--paths names a path twice: {args.paths}")
    args.paths = ",".join(names)
    if args.ga and args.controller != "fuzzy":
        raise UsageError(
            f"--ga reduces the paper FLC's rule base; it does not apply to "
            f"--controller {args.controller}"
        )
    if args.learning_rate is None:
        from .controllers import spec

        args.learning_rate = spec(args.controller).learning_rate
    from dynamics.paths import DT

    if args.duration < DT:
        raise UsageError(
            f"--duration {args.duration:g} is shorter than one step (dt = {DT:g} s)"
        )
    out = prepare_folder(args.out)
    if args.resume and not (out / CHECKPOINT).is_file():
        raise UsageError(f"--resume: there is no checkpoint at {out / CHECKPOINT}")


def config_of(args) -> dict:
    """The options that determine the result."""
    return {k: getattr(args, k) for k in RESULT_OPTIONS}


# ------------------------------------------------------------------ cached builders
# Built once per configuration, so that a second run in the same process (a resumed
# run, a test) reuses the compiled functions.


@lru_cache(maxsize=16)
def paper_objective(paths, duration, noise_seeds, seed, reduce, quantile, dtype):
    """The cached ``tuning.objectives.paper_objective`` of these settings."""
    from . import objectives

    return objectives.paper_objective(
        paths,
        duration=duration,
        noise_seeds=noise_seeds,
        seed=seed,
        reduce=reduce,
        quantile=quantile,
        dtype=dtype,
    )


@lru_cache(maxsize=16)
def controller_objective(
    controller, paths, duration, noise_seeds, seed, reduce, quantile, dtype
):
    """The cached objective of ``controller`` (``tuning.controllers``)."""
    if controller == "fuzzy":
        return paper_objective(
            paths, duration, noise_seeds, seed, reduce, quantile, dtype
        )
    from .controllers import spec

    return spec(controller).build(
        paths,
        duration=duration,
        noise_seeds=noise_seeds,
        seed=seed,
        reduce=reduce,
        quantile=quantile,
        dtype=dtype,
    )


@lru_cache(maxsize=16)
def truncated(objective, truncate):
    """``objective`` with truncated back-propagation (cached)."""
    from . import objectives

    return objectives.with_truncation(objective, truncate)


@lru_cache(maxsize=16)
def swarm(particles, topology, dtype):
    """The cached PSO strategy over the paper's bounds."""
    from . import objectives, pso

    lower, upper = objectives.paper_bounds(dtype)
    return pso.pso(
        particles, lower, upper, topology=topology, repair=objectives.project_vector
    )


@lru_cache(maxsize=16)
def controller_swarm(controller, particles, topology, dtype):
    """The cached PSO strategy over ``controller``'s bounds."""
    if controller == "fuzzy":
        return swarm(particles, topology, dtype)
    from . import pso
    from .controllers import spec

    s = spec(controller)
    lower, upper = s.bounds(dtype)
    return pso.pso(particles, lower, upper, topology=topology, repair=s.project)


def seeded(state, controller, dtype):
    """``state`` with the reference decisions of ``controller`` as its first
    particles (as many as there are particles)."""
    import jax.numpy as jnp

    from .controllers import spec

    refs = jnp.asarray(list(spec(controller).references.values()), dtype)
    refs = refs[: state.position.shape[0]]
    position = state.position.at[: refs.shape[0]].set(refs)
    return state._replace(position=position, best_position=position)


@lru_cache(maxsize=16)
def _jitted(name):
    import jax

    from . import refine

    if name == "refine":
        return jax.jit(
            refine.refine,
            static_argnums=(0,),
            static_argnames=(
                "steps",
                "optimizer",
                "learning_rate",
                "clip_norm",
                "project",
            ),
        )
    raise KeyError(name)


@lru_cache(maxsize=16)
def _trajectories(objective):
    """Jitted ``params -> poses (num_paths, N, 3)`` on ``objective``'s paths."""
    import jax

    import dynamics as dyn

    def run(params):
        return jax.vmap(lambda p: dyn.rollout(objective.controller, params, p).pose)(
            objective.paths
        )

    return jax.jit(run)


class _RuleKey:
    """Hashable wrapper of the tuned parameters for the cached GA objective."""

    def __init__(self, values):
        self.values = values
        import jax

        self.key = tuple(np.asarray(v).tobytes() for v in jax.tree.leaves(values))

    def __hash__(self):
        return hash(self.key)

    def __eq__(self, other):
        return isinstance(other, _RuleKey) and self.key == other.key


@lru_cache(maxsize=8)
def rule_objective(params_key, paths, duration, noise_seeds, seed, penalty, dtype):
    """The cached GA objective for the tuned parameters in ``params_key``."""
    from . import objectives

    (params,) = params_key.values
    return objectives.rule_objective(
        params,
        paths,
        duration=duration,
        noise_seeds=noise_seeds,
        seed=seed,
        penalty=penalty,
        dtype=dtype,
    )


# ------------------------------------------------------------------ the run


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


class _Run:
    """One tuning run: stages, checkpoints and outputs."""

    def __init__(self, args, on_checkpoint=None):
        import jax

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
        from . import checkpoint

        header = {"config": self.config, "stage": stage, **counters}
        checkpoint.save(self.ckpt, self.arrays, header)
        if self.on_checkpoint is not None:
            self.on_checkpoint(stage, counters)

    def load(self) -> dict:
        from . import checkpoint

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
        import jax
        import jax.numpy as jnp

        from . import checkpoint, pso, sharding, strategy

        a = self.args
        objective = controller_objective(
            a.controller,
            self.paths,
            a.duration,
            a.noise_seeds,
            a.seed,
            a.robust_reduce,
            a.robust_quantile,
            self.dtype,
        )
        swarm_ = controller_swarm(a.controller, a.particles, a.topology, self.dtype)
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
            state = strategy.jit_init_state(swarm_, self.key, shard)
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
                state, hist = strategy.jit_run_chunk(
                    swarm_, objective.batch_cost, key, state, n, None, shard
                )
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
        from .controllers import spec

        a = self.args
        if "refine.params" in self.arrays:
            return (
                self.arrays["refine.params"],
                float(self.arrays["refine.cost"]),
                self.arrays["refine.history"],
            )
        start = time.perf_counter()
        if a.refine_steps == 0:
            cost = float(objective.jitted("cost")(x0))
            params, history = np.asarray(x0), np.asarray([cost])
        else:
            grad_objective = truncated(objective, a.truncate or None)
            with _progress(1, 0, "refine", a.no_progress) as bar:
                result = _jitted("refine")(
                    grad_objective,
                    x0,
                    steps=a.refine_steps,
                    optimizer=a.optimizer,
                    learning_rate=a.learning_rate,
                    clip_norm=a.clip_norm,
                    project=spec(a.controller).project,
                )
                params, cost = np.asarray(result.params), float(result.cost)
                history = np.asarray(result.history)
                bar.update(1)
                bar.set_postfix(best=f"{cost:.5f}")
        self.arrays["refine.params"] = params
        self.arrays["refine.cost"] = np.asarray(cost)
        self.arrays["refine.history"] = history
        self.save("refine")
        self.timings["refine"] = time.perf_counter() - start
        return params, cost, history

    def ga_stage(self, tuned_params):
        import jax.numpy as jnp

        from . import checkpoint, ga, strategy

        a = self.args
        fitness, cands = rule_objective(
            _RuleKey((tuned_params,)),
            self.paths,
            a.duration,
            a.noise_seeds,
            a.seed,
            a.ga_penalty,
            self.dtype,
        )
        import fuzzyjax as fj

        seed = cands.chromosome_of(fj.presets.paper_system())
        gen = _ga_strategy(a.ga_population, cands.num_genes, _Bits(seed), self.dtype)
        key = jax_key(a.seed + 1)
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
            state = strategy.jit_init_state(gen, key, None)
            best, mean = [], []
        done = int(state.iteration)
        start = time.perf_counter()
        with _progress(a.ga_generations, done, "GA", a.no_progress) as bar:
            while done < a.ga_generations:
                n = min(a.chunk, a.ga_generations - done)
                state, hist = strategy.jit_run_chunk(
                    gen, fitness.batch_cost, strategy.run_key(key), state, n, None, None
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
        import jax.numpy as jnp

        from . import objectives
        from .controllers import spec

        header = self.load() if self.args.resume else None
        a = self.args
        objective, state = self.pso_stage(header)
        x_pso = np.asarray(state.global_best_position)
        pso_cost = float(state.global_best_cost)
        x_tuned, tuned_cost, refine_history = self.refine_stage(
            objective, jnp.asarray(x_pso)
        )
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
            return write_controller_outputs(
                self,
                objective,
                spec(a.controller).project(jnp.asarray(x_tuned)),
                tuned_cost,
                pso_cost,
                rows,
            )
        return write_outputs(
            self,
            objective,
            objectives.order_vector(jnp.asarray(x_tuned)),
            tuned_cost,
            pso_cost,
            rows,
            ga_result,
        )


def jax_key(seed):
    """``jax.random.key(seed)``."""
    import jax

    return jax.random.key(seed)


class _Bits:
    """Hashable wrapper of a seed chromosome."""

    def __init__(self, bits):
        self.bits = np.asarray(bits, bool)

    def __hash__(self):
        return hash(self.bits.tobytes())

    def __eq__(self, other):
        return isinstance(other, _Bits) and np.array_equal(self.bits, other.bits)


@lru_cache(maxsize=8)
def _ga_strategy(population, genes, seed, dtype):
    from . import ga

    return ga.ga(population, genes, elitism=GA_ELITISM, seed=seed.bits, dtype=dtype)


# ------------------------------------------------------------------ outputs


def _write_summary(
    run: _Run, title, note, pso_cost, tuned_cost, columns_plain, columns_noisy, extra
):
    """``summary.md``: the run's setup, the cost tables and ``extra`` lines."""
    from . import report

    a = run.args
    cost = (
        f"robust cost over {a.noise_seeds} noise seeds ({a.robust_reduce})"
        if a.noise_seeds
        else "plain cost"
    )
    lines = [
        title,
        "",
        f"Paths: {', '.join(run.paths)} ({a.duration:g} s each). PSO: {a.particles} "
        f"particles x {a.iterations} iterations ({a.topology} best), {cost}; "
        f"refinement: {a.refine_steps} {a.optimizer} steps; seed {a.seed}; {a.dtype}.",
        "",
        note,
        "",
        f"PSO best {pso_cost:.5f} m; after refinement {tuned_cost:.5f} m "
        f"(gain {100 * (pso_cost - tuned_cost) / pso_cost:.2f} %).",
        "",
        report.cost_table(run.paths, columns_plain, "Without noise"),
        "",
    ]
    if columns_noisy:
        lines += [
            report.cost_table(
                run.paths,
                columns_noisy,
                f"With noise (U(-0.01, 0.01) m, mean over {a.eval_noise_seeds} seeds)",
            ),
            "",
        ]
    lines += [
        *extra,
        "Wall time (s): "
        + ", ".join(f"{k} {v:.1f}" for k, v in run.timings.items())
        + ".",
        "",
    ]
    (run.out / "summary.md").write_text("\n".join(lines), encoding="utf-8")


def write_outputs(run: _Run, objective, x_tuned, tuned_cost, pso_cost, rows, ga_res):
    """Evaluate the default, published and tuned controllers; write every output."""
    import jax.numpy as jnp

    import fuzzyjax as fj
    from dynamics import controllers as ctl

    from . import objectives, report, rulebase

    a = run.args
    start = time.perf_counter()
    vectors = jnp.stack(
        [
            jnp.asarray(objectives.DEFAULT_VECTOR, x_tuned.dtype),
            jnp.asarray(objectives.PUBLISHED_VECTOR, x_tuned.dtype),
            x_tuned,
        ]
    )
    plain_obj = paper_objective(run.paths, a.duration, 0, a.seed, "mean", 0.9, a.dtype)
    plain = np.asarray(plain_obj.jitted("batch_path_costs")(vectors))
    columns_plain = dict(zip(("default", "published", "tuned"), plain, strict=True))
    columns_noisy = {}
    if a.eval_noise_seeds:
        noisy_obj = paper_objective(
            run.paths,
            a.duration,
            a.eval_noise_seeds,
            a.seed + EVAL_SEED_OFFSET,
            "mean",
            0.9,
            a.dtype,
        )
        noisy = np.asarray(noisy_obj.jitted("batch_path_costs")(vectors))
        columns_noisy = dict(zip(("default", "published", "tuned"), noisy, strict=True))
    tuned_params = objective.params(x_tuned)
    record = {
        "vector": [float(v) for v in np.asarray(x_tuned, dtype=np.float64)],
        "names": dict(
            zip(
                objectives.VECTOR_NAMES,
                (float(v) for v in np.asarray(x_tuned, np.float64)),
                strict=True,
            )
        ),
        "cost": float(tuned_cost),
        "pso_cost": float(pso_cost),
        "objective": "robust" if a.noise_seeds else "plain",
        "path_costs": dict(zip(run.paths, map(float, plain[2]), strict=True)),
        "noisy_path_costs": (
            dict(zip(run.paths, map(float, columns_noisy["tuned"]), strict=True))
            if columns_noisy
            else None
        ),
        "params": report.to_json_tree(tuned_params),
        "config": run.config,
    }
    system = fj.presets.paper_system()
    out = run.out
    fj.io.save_fis(system, tuned_params.fuzzy, out / "tuned.fis")
    fj.io.save_fll(system, tuned_params.fuzzy, out / "tuned.fll")
    ga_lines = []
    if ga_res is not None:
        fitness, cands, seed, chromosome, _, _ = ga_res
        reduced, reduced_params = cands.reduced_system(
            chromosome, tuned_params.fuzzy, name="tuned_reduced"
        )
        chroms = jnp.stack([jnp.asarray(seed), jnp.asarray(chromosome)])
        ga_plain = np.asarray(fitness.objective.jitted("batch_path_costs")(chroms))
        columns_plain["tuned + GA"] = ga_plain[1]
        if a.eval_noise_seeds:
            noisy_fit, _ = rule_objective(
                _RuleKey((tuned_params,)),
                run.paths,
                a.duration,
                a.eval_noise_seeds,
                a.seed + EVAL_SEED_OFFSET,
                a.ga_penalty,
                a.dtype,
            )
            ga_noisy = np.asarray(noisy_fit.objective.jitted("path_costs")(chroms[1]))
            columns_noisy["tuned + GA"] = ga_noisy
        fj.io.save_fis(reduced, reduced_params, out / "reduced.fis")
        fj.io.save_fll(reduced, reduced_params, out / "reduced.fll")
        before = int(cands.num_active(jnp.asarray(seed)))
        after = len(reduced.rules)
        record["ga"] = {
            "rules_before": before,
            "rules_after": after,
            "penalty": a.ga_penalty,
            "cost_before": float(ga_plain[0].mean()),
            "cost_after": float(ga_plain[1].mean()),
            "rules": [str(r) for r in reduced.rules],
            "chromosome": [int(b) for b in np.asarray(chromosome)],
        }
        ga_lines = [
            "## GA rule-base reduction (Section 3.2)",
            "",
            f"Rules: {before} before, {after} after (penalty {a.ga_penalty:g} m per "
            f"rule). Mean cost: {ga_plain[0].mean():.5f} m with the full rule base, "
            f"{ga_plain[1].mean():.5f} m with the reduced one.",
            "",
            "```",
            rulebase.format_rules(reduced),
            "```",
            "",
        ]
    report.write_json(out / "best.json", record)
    report.write_history(out / "history.csv", rows)
    # Figures.
    report.plot_convergence(out / "convergence.png", rows)
    _, published = fj.presets.paper_controller(dtype=a.dtype)
    report.plot_memberships(
        out / "memberships_before.png", system, published, "published parameters"
    )
    report.plot_memberships(
        out / "memberships_after.png", system, tuned_params.fuzzy, "tuned parameters"
    )
    _, published_ctl = ctl.paper_fuzzy(dtype=a.dtype)
    trace = _trajectories(plain_obj)
    report.plot_trajectories(
        out / "trajectories.png",
        run.paths,
        np.asarray(plain_obj.paths.samples.position),
        {"published": trace(published_ctl), "tuned": trace(tuned_params)},
    )
    run.timings["report"] = time.perf_counter() - start
    beats = {
        label: bool(np.all(cols["tuned"] < cols["published"]))
        for label, cols in (
            ("without noise", columns_plain),
            ("with noise", columns_noisy),
        )
        if cols
    }
    _write_summary(
        run,
        "# Tuning summary",
        "Costs are eq. (3.1c), the RMS position error e_xy (m). Default: evenly "
        "spaced peaks; published: the paper's PSO optimum; tuned: this run.",
        pso_cost,
        tuned_cost,
        columns_plain,
        columns_noisy,
        [
            "Tuned beats published on every path: "
            + ", ".join(f"{k}: {'yes' if v else 'no'}" for k, v in beats.items())
            + ".",
            "",
            "Tuned vector (a0, a1, a2, a3, a4, b1, b2, b3, b4): "
            + ", ".join(f"{v:.4g}" for v in record["vector"]),
            "",
            *ga_lines,
        ],
    )
    record["summary"] = {"plain": columns_plain, "noisy": columns_noisy}
    return record


def write_controller_outputs(run: _Run, objective, x_tuned, tuned_cost, pso_cost, rows):
    """The outputs of a ``--controller sliding_mode`` or ``fuzzy_type2`` run: its
    reference decisions and the tuned one evaluated with and without noise."""
    import jax.numpy as jnp

    from . import report
    from .controllers import spec

    a = run.args
    s = spec(a.controller)
    start = time.perf_counter()
    labels = (*s.references, "tuned")
    vectors = jnp.stack(
        [jnp.asarray(v, x_tuned.dtype) for v in s.references.values()] + [x_tuned]
    )

    def columns(noise_seeds, seed):
        obj = controller_objective(
            a.controller, run.paths, a.duration, noise_seeds, seed, "mean", 0.9, a.dtype
        )
        costs = np.asarray(obj.jitted("batch_path_costs")(vectors))
        return obj, dict(zip(labels, costs, strict=True))

    plain_obj, columns_plain = columns(0, a.seed)
    columns_noisy = {}
    if a.eval_noise_seeds:
        _, columns_noisy = columns(a.eval_noise_seeds, a.seed + EVAL_SEED_OFFSET)
    tuned_params = objective.params(x_tuned)
    vector = [float(v) for v in np.asarray(x_tuned, dtype=np.float64)]
    record = {
        "controller": a.controller,
        "vector": vector,
        "names": dict(zip(s.names, vector, strict=True)),
        "units": s.units,
        "cost": float(tuned_cost),
        "pso_cost": float(pso_cost),
        "objective": "robust" if a.noise_seeds else "plain",
        "path_costs": dict(
            zip(run.paths, map(float, columns_plain["tuned"]), strict=True)
        ),
        "noisy_path_costs": (
            dict(zip(run.paths, map(float, columns_noisy["tuned"]), strict=True))
            if columns_noisy
            else None
        ),
        "params": report.to_json_tree(tuned_params),
        "config": run.config,
    }
    out = run.out
    report.write_json(out / "best.json", record)
    report.write_history(out / "history.csv", rows)
    report.plot_convergence(out / "convergence.png", rows)
    trace = _trajectories(plain_obj)
    report.plot_trajectories(
        out / "trajectories.png",
        run.paths,
        np.asarray(plain_obj.paths.samples.position),
        {
            label: trace(objective.params(v))
            for label, v in zip(labels, vectors, strict=True)
        },
    )
    run.timings["report"] = time.perf_counter() - start
    _write_summary(
        run,
        f"# Tuning summary: {s.title} (--controller {a.controller})",
        "Costs are eq. (3.1c), the RMS position error e_xy (m). Reference "
        f"decisions (see tuning.controllers): {', '.join(s.references)}; the swarm "
        "starts with them as its first particles.",
        pso_cost,
        tuned_cost,
        columns_plain,
        columns_noisy,
        [
            f"Tuned decision ({s.units}): "
            + ", ".join(f"{n} {v:.4g}" for n, v in record["names"].items()),
            "",
            "No .fis / .fll export: those formats hold neither a sliding-mode law "
            "nor interval type-2 sets.",
            "",
        ],
    )
    record["summary"] = {"plain": columns_plain, "noisy": columns_noisy}
    return record


def parse(argv=None) -> argparse.Namespace:
    """Parse and check ``argv``: every option of ``python -m tuning``, alone and
    together, before any work (the output folder is created and tried).

    Raises:
        SystemExit: (status 2, one line on stderr) for a malformed option.
        UsageError: for options that do not go together.
    """
    args = build_parser().parse_args(argv)
    _check(args)
    return args


def run(argv=None, on_checkpoint=None) -> dict:
    """Parse ``argv`` and run; raises ``UsageError`` or ``CheckpointError``.

    Args:
        argv: the command-line arguments (default ``sys.argv[1:]``).
        on_checkpoint: optional ``(stage, counters) -> None`` called after every
            checkpoint (tests use it to stop a run midway).

    Returns:
        The content of ``best.json`` plus the summary's cost columns.
    """
    args = parse(argv)
    if args.dtype == "float64":
        import jax

        jax.config.update("jax_enable_x64", True)
    return _Run(args, on_checkpoint)()


def main(argv=None) -> int:
    """The entry point: run, printing one line for a bad option.

    Returns:
        The exit status: 0 on success, 2 for a bad option or checkpoint, or an
        output that cannot be written.
    """
    from .checkpoint import CheckpointError

    def command():
        record = run(argv)
        out = Path(build_parser().parse_args(argv).out)
        print(f"tuned cost {record['cost']:.5f} m; results in {out}")
        return 0

    return guarded("python -m tuning", command, (CheckpointError,))
