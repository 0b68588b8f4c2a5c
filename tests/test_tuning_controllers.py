"""``python -m tuning --controller sliding_mode | fuzzy_type2``: small runs, bad
combinations, and the decision <-> parameters mappings."""

import csv
import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from dynamics import controllers as dc
from tuning.paper import command as cli
from tuning.paper import controllers as tc
from tuning.paper import spaces as ts

# Small: 2 paths of 5 s, 8 particles, 2 iterations. The type-2 run skips refinement
# and the noisy evaluation to keep its compile time down.
SMALL = [
    "--paths",
    "straight,circular",
    "--duration",
    "5",
    "--particles",
    "8",
    "--iterations",
    "2",
    "--no-progress",
]
EXTRA = {
    "sliding_mode": ["--refine-steps", "2", "--eval-noise-seeds", "2"],
    "fuzzy_type2": ["--refine-steps", "0", "--eval-noise-seeds", "0"],
}


@pytest.mark.parametrize("controller", ["sliding_mode", "fuzzy_type2"])
def test_small_run(controller, tmp_path):
    record = cli.run(
        ["--controller", controller, *SMALL, *EXTRA[controller], "--out", str(tmp_path)]
    )
    for name in ("best.json", "history.csv", "summary.md", "convergence.png"):
        assert (tmp_path / name).is_file() and (tmp_path / name).stat().st_size > 0
    assert not (tmp_path / "tuned.fis").exists()
    best = json.loads((tmp_path / "best.json").read_text())
    space = tc.spec(controller).space()
    assert best["controller"] == controller
    vector = np.array(best["vector"])
    assert vector.shape == (len(space.names),)
    assert list(best["names"]) == list(space.names)
    assert np.all(vector >= np.array(space.lower)) and np.all(
        vector <= np.array(space.upper)
    )
    # The swarm starts at the default, so the tuned cost is never worse on the
    # training objective.
    plain = record["summary"]["plain"]
    assert plain["tuned"].mean() <= plain["default"].mean() + 1e-7
    assert best["cost"] == pytest.approx(plain["tuned"].mean(), rel=1e-4)
    with open(tmp_path / "history.csv") as f:
        stages = {row["stage"] for row in csv.DictReader(f)}
    assert stages == {"pso", "refine"}
    summary = (tmp_path / "summary.md").read_text()
    assert "No .fis / .fll export" in summary and "| mean |" in summary


def test_ga_refused(capsys, tmp_path):
    code = cli.main(["--controller", "sliding_mode", "--ga", "--out", str(tmp_path)])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and "--ga" in err and "sliding_mode" in err


def test_resume_checks_controller(tmp_path):
    cli.run(["--controller", "sliding_mode", *SMALL, "--refine-steps", "0",
             "--eval-noise-seeds", "0", "--out", str(tmp_path)])  # fmt: skip
    with pytest.raises(cli.UsageError, match="--controller"):
        cli.run([*SMALL, "--resume", "--out", str(tmp_path)])


def test_smc_mapping_round_trips():
    _, default = dc.make("sliding_mode")
    decode = ts.SMCDecoder(default)
    assert all(
        bool(jnp.allclose(a, b))
        for a, b in zip(
            jax.tree.leaves(decode(jnp.zeros(7))), jax.tree.leaves(default), strict=True
        )
    )
    x = jax.random.uniform(jax.random.key(0), (7,), minval=-1.0, maxval=1.0)
    params = decode(x)
    assert all(float(getattr(params, k)) > 0 for k in ts.SMC_NAMES)
    np.testing.assert_allclose(ts.smc_vector(params), x, atol=1e-5)
    # Outside the box: clipped to a tenth / ten times the default.
    far = decode(jnp.full(7, 5.0))
    np.testing.assert_allclose(float(far.k_along), 50.0, rtol=1e-5)


def test_type2_mapping_round_trips():
    _, published = dc.make("fuzzy_type2", footprint=0.1)
    decode = ts.Type2Decoder(published)
    x = jnp.asarray(ts.TYPE2_PUBLISHED_VECTOR, jnp.float32)
    assert all(
        bool(jnp.allclose(a, b, atol=1e-5))
        for a, b in zip(
            jax.tree.leaves(decode(x)), jax.tree.leaves(published), strict=True
        )
    )
    y = ts.type2_project(
        jnp.asarray([10.0, -20.0, 170.0, -90.0, -150.0, 30.0, 5.0, 60.0, 90.0, 80.0])
    )
    assert float(y[9]) == 50.0  # footprint clipped to 0.5
    np.testing.assert_allclose(ts.type2_vector(decode(y)), y, atol=1e-4)
    for f in decode(y).fuzzy.footprint.values():
        assert float(f) == pytest.approx(0.5)


def test_type2_tuned_as_the_experiment_evaluates_it():
    """The swarm tunes the type-2 FLC with the type reduction that the experiment's
    type-2 rows evaluate it with (the published-peaks row and the tuned one)."""
    from tuning.paper import experiment

    tuned = tc.spec("fuzzy_type2").make(None)[0].system
    vector = [*ts.TYPE2_PUBLISHED_VECTOR]
    rows, *_ = experiment.entries(
        {"tuning": {"vector": vector[:9]}, "tuning_type2": {"vector": vector}}
    )
    evaluated = {r.key: r.controller.system for r in rows if r.key.startswith("type2")}
    assert set(evaluated) == {"type2_flc", "type2_tuned"}
    assert tuned.type_reduction == ts.TYPE2_REDUCTION == "exhaustive"
    assert all(s.type_reduction == tuned.type_reduction for s in evaluated.values())
