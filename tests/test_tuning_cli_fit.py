"""python -m tuning fit: recovery end to end, kill and resume, bad input, a fuzzer.

The fuzzer's quick setting tries ``FUZZ_CLI_CASES`` (default 12) random command
lines; set it higher for a longer manual run, e.g. ``FUZZ_CLI_CASES=300``.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
import tuning
from tuning import cli_common, cli_fit

ROOT = Path(__file__).resolve().parents[1]
TANK = ROOT / "examples" / "tank.fis"
FAST = ["--particles", "8", "--iterations", "4", "--chunk", "2", "--no-progress"]


@pytest.fixture(scope="module")
def problem(tmp_path_factory):
    """tank.fis perturbed in its search space, and data of the original."""
    folder = tmp_path_factory.mktemp("fit")
    system, params = fj.io.load_fis(TANK)
    space = tuning.search_space(system, params, vary=("inputs",))
    rng = np.random.default_rng(0)
    v = np.asarray(space.point("initial"))
    span = np.asarray(space.upper - space.lower)
    v = np.clip(
        v + 0.06 * span * rng.choice([-1, 1], v.shape), space.lower, space.upper
    )
    fj.io.save_fis(system, space.decode(jnp.asarray(v)), folder / "start.fis")
    x = np.column_stack([rng.uniform(-1, 1, 300), rng.uniform(-0.1, 0.1, 300)])
    y = np.asarray(fj.evaluate(system, params, jnp.asarray(x)))
    lines = ["valve,rate,level"] + [
        f"{c},{b},{a}" for (a, b), (c,) in zip(x, y, strict=True)
    ]
    (folder / "data.csv").write_text("\n".join(lines) + "\n")
    return folder


def fit(problem, out, *extra, progress=False):
    argv = ["--fis", str(problem / "start.fis"), "--data", str(problem / "data.csv")]
    fast = [f for f in FAST if not (progress and f == "--no-progress")]
    return cli_fit.run([*argv, "--out", str(out), "--vary", "inputs", *fast, *extra])


def test_fit_end_to_end_recovers_the_system(problem, tmp_path):
    record = fit(
        problem,
        tmp_path,
        "--refine-steps",
        "200",
        "--learning-rate",
        "0.02",
        "--validation",
        "0.2",
    )
    assert record["initial_cost"] > 0.02
    assert record["cost"] < 0.2 * record["initial_cost"]
    assert record["validation_cost"] < 0.3 * record["initial_validation_cost"]
    best = json.loads((tmp_path / "best.json").read_text())
    assert best["cost"] == record["cost"]
    refinement = best["refinement"]
    assert refinement["cost"] == best["cost"] and refinement["steps_taken"] >= 1
    assert refinement["gain_percent"] >= 0 and refinement["start_grad_norm"] > 0
    assert "Refinement: gain" in (tmp_path / "summary.md").read_text()
    for name in (
        "history.csv",
        "summary.md",
        "convergence.png",
        "fit.png",
        "memberships_before.png",
        "memberships_after.png",
        "tuned.fll",
        "tuned.c",
        "tuned.h",
    ):
        assert (tmp_path / name).stat().st_size > 0, name
    # the tuned file loads back and has the reported cost on the training rows
    system, params = fj.io.load_fis(tmp_path / "tuned.fis")
    data = np.loadtxt(problem / "data.csv", delimiter=",", skiprows=1)
    cost = tuning.data_cost(system, data[:, [2, 1]], data[:, [0]])
    assert float(cost(params)) < 0.3 * record["initial_cost"]


def test_fit_kill_and_resume_equals_an_uninterrupted_run(
    problem, tmp_path, monkeypatch
):
    whole = fit(problem, tmp_path / "whole", "--refine-steps", "3")

    def kill(stage, done, total, best):
        if stage == "pso" and done == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(cli_common, "print_progress", kill)
    with pytest.raises(KeyboardInterrupt):
        fit(problem, tmp_path / "killed", "--refine-steps", "3", progress=True)
    resumed = fit(problem, tmp_path / "killed", "--refine-steps", "3", "--resume")
    assert resumed["vector"] == whole["vector"]
    assert resumed["cost"] == whole["cost"]


BAD = [
    (["--data", "{csv_missing}"], "missing level"),
    (["--data", "{csv_extra}"], "unknown 'colour'"),
    (["--data", "{csv_text}"], "'abc' is not a finite number"),
    (["--data", "{csv_nan}"], "'nan' is not a finite number"),
    (["--data", "{csv_short}", "--validation", "0.2"], "too few"),
    (["--data", "{csv_ragged}"], "2 cells, expected 3"),
    (["--data", "{csv_empty}"], "empty"),
    (["--fis", "{garbage_fis}"], "--fis"),
    (["--fis", "{wrong_suffix}"], "must end in .fis or .fll"),
    (["--fis", "nowhere.fis"], "no such file"),
    (["--seed", str(2**64)], "--seed"),
    (["--learning-rate", "inf"], "--learning-rate"),
    (["--ga-penalty", "inf"], "--ga-penalty"),
    (["--ga-population", "1"], "--ga-population"),
    (["--validation", "1.5"], "--validation"),
    (["--vary", "colours"], "colours"),
    (["--freeze", "level.tall"], "no term 'tall'"),
    (["--out", ""], "--out"),
    (["--out", "{a_file}/sub"], "is a file"),
    (["--particles", "0"], "--particles"),
    (["--iterations", "x"], "invalid int"),
]


@pytest.fixture(scope="module")
def bad_files(problem):
    files = {}
    header = "level,rate,valve\n"
    contents = {
        "csv_missing": "rate,valve\n0,0\n",
        "csv_extra": "level,rate,valve,colour\n0,0,0,1\n",
        "csv_text": header + "0,abc,0\n",
        "csv_nan": header + "0,nan,0\n",
        "csv_short": header + "0,0,0\n",
        "csv_ragged": header + "0,0\n",
        "csv_empty": "",
        "garbage_fis": "[System]\nName='x'\nType=\n\x00\x01",
        "wrong_suffix": "whatever",
        "a_file": "not a folder",
    }
    suffix = {"garbage_fis": ".fis", "wrong_suffix": ".txt", "a_file": ""}
    for name, text in contents.items():
        path = problem / f"{name}{suffix.get(name, '.csv')}"
        path.write_text(text)
        files[name] = str(path)
    return files


@pytest.mark.parametrize(("args", "message"), BAD)
def test_bad_input_is_one_line_and_exit_status_2(
    problem, bad_files, tmp_path, capsys, args, message
):
    args = [a.format(**bad_files) for a in args]
    base = {
        "--fis": str(problem / "start.fis"),
        "--data": str(problem / "data.csv"),
        "--out": str(tmp_path / "out"),
    }
    for flag, value in zip(args[::2], args[1::2], strict=True):
        base[flag] = value
    argv = [x for pair in base.items() for x in pair]
    extra = [a for a in args if a not in argv]
    status = cli_fit.main([*FAST, "--refine-steps", "0", *argv, *extra])
    err = capsys.readouterr().err
    assert status == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert message in err


def test_subcommand_dispatch_in_a_subprocess(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    ok = subprocess.run(
        [sys.executable, "-m", "tuning", "fit", "--help"],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=300,
    )
    assert ok.returncode == 0 and "--validation" in ok.stdout
    bad = subprocess.run(
        [
            sys.executable,
            "-m",
            "tuning",
            "fit",
            "--fis",
            "x.fis",
            "--data",
            "y.csv",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=300,
    )
    assert bad.returncode == 2 and "Traceback" not in bad.stderr


def test_command_line_fuzzer(problem, bad_files, tmp_path, capsys):
    """Random command lines: exit 0 or 2, never an exception."""
    rng = np.random.default_rng(int(os.environ.get("FUZZ_CLI_SEED", "0")))
    cases = int(os.environ.get("FUZZ_CLI_CASES", "12"))
    values = {
        "--fis": [str(problem / "start.fis"), bad_files["garbage_fis"], "", "a.fll"],
        "--data": [
            str(problem / "data.csv"),
            *(bad_files[k] for k in bad_files if k.startswith("csv")),
        ],
        "--validation": ["0", "0.25", "-1", "1", "nan", "1e-9"],
        "--vary": ["inputs", "weights", "outputs,weights", "", "x"],
        "--freeze": ["level", "rate.none", "valve", "level,rate", "nope"],
        "--particles": ["1", "3", "0", "-2", "1.5"],
        "--iterations": ["0", "1", "2", "-1"],
        "--chunk": ["1", "3", "0"],
        "--refine-steps": ["0", "1", "-1"],
        "--learning-rate": ["0.1", "0", "-1", "inf", "nan", "1e300"],
        "--clip-norm": ["1", "0", "inf"],
        "--seed": ["0", "7", "-1", str(2**32), "x"],
        "--ga-population": ["2", "1", "3"],
        "--ga-generations": ["0", "1"],
        "--ga-penalty": ["0", "1e-3", "-1", "nan"],
        "--optimizer": ["adam", "lbfgs", "sgd"],
        "--out": [str(tmp_path / "o"), "", bad_files["a_file"]],
    }
    flags = ["--ga", "--resume", "--no-keep-order"]
    for case in range(cases):
        argv = [
            "--out",
            str(tmp_path / f"run{case}"),
            "--no-progress",
            "--particles",
            "2",
            "--iterations",
            "1",
            "--refine-steps",
            "1",
        ]
        argv += [
            "--fis",
            str(problem / "start.fis"),
            "--data",
            str(problem / "data.csv"),
        ]
        for flag in rng.choice(list(values), size=rng.integers(1, 4), replace=False):
            argv += [flag, str(rng.choice(values[flag]))]
        argv += [f for f in flags if rng.uniform() < 0.2]
        status = cli_fit.main(argv)
        err = capsys.readouterr().err
        assert status in (0, 2), (argv, err)
        assert "Traceback" not in err


LINEAR_SUGENO = """[System]
Name='s'
Type='sugeno'
NumInputs=2
NumOutputs=1
NumRules=1
AndMethod='prod'
OrMethod='probor'
ImpMethod='prod'
AggMethod='sum'
DefuzzMethod='wtaver'

[Input1]
Name='level'
Range=[-1 1]
NumMFs=1
MF1='a':'trimf',[-1 0 1]

[Input2]
Name='rate'
Range=[-0.1 0.1]
NumMFs=1
MF1='b':'trimf',[-0.1 0 0.1]

[Output1]
Name='valve'
Range=[-1 1]
NumMFs=1
MF1='c':'linear',[1 1 0]

[Rules]
1 1, 1 (1) : 1
"""


def test_a_ga_it_cannot_do_is_refused_before_any_work(
    problem, tmp_path, capsys, monkeypatch
):
    """--ga on a system whose rule base the GA cannot reduce exactly (here linear
    consequents, which have no centre to merge by) is one line and status 2, before
    the swarm runs."""
    import importlib

    def no_work(*args, **kwargs):
        raise AssertionError("the run started")

    monkeypatch.setattr(importlib.import_module("tuning.tune"), "tune", no_work)
    fis = tmp_path / "linear.fis"
    fis.write_text(LINEAR_SUGENO)
    argv = ["--fis", str(fis), "--data", str(problem / "data.csv"), "--ga"]
    status = cli_fit.main([*FAST, *argv, "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert "--ga: rule-base reduction: output 'valve' has consequents" in err
