"""The experiment phase of ``make reproduce`` alone: ``tuning.paper.experiment.run_all``
on every controller of the reproduction (the tuned rows take the published peaks,
the tuned type-2 row a footprint of 0.2; no GA row), wall and CPU time per
controller group, compile included.

    python benchmarks/experiment.py            # 256 noise seeds, as make reproduce
    python benchmarks/experiment.py --seeds 16
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import jax  # noqa: E402
import numpy as np  # noqa: E402

import dynamics as dyn  # noqa: E402
import fuzzyjax as fj  # noqa: E402
from tuning.paper import experiment as ex  # noqa: E402


def cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=256, help="noise Monte Carlo")
    args = parser.parse_args(argv)
    published = [float(v) for v in fj.presets.PUBLISHED_VECTOR]
    records = {
        "tuning": {"vector": published},
        "tuning_robust": {"vector": published, "config": {"noise_seeds": 4}},
        "tuning_type2": {"vector": published + [20.0]},
    }
    rows, *_ = ex.entries(records)
    paths = dyn.paths.stack(dyn.paths.paper_paths())
    marks = []

    def progress(items):
        for controller, members in items:
            marks.append((time.perf_counter(), cpu_seconds(), members))
            yield controller, members
        marks.append((time.perf_counter(), cpu_seconds(), None))

    start = time.perf_counter()
    results = ex.run_all(rows, paths, jax.random.key(0), args.seeds, progress=progress)
    total = time.perf_counter() - start
    for (t0, c0, members), (t1, c1, _) in zip(marks, marks[1:], strict=False):
        keys = " + ".join(m.key for m in members)
        print(f"{keys}: wall {t1 - t0:.1f} s, CPU {c1 - c0:.1f} s")
    print(f"run_all: wall {total:.1f} s ({args.seeds} noise seeds)")
    for key in ("type2_flc", "type2_tuned"):
        rms = np.asarray(results[key].metrics.rms)
        print(f"{key}: RMS e_xy without noise {np.array2string(rms, precision=5)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
