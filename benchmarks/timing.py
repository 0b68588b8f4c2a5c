"""The timing the benchmarks share."""

from __future__ import annotations

import time

import jax


def best_of(fn, repeats):
    """The shortest wall time of ``repeats`` calls of ``fn`` (each result waited
    for), in seconds."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        jax.block_until_ready(fn())
        times.append(time.perf_counter() - start)
    return min(times)
