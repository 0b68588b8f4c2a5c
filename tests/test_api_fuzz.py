"""A fuzzer of the public inference API: random calls of ``evaluate``,
``firing_strengths``, ``fuzzify``, ``aggregated_output``, ``prepare``,
``evaluate_type2``, ``continuous_centroid`` and gradients, with inputs of random
shapes, dtypes and containers (lists, numpy, JAX; float16 to float64, integers,
booleans, complex) holding NaN, infinities, huge, tiny and negative-zero values, and
parameters with such values put in. Each call either returns finite numbers of the
documented shape or raises a ``ValueError`` / ``TypeError`` that says what is wrong;
nothing else (no ``IndexError``, no NaN, no error from inside JAX).

``FUZZYJAX_API_CASES`` (default 40) and ``FUZZYJAX_API_SEED`` set the run.
"""

from __future__ import annotations

import os

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj

CASES = int(os.environ.get("FUZZYJAX_API_CASES", "40"))
SEED = int(os.environ.get("FUZZYJAX_API_SEED", "0"))
ODD = (0.0, -0.0, 1e-45, 1e-38, 1e38, 3.4e38, -3.4e38, np.inf, -np.inf, np.nan, 1e300)
DTYPES = (np.float32, np.float64, np.float16, np.int32, np.int64, bool, np.uint8)
CALLS = (
    "evaluate",
    "firing_strengths",
    "fuzzify",
    "aggregated_output",
    "prepare",
    "evaluate_type2",
    "continuous_centroid",
    "grad",
)


@pytest.fixture(scope="module")
def systems():
    return {
        "published": fj.presets.paper_controller(),
        "default": fj.presets.paper_controller(optimised=False),
        "type2": fj.paper_controller_type2(0.1, type_reduction="exhaustive"),
    }


def _inputs(rng, n):
    shape = [(3, n), (n,), (1, 2, n), (0, n), (2, n), (3, n + 1), ()][rng.integers(7)]
    a = rng.uniform(-200, 200, shape)
    odd = rng.random(shape) < 0.4
    a = np.where(odd, rng.choice(ODD, shape) if a.size else a, a)
    kind = rng.integers(5)
    if kind == 0:
        return a.tolist()  # (Python floats)
    if kind == 1:
        return a.astype(np.complex64)
    with np.errstate(all="ignore"):
        a = a.astype(DTYPES[rng.integers(len(DTYPES))])
    return jnp.asarray(a) if kind == 2 else a


def _perturbed(rng, params):
    leaves, tree = jax.tree.flatten(params)
    out = []
    for leaf in leaves:
        leaf = np.array(leaf)
        if leaf.size and rng.random() < 0.3:
            flat = leaf.reshape(-1)
            flat[rng.integers(flat.size)] = rng.choice(ODD)
        out.append(jnp.asarray(leaf))
    return jax.tree.unflatten(tree, out)


def _call(name, system, params, x):
    if name == "evaluate":
        return fj.evaluate(system, params, x)
    if name == "firing_strengths":
        return fj.firing_strengths(system, params, x)
    if name == "fuzzify":
        return fj.fuzzify(system, params, x)
    if name == "aggregated_output":
        return fj.aggregated_output(system, params, x)
    if name == "prepare":
        return fj.evaluate(system, fj.prepare(system, params), x)
    if name == "continuous_centroid":
        return fj.continuous_centroid(system, params, x)
    # grad: with respect to every parameter, at float32 inputs
    x = np.asarray(np.real(np.asarray(x)), float)
    x = jnp.asarray(np.nan_to_num(x, nan=1.0), jnp.float32)
    return jax.grad(lambda q: jnp.sum(fj.evaluate(system, q, x)))(params)


@pytest.mark.parametrize("case", range(CASES))
def test_public_calls_return_finite_numbers_or_say_what_is_wrong(case, systems):
    rng = np.random.default_rng([SEED, case])
    name = CALLS[rng.integers(len(CALLS))]
    key = "type2" if name == "evaluate_type2" else ("published", "default")[case % 2]
    system, params = systems[key]
    if rng.random() < 0.5:
        params = _perturbed(rng, params)
    base = system.base if key == "type2" else system
    x = _inputs(rng, len(base.inputs))
    try:
        if name == "evaluate_type2":
            out = fj.evaluate_type2(system, params, x)
        else:
            out = _call(name, system, params, x)
    except (ValueError, TypeError) as e:
        message = str(e)
        assert message and type(e).__module__ in ("builtins", "fuzzyjax.io.common")
        # Refused for a reason the caller can act on: the input's shape or type.
        assert any(w in message for w in ("x must", "shape", "real", "params")), message
        return
    for leaf in jax.tree.leaves(out):
        leaf = np.asarray(leaf)
        assert leaf.dtype.kind != "f" or np.isfinite(leaf).all(), (name, x, leaf)
    if name in ("evaluate", "prepare", "evaluate_type2", "continuous_centroid"):
        assert out.shape == (*np.shape(x)[:-1], len(base.outputs))
