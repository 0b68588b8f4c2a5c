"""The stage loop of ``tuning.tune``: population stages, refinement, checkpoints.

PSO and the GA run through one ``population_stage``: jitted chunks of
``run_chunk``, the state and history written to the checkpoint after each, and read
back (every field checked against a fresh state's shape and dtype, iterations in
range) on resume. ``refine_stage`` runs the optax refinement in one jitted call and
keeps its result in the checkpoint.
"""

from __future__ import annotations

import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from . import checkpoint as ckpt
from . import refine as refine_
from . import sharding as sharding_
from . import strategy as strategy_


def _chunk(strategy, problem, key, state, n, sharding):
    state, history = strategy_.run_chunk(
        strategy, problem.batch, key, state, n, None, sharding
    )
    if sharding is not None:
        # the whole state on every device (and host): readable for checkpoints
        replicated = sharding_.replicated_like(sharding)
        state, history = jax.lax.with_sharding_constraint((state, history), replicated)
    return state, history


def replicate(tree, sharding):
    """``tree`` placed whole on every device of ``sharding``'s mesh (every host's:
    the values must be the same on every process, as they are for a seeded run)."""
    if sharding is None:
        return tree
    replicated = sharding_.replicated_like(sharding)

    def put(a):
        if jax.dtypes.issubdtype(a.dtype, jax.dtypes.prng_key):
            data = jax.device_put(np.asarray(jax.random.key_data(a)), replicated)
            return jax.random.wrap_key_data(data, impl=jax.random.key_impl(a))
        return jax.device_put(np.asarray(a), replicated)

    return jax.tree.map(put, tree)


def _refine(problem, start, steps, optimizer, learning_rate, clip_norm, patience):
    return refine_.refine(
        problem,
        start,
        steps=steps,
        optimizer=optimizer,
        learning_rate=learning_rate,
        clip_norm=clip_norm,
        project=problem.project,
        patience=patience,
    )


jit_chunk = jax.jit(_chunk, static_argnums=(0, 4, 5))
jit_refine = jax.jit(_refine, static_argnums=(2, 3, 4, 5, 6))
jit_cost = jax.jit(lambda problem, z: problem(z))
# The first population in one compiled call (its arithmetic fused as in the chunks').
jit_init = jax.jit(strategy_.init_state, static_argnums=(0,))


class Stages:
    """The stage loop's bookkeeping: history, timings, checkpoints."""

    def __init__(self, path, config, progress, resume, chunk):
        self.path, self.config, self.progress = path, config, progress
        self.arrays: dict = {}
        self.history: list = []
        self.times: dict = {}
        self.best_step = 0
        # The refinement's updates taken and gradient norm at its start.
        self.refine_steps_taken, self.refine_grad_norm = 0, None
        self.chunk = chunk
        if resume and path is not None and Path(path).is_file():
            arrays, header = ckpt.load(path)
            if header.get("config") != config:
                raise ckpt.CheckpointError(
                    f"{path} belongs to another run (other settings or space)"
                )
            self.arrays = arrays

    def save(self, stage, **counters):
        if self.path is not None and jax.process_index() == 0:
            header = {"config": self.config, "stage": stage, **counters}
            ckpt.save(self.path, self.arrays, header)

    def _report(self, stage, done, total, best):
        if self.progress is not None:
            self.progress(stage, done, total, best)

    def population_stage(self, name, strat, problem, key, state, total, sharding):
        start = time.perf_counter()
        best, mean = [], []
        if f"{name}.iteration" in self.arrays:
            template = jax.eval_shape(lambda: state)
            state = type(state)(
                *(
                    jnp.asarray(v)
                    for v in ckpt.unpack(
                        name, self.arrays, type(state), self.path, template
                    )
                )
            )
            done = int(state.iteration)
            if not 0 <= done <= total:
                raise ckpt.CheckpointError(
                    f"{self.path} is corrupt: {name} iteration {done} is not in "
                    f"[0, {total}]"
                )
            for field, out in (("best", best), ("mean", mean)):
                values = self.arrays.get(f"{name}_history.{field}")
                ckpt.check_array(
                    self.path, f"{name}_history.{field}", values, (done,), np.float64
                )
                out += list(values)
        done = int(state.iteration)
        if jax.process_count() > 1:
            problem, state, key = replicate((problem, state, key), sharding)
        while done < total:
            n = min(self.chunk, total - done)
            state, hist = jit_chunk(strat, problem, key, state, n, sharding)
            best += list(np.asarray(hist.best_cost, np.float64))
            mean += list(np.asarray(hist.mean_cost, np.float64))
            done = int(state.iteration)
            self.arrays.update(ckpt.pack(name, state))
            self.arrays[f"{name}_history.best"] = np.asarray(best, np.float64)
            self.arrays[f"{name}_history.mean"] = np.asarray(mean, np.float64)
            self.save(name, iteration=done)
            self._report(name, done, total, best[-1])
        self.history += [
            (name, i, b, m) for i, (b, m) in enumerate(zip(best, mean, strict=True))
        ]
        self.times[name] = time.perf_counter() - start
        return state

    def refines(self, steps) -> bool:
        """Whether ``refine_stage`` will run the refinement (not read it back)."""
        return steps > 0 and "refine.vector" not in self.arrays

    def refine_stage(self, problem, vector, cost, steps, settings, ahead=None):
        """The refinement from ``vector`` (``ahead``: its program compiled ahead,
        ``tuning.ahead.Ahead``, or ``None``)."""
        start = time.perf_counter()
        space = problem.space
        if "refine.vector" in self.arrays:
            a = self.arrays
            ckpt.check_array(
                self.path,
                "refine.vector",
                a.get("refine.vector"),
                vector.shape,
                vector.dtype,
            )
            ckpt.check_array(
                self.path,
                "refine.history",
                a.get("refine.history"),
                (steps + 1,),
                np.float64,
            )
            ckpt.check_array(
                self.path, "refine.cost", a.get("refine.cost"), (), np.float64
            )
            step = np.asarray(a.get("refine.best_step", -1))
            if step.shape != () or not 0 <= int(step) <= steps:
                raise ckpt.CheckpointError(f"{self.path} is corrupt: refine.best_step")
            history, self.best_step = list(a["refine.history"]), int(step)
            vector, cost = jnp.asarray(a["refine.vector"]), float(a["refine.cost"])
            self.refine_steps_taken = int(a.get("refine.steps_taken", steps))
            norm = a.get("refine.start_grad_norm")
            self.refine_grad_norm = None if norm is None else float(norm)
        elif steps == 0:
            history = [cost]
        else:
            z = vector
            if problem.normalized:
                z = (vector - space.lower) / (space.upper - space.lower)
            if ahead is None:
                res = jit_refine(problem, z, steps, *settings)
            else:
                res = ahead(problem, z)
            history = list(np.asarray(res.history, np.float64))
            if float(res.cost) < cost:
                vector, cost = problem.vector(res.params), float(res.cost)
                self.best_step = int(res.best_step)
            self.refine_steps_taken = int(res.steps_taken)
            self.refine_grad_norm = float(res.start_grad_norm)
            self.arrays["refine.steps_taken"] = np.asarray(self.refine_steps_taken)
            self.arrays["refine.start_grad_norm"] = np.asarray(self.refine_grad_norm)
            self.arrays["refine.vector"] = np.asarray(vector)
            self.arrays["refine.history"] = np.asarray(history, np.float64)
            self.arrays["refine.cost"] = np.asarray(cost, np.float64)
            self.arrays["refine.best_step"] = np.asarray(self.best_step)
            self.save("refine")
        running = np.minimum.accumulate(np.asarray(history, np.float64))
        self.history += [
            ("refine", i, float(b), float(c))
            for i, (b, c) in enumerate(zip(running, history, strict=True))
        ]
        self._report("refine", steps, steps, cost)
        self.times["refine"] = time.perf_counter() - start
        return jnp.asarray(vector), cost
