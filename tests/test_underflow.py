"""Mamdani rows whose every rule fires below float32's range (narrow Gaussian inputs)
get the output MATLAB's doubles give (``fuzzyjax.underflow``), against the
MATLAB-semantics reference (``tests/matlab_reference.py``, numpy doubles)."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from matlab_reference import evalfis, read

import fuzzyjax as fj
from fuzzyjax import underflow
from fuzzyjax.io import fis as fisio


def narrow_system(
    and_method="min",
    implication="min",
    aggregation="max",
    width=0.01,
    connective="and",
    **kw,
):
    """Two inputs of narrow Gaussians (sigma ``width`` and more on [0, 1]), one
    triangle output of four sets: between the centres every degree is far below
    float32's range. ``connective="or"`` makes the first and third rules OR rules
    (max OR)."""

    def gaussians(name):
        return fj.Variable(
            name,
            (0.0, 1.0),
            tuple(
                fj.Term(t, "gaussian", (c, width * (1.0 + 0.4 * k)))
                for k, (t, c) in enumerate(zip("abc", (0.2, 0.5, 0.8), strict=True))
            ),
        )

    out = fj.Variable(
        "y",
        (0.0, 1.0),
        tuple(
            fj.Term(t, "triangle", (c - 0.125, c, c + 0.125))
            for t, c in zip("ABCD", (0.125, 0.375, 0.625, 0.875), strict=True)
        ),
    )
    rules = [
        fj.parse_rule(text)
        for text in (
            f"if x1 is a {connective} x2 is c then y is A",
            "if x1 is b and x2 is b then y is B",
            f"if x1 is c {connective} x2 is a then y is D",
            "if x1 is c and x2 is c then y is C",
            "if x1 is a and x2 is a then y is D",
        )
    ]
    return fj.FuzzySystem(
        (gaussians("x1"), gaussians("x2")),
        (out,),
        rules,
        and_method=and_method,
        implication=implication,
        aggregation=aggregation,
        resolution=101,
        **kw,
    )


ROWS = np.random.default_rng(0).uniform(0, 1, (200, 2))


def reference(system, x):
    with jax.enable_x64(True):
        text = fisio.dumps(system, system.init_params(jnp.float64))
    return evalfis(read(text), x)


def underflowed(system, x):
    """Rows where every rule fires below float32's range but above double's."""
    with jax.enable_x64(True):
        s = np.asarray(fj.firing_strengths(system, system.init_params(), x))
    top = s.max(-1)
    return (top > 0) & (top < 1e-40)


@pytest.mark.parametrize(
    "operators",
    [
        dict(),
        dict(implication="product"),
        dict(aggregation="sum"),
        dict(aggregation="probor", implication="product"),
        dict(and_method="product"),
        dict(defuzzifier="mom"),
        dict(defuzzifier="lom"),
        dict(connective="or"),  # (an OR rule's log: its clauses' largest)
        dict(connective="or", and_method="product", implication="product"),
    ],
    ids=lambda d: "-".join(d.values()) or "min-min-max",
)
def test_rows_below_float32s_range_get_matlabs_double_outputs(operators):
    # (Not the bisector: where sets clipped at 1e-80 and 1e-112 make a flat top
    # whose half falls on a sample only up to 1e-32 of it, the reference's exactly
    # rounded areas and doubles' running sums break the tie apart.)
    system = narrow_system(**operators)
    x = ROWS  # (an OR rule fires above float32's range more often: more rows)
    if operators.get("connective") == "or":
        x = np.random.default_rng(1).uniform(0, 1, (2000, 2))
    low = underflowed(system, x)
    assert low.sum() >= 40  # the case is there
    want = reference(system, x)
    got = np.asarray(fj.evaluate(system, system.init_params(), x.astype(np.float32)))
    np.testing.assert_allclose(got, want, atol=2e-5)
    with jax.enable_x64(True):
        got64 = fj.evaluate(system, system.init_params(jnp.float64), x)
    np.testing.assert_allclose(np.asarray(got64), want, atol=1e-12)
    # Without the log-space rows float32 gives the default, 0.5, there.
    assert np.abs(want[low, 0] - 0.5).max() > 0.2


def test_below_doubles_range_nothing_fires_as_in_matlab():
    """A rule whose strength is below the smallest positive double does not fire,
    as in MATLAB: such rows keep the default."""
    system = narrow_system(width=0.005)
    far = np.array([[0.0, 0.0], [0.02, 0.0], [0.0, 0.02]])
    with jax.enable_x64(True):
        logs = fj.log_firing.log_strengths(
            system, system.init_params().inputs, jnp.ones(5), jnp.asarray(far), "min"
        )[0]
    assert np.asarray(logs).max() < underflow.FLOOR
    np.testing.assert_array_equal(reference(system, far), 0.5)
    got = fj.evaluate(system, system.init_params(), far.astype(np.float32))
    np.testing.assert_array_equal(np.asarray(got), 0.5)


def test_other_rows_are_bit_identical_to_the_outputs_own_path(monkeypatch):
    system = narrow_system()
    params = system.init_params()
    x = jnp.asarray(ROWS, jnp.float32)
    with_branch = np.asarray(fj.evaluate(system, params, x))
    monkeypatch.setattr(underflow, "applies", lambda *args: False)
    jax.clear_caches()  # (the compiled program without the branch)
    without = np.asarray(fj.evaluate(system, params, x))
    jax.clear_caches()
    top = np.asarray(fj.firing_strengths(system, params, x)).max(-1)
    taken = top < np.finfo(np.float32).tiny * underflow.THRESHOLD
    np.testing.assert_array_equal(with_branch[~taken], without[~taken])
    # Without the branch: the default where nothing fires in float32, and not MATLAB
    np.testing.assert_array_equal(without[top == 0], 0.5)
    assert (top == 0).sum() >= 40 and (with_branch[top == 0] != 0.5).sum() >= 40


def test_static_reach():
    assert underflow.applies(narrow_system(), 0)
    paper, _ = fj.presets.paper_controller()
    assert not underflow.applies(paper, 0)  # (triangles: no degree underflows)
    assert not underflow.applies(narrow_system(activation="proportional"), 0)
    # product AND, product implication and max: the activations are already taken
    # relative to their largest (fuzzyjax.log_firing)
    assert not underflow.applies(
        narrow_system(and_method="product", implication="product"), 0
    )


def test_gradients_stay_finite_and_vmap_matches_a_loop():
    system = narrow_system()
    params = system.init_params()
    x = jnp.asarray(ROWS[:64], jnp.float32)

    def loss(p):
        return jnp.sum(fj.evaluate(system, p, x, closed_form=True) ** 2)

    grads = jax.grad(loss)(params)
    assert all(bool(jnp.all(jnp.isfinite(g))) for g in jax.tree.leaves(grads))
    # Parameters batched under vmap: one branch for the batch, row by row the same.
    shifted = [
        params._replace(inputs=jax.tree.map(lambda a, s=s: a + s, params.inputs))
        for s in (0.0, 1e-3, -2e-3)
    ]
    stacked = jax.tree.map(lambda *a: jnp.stack(a), *shifted)
    batched = jax.vmap(lambda p: fj.evaluate(system, p, x, closed_form=True))(stacked)
    for k, p in enumerate(shifted):
        one = fj.evaluate(system, p, x, closed_form=True)
        np.testing.assert_allclose(np.asarray(batched[k]), np.asarray(one), atol=1e-6)


def test_the_branch_is_there_only_where_a_rule_may_fire_that_low():
    """Decided from the system's parameters on the inputs' universes: Gaussians
    wide for their universe never fire below float32's range (no branch to
    compile); in float64 the bound is exp(-691)."""
    assert not underflow.applies(narrow_system(width=0.1), 0)  # (5 sigma: -12.5)
    assert underflow.applies(narrow_system(width=0.05), 0)  # (16 sigma: -128)
    assert not underflow.applies(narrow_system(width=0.05), 0, np.float64)
    assert underflow.applies(narrow_system(width=0.01), 0, np.float64)
    # product AND adds the clauses' logs: two clauses of -50 make -100
    assert not underflow.applies(narrow_system(width=0.07), 0)
    assert underflow.applies(narrow_system(width=0.07, and_method="product"), 0)
