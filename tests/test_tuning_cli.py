"""``python -m tuning`` end to end on a small run, kill and resume, bad options."""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fuzzyjax as fj
from tuning import rulebase
from tuning.paper import command as cli

ROOT = Path(__file__).resolve().parents[1]
# Small but real: the four 30 s paths, 4 particles, 4 iterations in chunks of 2,
# 3 refinement steps, a GA of 4 chromosomes for 2 generations, 2 noise seeds.
SMALL = [
    "--particles",
    "4",
    "--iterations",
    "4",
    "--chunk",
    "2",
    "--refine-steps",
    "3",
    "--ga",
    "--ga-population",
    "4",
    "--ga-generations",
    "2",
    "--eval-noise-seeds",
    "2",
    "--seed",
    "3",
    "--no-progress",
]


class Killed(Exception):
    pass


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("small")
    record = cli.run([*SMALL, "--out", str(out)])
    return out, record


def _history(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_outputs(small_run):
    out, record = small_run
    for name in (
        "best.json",
        "history.csv",
        "summary.md",
        "convergence.png",
        "memberships_before.png",
        "memberships_after.png",
        "trajectories.png",
        "tuned.fis",
        "tuned.fll",
        "tuned.c",
        "tuned.h",
        "reduced.fis",
        "reduced.fll",
        "checkpoint.npz",
    ):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    best = json.loads((out / "best.json").read_text())
    vector = np.array(best["vector"])
    assert vector.shape == (9,)
    heading = vector[[4, 3, 0, 1, 2]]
    assert np.all(np.diff(heading) >= 0) and np.all(np.diff(vector[5:]) >= 0)
    assert np.all(np.abs(heading) <= 180) and np.all(
        (vector[5:] >= 0) & (vector[5:] <= 100)
    )
    # The parameter pytree holds the same peaks as the vector.
    ed = best["params"]["fuzzy"]["inputs"]["e_d"]
    assert ed["SD"][1] == pytest.approx(vector[5]) and ed["VLD"][1] == pytest.approx(
        vector[8]
    )
    assert best["params"]["distance_scale"] == 1000.0
    # Refinement keeps the best: never above the PSO best.
    assert best["cost"] <= best["pso_cost"]
    r = best["refinement"]
    assert r["start_cost"] == best["pso_cost"] and r["cost"] == best["cost"]
    assert r["gain_percent"] == pytest.approx(100 * (1 - r["cost"] / r["start_cost"]))
    assert 1 <= r["steps_taken"] <= 3 and "seconds" not in r
    assert r["start_grad_norm"] is None or r["start_grad_norm"] >= 0
    assert "Refinement: " in (out / "summary.md").read_text()
    assert np.mean(list(best["path_costs"].values())) == pytest.approx(
        best["cost"], rel=1e-3
    )
    # History: 4 PSO iterations, 3 + 1 refinement points, 2 GA generations.
    rows = _history(out / "history.csv")
    stages = [r["stage"] for r in rows]
    assert stages.count("pso") == 4 and stages.count("refine") == 4
    assert stages.count("ga") == 2
    pso_best = [float(r["best_cost"]) for r in rows if r["stage"] == "pso"]
    assert np.all(np.diff(pso_best) <= 0)
    assert pso_best[-1] == pytest.approx(best["pso_cost"])
    # Summary: every path, the three parameter sets, with and without noise.
    summary = (out / "summary.md").read_text()
    for word in ("straight", "circular", "triangular", "lissajous", "published"):
        assert word in summary
    assert "Without noise" in summary and "With noise" in summary
    assert "Rules: 25 before" in summary
    published = record["summary"]["plain"]["published"]
    np.testing.assert_allclose(published, [0.0198, 0.0195, 0.116, 0.0379], atol=2e-3)
    # The exported controller reads back with the tuned peaks.
    system, params = fj.io.load_fll(out / "tuned.fll")
    assert params.inputs["e_d"]["SD"][1] == pytest.approx(vector[5], rel=1e-5)
    system, params = fj.io.load_fis(out / "reduced.fis")
    assert len(system.rules) == best["ga"]["rules_after"]
    # The cells the reduced rule base leaves without a rule, in best.json and words.
    holes = rulebase.holes(system, params)
    assert best["ga"]["holes"] == rulebase.holes_record(holes)
    assert f"{rulebase.format_holes(holes)}." in summary


def test_kill_and_resume_equals_uninterrupted(small_run, tmp_path):
    out, _ = small_run
    resumed = tmp_path / "resumed"

    def kill_after_first_chunk(stage, counters):
        if stage == "pso" and counters["iteration"] == 2:
            raise Killed

    with pytest.raises(Killed):
        cli.run([*SMALL, "--out", str(resumed)], on_checkpoint=kill_after_first_chunk)
    assert not (resumed / "best.json").exists()
    cli.run([*SMALL, "--out", str(resumed), "--resume"])
    assert (resumed / "best.json").read_text() == (out / "best.json").read_text()
    assert (resumed / "history.csv").read_text() == (out / "history.csv").read_text()

    # Killed in the GA: resume again to the same result.
    again = tmp_path / "again"

    def kill_in_ga(stage, counters):
        if stage == "ga":
            raise Killed

    with pytest.raises(Killed):
        cli.run([*SMALL, "--out", str(again)], on_checkpoint=kill_in_ga)
    cli.run([*SMALL, "--out", str(again), "--resume"])
    assert (again / "best.json").read_text() == (out / "best.json").read_text()


def _main(capsys, argv):
    code = cli.main(argv)
    captured = capsys.readouterr()
    return code, captured.err


def test_bad_options(capsys, tmp_path):
    code, err = _main(capsys, ["--paths", "straight,spiral", "--out", str(tmp_path)])
    assert code == 2 and "unknown path 'spiral'" in err and "Traceback" not in err
    code, err = _main(capsys, ["--particles", "0", "--out", str(tmp_path)])
    assert code == 2 and "--particles: must be 1 to" in err
    assert len(err.strip().splitlines()) == 1
    a_file = tmp_path / "file.txt"
    a_file.write_text("not a folder")
    code, err = _main(capsys, ["--out", str(a_file)])
    assert code == 2 and "is not a folder" in err
    code, err = _main(capsys, ["--resume", "--out", str(tmp_path / "none")])
    assert code == 2 and "no checkpoint" in err


def test_corrupt_and_foreign_checkpoints(capsys, small_run, tmp_path):
    out, _ = small_run
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "checkpoint.npz").write_bytes(b"\x00garbage, not a zip file")
    code, err = _main(capsys, [*SMALL, "--out", str(broken), "--resume"])
    assert code == 2 and "corrupt" in err and "Traceback" not in err
    # Truncated in the middle of the file.
    data = (out / "checkpoint.npz").read_bytes()
    (broken / "checkpoint.npz").write_bytes(data[: len(data) // 2])
    code, err = _main(capsys, [*SMALL, "--out", str(broken), "--resume"])
    assert code == 2 and "corrupt" in err
    # A checkpoint of other options.
    (broken / "checkpoint.npz").write_bytes(data)
    other = list(SMALL)
    other[other.index("--seed") + 1] = "4"
    code, err = _main(capsys, [*other, "--out", str(broken), "--resume"])
    assert code == 2 and "--seed" in err


def test_help_in_a_subprocess():
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    result = subprocess.run(
        [sys.executable, "-m", "tuning", "--help"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=120,
    )
    assert result.returncode == 0
    for flag in (
        "--paths",
        "--particles",
        "--iterations",
        "--refine-steps",
        "--ga",
        "--ga-penalty",
        "--noise-seeds",
        "--seed",
        "--out",
        "--dtype",
        "--resume",
    ):
        assert flag in result.stdout
