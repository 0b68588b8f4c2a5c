"""The files a ``python -m tuning fit`` or ``control`` run writes into ``--out``.

``best.json`` (``cost``, ``initial_cost``, ``validation_cost``, ``vector``, ...),
``history.csv`` (stage, iteration, best, mean), ``summary.md`` (a before/after
table), ``convergence.png``, ``memberships_before.png`` / ``memberships_after.png``
and the tuned system as ``tuned.fis`` and ``tuned.fll`` (where a format cannot hold
the system, ``summary.md`` says why that file is missing).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np


def _number(x):
    return None if x is None else (float(x) if math.isfinite(float(x)) else None)


def _value(x):
    return x if x is None or isinstance(x, int) else _number(x)


def write_best(out: Path, result, extra: dict) -> dict:
    record = {
        "cost": _number(result.cost),
        "initial_cost": _number(result.initial_cost),
        "validation_cost": _number(result.validation_cost),
        "initial_validation_cost": _number(result.initial_validation_cost),
        "pso_cost": _number(result.pso_cost),
        "refine_gain": _number(result.refine_gain),
        "refine_best_step": int(result.refine_best_step),
        "refinement": {  # the wall time only in summary.md: resumed runs agree
            k: _value(v) for k, v in result.refinement.items() if k != "seconds"
        },
        "vector": [float(v) for v in np.asarray(result.vector)],
        **extra,
    }
    if result.ga is not None:
        from . import rulebase

        record["ga_rules"] = int(result.ga.system.n_rules)
        record["ga_cost"] = _number(result.ga.cost)
        record["ga_holes"] = rulebase.holes_record(result.ga.holes)
    (out / "best.json").write_text(json.dumps(record, indent=2) + "\n")
    return record


def write_history(out: Path, history) -> None:
    with open(out / "history.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["stage", "iteration", "best_cost", "mean_cost"])
        for stage, i, best, mean in history:
            w.writerow([stage, int(i), repr(float(best)), repr(float(mean))])


def write_systems(out: Path, system, params, stem: str = "tuned") -> list[str]:
    """``tuned.fis``, ``tuned.fll`` and ``tuned.c`` / ``tuned.h``; returns a note per
    file not written."""
    import fuzzyjax as fj

    notes = []
    for name, save in (
        (f"{stem}.fis", fj.io.save_fis),
        (f"{stem}.fll", fj.io.save_fll),
        (f"{stem}.c", fj.io.save_c),  # and {stem}.h beside it
    ):
        try:
            save(system, params, out / name)
        except ValueError as e:
            notes.append(f"{name} not written: {' '.join(str(e).split())}")
    return notes


def plot_convergence(out: Path, history, title: str) -> None:
    """``convergence.png``: the best cost of each stage (``tuning.plots``)."""
    from . import plots

    plots.save(
        plots.convergence(history, title=title, cost="cost"), out / "convergence.png"
    )


def plot_memberships(out: Path, system, before, after, title: str) -> None:
    """``memberships_before.png`` and ``memberships_after.png`` (``fuzzyjax.plot``)."""
    import matplotlib

    matplotlib.use("Agg")

    import fuzzyjax as fj

    from . import plots

    for name, params, when in (("before", before, "before"), ("after", after, "tuned")):
        fig = fj.plot.plot_memberships(system, params, title=f"{title}: {when}")
        plots.save(fig, out / f"memberships_{name}.png", dpi=100)


def _refinement_line(r: dict) -> str:
    norm = r["start_grad_norm"]
    seconds = r["seconds"]
    return (
        f"Refinement: gain {r['gain_percent']:.2f} % in {r['steps_taken']} steps"
        + ("" if seconds is None else f", {seconds:.2f} s")
        + ("" if norm is None else f"; gradient norm at its start {norm:.3g}")
        + "."
    )


def write_summary(out: Path, title: str, rows, result, notes, settings) -> None:
    """``summary.md``: a before/after table, the stages' times and the settings."""

    def fmt(x):
        return "-" if x is None else f"{float(x):.6g}"

    lines = [f"# {title}", "", "| | before | after |", "|---|---|---|"]
    lines += [f"| {label} | {fmt(a)} | {fmt(b)} |" for label, a, b in rows]
    lines += ["", "| stage | seconds |", "|---|---|"]
    lines += [f"| {k} | {v:.2f} |" for k, v in result.times.items()]
    lines += [
        "",
        f"Swarm best {fmt(result.pso_cost)}; refinement gained "
        f"{fmt(result.refine_gain)} (best at step {result.refine_best_step}).",
        _refinement_line(result.refinement),
    ]
    if result.ga is not None:
        from . import rulebase

        lines.append(
            f"GA: {result.ga.system.n_rules} rules kept, cost {fmt(result.ga.cost)}. "
            f"{rulebase.format_holes(result.ga.holes)}."
        )
    lines += ["", "Settings: " + ", ".join(f"{k}={v}" for k, v in settings.items())]
    lines += [f"- {n}" for n in notes]
    (out / "summary.md").write_text("\n".join(lines) + "\n")


def write_run(
    out: Path, a, system, before, result, *, name, title, extra, rows, settings
):
    """Every file a run writes but its own picture (``fit.png``, ``loop.png``):
    ``best.json`` (returned as a dict), ``history.csv``, the tuned (and reduced)
    systems, ``summary.md`` with ``rows`` and the options named in ``settings``,
    ``convergence.png`` and the memberships before and after."""
    record = write_best(out, result, extra)
    write_history(out, result.history)
    notes = write_systems(out, system, result.params)
    if result.ga is not None:
        notes += write_systems(out, result.ga.system, result.ga.params, "reduced")
    options = {k: getattr(a, k) for k in settings}
    write_summary(out, title, rows, result, notes, options)
    plot_convergence(out, result.history, title)
    plot_memberships(out, system, before, result.params, name)
    return record
