"""Large rule bases (part of ``benchmarks/fis.py --large``): compile time and
inputs/s of random systems of 20 inputs and 10^3 or 10^4 rules.

Each input has 5 to 7 terms (triangles, trapezoids and gaussians); each rule ANDs the
terms of a random subset of 2 to 6 inputs; one output of 7 terms. Mamdani with min /
max, min / sum, product / sum and min / probor (implication / aggregation), Sugeno with
constant and linear consequents; float32, batches of 10^3 and 10^4 rows. Prints and
returns which formulation each system took.

    python benchmarks/large.py [--rules 1000 10000] [--batches 1000 10000]
        [--cases 'sugeno linear' ...]
"""

from __future__ import annotations

import argparse
import time

import jax
import jax.numpy as jnp
import numpy as np
from timing import best_of

import fuzzyjax as fj
from fuzzyjax import aggregation, firing, gathered, log_firing

N_INPUTS = 20
CASES = {
    "mamdani min/max": ("mamdani", "constant", dict()),
    "mamdani min/sum": ("mamdani", "constant", dict(aggregation="sum")),
    "mamdani product/sum": (
        "mamdani",
        "constant",
        dict(implication="product", aggregation="sum"),
    ),
    "mamdani min/probor": ("mamdani", "constant", dict(aggregation="probor")),
    "sugeno constant": ("sugeno", "constant", dict(defuzzifier="weighted_average")),
    "sugeno linear": ("sugeno", "linear", dict(defuzzifier="weighted_average")),
}


def _term(rng, name, k, n):
    """Term ``k`` of ``n`` on [0, 1]: a triangle, trapezoid or gaussian near k/(n-1)."""
    c, w = k / (n - 1), 1.0 / (n - 1)
    shape = ("triangle", "trapezoid", "gaussian")[rng.integers(3)]
    if shape == "triangle":
        p = (c - w, c, c + w)
    elif shape == "trapezoid":
        p = (c - w, c - w / 4, c + w / 4, c + w)
    else:
        p = (c, w / 2)
    return fj.Term(name, shape, p)


def random_system(n_rules, kind, consequent, seed=0, **operators):
    """A random system of ``N_INPUTS`` inputs and ``n_rules`` rules (see above)."""
    rng = np.random.default_rng(seed)
    inputs = []
    for i in range(N_INPUTS):
        n = int(rng.integers(5, 8))
        terms = tuple(_term(rng, f"t{k}", k, n) for k in range(n))
        inputs.append(fj.Variable(f"x{i}", (0.0, 1.0), terms))
    if kind == "sugeno" and consequent == "linear":
        out_terms = tuple(
            fj.Term(f"c{j}", "linear", tuple(rng.normal(0, 0.1, N_INPUTS + 1)))
            for j in range(7)
        )
    elif kind == "sugeno":
        out_terms = tuple(fj.Term(f"c{j}", "constant", (j / 6,)) for j in range(7))
    else:
        out_terms = tuple(_term(rng, f"c{j}", j, 7) for j in range(7))
    rules = []
    for _ in range(n_rules):
        used = rng.choice(N_INPUTS, int(rng.integers(2, 7)), replace=False)
        clauses = tuple(
            (f"x{i}", f"t{rng.integers(len(inputs[i].terms))}", False)
            for i in sorted(used)
        )
        rules.append(fj.Rule(clauses, (("y", f"c{rng.integers(7)}"),)))
    output = fj.Variable("y", (0.0, 1.0), out_terms)
    return fj.FuzzySystem(
        tuple(inputs), (output,), tuple(rules), kind=kind, **operators
    )


def formulation(system) -> str:
    """Which formulation ``fj.evaluate`` takes for the firing and the output set."""
    if log_firing.applies(system):
        fire = "log-space gathered firing"
    elif system.n_rules >= gathered.LARGE:
        fire = "gathered firing"
    else:
        fire = "unrolled firing"
    if system.kind == "sugeno":
        return f"{fire}, weighted average"
    if firing.preaggregates(system):
        agg = "pre-aggregated per consequent set"
    elif aggregation.covers(system):
        agg = "binned activations per consequent set"
    else:
        agg = "rule by rule on the grid"
    return f"{fire}, {agg}"


def bench(
    rule_counts=(10**3, 10**4), batches=(10**3, 10**4), repeats=3, cases=tuple(CASES)
) -> list:
    """One row per (case, rule count, batch): compile seconds, inputs/s."""
    rows = []
    for name in cases:
        kind, consequent, operators = CASES[name]
        for n_rules in rule_counts:
            start = time.perf_counter()
            system = random_system(n_rules, kind, consequent, **operators)
            params = system.init_params()
            build_s = time.perf_counter() - start
            how = formulation(system)
            for n in batches:
                x = jnp.asarray(
                    np.random.default_rng(1).uniform(0, 1, (n, N_INPUTS)), jnp.float32
                )
                start = time.perf_counter()
                compiled = jax.jit(fj.evaluate).lower(system, params, x).compile()
                compile_s = time.perf_counter() - start
                y = np.asarray(compiled(system, params, x))
                seconds = best_of(
                    lambda c=compiled, s=system, p=params, x=x: c(s, p, x), repeats
                )
                row = {
                    "case": name,
                    "rules": n_rules,
                    "inputs": N_INPUTS,
                    "batch": n,
                    "formulation": how,
                    "build_s": build_s,
                    "compile_s": compile_s,
                    "run_s": seconds,
                    "per_s": n / seconds,
                    "finite": bool(np.isfinite(y).all()),
                }
                rows.append(row)
                print(
                    f"{name:20s} {n_rules:>6,} rules, batch {n:>6,}: "
                    f"{row['per_s']:10.4g} inputs/s, compile {compile_s:6.2f} s "
                    f"(build {build_s:.2f} s); {how}"
                )
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rules", type=int, nargs="+", default=[10**3, 10**4])
    parser.add_argument("--batches", type=int, nargs="+", default=[10**3, 10**4])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cases", nargs="+", default=list(CASES), choices=CASES)
    args = parser.parse_args(argv)
    return bench(tuple(args.rules), tuple(args.batches), args.repeats, args.cases)


if __name__ == "__main__":
    main()
