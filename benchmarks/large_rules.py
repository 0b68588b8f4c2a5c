"""Large rule bases: compile time and inputs per second of ``fj.evaluate`` (float32)
on random systems of many rules and inputs, Sugeno (weighted average) and Mamdani
(min implication, max and sum aggregation), compile and steady state apart.

The goal for such systems: up to 10^4 rules and 20 inputs compile in <= 10 s and
evaluate >= 10^5 inputs per second on 2 cores.

    python benchmarks/large_rules.py [--quick]

Measured (2 shared cores, under load, float32, batches of 10^4): 2,401 rules and 4
inputs, Sugeno: compile 2.8 s, 8.7e3 inputs/s; Mamdani min/max: compile 6.1 s,
1.0e4 inputs/s; Mamdani min/sum: not compiled within 8 minutes (before
fuzzyjax.aggregation; benchmarks/large.py measures it since). The goal is not
met yet.
"""

from __future__ import annotations

import argparse
import time

import jax
import jax.numpy as jnp
import numpy as np

import fuzzyjax as fj

SIZES = [  # (inputs, terms per input, rules)
    (4, 7, 2401),
    (20, 5, 10_000),
]
QUICK_SIZES = [(4, 7, 2401)]


def random_system(n_inputs, n_terms, n_rules, kind="sugeno", aggregation="max", seed=0):
    """Inputs with strong triangular partitions, one output of 7 terms, ``n_rules``
    distinct random rules (each tests every input)."""
    rng = np.random.default_rng(seed)
    names = [f"t{k}" for k in range(n_terms)]
    peaks = list(np.linspace(0.0, 1.0, n_terms))
    inputs = [
        fj.strong_partition(f"x{i}", (0.0, 1.0), names, peaks) for i in range(n_inputs)
    ]
    if kind == "sugeno":
        terms = tuple(fj.Term(f"c{k}", "constant", (k / 6.0,)) for k in range(7))
    else:
        terms = fj.strong_partition("y", (0.0, 1.0), [f"c{k}" for k in range(7)],
                                    list(np.linspace(0, 1, 7))).terms  # fmt: skip
    output = fj.Variable("y", (0.0, 1.0), terms)
    seen, rules = set(), []
    while len(rules) < n_rules:
        pick = tuple(int(k) for k in rng.integers(0, n_terms, n_inputs))
        if pick in seen:
            continue
        seen.add(pick)
        clauses = tuple((f"x{i}", names[k], False) for i, k in enumerate(pick))
        rules.append(fj.Rule(clauses, (("y", f"c{rng.integers(7)}"),)))
    options = {"defuzzifier": "weighted_average"} if kind == "sugeno" else {}
    if kind == "mamdani":
        options["aggregation"] = aggregation
    return fj.FuzzySystem(tuple(inputs), (output,), tuple(rules), kind=kind, **options)


def measure(system, batch=10_000, repeats=3):
    params = system.init_params(jnp.float32)
    x = jnp.asarray(
        np.random.default_rng(1).uniform(0, 1, (batch, len(system.inputs))),
        jnp.float32,
    )
    start = time.perf_counter()
    fj.evaluate(system, params, x).block_until_ready()
    compile_s = time.perf_counter() - start
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        fj.evaluate(system, params, x).block_until_ready()
        best = min(best, time.perf_counter() - start)
    return {"compile_s": compile_s, "per_s": batch / best}


KINDS = (("sugeno", None), ("mamdani", "max"), ("mamdani", "sum"))
# (Mamdani min implication with sum aggregation was written out rule by rule on the
# grid, and 2,401 rules did not finish compiling in 8 minutes under load; it is now
# binned per consequent set, fuzzyjax.aggregation.)
QUICK_KINDS = KINDS[:2]


def bench(sizes=SIZES, batch=10_000, kinds=KINDS) -> list[dict]:
    results = []
    for n_inputs, n_terms, n_rules in sizes:
        for kind, aggregation in kinds:
            system = random_system(
                n_inputs, n_terms, n_rules, kind, aggregation or "max"
            )
            r = {"inputs": n_inputs, "rules": n_rules, "kind": kind}
            if aggregation:
                r["aggregation"] = aggregation
            r.update(measure(system, batch))
            print(
                f"{n_rules:6d} rules, {n_inputs:2d} inputs, {kind:7s} "
                f"{aggregation or '':3s}: compile {r['compile_s']:.1f} s, "
                f"{r['per_s']:.3g} inputs/s",
                flush=True,
            )
            results.append(r)
            jax.clear_caches()
    return results


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2,401 rules only")
    args = parser.parse_args()
    if args.quick:
        bench(QUICK_SIZES, kinds=QUICK_KINDS)
    else:
        bench()
