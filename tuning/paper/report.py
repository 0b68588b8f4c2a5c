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
- figures: ``convergence.png``, ``memberships_before.png`` (the published peaks),
  ``memberships_after.png`` (the tuned ones) and ``trajectories.png``.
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


def plot_convergence(path, rows) -> None:
    """Best cost against evaluation step, one line per stage."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    offset = 0
    for stage in ("pso", "refine", "ga"):
        data = [(s, b) for st, s, b, _ in rows if st == stage]
        if not data:
            continue
        steps = np.array([s for s, _ in data]) + offset
        best = np.array([b for _, b in data], dtype=float)
        ax.plot(steps, best, label=stage)
        offset = steps[-1] + 1
    ax.set_xlabel("iteration (PSO), then step (refinement), then generation (GA)")
    ax.set_ylabel("best cost, RMS e_xy (m)")
    ax.set_yscale("log")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_memberships(path, system, params, title) -> None:
    """The fuzzy controller's sets (``fuzzyjax.plot.plot_memberships``)."""
    import matplotlib.pyplot as plt

    from fuzzyjax import plot

    fig = plot.plot_memberships(system, params, title=title)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_trajectories(path, names, references, traces: dict) -> None:
    """One panel per path: the reference and each controller's trajectory."""
    import matplotlib.pyplot as plt

    n = len(names)
    fig, axes = plt.subplots(1, n, figsize=(3.6 * n, 3.6), squeeze=False)
    for i, (ax, name) in enumerate(zip(axes[0], names, strict=True)):
        ref = np.asarray(references[i])
        ax.plot(ref[:, 0], ref[:, 1], "k--", lw=1.0, label="reference")
        for label, pose in traces.items():
            p = np.asarray(pose[i])
            ax.plot(p[:, 0], p[:, 1], lw=1.2, label=label)
        ax.set_title(name)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x (m)")
        ax.grid(True, alpha=0.3)
    axes[0][0].set_ylabel("y (m)")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def host(tree):
    """``tree`` as numpy arrays."""
    return jax.tree.map(np.asarray, tree)
