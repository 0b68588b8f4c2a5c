"""``python -m tuning fit``: tune any ``.fis`` / ``.fll`` system to input-output data.

    python -m tuning fit --fis tank.fis --data samples.csv --out runs/fit

The CSV has a header naming every input and output of the system (in any order) and
one sample per row. ``--validation F`` keeps a random fraction ``F`` of the rows out
of the cost and reports the validation cost before and after. The cost is
``tuning.data_cost`` (the RMSE of each output divided by its universe's span); the
search is ``tuning.tune`` (PSO, refinement, optionally ``--ga``), checkpointed to
``OUT/checkpoint.npz`` after every chunk (``--resume`` continues bit for bit).

Outputs in ``--out``: ``best.json``, ``history.csv``, ``summary.md``,
``convergence.png``, ``fit.png`` (outputs against targets, before and after),
``memberships_before.png``, ``memberships_after.png``, ``tuned.fis``, ``tuned.fll``.
Bad input (options, the file, the CSV) is one line on stderr and exit status 2.
"""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path

import numpy as np

from . import cli_common as common
from .cli_common import UsageError

_NUMBER = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")


def build_parser() -> common.Parser:
    p = common.Parser(
        prog="python -m tuning fit",
        description="Tune a .fis / .fll fuzzy system to input-output data (CSV).",
    )
    p.add_argument("--fis", required=True, help="the system: a .fis or .fll file")
    p.add_argument("--data", required=True, help="CSV with a header of variable names")
    p.add_argument(
        "--validation",
        type=float,
        default=0.0,
        help="fraction of rows kept for validation, in [0, 1)",
    )
    common.add_tuning_options(p)
    return p


def read_csv(path: str, system):
    """``(x, y)`` from a CSV whose header names the system's variables.

    Raises:
        UsageError: a missing file, a header that does not match the variables,
            a row of the wrong length, or a cell that is not a finite number.
    """
    p = Path(path)
    if not p.is_file():
        raise UsageError(f"--data {path}: no such file")
    try:
        with open(p, newline="", encoding="utf-8-sig") as f:
            rows = list(csv.reader(f))
    except (UnicodeDecodeError, csv.Error) as e:
        raise UsageError(f"--data {path}: not a readable CSV ({e})") from None
    rows = [r for r in rows if any(cell.strip() for cell in r)]
    if not rows:
        raise UsageError(f"--data {path}: the file is empty")
    header = [h.strip() for h in rows[0]]
    wanted = (*system.input_names, *system.output_names)
    missing = [n for n in wanted if n not in header]
    extra = [h for h in header if h not in wanted]
    repeated = sorted({h for h in header if header.count(h) > 1})
    if missing or extra or repeated:
        parts = []
        if missing:
            parts.append(f"missing {', '.join(missing)}")
        if extra:
            parts.append(f"unknown {', '.join(repr(h) for h in extra)}")
        if repeated:
            parts.append(f"repeated {', '.join(repeated)}")
        raise UsageError(
            f"--data {path}: the header must name the system's variables "
            f"({', '.join(wanted)}): {'; '.join(parts)}"
        )
    values = np.empty((len(rows) - 1, len(header)))
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise UsageError(
                f"--data {path}, line {i}: {len(row)} cells, expected {len(header)}"
            )
        for j, cell in enumerate(row):
            text = cell.strip()
            if not _NUMBER.fullmatch(text) or not math.isfinite(float(text)):
                raise UsageError(
                    f"--data {path}, line {i}, column {header[j]!r}: {cell!r} is "
                    "not a finite number"
                )
            values[i - 2, j] = float(text)
    if values.shape[0] == 0:
        raise UsageError(f"--data {path}: no rows below the header")
    column = {h: k for k, h in enumerate(header)}
    x = values[:, [column[n] for n in system.input_names]]
    y = values[:, [column[n] for n in system.output_names]]
    return x, y


def run(argv=None) -> dict:
    """Parse, tune, write; returns ``best.json``'s record."""
    import jax

    from .data import data_cost, split
    from .tune import tune

    a = build_parser().parse_args(argv)
    common.check_tuning_options(a)
    common.initialise_distributed(a)
    if not 0 <= a.validation < 1:
        raise UsageError(f"--validation must be in [0, 1), got {a.validation}")
    system, params = common.load_system(a.fis)
    common.check_ga(a, system)
    x, y = read_csv(a.data, system)
    try:
        train, val = split(x, y, a.validation, jax.random.key(a.seed))
    except ValueError as e:
        raise UsageError(f"--validation {a.validation}: {e}") from None
    space = common.search_space(system, params, a)
    cost = data_cost(system, *train)
    validation = None if val is None else data_cost(system, *val)
    result = tune(space, cost, validation=validation, **common.tune_options(a))
    if not common.writes_outputs():
        return {"cost": result.cost, "vector": [float(v) for v in result.vector]}
    return write_outputs(Path(a.out), a, system, params, cost, validation, result)


def write_outputs(out, a, system, before, cost, validation, result) -> dict:
    from . import run_outputs as ro

    after = result.params
    name = system.name or Path(a.fis).stem
    title = f"{name} fitted to {Path(a.data).name}"
    rows = [("cost (train)", result.initial_cost, result.cost)]
    if validation is not None:
        rows.append(
            (
                "cost (validation)",
                result.initial_validation_cost,
                result.validation_cost,
            )
        )
    per_before = np.asarray(cost.per_output(before))
    per_after = np.asarray(cost.per_output(after))
    rows += [
        (f"scaled RMSE of {v.name}", b, c)
        for v, b, c in zip(system.outputs, per_before, per_after, strict=True)
    ]
    record = ro.write_run(
        out,
        a,
        system,
        before,
        result,
        name=name,
        title=title,
        extra={"system": name, "samples": int(cost.x.shape[0])},
        rows=rows,
        settings=(
            "vary",
            "particles",
            "iterations",
            "refine_steps",
            "optimizer",
            "seed",
        ),
    )
    plot_fit(out, system, cost, before, after, title)
    return record


def plot_fit(out, system, cost, before, after, title) -> None:
    """``fit.png``: each output against its targets, before and after."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(system.outputs)
    fig, axes = plt.subplots(1, n, figsize=(4.5 * n, 4.2), squeeze=False)
    y = np.asarray(cost.y)
    for o, ax in enumerate(axes[0]):
        for params, label in ((before, "before"), (after, "tuned")):
            pred = np.asarray(cost.predict(params))[:, o]
            ax.plot(y[:, o], pred, ".", ms=3, alpha=0.6, label=label)
        lo, hi = system.outputs[o].universe
        ax.plot([lo, hi], [lo, hi], "k--", lw=0.8, label="target")
        ax.set_xlabel(f"{system.outputs[o].name} (data)")
        ax.set_ylabel(f"{system.outputs[o].name} (system)")
        ax.legend()
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out / "fit.png", dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    return common.guarded("python -m tuning fit", run, argv)
