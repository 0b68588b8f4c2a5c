"""fuzzylite's Triangle and Trapezoid with vertices out of order
(``fuzzyjax.unordered``): the values pyfuzzylite computes, finite gradients, and the
files that hold them
(``load_fll`` keeps fuzzylite's meaning, ``save_fll`` writes them back, ``save_fis``
refuses them)."""

import functools

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from test_io_fll import HAND_WRITTEN

import fuzzyjax as fj
from fuzzyjax.io import fll as fllio
from fuzzyjax.unordered import unordered_trapezoid, unordered_triangle

fl = pytest.importorskip("fuzzylite")
INF = float("inf")


def cases(seed, n_cases=600):
    """Random vertices in any order (snapped to a few values, so that vertices
    coincide, and with open ends), and inputs across them and on them: per vertex
    count, ``(P (N, n), X (N, 32))``."""
    rng = np.random.default_rng(seed)
    out = {3: ([], []), 4: ([], [])}
    for case in range(n_cases):
        n = 3 + case % 2
        p = rng.uniform(-1.0, 2.0, n)
        if case % 3 == 0:
            p = rng.choice([-1.0, 0.0, 0.5, 1.0, 2.0], n)
        if rng.random() < 0.1:
            p[0] = -INF
        if rng.random() < 0.1:
            p[-1] = INF
        on = p[np.isfinite(p)]
        x = np.r_[rng.uniform(-1.5, 2.5, 32 - len(on)), on]
        out[n][0].append(p)
        out[n][1].append(x)
    return {n: (np.array(ps), np.array(xs)) for n, (ps, xs) in out.items()}


SHAPE = {3: unordered_triangle, 4: unordered_trapezoid}


@functools.partial(jax.jit, static_argnums=0)
def values(n, p, x):
    return jax.vmap(lambda p, x: SHAPE[n](x, *p))(p, x)


@functools.partial(jax.jit, static_argnums=0)
def gradients(n, p, x):
    def total(p, x):
        return SHAPE[n](x, *p).sum()

    return jax.vmap(jax.grad(total, argnums=(0, 1)))(p, x)


def test_values_are_pyfuzzylites_exactly():
    with jax.enable_x64(True):
        for n, (p, x) in cases(0).items():
            got = np.asarray(values(n, jnp.asarray(p), jnp.asarray(x)))
            for q, row, ours in zip(p, x, got, strict=True):
                term = (fl.Triangle if n == 3 else fl.Trapezoid)("t", *q)
                want = [term.membership(float(v)) for v in row]
                np.testing.assert_array_equal(ours, want, err_msg=str(q))


def test_in_order_they_are_the_triangle_and_trapezoid():
    """(To an ulp: the ordered shapes divide as XLA does by a broadcast width.)"""
    x = jnp.linspace(-2.0, 3.0, 501)
    close = dict(rtol=0, atol=2e-7)
    for p in ((-1.0, 0.5, 2.0), (0.0, 0.0, 1.0), (0.0, 1.0, 1.0)):
        np.testing.assert_allclose(
            unordered_triangle(x, *p), fj.triangle(x, *p), **close
        )
    for p in ((-1.0, 0.0, 1.0, 2.0), (-INF, -INF, 0.0, 1.0), (0.0, 1.0, INF, INF)):
        np.testing.assert_allclose(
            unordered_trapezoid(x, *p), fj.trapezoid(x, *p), **close
        )


def test_gradients_are_finite_and_values_in_the_unit_interval():
    far = np.array([-1e30, 1e30, -INF, INF])
    for n, (p, x) in cases(1, 400).items():
        x = np.concatenate([x[:, :-4], np.broadcast_to(far, (len(x), 4))], axis=1)
        p, x = jnp.asarray(p, jnp.float32), jnp.asarray(x, jnp.float32)
        y = np.asarray(values(n, p, x))
        assert ((y >= 0) & (y <= 1)).all()
        gp, gx = gradients(n, p, x)
        assert np.isfinite(np.asarray(gx)).all() and np.isfinite(np.asarray(gp)).all()


def test_fll_terms_out_of_order_keep_fuzzylites_meaning(monkeypatch):
    """Cases like those of the corpus's four such files (``tests/corpus/fll``,
    where ``lorawan_fadr01.fll``'s genetic triangles take every order): a peak left
    of both feet (a ramp cut off at the first vertex, with a jump), and a trapezoid
    whose shoulders lie outside its feet (a rectangle). The whole order is checked
    against pyfuzzylite above."""
    text = HAND_WRITTEN.replace(
        "Triangle 0.000 5.000 10.000", "Triangle 5.0 0.0 10.0"
    ).replace("Trapezoid 7 9 inf inf", "Trapezoid 7 6 9.5 9")
    system, params = fllio.loads(text)
    cheap = system.outputs[0].terms[0]
    delicious = system.inputs[1].terms[1]
    assert (cheap.shape, cheap.parameters) == ("unordered_triangle", (5.0, 0.0, 10.0))
    assert delicious.shape == "unordered_trapezoid"
    assert system.outputs[0].terms[1].shape == "triangle"  # in order: unchanged
    z = jnp.asarray([4.9, 5.0, 7.5, 10.0, 10.1])
    np.testing.assert_allclose(
        fj.membership.membership(cheap.shape, z, params.outputs["tip"]["cheap"]),
        [0.0, 0.5, 0.25, 0.0, 0.0],
    )
    x = jnp.asarray([6.9, 7.0, 8.0, 9.0, 9.1])
    np.testing.assert_array_equal(
        fj.membership.membership(
            delicious.shape, x, params.inputs["food"][delicious.name]
        ),
        [0.0, 1.0, 1.0, 1.0, 0.0],
    )
    # fuzzylite reads what save_fll writes, and computes the same tips
    written = fllio.dumps(system, params)
    assert "Triangle 5 0 10" in written and "Trapezoid 7 6 9.5 9" in written
    assert fllio.loads(written)[0].outputs[0].terms[0] == cheap
    monkeypatch.setattr(fl.lib, "abs_tolerance", 0.0)  # (fuzzyjax keeps every rule)
    rows = np.random.default_rng(2).uniform(0.0, 10.0, (20, 2))
    with jax.enable_x64(True):  # (the file's numbers written from float64)
        again, again_params = fllio.loads(written)
        p64 = jax.tree.map(lambda a: jnp.asarray(a, jnp.float64), again_params)
        got = np.asarray(fj.evaluate(again, p64, jnp.asarray(rows, jnp.float64)))
        engine = fl.FllImporter().from_string(fllio.dumps(again, p64))
    for (service, food), tip in zip(rows, got[:, 0], strict=True):
        engine.input_variable("service").value = service
        engine.input_variable("food").value = food
        engine.process()
        want = engine.output_variable("tip").value
        if np.isfinite(want):
            assert abs(tip - want) <= 1e-6 * 30.0, (service, food)


def test_save_fis_refuses_them_naming_the_term():
    system, params = fllio.loads(
        HAND_WRITTEN.replace("Triangle 0.000 5.000 10.000", "Triangle 5.0 0.0 10.0")
    )
    for fuzzylite_mfs in (False, True):
        with pytest.raises(
            ValueError, match="term 'cheap'.*take their vertices in order"
        ):
            fj.io.fis.dumps(system, params, fuzzylite_mfs=fuzzylite_mfs)
