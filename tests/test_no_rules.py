"""Systems with no rules (a .fis saved before any rule was written): they load with
a warning, nothing fires, every output is its default (MATLAB's "no rules fired":
the middle of the range) with zero gradients, they save and load back, and the C
export refuses them by name."""

from __future__ import annotations

import dataclasses
import re

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from io_systems import HAND_WRITTEN_MAMDANI, HAND_WRITTEN_SUGENO

import fuzzyjax as fj
from fuzzyjax.io import fis as fisio
from fuzzyjax.io import fll as fllio


def _without_rules(text: str) -> str:
    text = text[: text.index("[Rules]") + len("[Rules]\n")]
    return re.sub(r"NumRules=\d+", "NumRules=0", text)


@pytest.mark.parametrize("text", [HAND_WRITTEN_MAMDANI, HAND_WRITTEN_SUGENO])
def test_a_file_without_rules_loads_with_a_warning(text):
    bare = _without_rules(text)
    with pytest.warns(fisio.FisWarning, match=r"bad\.fis, line \d+: .*has no rules"):
        system, params = fisio.loads(bare, "bad.fis")
    assert system.n_rules == 0 and system.tables.consequent.shape == (0, 1)
    x = np.random.default_rng(0).uniform(-2, 12, (64, 2)).astype(np.float32)
    x[0] = np.nan
    np.testing.assert_array_equal(np.asarray(fj.evaluate(system, params, x)), 15.0)
    assert fj.firing_strengths(system, params, x).shape == (64, 0)


def _systems():
    """The hand-written tipper as Mamdani (max and sum aggregation, with a default)
    and as Sugeno, every rule removed."""
    mamdani, _ = fisio.loads(HAND_WRITTEN_MAMDANI)
    sugeno, _ = fisio.loads(HAND_WRITTEN_SUGENO)
    return [
        dataclasses.replace(mamdani, rules=()),
        dataclasses.replace(mamdani, rules=(), aggregation="sum", defaults=(3.0,)),
        dataclasses.replace(sugeno, rules=()),
    ]


@pytest.mark.parametrize("system", _systems(), ids=["max", "sum-default", "sugeno"])
def test_every_output_is_its_default_with_zero_gradients(system):
    params = system.init_params()
    want = system.default_values()[0]
    x = jnp.asarray(np.random.default_rng(1).uniform(0, 10, (33, 2)), jnp.float32)
    np.testing.assert_array_equal(np.asarray(fj.evaluate(system, params, x)), want)
    prepared = fj.prepare(system, params)
    np.testing.assert_array_equal(np.asarray(fj.evaluate(system, prepared, x)), want)
    d_params, d_x = jax.grad(
        lambda p, x: fj.evaluate(system, p, x).sum(), argnums=(0, 1)
    )(params, x)
    for leaf in (*jax.tree.leaves(d_params), d_x):
        np.testing.assert_array_equal(np.asarray(leaf), 0.0)
    with jax.enable_x64(True):
        y = fj.evaluate(system, system.init_params(jnp.float64), np.asarray(x, float))
        assert y.dtype == jnp.float64
        np.testing.assert_array_equal(np.asarray(y), want)
    if system.kind == "mamdani":  # (interval type-2 inference is Mamdani)
        type2 = fj.Type2System(system)
        y2 = fj.evaluate_type2(type2, type2.init_params(params, 0.2), x)
        np.testing.assert_array_equal(np.asarray(y2), want)


@pytest.mark.parametrize("system", _systems(), ids=["max", "sum-default", "sugeno"])
def test_it_saves_and_loads_back_and_the_c_export_refuses_it(system, tmp_path):
    params = system.init_params()
    x = np.random.default_rng(2).uniform(0, 10, (20, 2)).astype(np.float32)
    want = np.asarray(fj.evaluate(system, params, x))
    if system.defaults is None:
        with pytest.warns(fisio.FisWarning, match="has no rules"):
            again = fisio.loads(fisio.dumps(system, params))
        np.testing.assert_array_equal(np.asarray(fj.evaluate(*again, x)), want)
    else:  # a .fis has no place for a default
        with pytest.raises(ValueError, match="has default 3"):
            fisio.dumps(system, params)
    again = fllio.loads(fllio.dumps(system, params))
    assert again[0].n_rules == 0
    np.testing.assert_array_equal(np.asarray(fj.evaluate(*again, x)), want)
    with pytest.raises(ValueError, match="cannot express a system without rules"):
        fj.io.save_c(system, params, tmp_path)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("defuzzifier", ["weighted_average", "weighted_sum"])
@pytest.mark.parametrize("activation", ["general", "highest", "proportional"])
def test_a_sugeno_output_that_no_rule_concludes_is_its_default(defuzzifier, activation):
    x = fj.Variable("x", (0, 1), (fj.Term("a", "triangle", (0, 0.5, 1)),))
    y = fj.Variable("y", (0, 1), (fj.Term("c", "constant", (0.3,)),))
    z = fj.Variable("z", (0, 4), (fj.Term("c", "constant", (0.7,)),))
    system = fj.FuzzySystem(
        (x,),
        (y, z),
        ("if x is a then y is c",),
        kind="sugeno",
        defuzzifier=defuzzifier,
        activation=activation,
    )
    got = fj.evaluate(system, system.init_params(), jnp.array([[0.5], [0.25]]))
    want_y = 0.3 if defuzzifier == "weighted_average" else [0.3, 0.15]
    if activation == "proportional":  # one rule: its strength over their sum, 1
        want_y = 0.3
    np.testing.assert_allclose(np.asarray(got[:, 0]), want_y, rtol=1e-6)
    np.testing.assert_array_equal(np.asarray(got[:, 1]), 2.0)


def test_a_command_names_the_warning_in_one_line(tmp_path, capsys):
    from tuning import cli_common

    path = tmp_path / "bare.fis"
    text = _without_rules(HAND_WRITTEN_MAMDANI)
    path.write_text(text)
    line = text.splitlines().index("[Rules]") + 1
    loaded = []
    status = cli_common.guarded(
        "prog", lambda argv: loaded.append(cli_common.load_system(argv)), str(path)
    )
    assert status == 0 and loaded[0][0].n_rules == 0
    err = capsys.readouterr().err
    assert err == (
        f"prog: warning: {path}, line {line}: the system has no rules: every "
        "output is the middle of its range\n"
    )
