"""Command-line fuzzer of ``python -m tuning`` and ``python -m tuning.reproduce``.

Random option values (valid, at the bounds, malformed, non-finite, huge, empty,
folders that cannot be written, malformed ``best.json`` files) in random
combinations. Every case either is refused as one line on stderr with exit
status 2, or is accepted, and then every static part the run builds from the
options (paths, PSO and GA strategies, PRNG keys, the output folder) builds
without an exception. A few cases are real runs in a subprocess: exit 0 or 2,
never a traceback.

Quick by default (seconds in-process and one small real run). Longer runs::

    CLI_FUZZ_CASES=5000 CLI_FUZZ_RUNS=8 pytest tests/test_cli_fuzz.py

(``CLI_FUZZ_CASES``: in-process cases per command, default 150; ``CLI_FUZZ_RUNS``:
real subprocess runs of ``python -m tuning``, default 1; with ``CLI_FUZZ_RUNS``
above 2 one ``python -m tuning.reproduce --quick --tuned`` run is added.)
"""

import contextlib
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import jax
import numpy as np
import pytest

import dynamics as dyn
import fuzzyjax as fj
from tuning import checkpoint, ga, options, pso, rulebase
from tuning.paper import command as cli
from tuning.paper import objectives, reproduce

ROOT = Path(__file__).resolve().parents[1]
CASES = int(os.environ.get("CLI_FUZZ_CASES", "150"))
RUNS = int(os.environ.get("CLI_FUZZ_RUNS", "1"))
BAD_NUMBERS = [
    "", " ", "x", "1x", "nan", "-nan", "inf", "-inf", "1e400", "-1e400", "0x10",
    "1_0", "\uff11", "\u0663", "2**64", str(2**64), str(-(2**64)), "9" * 40,
    "1e-400", "3.5e38", "--", "-", "None", "1,5",
]  # fmt: skip
INTEGERS = ["0", "1", "2", "3", "4", "-1", "+2", " 3 ", "32", "100001", "4097"]
REALS = ["0", "-0", "1e-9", "0.001", "0.004", "0.005", "0.01", "0.2", "1", "30"]
REALS += ["3600", "3600.1", "-1", "1e30", "3.4e38"]
FLAGS = {
    "--particles": INTEGERS,
    "--iterations": INTEGERS,
    "--chunk": INTEGERS,
    "--refine-steps": INTEGERS,
    "--refine-patience": INTEGERS,
    "--truncate": INTEGERS,
    "--ga-population": INTEGERS,
    "--ga-generations": INTEGERS,
    "--noise-seeds": INTEGERS,
    "--eval-noise-seeds": INTEGERS,
    "--seed": [*INTEGERS, str(2**32 - 1), str(2**32), str(2**64)],
    "--duration": REALS,
    "--learning-rate": REALS,
    "--clip-norm": REALS,
    "--ga-penalty": REALS,
    "--robust-quantile": [*REALS, "0.5", "0.9"],
    "--paths": ["straight", "circular,lissajous", "", ",", "spiral", "straight,"],
    "--controller": ["fuzzy", "sliding_mode", "fuzzy_type2", "pid"],
    "--topology": ["global", "ring", "star"],
    "--optimizer": ["adam", "lbfgs", "sgd"],
    "--robust-reduce": ["mean", "quantile", "max"],
    "--dtype": ["float32", "float64", "float16"],
}
SWITCHES = ["--ga", "--resume", "--no-progress", "--bogus"]


def _folders(tmp: Path):
    """Output folders: new, existing, nested, a file, under a file, unwritable,
    empty, too long a name, a dangling link."""
    afile = tmp / "afile"
    afile.write_text("x")
    dangling = tmp / "dangling"
    if not dangling.is_symlink():
        dangling.symlink_to(tmp / "nowhere" / "deeper")
    return [
        str(tmp / "new"),
        str(tmp),
        str(tmp / "a" / "b" / "c"),
        str(afile),
        str(afile / "sub"),
        "/proc/version/out",
        "/proc/out",
        "",
        " ",
        str(tmp / ("n" * 300)),
        str(dangling),
    ]


def _records(tmp: Path):
    """``--tuned`` files: valid, malformed in every field, not JSON, missing."""
    good = {"vector": list(objectives.PUBLISHED_VECTOR), "cost": 0.02}
    cands = rulebase.candidates(fj.presets.paper_system())
    bits = [1] * cands.num_genes
    ga_ok = {
        "chromosome": bits,
        "rules_before": 25,
        "rules_after": 25,
        "cost_before": 0.02,
        "cost_after": 0.02,
    }
    unordered = list(objectives.PUBLISHED_VECTOR)
    unordered[5], unordered[6] = unordered[6], unordered[5]
    variants = [
        good,
        {**good, "ga": ga_ok},
        {**good, "ga": {**ga_ok, "chromosome": [0] * cands.num_genes}},
        {**good, "ga": {**ga_ok, "chromosome": bits[:-1]}},
        {**good, "ga": {**ga_ok, "chromosome": [2] * cands.num_genes}},
        {**good, "ga": {**ga_ok, "rules_after": "x"}},
        {**good, "ga": {"chromosome": bits}},
        {**good, "ga": [1, 2]},
        {**good, "cost": "low"},
        {**good, "cost": None},
        {**good, "pso_cost": float("nan")},
        {"vector": [1, 2]},
        {"vector": ["a"] * 9},
        {"vector": [float("nan")] * 9},
        {"vector": [10**400] * 9},
        {"vector": [True] * 9},
        {"vector": unordered},
        {"vector": [500.0] * 9},
        {"vector": [[1]] * 9},
        {"vector": "abc"},
        {"cost": 1},
        [1, 2, 3],
        "just a string",
        None,
    ]
    files = []
    for i, record in enumerate(variants):
        path = tmp / f"best{i}.json"
        path.write_text(json.dumps(record))
        files.append(str(path))
    for i, text in enumerate([b"{", b"\xff\xfe\x00", b"", b"[" * 100_000]):
        path = tmp / f"raw{i}.json"
        path.write_bytes(text)
        files.append(str(path))
    return [*files, str(tmp / "missing.json"), str(tmp)]


def _call(parse, prog, argv):
    """``parse(argv)`` through the commands' own error layer: (status, stderr)."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        status = options.guarded(
            prog, lambda: (parse(argv), 0)[1], (checkpoint.CheckpointError,)
        )
    return status, err.getvalue()


def _assert_refused_in_one_line(status, stderr, argv):
    assert status in (0, 2), (argv, status)
    if status == 2:
        lines = stderr.strip().splitlines()
        assert len(lines) == 1 and "error:" in lines[0], (argv, stderr)
        assert "Traceback" not in stderr


def _static_parts(args):
    """Everything a tuning run builds in Python from its options (cheap)."""
    for name in args.paths.split(","):
        dyn.paths.path(name, duration=args.duration)
    lower, upper = objectives.paper_bounds()
    pso.pso(args.particles, lower, upper, topology=args.topology)
    ga.ga(args.ga_population, 8, elitism=cli.GA_ELITISM)
    for offset in (0, 1, cli.EVAL_SEED_OFFSET):
        jax.random.key(args.seed + offset)
    assert Path(args.out).is_dir()
    assert args.learning_rate > 0 and np.isfinite(args.learning_rate)
    assert 0 <= args.ga_penalty < np.inf


def _random_tuning_argv(rng, folders):
    argv = []
    for flag in rng.choice(list(FLAGS), size=rng.integers(0, 8), replace=False):
        pool = FLAGS[flag] + (BAD_NUMBERS if rng.random() < 0.3 else [])
        argv += [flag, str(rng.choice(pool))]
    argv += list(rng.choice(SWITCHES, size=rng.integers(0, 2), replace=False))
    if rng.random() < 0.95:
        argv += ["--out", str(rng.choice(folders))]
    return argv


def test_tuning_options_fuzzed(tmp_path):
    rng = np.random.default_rng(11)
    folders = _folders(tmp_path)
    accepted = refused = 0
    for _ in range(CASES):
        argv = _random_tuning_argv(rng, folders)
        if "--out" not in argv:
            argv += ["--out", str(tmp_path / "default")]
        status, stderr = _call(cli.parse, "python -m tuning", argv)
        _assert_refused_in_one_line(status, stderr, argv)
        if status == 0:
            accepted += 1
            _static_parts(cli.parse(argv))
        else:
            refused += 1
    assert refused > 0 and (accepted > 0 or CASES < 50)


def test_reproduce_options_fuzzed(tmp_path):
    rng = np.random.default_rng(12)
    folders = _folders(tmp_path)
    records = _records(tmp_path)
    pools = {
        "--seeds": [*INTEGERS, "256", *BAD_NUMBERS],
        "--seed": [*INTEGERS, str(2**64), *BAD_NUMBERS],
        "--tuned": records,
        "--out": folders,
    }
    outcomes = {0: 0, 2: 0}
    for _ in range(CASES):
        argv = []
        for flag in rng.choice(list(pools), size=rng.integers(0, 5), replace=False):
            argv += [flag, str(rng.choice(pools[flag]))]
        if rng.random() < 0.2:
            argv.append(str(rng.choice(["--quick", "--no-progress", "--bogus"])))
        if "--out" not in argv:
            argv += ["--out", str(tmp_path / "results")]
        status, stderr = _call(reproduce.parse, "python -m tuning.reproduce", argv)
        _assert_refused_in_one_line(status, stderr, argv)
        outcomes[status] += 1
        if status == 0 and "--tuned" in argv:
            record = reproduce.parse(argv).record
            assert len(record["vector"]) == 9
    assert outcomes[2] > 0


def test_every_tuned_file_is_accepted_or_refused_in_one_line(tmp_path):
    out = str(tmp_path / "o")
    verdicts = []
    for path in _records(tmp_path):
        argv = ["--tuned", path, "--out", out]
        status, stderr = _call(reproduce.parse, "python -m tuning.reproduce", argv)
        _assert_refused_in_one_line(status, stderr, argv)
        verdicts.append(status)
    # the first two are valid (with and without a GA record), the others not
    assert verdicts[:2] == [0, 0]
    assert [i for i, v in enumerate(verdicts) if v == 0] == [0, 1]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--duration", "0.001"], "shorter than one step"),
        (["--ga-population", "2"], "--ga-population: must be 3 to"),
        (["--seed", str(2**64)], "--seed: must be 0 to"),
        (["--learning-rate", "inf"], "--learning-rate: must be finite"),
        (["--ga-penalty", "inf"], "--ga-penalty: must be finite"),
        (["--out", ""], "must be named"),
        (["--out", "/proc/out"], "cannot write there"),
    ],
)
def test_the_reported_command_lines(argv, message, tmp_path):
    if "--out" not in argv:
        argv = [*argv, "--out", str(tmp_path)]
    status, stderr = _call(cli.parse, "python -m tuning", argv)
    assert status == 2 and message in stderr and len(stderr.splitlines()) == 1


def test_out_under_a_file(tmp_path):
    (tmp_path / "afile").write_text("x")
    for parse, prog in ((cli.parse, "python -m tuning"), (reproduce.parse, "r")):
        argv = ["--out", str(tmp_path / "afile" / "sub")]
        status, stderr = _call(parse, prog, argv)
        assert status == 2 and "which is not a folder" in stderr


def _subprocess(module, argv, timeout=600):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "JAX_PLATFORMS": "cpu"}
    return subprocess.run(
        [sys.executable, "-m", module, *argv],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=timeout,
    )


@pytest.mark.slow  # real runs of both commands: make test-slow
def test_real_runs_exit_0_or_2(tmp_path):
    rng = np.random.default_rng(13)
    bad = _subprocess("tuning", ["--duration", "0.001", "--out", str(tmp_path)])
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1
    for i in range(RUNS):
        argv = [
            *("--paths", str(rng.choice(["straight", "circular,triangular"]))),
            *("--duration", str(rng.choice(["0.01", "0.05", "0.2"]))),
            *("--particles", str(rng.integers(1, 4))),
            *("--iterations", str(rng.integers(1, 3))),
            *("--chunk", str(rng.integers(1, 3))),
            *("--refine-steps", str(rng.integers(0, 3))),
            *("--eval-noise-seeds", str(rng.integers(0, 2))),
            *("--noise-seeds", str(rng.integers(0, 2))),
            *("--learning-rate", str(rng.choice(["1e-9", "0.2", "1e30"]))),
            *("--seed", str(rng.choice([0, 2**32 - 1]))),
            *("--out", str(tmp_path / f"run{i}")),
            "--no-progress",
        ]
        if rng.random() < 0.5:
            argv += ["--ga", "--ga-population", "3", "--ga-generations", "1"]
            argv += ["--ga-penalty", str(rng.choice(["0", "1e30"]))]
        result = _subprocess("tuning", argv)
        assert result.returncode in (0, 2), (argv, result.stderr[-2000:])
        assert "Traceback" not in result.stderr, argv
    if RUNS > 2:
        tuned = tmp_path / "run0" / "best.json"
        argv = ["--quick", "--no-progress", "--seeds", "1"]
        argv += ["--tuned", str(tuned), "--out", str(tmp_path / "repro")]
        result = _subprocess("tuning.reproduce", argv)
        assert result.returncode in (0, 2) and "Traceback" not in result.stderr
