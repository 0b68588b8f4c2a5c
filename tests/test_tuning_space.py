"""Search spaces of any system: valid decodes, encode/decode round trips, gradients."""

import jax
import jax.flatten_util
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
import tuning
from fuzzyjax.membership import SHAPES
from tuning import pso, strategy


def random_term(rng, name, shape, lo, hi):
    """A term of ``shape`` with random valid parameters on ``[lo, hi]``."""
    span = hi - lo
    c = rng.uniform(lo, hi)
    w = rng.uniform(0.05, 0.4) * span
    spec = SHAPES[shape]
    if spec.ordered:
        params = np.sort(rng.uniform(lo, hi, len(spec.parameters)))
    elif shape in ("gaussian", "cosine", "spike"):
        params = (c, w)
    elif shape == "bell":
        params = (w, rng.uniform(1, 4), c)
    elif shape == "sigmoid":
        params = (rng.choice([-1, 1]) * 10 / span, c)
    elif shape == "gaussian2":
        params = (c - w, w / 2, c + w, w / 3)
    elif shape in ("sigmoid_difference", "sigmoid_product"):
        params = (10 / span, c - w, -10 / span if shape[8] == "p" else 10 / span, c + w)
    elif shape == "ramp":
        params = (c - w, c + w) if rng.uniform() < 0.5 else (c + w, c - w)
    elif shape == "discrete":
        xs, ys = np.sort(rng.uniform(lo, hi, 4)), rng.uniform(0, 1, 4)
        params = np.ravel(np.c_[xs, ys])
    elif shape.startswith("unordered_"):
        params = rng.permutation(np.sort(rng.uniform(lo, hi, len(spec.parameters))))
    elif shape == "binary":
        params = (c, c + w) if rng.uniform() < 0.5 else (c, c - w)
    else:  # concave
        params = (c - w, c) if rng.uniform() < 0.5 else (c + w, c)
    return fj.Term(name, shape, tuple(float(p) for p in params))


def random_system(seed, kind="mamdani"):
    """Two inputs whose terms cover every membership shape, one output."""
    rng = np.random.default_rng(seed)
    shapes = list(SHAPES)
    rng.shuffle(shapes)
    half = len(shapes) // 2
    inputs = []
    for i, group in enumerate((shapes[:half], shapes[half:])):
        lo, hi = sorted(rng.uniform(-50, 50, 2))
        terms = [random_term(rng, f"t{k}", s, lo, hi) for k, s in enumerate(group)]
        inputs.append(fj.Variable(f"x{i}", (lo, hi + 1.0), tuple(terms)))
    if kind == "mamdani":
        outs = [
            random_term(rng, f"o{k}", s, 0.0, 10.0) for k, s in enumerate(shapes[:4])
        ]
    else:
        outs = [
            fj.Term("o0", "constant", (2.0,)),
            fj.Term("o1", "linear", (0.5, -0.1, 1.0)),
            fj.Term("o2", "constant", (7.0,)),
        ]
    output = fj.Variable("y", (0.0, 10.0), tuple(outs))
    rules = [
        f"if x0 is t{a} and x1 is t{b} then y is o{(a + b) % len(outs)}"
        for a in range(3)
        for b in range(3)
    ]
    extra = {} if kind == "mamdani" else {"defuzzifier": "weighted_average"}
    return fj.FuzzySystem(tuple(inputs), (output,), rules, kind=kind, **extra)


def centres(space, params):
    """Every variable's term locations in the order of the chain, one array per
    chain of shape ``(..., terms)`` (``params`` batched or not)."""
    layout = space.layout

    def chains(p):
        loc = layout._locations(space.encode(p))
        return [jnp.stack([loc[k] for k in run.keys], -1) for run in layout.runs]

    return [np.asarray(c) for c in jax.jit(jax.vmap(chains))(params)]


def check_valid(system, params):
    """Every term can be built from the decoded parameters (orders kept)."""
    for block, variables in (("inputs", system.inputs), ("outputs", system.outputs)):
        for v in variables:
            for t in v.terms:
                p = np.asarray(params._asdict()[block][v.name][t.name], float)
                assert np.all(~np.isnan(p))
                fj.Term(t.name, t.shape, tuple(p))  # raises if the order is broken
                q0 = np.asarray(t.parameters)
                if t.shape in ("sigmoid", "gaussian", "cosine", "spike", "bell"):
                    assert np.sign(p[0]) == np.sign(q0[0]) or t.shape != "sigmoid"
                if t.shape in ("ramp", "binary"):
                    assert np.sign(p[1] - p[0]) == np.sign(q0[1] - q0[0])
                if t.shape == "discrete":
                    assert np.all((p[1::2] >= 0) & (p[1::2] <= 1))
    w = np.asarray(params.rule_weights)
    assert np.all((w >= 0) & (w <= 1))


@pytest.fixture(scope="module", params=[("mamdani", 0), ("mamdani", 1), ("sugeno", 2)])
def case(request):
    kind, seed = request.param
    system = random_system(seed, kind)
    return system, tuning.search_space(system)


def test_initial_point_decodes_to_initial_params(case):
    system, space = case
    params = space.decode(space.point("initial"))
    for a, b in zip(
        jax.tree.leaves(params), jax.tree.leaves(system.init_params()), strict=True
    ):
        np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-4)


def test_random_pso_population_decodes_to_valid_ordered_systems(case):
    system, space = case
    swarm = pso.pso(48, space.lower, space.upper)
    state = strategy.init_state(swarm, jax.random.key(3))
    population, _ = swarm.ask(jax.random.key(4), state, swarm.default_hyper)
    decode = jax.jit(jax.vmap(space.decode))
    decoded = decode(population)
    x = jnp.asarray([[0.0, 0.0], [-30.0, 40.0], [1e3, -1e3]])
    y = jax.jit(jax.vmap(lambda p: fj.evaluate(system, p, x)))(decoded)
    assert np.all(np.isfinite(np.asarray(y)))
    decoded = jax.tree.map(np.asarray, decoded)
    for i in range(population.shape[0]):
        check_valid(system, jax.tree.map(lambda a, i=i: a[i], decoded))
    for chain in centres(space, decoded):  # (members, terms)
        assert np.all(np.diff(chain, axis=-1) >= 0), chain
        assert np.all(np.isfinite(chain))


def test_encode_inverts_decode_inside_the_bounds(case):
    _, space = case
    key = jax.random.key(5)
    u = jax.random.uniform(key, (32, space.num_dims), minval=0.01, maxval=0.99)
    vectors = space.lower + u * (space.upper - space.lower)
    back = jax.jit(jax.vmap(lambda v: space.encode(space.decode(v))))(vectors)
    scale = np.asarray(space.upper - space.lower)
    np.testing.assert_allclose(
        np.asarray(back) / scale, np.asarray(vectors) / scale, atol=2e-4
    )


def test_decode_is_differentiable_with_the_right_derivative(case):
    system, space = case
    x = jnp.asarray([[0.3, -0.2], [5.0, 1.0], [-10.0, 20.0]])

    def loss(v):
        return jnp.sum(fj.evaluate(system, space.decode(v), x) ** 2)

    v = 0.5 * (space.lower + space.upper)
    g = jax.jit(jax.grad(loss))(v)
    assert np.all(np.isfinite(np.asarray(g)))
    assert np.any(np.asarray(g) != 0)
    # the derivative of decode along a random direction, against a central difference

    def flat(v):
        return jax.flatten_util.ravel_pytree(space.decode(v))[0]

    @jax.jit
    def derivatives(v, d, h):
        """The forward derivative and the central difference, one program."""
        numeric = (flat(v + h * d) - flat(v - h * d)) / (2 * h)
        return jax.jvp(flat, (v,), (d,))[1], numeric

    d = jax.random.normal(jax.random.key(0), v.shape) * (space.upper - space.lower)
    jvp, numeric = derivatives(v, d, 1e-3)
    finite = np.isfinite(np.asarray(numeric))
    scale = 1.0 + np.abs(np.asarray(jvp))
    err = np.abs(np.asarray(numeric) - np.asarray(jvp))[finite] / scale[finite]
    assert np.max(err) < 2e-2


def test_keep_order_keeps_the_order_of_locations_and_freeze_keeps_terms():
    system, params = fj.presets.paper_controller()
    space = tuning.search_space(system, params, freeze=("e_d.ZD", "V"))
    assert not any(n.startswith("V.") for n in space.names)
    assert not any(n.startswith("e_d.ZD") for n in space.names)
    rng = np.random.default_rng(0)
    for _ in range(20):
        v = space.lower + rng.uniform(size=space.num_dims) * (space.upper - space.lower)
        p = space.decode(v)
        peaks = [float(p.inputs["e_d"][t.name][1]) for t in system.inputs[0].terms]
        assert peaks[0] == float(params.inputs["e_d"]["ZD"][1])
        assert np.all(np.diff(peaks) >= 0)
        for t in system.outputs[0].terms:
            np.testing.assert_array_equal(
                p.outputs["V"][t.name], params.outputs["V"][t.name]
            )


def test_without_keep_order_locations_are_free():
    system, params = fj.presets.paper_controller()
    space = tuning.search_space(system, params, keep_order=False, vary=("inputs",))
    n = space.names.index("e_theta.ZA.location")
    v = space.point("initial").at[n].set(space.upper[n])
    p = space.decode(v)
    assert float(p.inputs["e_theta"]["ZA"][1]) == pytest.approx(float(space.upper[n]))
    assert len(space.names) == sum(
        len(t.parameters) for var in system.inputs for t in var.terms
    ) - sum(
        1
        for var in system.inputs
        for t in var.terms
        for x in t.parameters
        if not np.isfinite(x)
    )


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"vary": ("inputs", "colours")}, "colours"),
        ({"freeze": ("nope",)}, "no variable 'nope'"),
        ({"freeze": ("e_d.XX",)}, "no term 'XX'"),
        ({"vary": ("outputs",), "freeze": ("V", "omega")}, "nothing to search"),
    ],
)
def test_bad_options_are_refused(kwargs, message):
    system, params = fj.presets.paper_controller()
    with pytest.raises(ValueError, match=message):
        tuning.search_space(system, params, **kwargs)


def test_space_is_a_pytree_that_does_not_recompile():
    system = random_system(0)
    a = tuning.search_space(system)
    b = tuning.search_space(system, jax.tree.map(lambda x: x, system.init_params()))
    traces = []

    @jax.jit
    def f(space, v):
        traces.append(1)
        return space.decode(v).rule_weights

    f(a, a.point("initial"))
    f(b, b.point("initial") * 0.5 + 0.25 * (b.lower + b.upper))
    assert len(traces) == 1


def test_function_space_checks_bounds():
    space = tuning.SearchSpace.from_functions(
        [0.0, 1.0], [1.0, 2.0], lambda v: {"g": v}, lambda p: p["g"]
    )
    assert space.decode(jnp.asarray([0.5, 1.5]))["g"].shape == (2,)
    with pytest.raises(ValueError, match="upper bound"):
        tuning.SearchSpace.from_functions([0.0], [0.0], None, None)
    with pytest.raises(ValueError, match="no reference point 'x'"):
        space.point("x")
