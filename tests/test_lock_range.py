"""Variables that lock their range (``Variable.lock_range``, fuzzylite's
``lock-range: true``): inputs are clipped to their universe before anything reads
them, outputs (defaults and kept previous values included) after they are
computed; NaN stays NaN. Checked against the clipping done by hand, against
pyfuzzylite on the .fll that ``save_fll`` writes, and the .fis writer refuses it."""

from __future__ import annotations

import dataclasses

import fuzzylite as fl
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
from fuzzyjax.io import fis as fisio
from fuzzyjax.io import fll as fllio


def _locked(system, inputs=True, outputs=True):
    def lock(variables, on):
        return tuple(dataclasses.replace(v, lock_range=on) for v in variables)

    return dataclasses.replace(
        system,
        inputs=lock(system.inputs, inputs),
        outputs=lock(system.outputs, outputs),
    )


def _sugeno():
    """A Sugeno system whose linear consequent leaves its output's range."""
    x = fj.Variable(
        "x",
        (0.0, 1.0),
        (
            fj.Term("lo", "triangle", (-1.0, 0.0, 1.0)),
            fj.Term("hi", "ramp", (0.0, 1.0)),
        ),
    )
    y = fj.Variable(
        "y",
        (0.0, 2.0),
        (fj.Term("c", "constant", (0.5,)), fj.Term("l", "linear", (4.0, -1.0))),
    )
    return fj.FuzzySystem(
        (x,),
        (y,),
        ("if x is lo then y is c", "if x is hi then y is l"),
        kind="sugeno",
        defuzzifier="weighted_average",
    )


def test_inputs_are_clipped_before_their_terms_and_consequents_read_them():
    system = _locked(_sugeno(), outputs=False)
    params = system.init_params()
    x = jnp.array([[-3.0], [0.25], [7.0], [jnp.inf], [-jnp.inf], [jnp.nan]])
    clipped = jnp.array([[0.0], [0.25], [1.0], [1.0], [0.0], [jnp.nan]])
    free = _sugeno()
    np.testing.assert_array_equal(
        np.asarray(fj.evaluate(system, params, x)),
        np.asarray(fj.evaluate(free, params, clipped)),
    )
    np.testing.assert_array_equal(
        np.asarray(fj.firing_strengths(system, params, x)),
        np.asarray(fj.firing_strengths(free, params, clipped)),
    )
    # unlocked, the linear consequent reads 7: 4 * 7 - 1 = 27
    assert float(fj.evaluate(free, params, x[2:3])[0, 0]) == pytest.approx(27.0)
    g = jax.grad(lambda x: fj.evaluate(system, params, x).sum())(x[:3])
    np.testing.assert_array_equal(np.asarray(g)[[0, 2]], 0.0)  # outside: flat
    assert np.isfinite(np.asarray(g)).all() and float(g[1, 0]) != 0.0


def test_outputs_and_defaults_are_clipped_after_they_are_computed():
    system = _locked(_sugeno(), inputs=False)
    params = system.init_params()
    x = jnp.array([[0.9], [7.0], [0.1]])
    free = np.asarray(fj.evaluate(_sugeno(), params, x))
    assert free[1, 0] > 2.0  # beyond the range unlocked
    np.testing.assert_allclose(
        np.asarray(fj.evaluate(system, params, x)), np.clip(free, 0.0, 2.0)
    )
    # a Mamdani default outside the range, and nothing firing: the bound
    mamdani = fj.FuzzySystem(
        (fj.Variable("x", (0, 1), (fj.Term("a", "triangle", (0, 0.2, 0.4)),)),),
        (
            fj.Variable(
                "y", (0, 1), (fj.Term("b", "triangle", (0, 0.5, 1)),), lock_range=True
            ),
        ),
        ("if x is a then y is b",),
        defaults=(5.0,),
    )
    y = fj.evaluate(mamdani, mamdani.init_params(), jnp.array([[0.9], [0.2]]))
    np.testing.assert_allclose(np.asarray(y[:, 0]), [1.0, 0.5], atol=1e-6)


def test_a_kept_previous_value_is_the_clipped_one():
    base = _locked(_sugeno(), inputs=False)
    system = dataclasses.replace(base, lock_previous=(True,))
    x = jnp.array([[7.0], [jnp.nan], [0.5]])  # the NaN row fires nothing: kept
    y = np.asarray(fj.evaluate_sequence(system, system.init_params(), x))
    assert y[0, 0] == y[1, 0] == 2.0


def test_save_fll_writes_it_and_fuzzylite_agrees(tmp_path):
    system = _locked(_sugeno())
    params = system.init_params(jnp.float64)
    text = fllio.dumps(system, params)
    assert text.count("lock-range: true") == 2
    again, _ = fllio.loads(text)
    assert [v.lock_range for v in (*again.inputs, *again.outputs)] == [True, True]
    engine = fl.FllImporter().from_string(text)
    xs = np.array([-3.0, 0.0, 0.3, 0.9, 1.0, 7.0, 1e9])
    want = []
    for value in xs:
        engine.input_variable("x").value = float(value)
        engine.process()
        want.append(engine.output_variable("y").value)
    with jax.enable_x64(True):
        got = np.asarray(fj.evaluate(again, params, jnp.asarray(xs[:, None])))
    np.testing.assert_allclose(got[:, 0], want, rtol=0, atol=1e-12)


def test_save_fis_refuses_it_by_name():
    system = _locked(_sugeno(), outputs=False)
    with pytest.raises(ValueError, match="variable 'x' locks its range"):
        fisio.dumps(system, system.init_params())
    with pytest.raises(ValueError, match="lock_range True is not a bool|not a bool"):
        fj.Variable("x", (0, 1), (), lock_range="yes")
