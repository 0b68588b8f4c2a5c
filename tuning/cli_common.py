"""What ``python -m tuning fit`` and ``python -m tuning control`` share.

The tuning options (PSO, refinement, GA, seed, checkpoints) and their checks, the
conversion of flags to ``tuning.tune`` keywords, the loading of a ``.fis`` / ``.fll``
file, and ``guarded``: every expected failure (bad option, bad file, unwritable
folder, foreign checkpoint) becomes one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from .options import UsageError
from .options import guarded as _guarded

CHECKPOINT = "checkpoint.npz"
MAX_SEED = 2**32 - 1


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are ``UsageError`` (exit 2, one line)."""

    def error(self, message):
        raise UsageError(message)


def add_tuning_options(parser: argparse.ArgumentParser) -> None:
    """The options of ``tuning.tune`` as flags."""
    g = parser.add_argument_group("search")
    g.add_argument("--out", required=True, help="output folder (created)")
    g.add_argument(
        "--vary",
        default="inputs,outputs,weights",
        help="what to tune: inputs, outputs, weights (comma-separated)",
    )
    g.add_argument(
        "--freeze",
        default="",
        help="variables or variable.term to keep, comma-separated",
    )
    g.add_argument(
        "--no-keep-order",
        action="store_true",
        help="let the terms of a variable change their order",
    )
    g.add_argument("--particles", type=int, default=64)
    g.add_argument("--iterations", type=int, default=50)
    g.add_argument("--topology", choices=("global", "ring"), default="global")
    g.add_argument("--chunk", type=int, default=10, help="iterations per jitted call")
    g.add_argument("--refine-steps", type=int, default=100)
    g.add_argument("--optimizer", choices=("adam", "lbfgs"), default="adam")
    g.add_argument(
        "--learning-rate",
        type=float,
        default=1e-2,
        help="Adam's step in unit-box coordinates",
    )
    g.add_argument("--clip-norm", type=float, default=None)
    g.add_argument("--ga", action="store_true", help="GA rule-base reduction after")
    g.add_argument("--ga-population", type=int, default=32)
    g.add_argument("--ga-generations", type=int, default=20)
    g.add_argument("--ga-penalty", type=float, default=1e-3)
    g.add_argument("--seed", type=int, default=0)
    g.add_argument(
        "--resume", action="store_true", help="continue from OUT/checkpoint.npz"
    )
    g.add_argument("--no-progress", action="store_true")
    g.add_argument(
        "--distributed",
        action="store_true",
        help="jax.distributed.initialize() first: one swarm over hosts (the "
        "cluster's settings, e.g. SLURM's, or the three options below)",
    )
    g.add_argument("--coordinator", default=None, help="HOST:PORT of process 0")
    g.add_argument("--num-processes", type=int, default=None)
    g.add_argument("--process-id", type=int, default=None)


def check_tuning_options(a) -> None:
    """Refuse option values that pass argparse but cannot run.

    Raises:
        UsageError: naming the option and the value.
    """
    for name, least in (
        ("particles", 1),
        ("iterations", 0),
        ("chunk", 1),
        ("refine_steps", 0),
        ("ga_population", 2),
        ("ga_generations", 0),
    ):
        value = getattr(a, name)
        if value < least:
            raise UsageError(
                f"--{name.replace('_', '-')} must be >= {least}, got {value}"
            )
    if not 0 <= a.seed <= MAX_SEED:
        raise UsageError(f"--seed must be in [0, {MAX_SEED}], got {a.seed}")
    for name in ("learning_rate", "clip_norm"):
        value = getattr(a, name)
        if value is not None and not (math.isfinite(value) and value > 0):
            raise UsageError(
                f"--{name.replace('_', '-')} must be finite and > 0, got {value}"
            )
    if not (math.isfinite(a.ga_penalty) and a.ga_penalty >= 0):
        raise UsageError(f"--ga-penalty must be finite and >= 0, got {a.ga_penalty}")
    out = Path(a.out) if a.out else None
    if out is None or not str(a.out).strip():
        raise UsageError("--out must name a folder")
    for parent in (out, *out.parents):
        if parent.exists() and not parent.is_dir():
            raise UsageError(f"--out {a.out}: {parent} is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as e:
        raise UsageError(f"--out {a.out}: cannot write there ({e.strerror})") from None


def names(text: str) -> tuple[str, ...]:
    return tuple(p.strip() for p in text.split(",") if p.strip())


def search_options(a) -> dict:
    """The ``tuning.tune`` keywords every tuning command maps the same way: the
    swarm, the refinement (its program compiled while the swarm runs) and the
    checkpoint in ``--out``."""
    return dict(
        key=a.seed,
        particles=a.particles,
        iterations=a.iterations,
        topology=a.topology,
        chunk=a.chunk,
        refine_steps=a.refine_steps,
        optimizer=a.optimizer,
        learning_rate=a.learning_rate,
        clip_norm=a.clip_norm,
        checkpoint=Path(a.out) / CHECKPOINT,
        resume=a.resume,
        compile_ahead=True,
    )


def tune_options(a) -> dict:
    """``tuning.tune`` keywords from the flags."""
    from .rule_search import RuleSearch

    ga = None
    if a.ga:
        ga = RuleSearch(a.ga_population, a.ga_generations, float(a.ga_penalty))
    progress = None if a.no_progress else print_progress
    return dict(search_options(a), ga=ga, progress=progress)


def print_progress(stage, done, total, best):
    print(f"{stage} {done}/{total} best {best:.6g}", file=sys.stderr, flush=True)


def load_system(path: str):
    """``(system, params)`` of a ``.fis`` or ``.fll`` file.

    Raises:
        UsageError: an unknown suffix, a missing file or what the loader refuses.
    """
    import fuzzyjax as fj

    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in (".fis", ".fll"):
        raise UsageError(f"--fis {path}: the file must end in .fis or .fll")
    if not p.is_file():
        raise UsageError(f"--fis {path}: no such file")
    loader = fj.io.load_fis if suffix == ".fis" else fj.io.load_fll
    try:
        return loader(p)
    except (fj.io.FormatError, ValueError, UnicodeDecodeError) as e:
        raise UsageError(f"--fis {path}: {_one_line(e)}") from None


def check_ga(a, system) -> None:
    """Refuse ``--ga`` for a system whose rule base the GA cannot reduce exactly
    (``tuning.rulebase.unreducible``), before any work."""
    from .rulebase import unreducible

    reason = unreducible(system) if a.ga else None
    if reason is not None:
        raise UsageError(f"--ga: rule-base reduction: {reason}")


def search_space(system, params, a):
    from .system_space import search_space as build

    try:
        return build(
            system,
            params,
            vary=names(a.vary),
            freeze=names(a.freeze),
            keep_order=not a.no_keep_order,
        )
    except ValueError as e:
        raise UsageError(str(e)) from None


def initialise_distributed(a) -> None:
    """``jax.distributed.initialize`` with the flags, or from the cluster's
    environment (SLURM, Open MPI, ...) where they are left out."""
    if not a.distributed:
        if a.coordinator or a.num_processes is not None or a.process_id is not None:
            raise UsageError(
                "--coordinator, --num-processes and --process-id need --distributed"
            )
        return
    import jax

    if a.num_processes is not None and a.num_processes < 1:
        raise UsageError(f"--num-processes must be >= 1, got {a.num_processes}")
    if a.process_id is not None and not (
        0 <= a.process_id < (a.num_processes or 1 << 30)
    ):
        raise UsageError(f"--process-id {a.process_id} is not in [0, --num-processes)")
    try:
        jax.distributed.initialize(a.coordinator, a.num_processes, a.process_id)
    except (RuntimeError, ValueError) as e:
        raise UsageError(f"--distributed: {_one_line(e)}") from None


def writes_outputs() -> bool:
    """Whether this process writes the run's files (process 0 of a distributed run)."""
    import jax

    return jax.process_index() == 0


def _one_line(error) -> str:
    return " ".join(str(error).split())


def guarded(prog: str, run, argv) -> int:
    """``run(argv)`` under ``tuning.options.guarded``: a bad option or file, an
    unwritable folder or a foreign checkpoint is one line on stderr, exit status 2."""
    from .checkpoint import CheckpointError

    def command():
        run(argv)
        return 0

    return _guarded(prog, command, (CheckpointError,))
