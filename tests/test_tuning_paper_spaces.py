"""The paper's three decisions as search spaces: reference points decode to the
controllers they name, encode inverts decode, repair keeps bounds and order."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
from dynamics import controllers as dc
from tuning.paper import controllers as tc
from tuning.paper import spaces

NAMES = ("fuzzy", "sliding_mode", "fuzzy_type2")


def _same(a, b, atol=1e-5):
    la, lb = jax.tree.leaves(a), jax.tree.leaves(b)
    return len(la) == len(lb) and all(
        np.allclose(np.asarray(x), np.asarray(y), atol=atol)
        for x, y in zip(la, lb, strict=False)
    )


def _ordered(space, v):
    v = np.asarray(v)
    peaks_ok = np.all(np.diff(v[[4, 3, 0, 1, 2]]) >= 0) and np.all(np.diff(v[5:9]) >= 0)
    return bool(peaks_ok) if len(space.names) >= 9 else True


def test_reference_points_decode_to_the_controllers_they_name():
    flc = tc.spec("fuzzy").space()
    _, published = dc.paper_fuzzy()
    _, default = dc.paper_fuzzy(optimised=False)
    assert _same(flc.decode(flc.point("published")), published)
    assert _same(flc.decode(flc.point("default")), default)
    smc = tc.spec("sliding_mode").space()
    assert _same(smc.decode(smc.point("default")), dc.make("sliding_mode")[1])
    t2 = tc.spec("fuzzy_type2").space()
    assert _same(t2.decode(t2.point("published")), dc.make("fuzzy_type2")[1])
    _, even = dc.paper_fuzzy_type2(0.1, optimised=False)
    assert _same(t2.decode(t2.point("default")), even)
    assert not _same(t2.decode(t2.point("default")), dc.make("fuzzy_type2")[1])
    assert sorted(flc.points) == ["default", "published"]
    assert sorted(smc.points) == ["default"]
    np.testing.assert_allclose(
        flc.point("published"), fj.presets.PUBLISHED_VECTOR, rtol=1e-7
    )


@pytest.mark.parametrize("name", NAMES)
def test_repair_keeps_bounds_and_order_and_encode_inverts_decode(name):
    space = tc.spec(name).space()
    lo, hi = np.asarray(space.lower), np.asarray(space.upper)
    span = hi - lo
    x = jax.random.uniform(
        jax.random.key(1), (32, space.num_dims), minval=lo - 0.3 * span,
        maxval=hi + 0.3 * span,
    )  # fmt: skip
    y = jax.vmap(space.project)(x)
    assert np.all((np.asarray(y) >= lo) & (np.asarray(y) <= hi))
    for v in np.asarray(y):
        assert _ordered(space, v)
        assert space.contains(v)
        np.testing.assert_allclose(space.encode(space.decode(v)), v, atol=2e-4)
    # A repaired vector is a fixed point of the repair.
    np.testing.assert_array_equal(jax.vmap(space.project)(y), y)


@pytest.mark.parametrize("name", NAMES)
def test_the_cost_of_a_decision_is_the_cost_of_its_parameters(name):
    s = tc.spec(name)
    space, cost = s.problem(("straight",), duration=1.0)
    objective = s.objective(("straight",), duration=1.0)
    v = space.point("default")
    a = float(jax.jit(lambda c, p: c(p))(cost, space.decode(v)))
    b = float(jax.jit(lambda o, x: o(x))(objective, v))
    assert np.isfinite(a) and a == b
    if name == "fuzzy_type2":
        return  # a minute to compile; type-2 gradients: tests/test_type2.py
    grad = jax.grad(lambda x: cost(space.decode(x)))(jnp.asarray(v))
    assert np.all(np.isfinite(np.asarray(grad))) and np.any(np.asarray(grad) != 0)


def test_spaces_are_pytrees_compiled_once_per_layout():
    traces = []

    @jax.jit
    def decode(space, v):
        traces.append(1)
        return space.decode(v)

    for dtype in ("float32", "float32"):
        space = tc.spec("fuzzy").space(dtype)
        decode(space, space.point("default"))
    assert len(traces) == 1
    assert spaces.flc_space(dc.paper_fuzzy()[1]).repair is spaces.project_vector
