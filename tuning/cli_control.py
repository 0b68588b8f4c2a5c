"""``python -m tuning control``: tune any ``.fis`` / ``.fll`` controller on a plant.

    python -m tuning control --fis tank.fis --plant tank --out runs/tank

The plant is one of ``dynamics.plants.PLANTS`` with its options set by
``--plant-option name=value`` (repeatable); the file's system becomes the plant's
fuzzy controller (``plant.fuzzy_controller``) and the cost is the RMS of the
plant's error over its default closed loop (``tuning.loop_cost``), or with
``--noise-seeds S`` the mean over ``S`` measurement-noise keys (the robust cost).
The search, checkpoints and outputs are those of ``python -m tuning fit``, with
``loop.png`` (the error and the command over time, before and after) instead of
``fit.png``. Bad input is one line on stderr and exit status 2.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import cli_common as common
from .cli_common import UsageError


def build_parser() -> common.Parser:
    import dynamics as dyn

    p = common.Parser(
        prog="python -m tuning control",
        description="Tune a .fis / .fll fuzzy controller on a plant's closed loop.",
    )
    p.add_argument("--fis", required=True, help="the controller: a .fis or .fll file")
    p.add_argument("--plant", required=True, choices=tuple(dyn.plants.PLANTS))
    p.add_argument(
        "--plant-option",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a plant option (repeatable); see dynamics.plants",
    )
    p.add_argument(
        "--noise-seeds",
        type=int,
        default=0,
        help="robust cost: the mean over this many noise seeds",
    )
    common.add_tuning_options(p)
    return p


def make_cost(a, system):
    import dynamics as dyn

    from .loop_cost import loop_cost

    if not 0 <= a.noise_seeds <= 1024:
        raise UsageError(f"--noise-seeds must be in [0, 1024], got {a.noise_seeds}")
    try:
        plant = dyn.plants.make(a.plant, a.plant_option)
    except ValueError as e:
        raise UsageError(f"--plant {a.plant}: {e}") from None
    try:
        cost = loop_cost(plant, system, noise_seeds=a.noise_seeds, seed=a.seed)
        float(cost(system.init_params()))  # the loop's own checks, before tuning
    except ValueError as e:
        raise UsageError(f"--fis {a.fis} on plant {a.plant}: {e}") from None
    return cost


def run(argv=None) -> dict:
    """Parse, tune, write; returns ``best.json``'s record."""
    from .tune import tune

    a = build_parser().parse_args(argv)
    common.check_tuning_options(a)
    common.initialise_distributed(a)
    system, params = common.load_system(a.fis)
    common.check_ga(a, system)
    cost = make_cost(a, system)
    space = common.search_space(system, params, a)
    result = tune(space, cost, **common.tune_options(a))
    if not common.writes_outputs():
        return {"cost": result.cost, "vector": [float(v) for v in result.vector]}
    return write_outputs(Path(a.out), a, system, params, cost, result)


def write_outputs(out, a, system, before, cost, result) -> dict:
    from . import run_outputs as ro

    after = result.params
    name = system.name or Path(a.fis).stem
    title = f"{name} on the {a.plant} plant"
    extra = {
        "system": name,
        "plant": a.plant,
        "plant_options": list(a.plant_option),
        "noise_seeds": a.noise_seeds,
    }
    rows = [("closed-loop cost", result.initial_cost, result.cost)]
    record = ro.write_run(
        out,
        a,
        system,
        before,
        result,
        name=name,
        title=title,
        extra=extra,
        rows=rows,
        settings=(
            "vary",
            "particles",
            "iterations",
            "refine_steps",
            "noise_seeds",
            "seed",
        ),
    )
    plot_loop(out, cost, before, after, title)
    return record


def plot_loop(out, cost, before, after, title) -> None:
    """``loop.png``: the plant's error and the command over time, before and after."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    for params, label in ((before, "before"), (after, "tuned")):
        run = cost.run(params)
        t = np.asarray(run.time)
        top.plot(t, np.asarray(run.error), label=label)
        command = np.asarray(run.applied).reshape(len(t), -1)
        for k in range(command.shape[1]):
            bottom.plot(t, command[:, k], label=f"{label}, command {k + 1}")
    top.set_ylabel("error (plant units)")
    top.set_title(title)
    top.legend()
    bottom.set_xlabel("time (s)")
    bottom.set_ylabel("applied command")
    bottom.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "loop.png", dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    return common.guarded("python -m tuning control", run, argv)
