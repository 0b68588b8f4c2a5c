"""The paper's controller exported as C: evaluations per second and flash size.

In one run: the exported C (``float``, ``-O2``, one core, one call per input) on
10^5 inputs, and fuzzyjax (float32, jitted, steady state, compile time apart) on
batches of 1 and 10^5; then the code and data size in bytes of the object file
(``size``), what a microcontroller's flash must hold. Writes JSON.

    python benchmarks/c_export.py [--quick] [--out benchmarks/c_export.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import jax
import numpy as np
from timing import best_of

import fuzzyjax as fj

BENCH = r"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "paper_flc.h"

/* bench N REPEATS < inputs: evaluations per second of the best repeat */
int main(int argc, char **argv)
{
    const int n = atoi(argv[1]), repeats = atoi(argv[2]);
    float *in = (float *)malloc(sizeof(float) * 2 * (size_t)n), out[2];
    double best = 1e30, sink = 0.0;
    int r, i;
    if (fread(in, sizeof(float), 2 * (size_t)n, stdin) != 2 * (size_t)n) {
        return 1;
    }
    for (r = 0; r < repeats; ++r) {
        struct timespec a, b;
        double seconds;
        clock_gettime(CLOCK_MONOTONIC, &a);
        for (i = 0; i < n; ++i) {
            paper_flc_evaluate(in + 2 * i, out);
            sink += out[0] + out[1];
        }
        clock_gettime(CLOCK_MONOTONIC, &b);
        seconds = (double)(b.tv_sec - a.tv_sec)
            + 1e-9 * (double)(b.tv_nsec - a.tv_nsec);
        best = seconds < best ? seconds : best;
    }
    printf("%.6g %.17g\n", n / best, sink);
    free(in);
    return 0;
}
"""


def inputs(n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform([0.0, -180.0], [100.0, 180.0], (n, 2)).astype(np.float32)


def measure_c(system, params, x, repeats, folder: Path, compiler: str):
    fj.io.save_c(system, params, folder, name="paper_flc")
    (folder / "bench.c").write_text(BENCH)
    flags = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic"]
    obj = folder / "paper_flc.o"
    subprocess.run(
        [compiler, *flags, "-c", str(folder / "paper_flc.c"), "-o", str(obj)],
        check=True,
    )
    binary = folder / "bench"
    subprocess.run(
        [
            compiler,
            "-std=gnu99",
            "-O2",
            "-I",
            str(folder),
            str(folder / "bench.c"),
            str(obj),
            "-o",
            str(binary),
            "-lm",
        ],
        check=True,
    )
    # taskset: one core, where available
    pin = ["taskset", "-c", "0"] if shutil.which("taskset") else []
    done = subprocess.run(
        [*pin, str(binary), str(len(x)), str(repeats)],
        input=x.tobytes(),
        capture_output=True,
        check=True,
    )
    rate = float(done.stdout.split()[0])
    size = subprocess.run(["size", "-A", str(obj)], capture_output=True, text=True)
    sections = {}
    for line in size.stdout.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            sections[parts[0]] = int(parts[1])
    code = sum(v for k, v in sections.items() if k.startswith(".text"))
    data = sum(
        v for k, v in sections.items() if k.startswith((".rodata", ".data", ".bss"))
    )
    return rate, code, data


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="10^4 inputs, 3 repeats")
    parser.add_argument("--out", type=Path, default=Path("benchmarks/c_export.json"))
    parser.add_argument("--cc", default=os.environ.get("CC", "gcc"))
    args = parser.parse_args()
    n, repeats = (10_000, 3) if args.quick else (100_000, 7)
    system, params = fj.presets.paper_controller()
    x = inputs(n)
    with tempfile.TemporaryDirectory() as tmp:
        rate_c, code, data = measure_c(system, params, x, repeats, Path(tmp), args.cc)
    results = {"machine": platform.processor() or platform.machine(), "inputs": n}
    results["c"] = {"evaluations_per_s": rate_c, "code_bytes": code, "data_bytes": data}
    for batch in (1, n):
        xb = jax.numpy.asarray(x[:batch])
        start = time.perf_counter()
        jax.block_until_ready(fj.evaluate(system, params, xb))
        compile_s = time.perf_counter() - start
        run_s = best_of(lambda xb=xb: fj.evaluate(system, params, xb), repeats)
        results[f"fuzzyjax_batch_{batch}"] = {
            "evaluations_per_s": batch / run_s,
            "compile_s": compile_s,
        }
    for key, value in results.items():
        print(f"{key}: {value}")
    args.out.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
