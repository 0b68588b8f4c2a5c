"""``python -m tuning.reproduce``: the paper's Tables IV-VI and figures, ours beside
the paper's (Section 4).

1. Tuning with the tuning script's code and the paper's configuration (50 particles,
   100 iterations, four 30 s paths, refinement, the GA), or parameters the user names
   with ``--tuned best.json``; and two runs beyond the paper (``RUNS``): the FLC
   tuned on the robust cost (4 noise seeds inside the cost) and the interval type-2
   FLC with its footprint tuned beside its peaks (not with ``--tuned``).
2. Every controller (MNS, CLIK, Jacobian transpose, Kanayama, the FLC with default,
   published and tuned parameters, the GA-reduced FLC, the robustly tuned FLC, a
   fuzzy sliding-mode controller, an interval type-2 FLC with the published peaks
   and one tuned) on the four paths in one vmapped call each, without noise, and a
   Monte Carlo over ``--seeds`` noise keys with noise, again one call each.
3. ``OUT/tables.md`` (Tables IV, V, VI and the e_d unit table, the paper's numbers
   beside ours, a paragraph each), ``results.json``, CSVs, and the figures.

``--quick`` shrinks tuning and the Monte Carlo (for tests: under a minute).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from ..options import (
    SEED,
    Parser,
    folder,
    guarded,
    integer,
    prepare_folder,
)

QUICK_TUNING = dict(
    particles=16, iterations=4, chunk=2, refine_steps=3, ga_population=6,
    ga_generations=2, eval_noise_seeds=2, duration=6.0,
)  # fmt: skip
# The runs of the reproduction: the paper's (the FLC's peaks, then the GA), and two
# beyond it: the FLC tuned on the robust cost (4 noise seeds inside the cost) and
# the interval type-2 FLC with its footprint tuned beside its peaks.
RUNS = {
    "tuning": dict(ga=True),
    "tuning_robust": dict(noise_seeds=4),
    "tuning_type2": dict(controller="fuzzy_type2"),
}


MAX_SEEDS = 4096  # the Monte Carlo is one vmapped call per controller


def build_parser():
    p = Parser(
        prog="python -m tuning.reproduce",
        description="Reproduce the paper's Tables IV-VI and figures, ours beside "
        "the paper's numbers.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("--out", type=folder, default="results", help="output folder")
    p.add_argument(
        "--tuned",
        default=None,
        help="a best.json written by python -m tuning, instead of tuning here",
    )
    p.add_argument(
        "--seeds",
        type=integer(1, MAX_SEEDS),
        default=256,
        help="noise Monte Carlo seeds",
    )
    p.add_argument("--seed", type=SEED, default=0, help="random seed")
    p.add_argument("--quick", action="store_true", help="a small run (for tests)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    return p


def parse(argv=None) -> argparse.Namespace:
    """Parse and check ``argv`` before any work: the output folder is created and
    tried, and ``--tuned`` is read and checked (``tuned_record``).

    Raises:
        SystemExit: (status 2, one line on stderr) for a malformed option.
        UsageError: for a ``--tuned`` file that is not a valid best.json.
    """
    args = build_parser().parse_args(argv)
    if args.tuned is not None:
        from .record import tuned_record

        args.record = tuned_record(args.tuned)
    prepare_folder(args.out)
    return args


def tune(args, out: Path) -> dict:
    """The tuning runs of ``RUNS`` into ``out/<name>``, each ``tuning.tune`` on
    the paper's space and cost (``tuning.paper.run.execute``); returns ``{name:
    best.json}`` (with ``--tuned``, that file alone as the paper's run)."""
    if args.tuned is not None:
        return {"tuning": args.record}
    from . import command
    from .run import execute

    records = {}
    for name, options in RUNS.items():
        settings = command.settings(
            **options,
            **(QUICK_TUNING if args.quick else {}),
            seed=args.seed,
            out=str(out / name),
            no_progress=args.no_progress,
        )
        records[name] = execute(settings)
    return records


def _progress(items, desc, disable):
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        return items
    return tqdm(items, desc=desc, disable=disable, leave=False)


def run(argv=None) -> dict:
    """Parse ``argv``, run the reproduction, write every output; returns results."""
    args = parse(argv)
    out = Path(args.out)
    seeds = min(args.seeds, 8) if args.quick else args.seeds
    timings = {}

    start = time.perf_counter()
    records = tune(args, out)
    record = records["tuning"]
    timings["tuning"] = time.perf_counter() - start

    import jax

    import dynamics as dyn
    import fuzzyjax as fj

    from .. import rulebase
    from . import experiment as ex
    from . import figures, tables

    rows, system, fuzzy_params = ex.entries(records)
    labels = {e.key: e.label for e in rows}
    paths = dyn.paths.stack(dyn.paths.paper_paths())

    start = time.perf_counter()
    cm = {  # the cm reading of e_d (paper-setup: "The unit of e_d")
        e.key: e._replace(
            key=e.key + "_cm",
            params=e.params._replace(
                distance_scale=np.asarray(
                    dyn.controllers.CM, e.params.distance_scale.dtype
                )
            ),
        )
        for e in rows
        if e.key in ("flc_default", "flc_published")
    }
    results = ex.run_all(
        rows + list(cm.values()),
        paths,
        jax.random.key(args.seed),
        seeds,
        progress=lambda items: _progress(items, "controllers", args.no_progress),
    )
    timings["rollouts and noise Monte Carlo"] = time.perf_counter() - start
    cm_rows = {k: results.pop(e.key).metrics for k, e in cm.items()}

    start = time.perf_counter()
    metrics = {k: r.metrics._asdict() for k, r in results.items()}
    noise_metrics = {k: r.noise._asdict() for k, r in results.items()}
    effort_keys = [k for k in metrics if k not in ("mns", "kanayama")] + ["kanayama"]
    text = [
        "# Reproduction of Tolossa et al., Tables IV-VI",
        "",
        "Every number below comes from this run; the columns headed *paper* are the "
        "paper's own figures, copied for comparison. Setup: the pinned experiment "
        "(Table III robot, explicit Euler at dt = 0.01 s, 30 s paths, initial pose "
        "(0.01 m, 0.01 m, -0.2 rad), e_d in mm).",
        "",
        "## Table IV: controller efforts",
        "",
        tables.table_iv({k: metrics[k] for k in effort_keys}, labels),
        "",
        tables.paragraph_iv(metrics, labels),
        "",
        "## Table V: tracking without noise",
        "",
        tables.table_v(metrics, labels),
        "",
        tables.paragraph_v(metrics, labels),
        "",
        f"## Table VI: with localisation noise (U(-0.01, 0.01) m, {seeds} seeds)",
        "",
        tables.table_vi(noise_metrics, labels, seeds),
        "",
        tables.paragraph_vi(metrics, noise_metrics, labels),
        "",
        "## The unit of e_d: mm (used above) against cm",
        "",
        "| Controller | Path | RMS e_xy, e_d in mm (m) | RMS e_xy, e_d in cm (m) |",
        "|---|---|---|---|",
    ]
    for k, m in cm_rows.items():
        for p, path in enumerate(tables.PATHS):
            text.append(
                f"| {labels[k]} | {path} | {metrics[k]['rms'][p]:.4f} | "
                f"{float(m.rms[p]):.4f} |"
            )
    text += [
        "",
        "Read in cm, the rules ask for V = SS (5 cm/s) at every e_d below b1 = 9.4 "
        "cm, so on the 10 cm/s paths the robot lags by more than b1: the errors are "
        "ten times the paper's. Read in mm they land near the paper's, which is why "
        "the project reads the paper's e_d in mm.",
        "",
        "## Tuning",
        "",
        "Tuned vector (a0, a1, a2, a3, a4, b1, b2, b3, b4): "
        + ", ".join(f"{v:.4g}" for v in record["vector"])
        + f"; four-path cost {record.get('cost', float('nan')):.5f} m "
        f"(PSO alone {record.get('pso_cost', float('nan')):.5f} m).",
    ]
    for name, what in (
        ("tuning_robust", "FLC tuned on the robust cost"),
        ("tuning_type2", "Interval type-2 FLC (peaks, then the footprint in %)"),
    ):
        if name in records:
            r = records[name]
            text += [
                "",
                f"{what}: "
                + ", ".join(f"{v:.4g}" for v in r["vector"])
                + f"; training cost {r['cost']:.5f} m.",
            ]
    if record.get("ga"):
        ga = record["ga"]
        text += [
            "",
            f"GA rule-base reduction: {ga['rules_before']} rules before, "
            f"{ga['rules_after']} after; mean cost {ga['cost_before']:.5f} m before, "
            f"{ga['cost_after']:.5f} m after.",
        ]
        reduced = next(e for e in rows if e.key == "flc_reduced")
        found = rulebase.holes(reduced.controller.system, reduced.params.fuzzy)
        text[-1] += f" {rulebase.format_holes(found)}."
    text += [
        "",
        "Wall time (s): " + ", ".join(f"{k} {v:.1f}" for k, v in timings.items()) + ".",
        "",
        "Figures: "
        + ", ".join(f"`{n}`" for n in FIGURES if args.tuned is None or "conv" not in n)
        + ".",
        "",
    ]

    figures.write_all(
        out,
        results,
        labels,
        paths,
        system,
        fuzzy_params,
        out / "tuning" / "history.csv",
        "reproduction"
        + (" --quick" if args.quick else "")
        + (f", tuned in {args.tuned}" if args.tuned else f", seed {args.seed}"),
    )
    fj.io.save_fis(system, fuzzy_params["tuned"], out / "flc_tuned.fis")
    fj.io.save_fll(system, fuzzy_params["tuned"], out / "flc_tuned.fll")
    fj.io.save_c(system, fuzzy_params["tuned"], out, name="flc_tuned")
    fj.io.save_fis(system, fuzzy_params["default"], out / "flc_default.fis")
    fj.io.save_fll(system, fuzzy_params["default"], out / "flc_default.fll")
    timings["tables and figures"] = time.perf_counter() - start

    (out / "tables.md").write_text("\n".join(text), encoding="utf-8")
    tables.write_csv(out / "table_v.csv", metrics, labels)
    tables.write_csv(out / "table_vi.csv", noise_metrics, labels, noise=True)
    results = {
        "paths": list(tables.PATHS),
        "labels": labels,
        "noise_free": {k: _jsonable(m) for k, m in metrics.items()},
        "noise": {
            k: {f: _spread(v) for f, v in m.items()} for k, m in noise_metrics.items()
        },
        "noise_seeds": seeds,
        "e_d_in_cm": {k: _jsonable(m._asdict()) for k, m in cm_rows.items()},
        "tuned": {k: record.get(k) for k in ("vector", "cost", "pso_cost", "ga")},
        **{
            name.replace("tuning", "tuned"): {
                k: records[name].get(k) for k in ("vector", "cost", "pso_cost")
            }
            for name in ("tuning_robust", "tuning_type2")
            if name in records
        },
        "timings_s": timings,
    }
    (out / "results.json").write_text(json.dumps(results, indent=2), encoding="utf-8")
    return results


FIGURES = (
    "trajectories.png",
    "trajectories_noise.png",
    "errors.png",
    "errors_noise.png",
    "wheels.png",
    "wheels_noise.png",
    "noise_histogram.png",
    "memberships.png",
    "surfaces.png",
    "convergence.png",
)


def _jsonable(m: dict) -> dict:
    return {
        k: [None if not np.isfinite(x) else float(x) for x in np.asarray(v)]
        for k, v in m.items()
    }


def _spread(values) -> dict:
    """Mean and standard deviation over seeds, per path; the share of seeds with an
    infinite value (a settling time never reached) apart."""
    v = np.asarray(values, dtype=float)
    finite = np.isfinite(v)
    count = np.maximum(finite.sum(0), 1)
    mean = np.where(finite, v, 0.0).sum(0) / count
    var = np.where(finite, (v - mean) ** 2, 0.0).sum(0) / count
    return {
        "mean": mean.tolist(),
        "std": np.sqrt(var).tolist(),
        "share_infinite": (1.0 - finite.mean(0)).tolist(),
    }


def main(argv=None) -> int:
    """The entry point; exit status 0, or 2 with one line for bad input."""
    from ..checkpoint import CheckpointError

    def command():
        results = run(argv)
        out = build_parser().parse_args(argv).out
        print(
            f"wrote {out}/tables.md, results.json, table_v.csv, table_vi.csv and "
            f"{len(FIGURES)} figures ({sum(results['timings_s'].values()):.0f} s)"
        )
        return 0

    return guarded("python -m tuning.reproduce", command, (CheckpointError,))


if __name__ == "__main__":
    sys.exit(main())
