"""Benchmark of ``tuning.tune``: a data fit and the tank loop, beside an ANFIS peer.

    python benchmarks/tune.py            # 256 x 50 PSO + 100 refinement steps
    python benchmarks/tune.py --quick    # 32 x 5 + 10, 10^3 samples (a busy laptop)

Data fit: a 2-input, 25-rule Mamdani system (five triangles per input, five output
triangles, min/max, 101-point centroid) started evenly spaced and fitted to ``N``
samples of ``y = 0.5 + 0.4 sin(x1) cos(x2)`` on ``[-pi, pi]^2``. Tank loop: MATLAB's
``tank.fis`` (``examples/tank.fis``) on the ``tank`` plant, where ``dynamics`` has it.
Each is timed twice: the first call includes compilation, the second is the steady
state (the compiled chunks are reused). Evaluations per second count the swarm's
cost evaluations and the refinement's gradient steps. The peer, where it installs
(``anfis-toolbox``, a Sugeno ANFIS with its hybrid least-squares / gradient
training), fits the same samples with 5 Gaussian sets per input (25 rules) for
``--peer-epochs`` epochs; its error is the same scaled RMSE.
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import jax
import numpy as np

import fuzzyjax as fj
import tuning

ROOT = Path(__file__).resolve().parents[1]


def mamdani_25():
    def partition(name, lo, hi, n=5):
        peaks = np.linspace(lo, hi, n)
        h = peaks[1] - peaks[0]
        terms = tuple(
            fj.Term(f"{name}{k}", "triangle", (p - h, p, p + h))
            for k, p in enumerate(peaks)
        )
        return fj.Variable(name, (lo, hi), terms)

    inputs = (partition("a", -np.pi, np.pi), partition("b", -np.pi, np.pi))
    out = partition("y", 0.0, 1.0)
    rules = [
        f"if a is a{i} and b is b{j} then y is y{(i * j) % 5}"
        for i in range(5)
        for j in range(5)
    ]
    return fj.FuzzySystem(inputs, (out,), rules, resolution=101)


def data(n, seed=0):
    x = np.random.default_rng(seed).uniform(-np.pi, np.pi, (n, 2))
    y = 0.5 + 0.4 * np.sin(x[:, :1]) * np.cos(x[:, 1:])
    return x, y


def timed(space, cost, a):
    options = dict(
        key=0,
        particles=a.particles,
        iterations=a.iterations,
        refine_steps=a.refine_steps,
        chunk=a.iterations,
    )
    times = []
    for _ in range(2):
        start = time.perf_counter()
        result = tuning.tune(space, cost, **options)
        jax.block_until_ready(result.vector)
        times.append(time.perf_counter() - start)
    evals = a.particles * a.iterations + a.refine_steps
    return result, times, evals


def report(label, result, times, evals):
    first, steady = times
    print(
        f"| {label} | {first:.1f} | {steady:.1f} | {evals / steady:,.0f} | "
        f"{result.initial_cost:.4f} | {result.cost:.4f} |"
    )


def peer(x, y, epochs):
    try:
        from anfis_toolbox import ANFISRegressor
    except ImportError:
        print("| anfis-toolbox | not installed |")
        return
    start = time.perf_counter()
    model = ANFISRegressor(n_mfs=5, mf_type="gaussian", epochs=epochs, random_state=0)
    model.fit(x, y[:, 0])
    elapsed = time.perf_counter() - start
    rmse = float(np.sqrt(np.mean((model.predict(x) - y[:, 0]) ** 2)))
    print(
        f"| anfis-toolbox ANFIS, {epochs} epochs | {elapsed:.1f} | - | "
        f"{epochs * x.shape[0] / elapsed:,.0f} samples/s | - | {rmse:.4f} |"
    )


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--samples", type=int, default=10_000)
    p.add_argument("--particles", type=int, default=256)
    p.add_argument("--iterations", type=int, default=50)
    p.add_argument("--refine-steps", type=int, default=100)
    p.add_argument("--peer-epochs", type=int, default=50)
    a = p.parse_args()
    if a.quick:
        a.samples, a.particles, a.iterations, a.refine_steps = 1000, 32, 5, 10
        a.peer_epochs = 10
    print(
        f"{platform.processor() or platform.machine()}, {jax.devices()[0].platform}, "
        f"{a.samples} samples, {a.particles} x {a.iterations} PSO + "
        f"{a.refine_steps} refinement steps"
    )
    print("| run | first call (s) | steady (s) | evaluations/s | initial | final |")
    print("|---|---|---|---|---|---|")
    system = mamdani_25()
    x, y = data(a.samples)
    cost = tuning.data_cost(system, x, y)
    space = tuning.search_space(system)
    report("data fit, 25-rule Mamdani", *timed(space, cost, a))
    import dynamics as dyn

    if "tank" in dyn.plants.PLANTS:
        tank, params = fj.io.load_fis(ROOT / "examples" / "tank.fis")
        plant = dyn.plants.make("tank")
        loop = tuning.loop_cost(plant, tank)
        report(
            "tank loop, tank.fis", *timed(tuning.search_space(tank, params), loop, a)
        )
    else:
        print("| tank loop | no tank plant in dynamics.plants |")
    peer(x, y, a.peer_epochs)


if __name__ == "__main__":
    main()
