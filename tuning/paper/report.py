"""What a tuning run writes: parameters, cost history, summary and figures.

- ``best.json``: the paper-order nine-vector under ``vector`` (Section 3.1's
  ``a0 .. a4, b1 .. b4``), the same numbers by name, the full parameter pytree of the
  fuzzy controller (``params``: ``{inputs, outputs, rule_weights, distance_scale}``;
  the shoulders' open feet are written as the strings ``"inf"`` and ``"-inf"``), the
  costs, and the reduced rule base when the GA ran.
- ``history.csv``: ``stage, step, best_cost, cost`` for every PSO iteration,
  refinement step and GA generation.
- ``summary.md``: per path, the costs (eq. 3.1c, RMS e_xy in m) of the default,
  published and tuned parameters, without and with localisation noise.
- figures (``tuning.paper.outputs``, drawn by ``tuning.plots`` and
  ``fuzzyjax.plot``): ``convergence.png``, ``memberships_before.png`` (the
  published peaks), ``memberships_after.png`` (the tuned ones) and
  ``trajectories.png``.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import jax
import numpy as np


def _number(x: float):
    x = float(x)
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if math.isnan(x):
        return "nan"
    return x


def to_json_tree(tree):
    """Arrays and NamedTuples as nested lists and dicts of JSON numbers."""
    if hasattr(tree, "_asdict"):
        return {k: to_json_tree(v) for k, v in tree._asdict().items()}
    if isinstance(tree, dict):
        return {str(k): to_json_tree(v) for k, v in tree.items()}
    a = np.asarray(tree, dtype=np.float64)
    if a.ndim == 0:
        return _number(a)
    return [to_json_tree(v) for v in a]


def write_json(path, record: dict) -> None:
    """Write ``record`` as indented JSON (whole or not at all)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    tmp.replace(path)


def write_history(path, rows) -> None:
    """Write ``(stage, step, best_cost, cost)`` rows as CSV."""
    path = Path(path)
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["stage", "step", "best_cost", "cost"])
        for stage, step, best, cost in rows:
            w.writerow([stage, int(step), repr(float(best)), repr(float(cost))])


def cost_table(names, columns: dict, title: str) -> str:
    """A Markdown table: one row per path plus the mean, one column per set."""
    labels = list(columns)
    lines = [
        f"### {title}",
        "",
        "| path | " + " | ".join(labels) + " |",
        "|---|" + "---:|" * len(labels),
    ]
    values = {k: np.asarray(v, dtype=float) for k, v in columns.items()}
    for i, name in enumerate(names):
        cells = " | ".join(f"{values[k][i]:.4f}" for k in labels)
        lines.append(f"| {name} | {cells} |")
    means = " | ".join(f"**{values[k].mean():.4f}**" for k in labels)
    lines.append(f"| mean | {means} |")
    return "\n".join(lines)


def host(tree):
    """``tree`` as numpy arrays."""
    return jax.tree.map(np.asarray, tree)
