"""Refinement variants on the paper's objective: final exact cost and wall time
against the paper's PSO alone (50 particles x 100 iterations, four paths, 30 s).

    PYTHONPATH=. python benchmarks/refine.py [--robust] [--skip adam,...] [--out F]

Every variant's result is scored with the exact cost (plain, or the robust cost
over 4 fixed noise seeds with ``--robust``). Compilation and run times are
measured apart (ahead-of-time compile, then the call), one stage after the other
in one process; a variant's times include the PSO's. Variants:

- ``pso``: PSO alone (seed 0), the reference;
- ``pso + adam``: the tuning script's refinement (100 Adam steps on the exact
  gradient, truncate 100, clip 1e-2) from the PSO best;
- ``pso + line search``: the exact cost at 24 steps along the gradient (bounded
  adjoint, no truncation), the best kept;
- ``pso + smoothed``: ``tuning.smoothing.smoothed_refine`` (antithetic estimator,
  40 steps x 8 pairs, spread 2 % -> 0.2 % of the box) from the PSO best;
- ``pso + smoothed (pathwise)``: the same schedule, 10 steps x 4 exact gradients;
- ``pso, min gap 1 %``: PSO over the spaced decode (``tuning.paper.gaps``), then
  scored by the exact cost of the decoded peaks;
- ``memetic pso``: PSO with 8 smoothed steps x 8 pairs on the best every 25
  iterations (``tuning.memetic``), then 10 more on its best.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import jax
import jax.numpy as jnp
import numpy as np

from tuning import memetic, paper, pso, refine, smoothing, strategy
from tuning.paper import gaps, objectives

PARTICLES, ITERATIONS = 50, 100


def _load():
    return os.getloadavg()[0]


def _timed(fn, *args):
    """``(out, compile_s, run_s)`` of a jitted ``fn`` with dynamic ``args``."""
    start = time.perf_counter()
    compiled = fn.lower(*args).compile()
    middle = time.perf_counter()
    out = jax.block_until_ready(compiled(*args))
    return out, middle - start, time.perf_counter() - middle


def _smoothed(cost, lower, upper, steps, samples, estimator="antithetic"):
    def run(x, key):
        return smoothing.smoothed_refine(
            cost.batch_cost,
            x,
            lower,
            upper,
            key,
            steps=steps,
            num_samples=samples,
            estimator=estimator,
            project=objectives.project_vector,
        )

    return jax.jit(run)


def _adam(cost, x_pso, c_pso, r_pso, row):
    truncated = objectives.with_truncation(cost, 100)
    adam = jax.jit(
        lambda x: refine.refine(
            truncated,
            x,
            steps=100,
            learning_rate=0.2,
            clip_norm=1e-2,
            project=objectives.project_vector,
        )
    )
    result, c, r = _timed(adam, x_pso)
    row("pso + adam (100 steps)", result.params, c_pso + c, r_pso + r)


def _line_search(cost):
    """The best of 24 exact costs along the gradient (steps 1e-3 to 10 decision
    units), and the gradient's norm."""

    def search(x):
        grad = jax.grad(cost)(x)
        norm = jnp.linalg.norm(grad)
        direction = grad / jnp.where(norm > 0, norm, 1.0)
        steps = jnp.logspace(-3, 1, 24, dtype=x.dtype)
        points = jax.vmap(objectives.project_vector)(x - steps[:, None] * direction)
        points = jnp.concatenate([x[None], points])
        costs = cost.batch_cost(points)
        return points[jnp.argmin(costs)], norm

    return jax.jit(search)


def _memetic(cost, swarm, key, k_refine, iterations, every, seeds, row):
    lower, upper = paper.paper_bounds()
    local = _smoothed(cost, lower, upper, 8, 8)
    final = _smoothed(cost, lower, upper, 10, 8)
    times = []
    for _ in range(1 if seeds else 2):  # the second run is compiled already
        start = time.perf_counter()
        out = memetic.memetic_pso(swarm, cost.batch_cost, key, iterations, every, local)
        best = final(out.state.global_best_position, k_refine)
        jax.block_until_ready(best)
        times.append(time.perf_counter() - start)
    if len(times) > 1:
        row(
            "memetic pso (3 x 8 + 10 steps)", best.params, times[0] - times[1], times[1]
        )
    else:  # one run: its time includes the compilation (compile_s: NaN)
        row("memetic pso (3 x 8 + 10 steps)", best.params, float("nan"), times[0])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robust", action="store_true", help="4 noise seeds")
    parser.add_argument("--out", help="write the rows as JSON here")
    parser.add_argument("--duration", type=float, default=30.0, help="path length")
    parser.add_argument("--particles", type=int, default=PARTICLES)
    parser.add_argument("--iterations", type=int, default=ITERATIONS)
    parser.add_argument(
        "--skip",
        default="",
        help="comma-separated variants to leave out: adam, line, smoothed, "
        "pathwise, gap, memetic",
    )
    args = parser.parse_args(argv)
    skip = set(filter(None, args.skip.split(",")))
    seeds = 4 if args.robust else 0
    iterations, every = args.iterations, max(args.iterations // 4, 1)
    cost = paper.paper_objective(noise_seeds=seeds, duration=args.duration)
    lower, upper = paper.paper_bounds()
    key = jax.random.key(0)
    swarm = pso.pso(args.particles, lower, upper, repair=objectives.project_vector)
    rows = []
    load = [_load()]

    def row(name, x, compile_s, run_s):
        exact = float(cost.jitted("cost")(jnp.asarray(x)))
        rows.append(
            {"variant": name, "cost": exact, "compile_s": compile_s, "run_s": run_s}
        )
        print(
            f"{name}: cost {exact:.5f} m, {compile_s:.1f} + {run_s:.1f} s", flush=True
        )

    def swarm_run(batch_cost):
        return jax.jit(lambda k: strategy.run(swarm, batch_cost, k, iterations))

    (state, _), c_pso, r_pso = _timed(swarm_run(cost.batch_cost), key)
    x_pso = state.global_best_position
    row("pso", x_pso, c_pso, r_pso)

    if "adam" not in skip:
        _adam(cost, x_pso, c_pso, r_pso, row)

    if "line" not in skip:
        (x, norm), c, r = _timed(_line_search(cost), x_pso)
        print(f"gradient norm at the PSO best (no truncation): {float(norm):.3g}")
        row("pso + line search on the gradient (24 steps)", x, c_pso + c, r_pso + r)

    k_refine = jax.random.fold_in(key, 1)
    if "smoothed" not in skip:
        smoothed = _smoothed(cost, lower, upper, 40, 8)
        result, c, r = _timed(smoothed, x_pso, k_refine)
        row("pso + smoothed (40 x 8 pairs)", result.params, c_pso + c, r_pso + r)

    if "pathwise" not in skip:
        pathwise = _smoothed(cost, lower, upper, 10, 4, "pathwise")
        result, c, r = _timed(pathwise, x_pso, k_refine)
        row("pso + smoothed pathwise (10 x 4)", result.params, c_pso + c, r_pso + r)

    if "gap" not in skip:
        spaced = gaps.gap_objective(0.01, noise_seeds=seeds, duration=args.duration)
        (state, _), c, r = _timed(swarm_run(spaced.batch_cost), key)
        x = gaps.paper_spaced(state.global_best_position, 0.01)
        row("pso, min gap 1 %", x, c, r)

    if "memetic" not in skip:
        _memetic(cost, swarm, key, k_refine, iterations, every, seeds, row)

    load.append(_load())
    base = rows[0]
    print(f"\n{'robust' if seeds else 'plain'} cost; load average {load}")
    print("| variant | cost (m) | vs PSO | compile + run (s) | run vs PSO |")
    print("|---|---:|---:|---:|---:|")
    for r in rows:
        gain = 100 * (r["cost"] / base["cost"] - 1)
        extra = 100 * (r["run_s"] / base["run_s"] - 1)
        print(
            f"| {r['variant']} | {r['cost']:.5f} | {gain:+.1f} % | "
            f"{r['compile_s']:.0f} + {r['run_s']:.0f} | {extra:+.0f} % |"
        )
    if args.out:
        with open(args.out, "w") as f:
            json.dump({"robust": bool(seeds), "load": load, "rows": rows}, f, indent=1)
    return rows


if __name__ == "__main__":
    np.set_printoptions(precision=5)
    main()
