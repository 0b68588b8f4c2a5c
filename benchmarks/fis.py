"""Evaluations per second of the paper's controller: fuzzyjax against the others.

fuzzyjax (float32, 201-point sampled centroid) on batches of 10^3 to 10^6 inputs,
compile time reported apart, by the path ``fj.evaluate`` takes (the closed form, for
this controller) and by the grid pass beside it, with their largest difference; in
the same run a straightforward JAX implementation
(``jax.vmap`` of the textbook formula: every rule's clipped set on the grid, max,
centroid) and scikit-fuzzy, simpful and pyfuzzylite on a batch they can finish. Prints
the ratios and writes everything as JSON. Also the controller exported as C
(``benchmarks/c_export.py``: evaluations/s on one core, code and data bytes), the
loading time of large .fis files
(``benchmarks/loading.py``: 40,000 membership functions, 10,000 inputs), and with
``--large`` the compile time and inputs/s of large rule bases
(``benchmarks/large.py``: random systems of 20 inputs and 10^3 / 10^4 rules, and
complete rule bases of 2,401 and 10^4 rules, each formulation named).

    python benchmarks/fis.py [--quick] [--large] [--out benchmarks/fis.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

import c_export  # noqa: E402
import large as large_systems  # noqa: E402
import loading  # noqa: E402
import peers  # noqa: E402
from timing import best_of  # noqa: E402

import fuzzyjax as fj  # noqa: E402
from fuzzyjax import closed_form, inference  # noqa: E402


def path(system) -> str:
    """Which path ``fj.evaluate`` takes for each output of ``system``."""
    closed = f"closed form from {inference.CLOSED_FORM_ROWS} rows"
    return ", ".join(
        f"{v.name}: {closed if closed_form.reach(system, o) else 'grid'}"
        for o, v in enumerate(system.outputs)
    )


@jax.jit
def grid_pass(system, params, x):
    """``fj.evaluate`` with every output on the sampled grid (the reference path)."""
    rows = x.reshape(-1, x.shape[-1])
    fn = lambda r: inference._evaluate_rows(system, params, r, closed=False)  # noqa: E731
    return inference._chunked(fn, rows).reshape(*x.shape[:-1], len(system.outputs))


def inputs(n, seed=0, dtype=np.float32):
    rng = np.random.default_rng(seed)
    return rng.uniform([0.0, -180.0], [100.0, 180.0], (n, 2)).astype(dtype)


def textbook(system, params):
    """vmap of the textbook Mamdani formula, rule by rule on the grid (no shortcut)."""
    tables = system.tables
    grids = [jnp.linspace(*v.universe, system.resolution) for v in system.outputs]

    def degree(var, block, term, x):
        t = var.terms[term]
        return fj.membership.membership(t.shape, x, block[var.name][t.name])

    def one(x):
        strengths = []
        for r in range(system.n_rules):
            d = [
                degree(v, params.inputs, int(tables.antecedent[r, i]), x[i])
                for i, v in enumerate(system.inputs)
            ]
            strengths.append(jnp.minimum(*d))
        ys = []
        for o, var in enumerate(system.outputs):
            z = grids[o]
            sets = jnp.stack(
                [
                    jnp.minimum(
                        strengths[r],
                        degree(var, params.outputs, int(tables.consequent[r, o]), z),
                    )
                    for r in range(system.n_rules)
                ]
            )
            agg = sets.max(0)
            ys.append(jnp.sum(agg * z) / jnp.maximum(jnp.sum(agg), 1e-12))
        return jnp.stack(ys)

    return jax.jit(jax.vmap(one))


def bench_fuzzyjax(system, params, batches, repeats):
    rows = []
    spans = np.array([v.universe[1] - v.universe[0] for v in system.outputs])
    for n in batches:
        x = jnp.asarray(inputs(n))
        row = {"batch": n}
        for label, fn in (("evaluate", fj.evaluate), ("grid", grid_pass)):
            start = time.perf_counter()
            compiled = jax.jit(fn).lower(system, params, x).compile()
            compile_s = time.perf_counter() - start
            y = jax.block_until_ready(compiled(system, params, x))
            seconds = best_of(lambda c=compiled, x=x: c(system, params, x), repeats)
            row[label] = {
                "compile_s": compile_s,
                "run_s": seconds,
                "per_s": n / seconds,
            }
            row[f"{label}_y"] = np.asarray(y)
        error = np.abs(row.pop("evaluate_y") - row.pop("grid_y")).max(0) / spans
        row.update(
            per_s=row["evaluate"]["per_s"],
            compile_s=row["evaluate"]["compile_s"],
            speedup_vs_grid=row["evaluate"]["per_s"] / row["grid"]["per_s"],
            max_difference_of_range=error.tolist(),
        )
        rows.append(row)
        print(
            f"fuzzyjax  batch {n:>9,}: {row['per_s']:12.4g} eval/s "
            f"(compile {row['compile_s']:.2f} s); grid pass "
            f"{row['grid']['per_s']:10.4g} eval/s: {row['speedup_vs_grid']:.1f} x; "
            f"max difference {error.max():.2g} of range"
        )
    return rows


def bench_textbook(system, params, n, repeats):
    f = textbook(system, params)
    x = jnp.asarray(inputs(n))
    start = time.perf_counter()
    jax.block_until_ready(f(x))
    compile_s = time.perf_counter() - start
    seconds = best_of(lambda: f(x), repeats)
    print(f"textbook JAX vmap, batch {n:,}: {n / seconds:.4g} eval/s")
    return {"batch": n, "compile_s": compile_s, "run_s": seconds, "per_s": n / seconds}


def bench_peer(name, build, evaluate, n, reference):
    engine = build()
    x = inputs(n, seed=1, dtype=np.float64)
    start = time.perf_counter()
    y = evaluate(engine, x)
    seconds = time.perf_counter() - start
    difference = np.abs(y - reference(x))
    print(
        f"{name:12s} {n:>6} inputs: {n / seconds:10.4g} eval/s, "
        f"max |difference| to fuzzyjax V {difference[:, 0].max():.3g}, "
        f"omega {difference[:, 1].max():.3g}"
    )
    return {
        "inputs": n,
        "run_s": seconds,
        "per_s": n / seconds,
        "max_abs_difference": difference.max(axis=0).tolist(),
    }


def bench_exported_c(system, params, n, repeats):
    """The controller exported as C (``benchmarks/c_export.py``: one core, -O2, one
    call per input) and the object file's code and data bytes; None without gcc."""
    compiler = os.environ.get("CC", "gcc")
    if shutil.which(compiler) is None:
        print(f"exported C: no {compiler} on this machine")
        return None
    with tempfile.TemporaryDirectory() as folder:
        rate, code, data = c_export.measure_c(
            system, params, c_export.inputs(n), repeats, Path(folder), compiler
        )
    print(
        f"exported C ({compiler} -O2, one core, one call per input): {rate:.3g} "
        f"eval/s; object file {code} bytes of code, {data} bytes of data"
    )
    return {"per_s": rate, "code_bytes": code, "data_bytes": data, "compiler": compiler}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--quick", action="store_true", help="small batches, few repeats"
    )
    parser.add_argument("--out", default=str(Path(__file__).with_name("fis.json")))
    parser.add_argument("--peer-inputs", type=int, default=None)
    parser.add_argument(
        "--large",
        action="store_true",
        help="also large rule bases (benchmarks/large.py): compile time and inputs/s",
    )
    args = parser.parse_args(argv)
    batches = [10**3, 10**4, 10**5] if args.quick else [10**3, 10**4, 10**5, 10**6]
    repeats = 3 if args.quick else 5
    peer_n = args.peer_inputs or (20 if args.quick else 200)

    system, params = fj.presets.paper_controller(dtype=jnp.float32)
    print(
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"jax {jax.__version__} on {jax.devices()[0].platform}, "
        f"load average {os.getloadavg()[0]:.1f}"
    )
    print(f"paper controller: {path(system)}")
    ours = bench_fuzzyjax(system, params, batches, repeats)
    naive = bench_textbook(system, params, 10**5 if not args.quick else 10**4, repeats)

    with jax.enable_x64(True):
        system64, params64 = fj.presets.paper_controller(dtype=jnp.float64)

        def reference(x):
            return np.asarray(fj.evaluate(system64, params64, jnp.asarray(x)))

        others = {
            "scikit-fuzzy": bench_peer(
                "scikit-fuzzy",
                peers.skfuzzy_controller,
                peers.skfuzzy_evaluate,
                peer_n,
                reference,
            ),
            "simpful": bench_peer(
                "simpful",
                peers.simpful_controller,
                peers.simpful_evaluate,
                peer_n,
                reference,
            ),
        }
        # fuzzyjax's .fll export widens the range by half a cell, so that
        # fuzzylite's midpoint rule samples the same 201 points.
        others["pyfuzzylite"] = bench_peer(
            "pyfuzzylite",
            lambda: peers.fuzzylite_engine(system64, params64),
            peers.fuzzylite_evaluate,
            peer_n,
            reference,
        )

    exported = bench_exported_c(system, params, 10**4 if args.quick else 10**5, repeats)
    large = [r for r in ours if r["batch"] >= 10**4]
    worst = min(r["per_s"] for r in large)
    ratios = {
        "worst_batch_ge_1e4_vs_textbook_jax": worst / naive["per_s"],
        **{f"worst_batch_ge_1e4_vs_{k}": worst / v["per_s"] for k, v in others.items()},
    }
    print(f"\nfuzzyjax, slowest batch >= 10^4: {worst:.4g} eval/s")
    for name, ratio in ratios.items():
        print(f"  {ratio:12,.1f} x  {name.replace('worst_batch_ge_1e4_vs_', '')}")
    result = {
        "machine": {
            "processor": platform.processor() or platform.machine(),
            "cores": os.cpu_count(),
            "jax": jax.__version__,
            "device": str(jax.devices()[0]),
            "load_average": os.getloadavg(),
        },
        "path": path(system),
        "fuzzyjax": ours,
        "textbook_jax": naive,
        "exported_c": exported,
        "peers": others,
        "ratios": ratios,
        "loading": loading.bench(*((4000, 1000) if args.quick else (40_000, 10_000))),
    }
    if args.large:
        sizes = large_systems.COMPLETE_SIZES[: 1 if args.quick else None]
        kinds = large_systems.COMPLETE_KINDS[: 2 if args.quick else None]
        result["large_rule_bases"] = large_systems.bench_complete(sizes, kinds)
        print("\nlarge rule bases, 20 inputs, float32:")
        result["large"] = large_systems.bench(repeats=2 if args.quick else 3)
    Path(args.out).write_text(json.dumps(result, indent=2))
    print(f"written {args.out}")
    return result


if __name__ == "__main__":
    main()
