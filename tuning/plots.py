"""Figures of a tuning run's report: the convergence of its stages and closed-loop
trajectories (the fuzzy figures, memberships and control surfaces, are
``fuzzyjax.plot``'s).

Every function returns a ``matplotlib.figure.Figure`` built without ``pyplot`` (no
global state, any backend), with a title and axis labels with units; ``save``
writes one.
"""

from __future__ import annotations

import csv
import sys
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

# The stages of a tuning run in their order, and what their steps are called.
STAGES = {"pso": "PSO", "refine": "refinement", "ga": "GA"}
STEP_NAMES = {"pso": "iteration", "refine": "step", "ga": "generation"}


def save(fig: Figure, path, dpi: int = 110) -> None:
    """Lay out ``fig``, write it to ``path`` (PNG) and close it when ``pyplot``
    holds it (the ``fuzzyjax.plot`` figures)."""
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close(fig)


def line_style(k: int) -> dict:
    """Colour and line style of the ``k``-th series: the ten colours of the
    default cycle, then again dashed, dash-dotted and dotted, so that no two of up
    to forty series look alike."""
    return {"color": f"C{k % 10}", "ls": ("-", "--", "-.", ":")[k // 10 % 4]}


def _wrap(title: str, inches: float) -> str:
    """``title`` broken into lines that fit a figure ``inches`` wide."""
    return "\n".join(textwrap.wrap(title, max(30, int(9 * inches))))


def read_history(path) -> list[tuple[str, int, float, float]]:
    """The rows ``(stage, step, best_cost, cost)`` of a run's ``history.csv``
    (``[]`` when there is no such file)."""
    path = Path(path)
    if not path.is_file():
        return []
    with open(path, encoding="utf-8") as f:
        return [
            (r["stage"], int(r["step"]), float(r["best_cost"]), float(r["cost"]))
            for r in csv.DictReader(f)
        ]


def convergence(rows, *, title: str, cost: str = "best cost (m)") -> Figure:
    """The best cost against the step, the stages one after the other.

    Args:
        rows: ``(stage, step, best_cost, cost)`` rows (``history.csv``), stages
            among ``STAGES``.
        title: what the figure shows: the controller and the run.
        cost: the cost axis label, with its unit.
    """
    fig = Figure(figsize=(7, 4))
    ax = fig.add_subplot()
    offset, steps_named = 0, []
    for stage, name in STAGES.items():
        best = np.array([b for st, _, b, _ in rows if st == stage], dtype=float)
        if not best.size:
            continue
        steps = offset + np.arange(best.size)
        ax.plot(steps, best, lw=1.5, label=name)
        offset = steps[-1] + 1
        steps_named.append(f"{STEP_NAMES[stage]} ({name})")
    ax.set_xlabel(", then ".join(steps_named) or "step")
    ax.set_ylabel(cost)
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    if steps_named:
        ax.legend()
    ax.set_title(_wrap(title, 7), fontsize=10)
    return fig


def trajectories(
    reference,
    traces: Mapping[str, object],
    names: Sequence[str],
    *,
    title: str,
    columns: int | None = None,
) -> Figure:
    """One panel per path: the reference and every controller's trajectory.

    Args:
        reference: ``(num_paths, N, 2)`` reference positions (m).
        traces: ``{label: (num_paths, N, >= 2) poses}`` (x, y first, in m).
        names: the paths' names, one per panel.
        title: what the figure shows: the controllers and the run.
        columns: panels per row (default: all in one row up to four paths, two
            per row beyond).
    """
    n = len(names)
    columns = columns or (n if n <= 4 else 2)
    rows = -(-n // columns)
    fig = Figure(figsize=(3.8 * columns, 3.8 * rows + 0.6))
    axes = list(fig.subplots(rows, columns, squeeze=False).flat)
    for i, (ax, name) in enumerate(zip(axes, names, strict=False)):
        ref = np.asarray(reference[i])
        ax.plot(ref[:, 0], ref[:, 1], "k--", lw=1.5, label="reference")
        for k, (label, poses) in enumerate(traces.items()):
            p = np.asarray(poses[i])
            ax.plot(p[:, 0], p[:, 1], lw=1.2, label=label, **line_style(k))
        ax.set_title(f"{name} path", fontsize=10)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.grid(alpha=0.3)
    for ax in axes[n:]:
        ax.set_visible(False)
    axes[0].legend(fontsize=7, loc="best")
    fig.suptitle(_wrap(title, 3.8 * columns), fontsize=11)
    return fig
