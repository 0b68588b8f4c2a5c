"""``python -m tuning``: the command line of the paper's tuning run (its options).

PSO over the nine membership peaks (Section 3.1, eq. 3.1c over the chosen paths),
then gradient refinement from the PSO best, then (with ``--ga``) the GA rule-base
reduction of Section 3.2. The defaults reproduce the paper's setup: 50 particles,
100 iterations, the four paths of 30 s, the plain cost. ``--noise-seeds S`` tunes
the robust cost instead (the mean, or a quantile, over ``S`` noise seeds).

The run is done in jitted chunks of ``--chunk`` iterations with a progress bar
showing the best cost; after each chunk a checkpoint is written atomically to
``OUT/checkpoint.npz``. ``--resume`` continues a killed run from its last
checkpoint to the same result as an uninterrupted run (bit for bit: the same
chunks, the same keys).

Outputs in ``--out``: ``best.json``, ``history.csv``, ``summary.md``, the figures
(``convergence.png``, ``memberships_before.png``, ``memberships_after.png``,
``trajectories.png``) and the tuned controller as ``tuned.fis`` and ``tuned.fll``
(``reduced.fis`` and ``reduced.fll`` too when the GA ran).

``--controller sliding_mode`` or ``--controller fuzzy_type2`` tunes the fuzzy
sliding-mode controller's gains or the interval type-2 FLC's peaks and footprint
instead (``tuning.paper.controllers``), on the same cost with the same PSO and
refinement (no GA: the rule-base reduction is the paper FLC's). Their swarm starts
with the reference decisions as its first particles. Outputs: ``best.json``
(``vector`` is that controller's decision, ``controller`` its name), ``history.csv``,
``summary.md``, ``convergence.png`` and ``trajectories.png``; no .fis / .fll (those
formats hold neither a sliding-mode law nor interval type-2 sets).

This module parses and checks the options; ``tuning.paper.run`` runs them on
``tuning.tune`` and ``tuning.paper.outputs`` writes the files.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..cli_common import CHECKPOINT as CHECKPOINT
from ..options import (
    SEED,
    Parser,
    UsageError,
    folder,
    guarded,
    integer,
    prepare_folder,
    real,
)
from .controllers import CONTROLLERS
from .rules import GA_ELITISM as GA_ELITISM

DEFAULT_OUT = "runs/tuning"
# The options that change the result; a resumed run must have the same ones.
RESULT_OPTIONS = (
    "controller",
    "paths",
    "duration",
    "particles",
    "iterations",
    "topology",
    "chunk",
    "refine_steps",
    "refine_patience",
    "optimizer",
    "learning_rate",
    "clip_norm",
    "truncate",
    "ga",
    "ga_penalty",
    "ga_population",
    "ga_generations",
    "noise_seeds",
    "robust_reduce",
    "robust_quantile",
    "eval_noise_seeds",
    "seed",
    "dtype",
)
EVAL_SEED_OFFSET = 7919  # evaluation noise seeds differ from the training ones


# Upper bounds of the sizes: beyond them a run does not fit in memory (or a day).
MAX_POPULATION = 100_000
MAX_STEPS = 1_000_000
MAX_SEEDS = 4096
MAX_DURATION = 3600.0


def build_parser() -> argparse.ArgumentParser:
    """The command line of ``python -m tuning``."""
    p = Parser(
        prog="python -m tuning",
        description=(
            "Tune the paper's fuzzy tracking controller: PSO over the nine "
            "membership peaks (Section 3.1), gradient refinement from the PSO best, "
            "and optionally the GA rule-base reduction (Section 3.2); or, with "
            "--controller, the fuzzy sliding-mode controller's gains or the interval "
            "type-2 FLC's peaks and footprint by the same PSO. Costs are the "
            "RMS position error (eq. 3.1c, m), averaged over the paths."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    a = p.add_argument
    a(
        "--controller",
        choices=CONTROLLERS,
        default="fuzzy",
        help="the controller to tune: the paper's FLC (nine peaks), the fuzzy "
        "sliding-mode controller (seven gains, log space) or the interval type-2 "
        "FLC (nine peaks and one shared footprint)",
    )
    a(
        "--paths",
        default="straight,circular,triangular,lissajous",
        help="comma-separated reference paths to tune on (straight, circular, "
        "triangular, lissajous)",
    )
    a(
        "--duration",
        type=real(0, MAX_DURATION, lo_open=True),
        default=30.0,
        help="length of every path (s)",
    )
    a("--particles", type=integer(1, MAX_POPULATION), default=50, help="PSO swarm size")
    a("--iterations", type=integer(1, MAX_STEPS), default=100, help="PSO iterations")
    a(
        "--topology",
        choices=("global", "ring"),
        default="global",
        help="PSO topology: global best, or a ring of 3 (local best)",
    )
    a(
        "--chunk",
        type=integer(1, MAX_STEPS),
        default=10,
        help="iterations per jitted chunk (progress and checkpoint after each)",
    )
    a(
        "--refine-steps",
        type=integer(0, MAX_STEPS),
        default=100,
        help="gradient refinement steps from the PSO best (0: none)",
    )
    a(
        "--refine-patience",
        type=integer(0, MAX_STEPS),
        default=20,
        help="stop the refinement after this many steps without a gain (0: take "
        "every step)",
    )
    a(
        "--optimizer",
        choices=("adam", "lbfgs"),
        default="adam",
        help="refinement optimiser (optax)",
    )
    a(
        "--learning-rate",
        type=real(0, lo_open=True),
        default=None,
        help="Adam step size in decision units (default 0.2 for the peaks in "
        "degrees / mm and the footprint in percent; 0.01 for the SMC's log10 gains)",
    )
    a(
        "--clip-norm",
        type=real(0, lo_open=True),
        default=1e-2,
        help="gradient clipping (global norm)",
    )
    a(
        "--truncate",
        type=integer(0, MAX_STEPS),
        default=100,
        help="truncated back-propagation every N steps of the rollout (0: none)",
    )
    a("--ga", action="store_true", help="run the GA rule-base reduction after")
    a(
        "--ga-penalty",
        type=real(0),
        default=2e-3,
        help="GA fitness: cost added per active rule (m); at 2e-4 the GA rewrites "
        "consequents but keeps every rule",
    )
    a(
        "--ga-population",
        type=integer(GA_ELITISM + 1, MAX_POPULATION),
        default=32,
        help="GA population size",
    )
    a("--ga-generations", type=integer(0, MAX_STEPS), default=20, help="GA generations")
    a(
        "--noise-seeds",
        type=integer(0, MAX_SEEDS),
        default=0,
        help="robust tuning: noise seeds inside the cost (0: the plain cost)",
    )
    a(
        "--robust-reduce",
        choices=("mean", "quantile"),
        default="mean",
        help="robust cost over the noise seeds: their mean or a quantile",
    )
    a(
        "--robust-quantile",
        type=real(0, 1, lo_open=True),
        default=0.9,
        help="the quantile of --robust-reduce quantile",
    )
    a(
        "--eval-noise-seeds",
        type=integer(0, MAX_SEEDS),
        default=16,
        help="noise seeds of the summary's noisy costs (other seeds than training)",
    )
    a("--seed", type=SEED, default=0, help="random seed")
    a("--out", type=folder, default=DEFAULT_OUT, help="output folder")
    a(
        "--dtype",
        choices=("float32", "float64"),
        default="float32",
        help="floating-point precision",
    )
    a("--resume", action="store_true", help="continue from OUT/checkpoint.npz")
    a("--no-progress", action="store_true", help="no progress bar")
    return p


def _check(args) -> None:
    from dynamics.paths import PATH_NAMES

    names = tuple(n.strip() for n in args.paths.split(",") if n.strip())
    if not names:
        raise UsageError("--paths names no path")
    for name in names:
        if name not in PATH_NAMES:
            raise UsageError(
                f"unknown path {name!r} in --paths; choose from {', '.join(PATH_NAMES)}"
            )
    if len(set(names)) != len(names):
        raise UsageError(f"--paths names a path twice: {args.paths}")
    args.paths = ",".join(names)
    if args.ga and args.controller != "fuzzy":
        raise UsageError(
            f"--ga reduces the paper FLC's rule base; it does not apply to "
            f"--controller {args.controller}"
        )
    if args.learning_rate is None:
        from .controllers import spec

        args.learning_rate = spec(args.controller).learning_rate
    from dynamics.paths import DT

    if args.duration < DT:
        raise UsageError(
            f"--duration {args.duration:g} is shorter than one step (dt = {DT:g} s)"
        )
    out = prepare_folder(args.out)
    if args.resume and not (out / CHECKPOINT).is_file():
        raise UsageError(f"--resume: there is no checkpoint at {out / CHECKPOINT}")


def config_of(args) -> dict:
    """The options that determine the result."""
    return {k: getattr(args, k) for k in RESULT_OPTIONS}


def parse(argv=None) -> argparse.Namespace:
    """Parse and check ``argv``: every option of ``python -m tuning``, alone and
    together, before any work (the output folder is created and tried).

    Raises:
        SystemExit: (status 2, one line on stderr) for a malformed option.
        UsageError: for options that do not go together.
    """
    args = build_parser().parse_args(argv)
    _check(args)
    return args


def settings(**options) -> argparse.Namespace:
    """The options of a run given by name (``particles=16``, ``ga=True``, ...),
    the others at their defaults, checked as on the command line (for
    ``tuning.paper.run.execute``, which runs them on ``tuning.tune``).

    Raises:
        ValueError: for a name that is not an option.
        UsageError: for options that do not go together.
    """
    args = build_parser().parse_args([])
    for name, value in options.items():
        if not hasattr(args, name):
            raise ValueError(f"python -m tuning has no option {name!r}")
        setattr(args, name, value)
    _check(args)
    return args


def run(argv=None, on_checkpoint=None) -> dict:
    """Parse ``argv`` and run; raises ``UsageError`` or ``CheckpointError``.

    Args:
        argv: the command-line arguments (default ``sys.argv[1:]``).
        on_checkpoint: optional ``(stage, counters) -> None`` called after every
            checkpoint (tests use it to stop a run midway).

    Returns:
        The content of ``best.json`` plus the summary's cost columns.
    """
    from .run import execute

    return execute(parse(argv), on_checkpoint)


def main(argv=None) -> int:
    """The entry point: run, printing one line for a bad option.

    Returns:
        The exit status: 0 on success, 2 for a bad option or checkpoint, or an
        output that cannot be written.
    """
    from ..checkpoint import CheckpointError

    def command():
        record = run(argv)
        out = Path(build_parser().parse_args(argv).out)
        print(f"tuned cost {record['cost']:.5f} m; results in {out}")
        return 0

    return guarded("python -m tuning", command, (CheckpointError,))
