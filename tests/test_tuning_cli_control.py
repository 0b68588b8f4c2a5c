"""python -m tuning control: a loop tuned end to end, kill and resume, bad input."""

import json
import os
from pathlib import Path

import jax
import numpy as np
import pytest

import dynamics as dyn
import fuzzyjax as fj
from tuning import cli_common, cli_control
from tuning.loop_cost import loop_cost

ROOT = Path(__file__).resolve().parents[1]
ROBOT = [
    "--plant",
    "robot",
    "--plant-option",
    "duration=2",
    "--plant-option",
    "path=circular",
]
FAST = [
    "--particles",
    "4",
    "--iterations",
    "4",
    "--chunk",
    "2",
    "--refine-steps",
    "4",
    "--vary",
    "inputs",
    "--no-progress",
]


@pytest.fixture(scope="module")
def fis(tmp_path_factory):
    path = tmp_path_factory.mktemp("control") / "flc.fis"
    system, params = fj.presets.paper_controller(optimised=False)
    fj.io.save_fis(system, params, path)
    return path


def test_loop_cost_is_the_closed_loop_rms_and_the_robust_mean():
    plant = dyn.plants.make("robot", ["duration=2"])
    system, params = fj.presets.paper_controller()
    controller, base = plant.fuzzy_controller(system)
    base = base._replace(fuzzy=params)
    cost = loop_cost(plant, system)
    expected = dyn.closed_loop_cost(plant, controller, base)
    assert float(cost(params)) == pytest.approx(float(expected), rel=1e-6)
    robust = loop_cost(plant, system, noise_seeds=2, seed=4)
    keys = jax.random.split(jax.random.key(4), 2)
    each = [
        float(dyn.closed_loop_cost(plant, controller, base, noise=robust.noise, key=k))
        for k in keys
    ]
    assert float(robust(params)) == pytest.approx(np.mean(each), rel=1e-5)
    assert each[0] != each[1]


@pytest.mark.slow  # end to end with a kill: make test-slow
def test_control_end_to_end_with_kill_and_resume(fis, tmp_path, monkeypatch):
    argv = ["--fis", str(fis), *ROBOT, *FAST]
    whole = cli_control.run([*argv, "--out", str(tmp_path / "whole")])
    assert whole["cost"] < whole["initial_cost"]
    for name in (
        "best.json",
        "history.csv",
        "summary.md",
        "convergence.png",
        "loop.png",
        "memberships_before.png",
        "memberships_after.png",
        "tuned.fis",
        "tuned.fll",
        "tuned.c",
        "tuned.h",
    ):
        assert (tmp_path / "whole" / name).stat().st_size > 0, name
    system, params = fj.io.load_fis(tmp_path / "whole" / "tuned.fis")
    plant = dyn.plants.make("robot", ["duration=2", "path=circular"])
    reloaded = float(loop_cost(plant, system)(params))
    assert reloaded == pytest.approx(whole["cost"], rel=1e-3)

    def kill(stage, done, total, best):
        if stage == "pso" and done == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(cli_common, "print_progress", kill)
    killed = [a for a in argv if a != "--no-progress"]
    with pytest.raises(KeyboardInterrupt):
        cli_control.run([*killed, "--out", str(tmp_path / "killed")])
    resumed = cli_control.run([*argv, "--out", str(tmp_path / "killed"), "--resume"])
    assert resumed["vector"] == whole["vector"]
    assert (
        json.loads((tmp_path / "killed" / "best.json").read_text())["cost"]
        == (whole["cost"])
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--plant", "boat"], "invalid choice: 'boat'"),
        (["--plant", "robot", "--plant-option", "colour=red"], "unknown option"),
        (["--plant", "robot", "--plant-option", "duration=abc"], "takes a float"),
        (["--plant", "robot", "--plant-option", "duration"], "name=value"),
        (["--plant", "robot", "--noise-seeds", "-1"], "--noise-seeds"),
        (["--plant", "robot", "--fis", "{tipper}"], "on plant robot"),
    ],
)
def test_bad_input_is_one_line_and_exit_status_2(fis, tmp_path, capsys, args, message):
    tipper = tmp_path / "one_output.fis"
    system = fj.FuzzySystem(
        (fj.Variable("a", (0.0, 1.0), (fj.Term("L", "triangle", (0, 0, 1)),)),),
        (fj.Variable("y", (0.0, 1.0), (fj.Term("L", "triangle", (0, 0, 1)),)),),
        ["if a is L then y is L"],
    )
    fj.io.save_fis(system, system.init_params(), tipper)
    args = [a.format(tipper=tipper) for a in args]
    argv = ["--fis", str(fis), "--out", str(tmp_path / "o"), *FAST, *args]
    status = cli_control.main(argv)
    err = capsys.readouterr().err
    assert status == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert message in err


@pytest.mark.slow  # a real tuning run: make test-slow
def test_tank_fis_improves_on_the_tank_plant(tmp_path):
    record = cli_control.run(
        [
            "--fis",
            str(ROOT / "examples" / "tank.fis"),
            "--plant",
            "tank",
            "--plant-option",
            "duration=40",
            "--plant-option",
            "levels=1.5,0.75",
            "--out",
            str(tmp_path),
            *FAST,
        ]
    )
    assert record["cost"] < 0.95 * record["initial_cost"]


def test_plants_of_the_registry_are_the_choices():
    parser = cli_control.build_parser()
    action = next(a for a in parser._actions if a.dest == "plant")
    assert tuple(action.choices) == tuple(dyn.plants.PLANTS)


def test_command_line_fuzzer(tmp_path, capsys):
    """Random plant options and settings: exit 0 or 2, never an exception
    (``FUZZ_CLI_CASES`` cases, default 6; raise it for a longer manual run)."""
    rng = np.random.default_rng(int(os.environ.get("FUZZ_CLI_SEED", "0")))
    cases = int(os.environ.get("FUZZ_CLI_CASES", "6"))
    tank = str(ROOT / "examples" / "tank.fis")
    options = [
        "duration=5",
        "duration=0",
        "duration=-1",
        "duration=1e400",
        "dt=0.5",
        "dt=0",
        "levels=1,2",
        "levels=",
        "levels=nan",
        "area=0",
        "colour=1",
        "duration",
        "=3",
        "valve_rate=inf",
        "initial_level=-1",
    ]
    for case in range(cases):
        argv = [
            "--fis",
            tank,
            "--plant",
            str(rng.choice(["tank", "pendulum", "x"])),
            "--out",
            str(tmp_path / f"run{case}"),
            "--particles",
            "2",
            "--iterations",
            "1",
            "--refine-steps",
            "1",
            "--no-progress",
            "--plant-option",
            "duration=5",
        ]
        for option in rng.choice(options, size=rng.integers(0, 3), replace=False):
            argv += ["--plant-option", str(option)]
        if rng.uniform() < 0.3:
            argv += ["--noise-seeds", str(rng.choice(["-1", "2", "x", "5000"]))]
        status = cli_control.main(argv)
        err = capsys.readouterr().err
        assert status in (0, 2), (argv, err)
        assert "Traceback" not in err


@pytest.mark.parametrize("seeds", [0, 3])
def test_loop_population_cost_is_each_members_cost(seeds):
    """The population innermost (the keys outside it) gives each member's cost, as
    ``SpaceCost.batch`` asks for it with the space's decoder."""
    from tuning import search_space
    from tuning.space_cost import SpaceCost

    plant = dyn.plants.make("tank", ["duration=3"])
    system, params = fj.io.load_fis(ROOT / "examples" / "tank.fis")
    cost = loop_cost(plant, system, noise_seeds=seeds, seed=2)
    space = search_space(system, params)
    rng = np.random.default_rng(0)
    population = space.lower + (space.upper - space.lower) * rng.uniform(
        size=(5, space.num_dims)
    ).astype(np.float32)
    batch = SpaceCost(space, cost).batch(population)
    each = [float(cost(space.decode(m))) for m in population]
    np.testing.assert_allclose(np.asarray(batch), each, rtol=1e-5)
    assert len(set(np.round(each, 7))) == len(each)  # the members differ
