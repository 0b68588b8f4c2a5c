"""``fuzzyjax.prepare``: the output sets sampled once, for the many evaluations of a
closed loop. The outputs must be ``evaluate``'s bit for bit, the gradients its own,
and the closed loop, which prepares its fuzzy controllers' parameters before its
steps, must give the rollouts and gradients of a controller that does not."""

from dataclasses import dataclass
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import dynamics as dyn
import fuzzyjax as fj
from fuzzyjax import presets

EXAMPLES = Path(__file__).resolve().parents[2] / "shared/oracles/fuzzylite-examples"


def systems():
    """The paper controller; a Mamdani file with every shape (grid path only); a
    Sugeno one (nothing to sample)."""
    out = [("paper", *presets.paper_controller())]
    for name in ("mamdani/AllTerms.fll", "takagi-sugeno/SimpleDimmer.fll"):
        path = EXAMPLES / name
        if path.exists():
            out.append((name, *fj.io.load_fll(path)))
    return out


def inputs(system, n, seed=0, dtype=jnp.float32):
    rng = np.random.default_rng(seed)
    lo, hi = (np.array([v.universe[k] for v in system.inputs]) for k in (0, 1))
    span = hi - lo
    return jnp.asarray(
        rng.uniform(lo - 0.1 * span, hi + 0.1 * span, (n, lo.size)), dtype
    )


@pytest.mark.parametrize("case", systems(), ids=lambda c: c[0])
@pytest.mark.parametrize("closed_form", [None, True, False])
def test_prepared_outputs_are_evaluates_bit_for_bit(case, closed_form):
    _, system, params = case
    x = inputs(system, 600)  # above CLOSED_FORM_ROWS: None takes the closed form
    prepared = fj.prepare(system, params)
    assert isinstance(prepared, fj.Prepared)
    kinds = {d is None for d in prepared.degrees}
    assert kinds == {system.kind != "mamdani"}
    plain = fj.evaluate(system, params, x, closed_form=closed_form)
    np.testing.assert_array_equal(
        fj.evaluate(system, prepared, x, closed_form=closed_form), plain
    )


def test_prepared_in_another_dtype_is_sampled_again():
    system, params = presets.paper_controller()
    prepared = fj.prepare(system, params)  # float32 degrees
    # degrees that would be wrong if they were used: they must not be
    wrong = prepared._replace(degrees=tuple(d * 0.5 for d in prepared.degrees))
    with jax.enable_x64():
        x = inputs(system, 50, dtype=jnp.float64)
        got = fj.evaluate(system, wrong, x)
        assert got.dtype == jnp.float64
        np.testing.assert_array_equal(got, fj.evaluate(system, params, x))
    x = inputs(system, 50)
    assert (
        np.abs(np.asarray(fj.evaluate(system, wrong, x) - got.astype(x.dtype))).max()
        > 0
    )


@pytest.mark.parametrize("closed_form", [True, False])
def test_gradients_through_prepare_are_evaluates(closed_form):
    system, params = presets.paper_controller()
    x = inputs(system, 64, seed=3)

    def loss(p, prepare):
        q = fj.prepare(system, p) if prepare else p
        return jnp.sum(fj.evaluate(system, q, x, closed_form=closed_form) ** 2)

    want = jax.grad(loss)(params, False)
    got = jax.grad(loss)(params, True)
    for g, w in zip(jax.tree.leaves(got), jax.tree.leaves(want), strict=True):
        assert np.all(np.isfinite(np.asarray(g)))
        np.testing.assert_allclose(g, w, rtol=2e-5, atol=1e-6 * np.abs(w).max())
    assert max(float(jnp.abs(g).max()) for g in jax.tree.leaves(want.outputs)) > 0


@dataclass(frozen=True)
class Unprepared:
    """A controller that evaluates the wrapped one without ``prepare``."""

    inner: object

    def __call__(self, params, robot, pose, reference):
        return self.inner(params, robot, pose, reference)


jax.tree_util.register_static(Unprepared)


@pytest.mark.parametrize("name", ["fuzzy", "sliding_mode", "fuzzy_type2"])
def test_closed_loop_prepares_without_changing_the_rollout(name):
    controller, params = dyn.controllers.make(name)
    assert hasattr(controller, "prepare")
    path = dyn.paths.paper_paths()["lissajous"]

    def cost(c, p):
        return dyn.rollout_cost(c, p, path)

    np.testing.assert_array_equal(
        jax.jit(cost, static_argnums=0)(controller, params),
        jax.jit(cost, static_argnums=0)(Unprepared(controller), params),
    )
    grad = jax.jit(jax.grad(cost, argnums=1), static_argnums=0)
    got, want = grad(controller, params), grad(Unprepared(controller), params)
    for g, w in zip(jax.tree.leaves(got), jax.tree.leaves(want), strict=True):
        np.testing.assert_allclose(g, w, rtol=1e-4, atol=1e-5 * np.abs(w).max())


@pytest.mark.parametrize("method", ["km", "exhaustive"])
def test_type2_prepared_is_evaluate_type2_bit_for_bit(method):
    system, params = fj.paper_controller_type2(0.2, type_reduction=method)
    x = inputs(system.base, 300, seed=5)
    prepared = fj.prepare(system, params)
    assert isinstance(prepared, fj.type2.Type2Prepared)
    np.testing.assert_array_equal(
        fj.evaluate_type2(system, prepared, x), fj.evaluate_type2(system, params, x)
    )
    got, want = fj.type_reduce(system, prepared, x), fj.type_reduce(system, params, x)
    for g, w in zip(got, want, strict=True):
        np.testing.assert_array_equal(g, w)

    def loss(p, prepare):
        q = fj.prepare(system, p) if prepare else p
        return jnp.sum(fj.evaluate_type2(system, q, x[:40]) ** 2)

    want = jax.grad(loss)(params, False)
    got = jax.grad(loss)(params, True)
    for g, w in zip(jax.tree.leaves(got), jax.tree.leaves(want), strict=True):
        np.testing.assert_allclose(g, w, rtol=2e-5, atol=1e-6 * np.abs(w).max())
    # bounds that would be wrong if they were used in another dtype
    wrong = prepared._replace(
        bounds=tuple((lo * 0.5, hi) for lo, hi in prepared.bounds)
    )
    with jax.enable_x64():
        x64 = inputs(system.base, 20, dtype=jnp.float64)
        np.testing.assert_array_equal(
            fj.evaluate_type2(system, wrong, x64),
            fj.evaluate_type2(system, params, x64),
        )
