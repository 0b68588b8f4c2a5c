"""The paper's tuning run (``python -m tuning``) on ``tuning.tune``.

``execute(args)`` runs what ``tuning.paper.command`` checked: ``tuning.tune`` over
the search space of ``--controller`` (``tuning.paper.spaces``) against the
eq. (3.1c) cost of ``--paths`` (plain or robust), PSO then gradient refinement (on
the rollout truncated every ``--truncate`` steps) and, with ``--ga``, the GA
rule-base reduction of Section 3.2 (``rules.PaperRuleSearch``); a checkpoint after
every chunk, ``--resume`` to the same result; then the outputs
(``tuning.paper.outputs``).

The keys are the run's seed for PSO and the seed + 1 for the GA.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path

import jax
import numpy as np

from .. import checkpoint
from ..ahead import in_background
from ..cli_common import search_options
from ..options import UsageError
from ..tune import TuneResult, tune
from . import objectives, outputs
from .command import CHECKPOINT, RESULT_OPTIONS, config_of
from .controllers import spec
from .rules import PaperRuleSearch

_LABELS = {"pso": "PSO", "refine": "refine", "ga": "GA"}
_COUNTERS = {"pso": "iteration", "ga": "generation"}


@dataclass
class RunInfo:
    """What the writers need of a run: its options and what ``tune`` reported.

    Attributes:
        args: the checked options.
        out: the output folder.
        paths: the path names.
        config: the options that determine the result.
        timings: seconds per stage (the writers add theirs).
        refine_steps_taken: the refinement's updates.
        refine_grad_norm: the gradient norm at its start (``None``: not finite).
    """

    args: object
    out: Path
    paths: tuple[str, ...]
    config: dict
    timings: dict = field(default_factory=dict)
    refine_steps_taken: int | None = None
    refine_grad_norm: float | None = None


class Progress:
    """``tune``'s progress callback: a bar per stage (best cost shown), the
    caller's ``on_checkpoint(stage, counters)`` after every checkpoint and
    ``on_first()`` once, at the first."""

    def __init__(self, disable: bool, on_checkpoint=None, on_first=None):
        self.disable, self.on_checkpoint = disable, on_checkpoint
        self.on_first = on_first
        self.bars: dict = {}

    def __call__(self, stage, done, total, best):
        from tqdm import tqdm

        if self.on_first is not None:
            first, self.on_first = self.on_first, None
            first()

        bar = self.bars.get(stage)
        if bar is None:
            bar = self.bars[stage] = tqdm(
                total=total,
                desc=_LABELS.get(stage, stage),
                disable=self.disable,
                unit="it",
                dynamic_ncols=True,
                file=sys.stderr,
            )
        bar.update(done - bar.n)
        bar.set_postfix(best=f"{float(best):.5f}")
        if self.on_checkpoint is not None:
            counters = {_COUNTERS[stage]: done} if stage in _COUNTERS else {}
            self.on_checkpoint(stage, counters)

    def close(self):
        for bar in self.bars.values():
            bar.close()


def check_resume(path: Path, config: dict) -> None:
    """Refuse to resume a checkpoint of other options (naming each).

    Raises:
        UsageError: options that differ from the checkpoint's.
        CheckpointError: a corrupt checkpoint, or one without the run's options.
    """
    _, header = checkpoint.load(path)
    saved = (header.get("config") or {}).get("settings")
    if not isinstance(saved, dict):
        raise checkpoint.CheckpointError(
            f"{path} holds no options of python -m tuning (an older version's or "
            "another command's checkpoint): run again without --resume"
        )
    changed = [
        f"--{k.replace('_', '-')} (checkpoint: {saved.get(k)!r}, now: {config[k]!r})"
        for k in RESULT_OPTIONS
        if saved.get(k) != config[k]
    ]
    if changed:
        raise UsageError(
            "--resume with other options than the checkpoint's: " + "; ".join(changed)
        )


def tune_controller(args, progress=None) -> TuneResult:
    """``tuning.tune`` of ``args.controller``'s space on the run's cost.

    Args:
        args: the checked options (``command.parse`` or ``command.settings``).
        progress: ``tune``'s progress callback, or ``None``.

    Returns:
        The ``TuneResult`` (its ``ga`` is ``PaperRuleSearch.result``'s).
    """
    s = spec(args.controller)
    paths = tuple(args.paths.split(","))
    space, cost = s.problem(
        paths,
        duration=args.duration,
        noise_seeds=args.noise_seeds,
        seed=args.seed,
        reduce=args.robust_reduce,
        quantile=args.robust_quantile,
        dtype=args.dtype,
    )
    ga = None
    if args.ga:
        ga = PaperRuleSearch(
            args.ga_population,
            args.ga_generations,
            args.ga_penalty,
            paths,
            args.duration,
            args.noise_seeds,
            args.seed,
            args.dtype,
        )
    return tune(
        space,
        cost,
        **search_options(args),
        refine_patience=args.refine_patience or None,
        normalize=False,
        seed_points=s.seed_points,
        initial=None,
        refine_cost=objectives.with_truncation(cost, args.truncate or None),
        ga=ga,
        ga_key=args.seed + 1,
        progress=progress,
        settings=config_of(args),
    )


def execute(args, on_checkpoint=None) -> dict:
    """Tune as ``args`` say and write the outputs; returns the content of
    ``best.json`` plus the summary's cost columns.

    Args:
        args: the checked options (``command.parse`` or ``command.settings``).
        on_checkpoint: optional ``(stage, counters) -> None`` called after every
            checkpoint (tests use it to stop a run midway).
    """
    if args.dtype == "float64":
        jax.config.update("jax_enable_x64", True)
    info = RunInfo(args, Path(args.out), tuple(args.paths.split(",")), config_of(args))
    if args.resume:
        check_resume(info.out / CHECKPOINT, info.config)
    space = spec(args.controller).space(args.dtype)
    warming = []

    def warm():
        # at the first checkpoint (the swarm's program compiled and running) the
        # report's programs start compiling on another core
        warming.append(in_background(lambda: outputs.warm(info, space)))

    single = jax.process_count() == 1
    progress = Progress(args.no_progress, on_checkpoint, warm if single else None)
    try:
        result = tune_controller(args, progress)
    finally:
        progress.close()
    for thread in warming:
        thread.join()
    info.timings.update(result.times)
    norm = result.refinement["start_grad_norm"]
    info.refine_steps_taken = result.refinement["steps_taken"]
    info.refine_grad_norm = norm if norm is not None and np.isfinite(norm) else None
    vector = space.project(jax.numpy.asarray(result.vector))
    write = (
        outputs.write_outputs
        if args.controller == "fuzzy"
        else outputs.write_controller_outputs
    )
    return write(
        info, space, vector, result.cost, result.pso_cost, result.history, result.ga
    )
