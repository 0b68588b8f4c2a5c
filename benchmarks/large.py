"""Large rule bases (part of ``benchmarks/fis.py --large``): compile time and
inputs/s of ``fj.evaluate`` (float32) against the goal: any system of up to 10^4 rules
and 20 inputs compiles in <= 10 s and evaluates >= 10^5 inputs/s on 2 cores.

Random systems (``bench``): 20 inputs of 5 to 7 terms (triangles, trapezoids and
gaussians); each rule ANDs the terms of a random subset of 2 to 6 inputs; one output
of 7 terms. Mamdani with min / max, min / sum, product / sum and min / probor
(implication / aggregation), Sugeno with constant and linear consequents (min AND),
Sugeno linear and Mamdani product / sum with product AND (log-space firing); batches
of 10^3 and 10^4 rows. Prints and returns which formulation each system took.

Complete rule bases (``bench_complete``, with ``--complete``): strong triangular
partitions, every rule testing every input (2,401 rules of 4 inputs of 7 terms,
10^4 rules of 20 inputs of 5 terms), Sugeno, Mamdani min / max and min / sum;
batches of 10^4 rows.

With ``--floor``, the kernels any formulation needs (``bench_floor``).

    python benchmarks/large.py [--rules 1000 10000] [--batches 1000 10000]
        [--cases 'sugeno linear' ...] [--complete] [--floor]
"""

from __future__ import annotations

import argparse
import time

import jax
import jax.numpy as jnp
import numpy as np
from timing import best_of

import fuzzyjax as fj
from fuzzyjax import aggregation, firing, gathered, log_firing, tabulated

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
    "sugeno product AND": (
        "sugeno",
        "linear",
        dict(defuzzifier="weighted_average", and_method="product"),
    ),
    "mamdani product AND, product/sum": (
        "mamdani",
        "constant",
        dict(and_method="product", implication="product", aggregation="sum"),
    ),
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
        if system.n_rules >= gathered.LARGE:
            fire += " by rows"
    elif system.n_rules >= gathered.LARGE:
        fire = "gathered firing"
    else:
        fire = "unrolled firing"
    if system.kind == "sugeno":
        return f"{fire}, weighted average"
    if tabulated.applies(system, 0):
        agg = "tabulated set sums per degree column"
    elif firing.preaggregates(system):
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


# (inputs, terms per input, rules) of the complete rule bases
COMPLETE_SIZES = ((4, 7, 2401), (20, 5, 10_000))
COMPLETE_KINDS = (("sugeno", None), ("mamdani", "max"), ("mamdani", "sum"))


def complete_system(n_inputs, n_terms, n_rules, kind, aggregation="max", seed=0):
    """Inputs with strong triangular partitions, one output of 7 terms, ``n_rules``
    distinct random rules, each testing every input."""
    rng = np.random.default_rng(seed)
    names = [f"t{k}" for k in range(n_terms)]
    peaks = list(np.linspace(0.0, 1.0, n_terms))
    inputs = [
        fj.strong_partition(f"x{i}", (0.0, 1.0), names, peaks) for i in range(n_inputs)
    ]
    if kind == "sugeno":
        terms = tuple(fj.Term(f"c{k}", "constant", (k / 6.0,)) for k in range(7))
    else:
        sets = [f"c{k}" for k in range(7)]
        terms = fj.strong_partition("y", (0.0, 1.0), sets, list(np.linspace(0, 1, 7)))
        terms = terms.terms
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
    output = fj.Variable("y", (0.0, 1.0), terms)
    return fj.FuzzySystem(tuple(inputs), (output,), tuple(rules), kind=kind, **options)


def bench_complete(
    sizes=COMPLETE_SIZES, kinds=COMPLETE_KINDS, batch=10_000, repeats=3
) -> list:
    """One row per (size, kind): compile seconds, inputs/s."""
    rows = []
    for n_inputs, n_terms, n_rules in sizes:
        for kind, aggregate in kinds:
            system = complete_system(n_inputs, n_terms, n_rules, kind, aggregate)
            params = system.init_params(jnp.float32)
            x = np.random.default_rng(1).uniform(0, 1, (batch, n_inputs))
            x = jnp.asarray(x, jnp.float32)
            start = time.perf_counter()
            compiled = jax.jit(fj.evaluate).lower(system, params, x).compile()
            compile_s = time.perf_counter() - start
            seconds = best_of(
                lambda c=compiled, s=system, p=params, x=x: c(s, p, x), repeats
            )
            row = {"inputs": n_inputs, "rules": n_rules, "kind": kind, "batch": batch}
            if aggregate:
                row["aggregation"] = aggregate
            row.update(
                compile_s=compile_s,
                per_s=batch / seconds,
                formulation=formulation(system),
            )
            rows.append(row)
            print(
                f"complete {n_rules:6,} rules, {n_inputs:2d} inputs, {kind:7s} "
                f"{aggregate or '':3s}: {row['per_s']:10.4g} inputs/s, compile "
                f"{compile_s:.1f} s; {row['formulation']}",
                flush=True,
            )
    return rows


def bench_floor(n_rules=10**4, clauses=4, batch=8192, grid=201, repeats=3) -> dict:
    """The kernels any formulation needs, written as tightly as we can: per rule and
    row, ``clauses`` gathers of degrees and a min over them, then a max per
    consequent set (7 sets; JAX: batch-innermost blocks of 128 rows with the max fused
    into the gather, as ``fuzzyjax.gathered``; numpy: the same in blocks); and for
    min implication with another aggregation than max, the per-rule binary search of
    each activation among a set's ``grid`` sorted samples (JAX and numpy). In
    inputs (rows) per second, each kernel alone."""
    rng = np.random.default_rng(0)
    n_columns = 130
    degrees = rng.uniform(0, 1, (n_columns, batch)).astype(np.float32)
    columns = rng.integers(0, n_columns, (n_rules, clauses)).astype(np.int32)
    segment = np.sort(rng.integers(0, 7, n_rules)).astype(np.int32)
    rows = 128

    @jax.jit
    def fire(d):
        def block(v):
            s = jnp.take(v, columns[:, 0], axis=0)
            for c in range(1, clauses):
                s = jnp.minimum(s, jnp.take(v, columns[:, c], axis=0))
            return jax.ops.segment_max(s, segment, 7, indices_are_sorted=True)

        blocks = d.reshape(n_columns, batch // rows, rows).transpose(1, 0, 2)
        return jax.lax.map(block, blocks)

    def fire_numpy(d):
        starts = np.searchsorted(segment, np.arange(7))
        for b in range(0, batch, rows):
            v = d[:, b : b + rows]
            s = v[columns[:, 0]]
            for c in range(1, clauses):
                np.minimum(s, v[columns[:, c]], out=s)
            np.maximum.reduceat(s, starts, axis=0)

    d = jnp.asarray(degrees)
    result = {"rules": n_rules, "clauses": clauses, "grid": grid}
    result["fire_jax_per_s"] = batch / best_of(lambda: fire(d), repeats)
    result["fire_numpy_per_s"] = batch / best_of(lambda: fire_numpy(degrees), repeats)
    n = batch // 8  # the search: 10^4 activations a row
    a = np.where(rng.random((n, n_rules)) < 0.12, rng.random((n, n_rules)), 0.0)
    a = a.astype(np.float32)
    v = np.sort(rng.uniform(0, 1, grid)).astype(np.float32)
    search = jax.jit(
        lambda a, v: jnp.searchsorted(v, a, side="right", method="scan_unrolled")
    )
    aj, vj = jnp.asarray(a), jnp.asarray(v)
    result["search_jax_per_s"] = n / best_of(lambda: search(aj, vj), repeats)
    result["search_numpy_per_s"] = n / best_of(
        lambda: np.searchsorted(v, a, side="right"), repeats
    )
    # the alpha-cut form: per rule and row, the two ends of the grid interval where
    # its set is >= its activation from closed forms (a triangle's), and four
    # scatter-adds (weight and count at both ends) into difference arrays
    lo, hi = rng.uniform(0, 100, 7), rng.uniform(10, 40, 7)
    of_set = jnp.asarray(segment)

    @jax.jit
    def cut(a):
        def block(a):
            left = jnp.ceil(lo[segment] + hi[segment] * a)
            right = jnp.floor(lo[segment] + 2 * hi[segment] * (1 - a / 2)) + 1
            base = (grid + 2) * of_set + (7 * (grid + 2)) * jnp.arange(rows)[:, None]
            ends = [
                jnp.clip(e, 0, grid).astype(jnp.int32) + base for e in (left, right)
            ]
            v = jnp.stack([a, jnp.ones_like(a)], -1).reshape(-1, 2)
            entries = jax.ops.segment_sum(
                jnp.concatenate([v, -v]),
                jnp.concatenate([e.ravel() for e in ends]),
                rows * 7 * (grid + 2),
            )
            return jnp.cumsum(entries.reshape(rows, 7, grid + 2, 2), 2)[:, :, :grid]

        return jax.lax.map(block, a.reshape(-1, rows, a.shape[1]))

    result["cut_jax_per_s"] = n / best_of(lambda: cut(aj), repeats)
    print(
        f"floor, {n_rules:,} rules of {clauses} clauses, inputs/s: gathers + min + "
        f"max per set {result['fire_jax_per_s']:.3g} (JAX), "
        f"{result['fire_numpy_per_s']:.3g} (numpy); binary search among {grid} "
        f"samples {result['search_jax_per_s']:.3g} (JAX), "
        f"{result['search_numpy_per_s']:.3g} (numpy); alpha-cut ends into difference "
        f"arrays {result['cut_jax_per_s']:.3g} (JAX)",
        flush=True,
    )
    return result


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rules", type=int, nargs="+", default=[10**3, 10**4])
    parser.add_argument("--batches", type=int, nargs="+", default=[10**3, 10**4])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cases", nargs="+", default=list(CASES), choices=CASES)
    parser.add_argument(
        "--complete", action="store_true", help="also the complete rule bases"
    )
    parser.add_argument(
        "--floor", action="store_true", help="also the kernels' floor (bench_floor)"
    )
    args = parser.parse_args(argv)
    rows = bench(tuple(args.rules), tuple(args.batches), args.repeats, args.cases)
    if args.complete:
        rows += bench_complete(repeats=args.repeats)
    if args.floor:
        rows.append(bench_floor(repeats=args.repeats))
    return rows


if __name__ == "__main__":
    main()
