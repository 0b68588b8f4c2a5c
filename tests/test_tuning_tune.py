"""tune(): recovery of known systems, kill and resume, checkpoints, keep-best, GA."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
import tuning
from tuning import checkpoint

T = fj.Term


def mamdani():
    """Two inputs, three triangles each, nine rules, one output of three triangles."""
    inputs = tuple(
        fj.Variable(
            name,
            (-1.0, 1.0),
            (
                T("N", "triangle", (-2.0, -1.0, 0.0)),
                T("Z", "triangle", (-1.0, 0.0, 1.0)),
                T("P", "triangle", (0.0, 1.0, 2.0)),
            ),
        )
        for name in ("a", "b")
    )
    out = fj.Variable(
        "y",
        (0.0, 10.0),
        (
            T("L", "triangle", (-5.0, 0.0, 5.0)),
            T("M", "triangle", (0.0, 5.0, 10.0)),
            T("H", "triangle", (5.0, 10.0, 15.0)),
        ),
    )
    names = ("N", "Z", "P")
    rules = [
        f"if a is {p} and b is {q} then y is {('L', 'M', 'H')[min(i + j, 2)]}"
        for i, p in enumerate(names)
        for j, q in enumerate(names)
    ]
    return fj.FuzzySystem(inputs, (out,), rules, resolution=101)


def sugeno():
    inputs = tuple(
        fj.Variable(
            name,
            (-1.0, 1.0),
            (T("N", "gaussian", (-1.0, 0.6)), T("P", "gaussian", (1.0, 0.6))),
        )
        for name in ("a", "b")
    )
    out = fj.Variable(
        "y",
        (-3.0, 3.0),
        (
            T("k0", "linear", (1.0, 0.5, 0.0)),
            T("k1", "linear", (-0.5, 1.0, 1.0)),
            T("k2", "constant", (-1.0,)),
        ),
    )
    rules = [
        "if a is N and b is N then y is k0",
        "if a is N and b is P then y is k1",
        "if a is P and b is N then y is k2",
        "if a is P and b is P then y is k0",
    ]
    return fj.FuzzySystem(
        inputs, (out,), rules, kind="sugeno", defuzzifier="weighted_average"
    )


def perturbed(system, scale, seed=0):
    """The system's parameters, every searchable coordinate moved by ``scale`` of its
    range (the order kept: the move is made in the search space)."""
    space = tuning.search_space(system, vary=("inputs", "outputs"))
    rng = np.random.default_rng(seed)
    v = np.asarray(space.point("initial"))
    span = np.asarray(space.upper - space.lower)
    v = np.clip(
        v + scale * span * rng.choice([-1, 1], v.shape), space.lower, space.upper
    )
    return space.decode(jnp.asarray(v))


def samples(n=200, seed=1):
    return np.random.default_rng(seed).uniform(-1, 1, (n, 2))


@pytest.mark.parametrize(("make", "scale"), [(mamdani, 0.04), (sugeno, 0.05)])
def test_tune_recovers_a_known_system_from_a_perturbed_copy(make, scale):
    system = make()
    x = samples()
    y = np.asarray(fj.evaluate(system, system.init_params(), jnp.asarray(x)))
    start = perturbed(system, scale)
    cost = tuning.data_cost(system, x, y)
    space = tuning.search_space(system, start, vary=("inputs", "outputs"))
    result = tuning.tune(
        space, cost, key=0, particles=16, iterations=4, refine_steps=300
    )
    assert result.initial_cost > 1e-2
    assert result.cost < 0.15 * result.initial_cost
    assert result.cost == pytest.approx(float(cost(result.params)), rel=1e-4)
    assert result.refine_gain > 0
    assert [row[0] for row in result.history].count("refine") == 301
    r = result.refinement
    assert r["start_cost"] == result.pso_cost and r["cost"] == result.cost
    assert r["gain_percent"] == pytest.approx(100 * (1 - result.cost / result.pso_cost))
    assert 0 < r["steps_taken"] <= 300 and r["best_step"] == result.refine_best_step
    assert np.isfinite(r["start_grad_norm"]) and r["start_grad_norm"] > 0
    assert r["seconds"] > 0


def test_a_refinement_that_cannot_gain_stops_early():
    system = mamdani()
    space = tuning.search_space(system)

    def flat(params):  # depends on the parameters, never changes with them
        return 1.0 + 0.0 * sum(jnp.sum(v) for v in jax.tree.leaves(params))

    result = tuning.tune(
        space,
        flat,
        key=0,
        particles=4,
        iterations=1,
        refine_steps=50,
        refine_patience=5,
    )
    r = result.refinement
    assert r["steps_taken"] == 6  # the first update sets the best, five idle ones
    assert r["gain"] == 0 and r["start_grad_norm"] == 0
    with pytest.raises(ValueError, match="refine_patience"):
        tuning.tune(space, flat, key=0, refine_patience=0)


def small_run(tmp_path=None, **kwargs):
    system = mamdani()
    x = samples(60)
    y = np.asarray(fj.evaluate(system, perturbed(system, 0.05), jnp.asarray(x)))
    space = tuning.search_space(system)
    options = dict(key=3, particles=8, iterations=6, refine_steps=5, chunk=2)
    options.update(kwargs)
    if tmp_path is not None:
        options["checkpoint"] = tmp_path / "run.npz"
    return space, tuning.data_cost(system, x, y), options


class Killed(Exception):
    pass


def test_kill_and_resume_equals_an_uninterrupted_run(tmp_path):
    space, cost, options = small_run(tmp_path)
    whole = tuning.tune(space, cost, **{**options, "checkpoint": None})

    def kill(stage, done, total, best):
        if stage == "pso" and done == 4:
            raise Killed

    with pytest.raises(Killed):
        tuning.tune(space, cost, **options, progress=kill)
    _, header = checkpoint.load(tmp_path / "run.npz")
    assert header["stage"] == "pso" and header["iteration"] == 4
    resumed = tuning.tune(space, cost, **options, resume=True)
    np.testing.assert_array_equal(resumed.vector, whole.vector)
    assert resumed.cost == whole.cost
    assert [r[2] for r in resumed.history] == [r[2] for r in whole.history]
    # a finished run resumes to the same result without searching again
    seen = []
    again = tuning.tune(
        space, cost, **options, resume=True, progress=lambda *a: seen.append(a[0])
    )
    np.testing.assert_array_equal(again.vector, whole.vector)
    assert seen == ["refine"]


def test_checkpoints_are_validated(tmp_path):
    space, cost, options = small_run(tmp_path)
    tuning.tune(space, cost, **options)
    path = tmp_path / "run.npz"
    arrays, header = checkpoint.load(path)
    bad = [
        ("pso.position", arrays["pso.position"][:3], "shape"),
        ("pso.velocity", arrays["pso.velocity"].astype(np.float16), "dtype"),
        ("pso.iteration", np.asarray(-3, np.int32), "iteration -3"),
        ("refine.vector", arrays["refine.vector"] * np.nan, "NaN"),
    ]
    for name, value, message in bad:
        checkpoint.save(path, {**arrays, name: value}, header)
        with pytest.raises(checkpoint.CheckpointError, match=message):
            tuning.tune(space, cost, **options, resume=True)
    checkpoint.save(path, arrays, header)
    with pytest.raises(checkpoint.CheckpointError, match="another run"):
        tuning.tune(space, cost, **{**options, "iterations": 8}, resume=True)
    leftovers = [p.name for p in tmp_path.iterdir() if p.name != "run.npz"]
    assert leftovers == []


def test_nan_costs_never_become_the_best_and_the_result_never_worsens():
    space, cost, options = small_run()

    def nan_cost(params):
        value = cost(params)
        # NaN for half of the space: where the first coordinate's term moved right
        return jnp.where(params.inputs["a"]["N"][1] > -1.0, jnp.nan, value)

    result = tuning.tune(space, nan_cost, **options)
    assert np.isfinite(result.cost)
    assert result.cost <= result.initial_cost
    assert float(result.params.inputs["a"]["N"][1]) <= -1.0


def test_ga_stage_keeps_the_best_rule_base():
    space, cost, options = small_run()
    search = tuning.RuleSearch(population=8, generations=4, penalty=1e-4)
    result = tuning.tune(space, cost, **options, ga=search)
    ga = result.ga
    assert ga.fitness <= ga.seed_fitness
    assert ga.system.n_rules == int(np.sum(np.any(ga.chromosome.reshape(9, 3), 1)))
    assert ga.cost == pytest.approx(ga.fitness - 1e-4 * ga.system.n_rules, abs=1e-5)
    assert [r[0] for r in result.history].count("ga") == 4
    assert ga.holes == tuning.rulebase.holes(ga.system, ga.params)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"strategy": "annealing"}, "strategy"),
        ({"particles": 0}, "particles"),
        ({"iterations": -1}, "iterations"),
        ({"chunk": 0}, "chunk"),
    ],
)
def test_bad_settings_are_refused(kwargs, message):
    space, cost, options = small_run()
    with pytest.raises(ValueError, match=message):
        tuning.tune(space, cost, **{**options, **kwargs})


def test_data_cost_is_the_scaled_rmse_and_split_checks_rows():
    system = mamdani()
    x = samples(10)
    y = np.asarray(fj.evaluate(system, system.init_params(), jnp.asarray(x)))
    cost = tuning.data_cost(system, x, y + 2.0)
    assert float(cost(system.init_params())) == pytest.approx(2.0 / 10.0, rel=1e-5)
    (xt, yt), (xv, yv) = tuning.split(x, y, 0.2, jax.random.key(0))
    assert xt.shape == (8, 2) and xv.shape == (2, 2)
    assert sorted(map(tuple, np.vstack([xt, xv]))) == sorted(map(tuple, x))
    with pytest.raises(ValueError, match="too few"):
        tuning.split(x[:1], y[:1], 0.2, jax.random.key(0))
    with pytest.raises(ValueError, match="row 3 column 1 is not finite"):
        tuning.data_cost(
            system, np.where(np.arange(20).reshape(10, 2) == 7, np.nan, x), y
        )
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        tuning.data_cost(system, x[:, :1], y)
