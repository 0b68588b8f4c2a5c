"""The sampled centroid in closed form against the grid pass it replaces: the paper
controller and random partition systems, at knots, clip points on grid points,
nothing firing, one set fully active, resolutions 2 to 1001; the static choice; the
gradients. ``FUZZYJAX_CLOSED_FORM_CASES`` sets how many random systems (default 6)."""

import os
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
from fuzzyjax import Params, closed_form, inference, presets
from fuzzyjax import defuzzify as dz
from fuzzyjax.closed_form import series

CASES = int(os.environ.get("FUZZYJAX_CLOSED_FORM_CASES", "6"))
INF = float("inf")


def masses(system, params, acts):
    """Total membership of each output's aggregated set on the grid, ``(B, O)``."""
    sums = []
    for o, a in enumerate(acts):
        z = inference._output_grid(system, o, a.dtype)
        sums.append(inference._aggregated_set(system, params, a, o, z).sum(-1))
    return jnp.stack(sums, -1)


@jax.jit
def both(system, params, x):
    """The closed form, the grid pass and the grid's masses (no chunking)."""
    acts = fj.firing.activations(system, params.inputs, params.rule_weights, x)
    return (
        inference._evaluate_rows(system, params, x, True),
        inference._evaluate_rows(system, params, x, False),
        masses(system, params, acts),
    )


@jax.jit
def grid_only(system, params, x):
    return inference._evaluate_rows(system, params, x, False)


@jax.jit
def from_activations(system, params, acts):
    """Per output: closed-form and grid centroid of given item activations."""
    closed, grid = [], []
    for o, a in enumerate(acts):
        default = system.default_values()[o]
        grid_path = partial(inference._grid_output, system, o=o, dtype=a.dtype)
        closed.append(
            closed_form.centroid(system, params, a, o, default, None, grid_path)
        )
        grid.append(grid_path(params, a))
    return jnp.stack(closed, -1), jnp.stack(grid, -1), masses(system, params, acts)


def spans(system):
    return np.array([v.universe[1] - v.universe[0] for v in system.outputs])


def paper_inputs(n, seed):
    rng = np.random.default_rng(seed)
    x = rng.uniform([-10.0, -200.0], [110.0, 200.0], (n, 2))
    knots = np.array(presets.PUBLISHED_VECTOR)
    x[: len(knots), 1] = knots  # e_theta on its peaks
    x[len(knots) : 2 * len(knots), 0] = np.r_[0.0, knots[5:], 100.0, 0.0, 50.0, 3]
    return x


def test_grid_points_are_the_grids():
    for rule in ("endpoints", "midpoints"):
        for n in (2, 3, 101, 201, 1001):
            g = series.Grid((-180.0, 180.0), n, rule, jnp.float32)
            expected = dz.grid((-180.0, 180.0), n, rule).astype(jnp.float32)
            np.testing.assert_array_equal(g.point(jnp.arange(n)), expected)


@pytest.mark.parametrize("optimised", [True, False])
def test_paper_controller_float32_and_float64(optimised):
    system, params = presets.paper_controller(optimised)
    assert closed_form.reach(system, 0) and closed_form.reach(system, 1)
    x = paper_inputs(4000, 1)
    closed, grid, mass = both(system, params, jnp.asarray(x, jnp.float32))
    assert_close(closed, grid, mass, system)
    # fj.evaluate takes the closed form on a large batch, the grid on a small one
    y = fj.evaluate(system, params, jnp.asarray(x, jnp.float32))
    assert np.abs(np.asarray(y - grid)).max() > 0
    np.testing.assert_allclose(y, closed, rtol=0, atol=1e-6 * spans(system).max())
    small = jnp.asarray(x[:8], jnp.float32)
    # (the grid's sums in two compiled programs: float32 rounding, 1e-5 of range)
    error = np.abs(np.asarray(fj.evaluate(system, params, small) - grid[:8]))
    assert (error <= 1e-5 * spans(system)).all(), error
    with jax.enable_x64(True):
        system, params = presets.paper_controller(optimised, dtype=jnp.float64)
        closed, grid, mass = both(system, params, jnp.asarray(x, jnp.float64))
        assert_close(closed, grid, mass, system, 1e-12)
        assert np.abs(np.asarray(closed - grid)).max() > 0  # two computations


def random_system(implication, aggregation, resolution, rule="endpoints"):
    """Two inputs of three triangles, two outputs of four trapezoids, eight rules: the
    structure is fixed, ``random_params`` draws the numbers (one compile per system)."""
    rng = np.random.default_rng(0)
    triangle = ("triangle", (0.0, 0.5, 1.0))
    inputs = tuple(
        fj.Variable(
            f"x{i}", (0.0, 1.0), tuple(fj.Term(f"A{k}", *triangle) for k in range(3))
        )
        for i in range(2)
    )
    outputs = tuple(
        fj.Variable(
            f"y{o}",
            universe,
            tuple(
                fj.Term(
                    f"T{j}", "trapezoid", (lo + j, lo + j + 1, lo + j + 2, lo + j + 3)
                )
                for j, lo in ((j, universe[0] + 2 * j) for j in range(4))
            ),
        )
        for o, universe in enumerate(((0.0, 10.0), (-3.0, 5.0)))
    )
    rules = [
        f"if x0 is A{rng.integers(3)} and x1 is A{rng.integers(3)} "
        f"then y0 is T{rng.integers(4)} and y1 is T{rng.integers(4)}"
        for _ in range(8)
    ]
    return fj.FuzzySystem(
        inputs,
        outputs,
        rules,
        implication=implication,
        aggregation=aggregation,
        resolution=resolution,
        grid=rule,
    )


def output_knots(rng, universe, step, any_overlap):
    """Four trapezoids in centre order overlapping only their neighbours, flank against
    flank (or anywhere, for sum aggregation), with knots on grid points, vertical
    edges, triangles (``b == c``) and the paper's open shoulders."""
    lo, hi = universe
    if any_overlap:
        return np.sort(rng.uniform(lo - 1.0, hi + 1.0, (4, 4)), axis=1)
    q = np.sort(rng.uniform(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo), 10))
    snap = rng.random(10) < 0.4
    q = np.maximum.accumulate(np.where(snap, lo + np.round((q - lo) / step) * step, q))
    knots = np.array([q[2 * j : 2 * j + 4] for j in range(4)])
    for j in range(4):
        kind = rng.integers(4)
        if kind == 1:
            knots[j, 2] = knots[j, 1]  # a triangle
        elif kind == 2:
            knots[j, 1] = knots[j, 0]  # a vertical edge
    if rng.random() < 0.5:
        knots[0, :2] = -INF
    if rng.random() < 0.5:
        knots[3, 2:] = INF
    return knots


def random_params(system, seed):
    rng = np.random.default_rng(seed)
    inputs = {
        v.name: {
            t.name: jnp.asarray(np.sort(rng.uniform(-0.2, 1.2, 3))) for t in v.terms
        }
        for v in system.inputs
    }
    outputs = {}
    for v in system.outputs:
        step = (v.universe[1] - v.universe[0]) / (system.resolution - 1)
        knots = output_knots(rng, v.universe, step, system.aggregation == "sum")
        outputs[v.name] = {
            t.name: jnp.asarray(k) for t, k in zip(v.terms, knots, strict=True)
        }
    weights = jnp.asarray(rng.uniform(0.2, 1.0, system.n_rules))
    return Params(inputs, outputs, weights)


def in_reach(system, seed):
    """Random parameters that keep the order (on a coarse grid, snapped knots can make
    three sets meet at one point, which is the grid's case)."""
    for tries in range(50):
        params = random_params(system, seed + 1000 * tries)
        if system.aggregation == "sum" or bool(closed_form.guard(system, params)):
            return params
    raise AssertionError(f"no parameters in reach for seed {seed}")


def assert_close(closed, grid, mass, system, tolerance=1e-5):
    """Within ``tolerance`` of each output's range, widened where the aggregated set's
    mass is small (the centroid of a faint set amplifies the grid's own rounding)."""
    eps = np.finfo(np.asarray(grid).dtype).eps
    bound = spans(system) * (
        tolerance + 4 * eps * system.resolution / np.maximum(mass, 1e-30)
    )
    error = np.abs(np.asarray(closed) - np.asarray(grid))
    assert (error <= bound).all(), (error / bound).max()


CASES_BY_RESOLUTION = [
    ("min", "max", 2, "endpoints"),
    ("min", "max", 3, "endpoints"),
    ("min", "max", 101, "midpoints"),
    ("min", "max", 201, "endpoints"),
    ("min", "max", 1001, "endpoints"),
    ("product", "max", 3, "endpoints"),
    ("product", "max", 201, "endpoints"),
    ("min", "sum", 2, "endpoints"),
    ("min", "sum", 201, "midpoints"),
    ("product", "sum", 101, "endpoints"),
    ("product", "sum", 1001, "endpoints"),
]


@pytest.mark.parametrize(
    "implication, aggregation, resolution, rule", CASES_BY_RESOLUTION
)
def test_random_partition_systems(implication, aggregation, resolution, rule):
    system = random_system(implication, aggregation, resolution, rule)
    assert closed_form.reach(system, 0) and closed_form.reach(system, 1)
    for case in range(CASES):
        params = in_reach(system, case)
        x = np.random.default_rng(case).uniform(-0.3, 1.3, (300, 2))
        peaks = [float(params.inputs["x0"][t][1]) for t in ("A0", "A1", "A2")]
        x[:30, 0] = np.repeat(peaks, 10)  # on the input knots
        closed, grid, mass = both(system, params, jnp.asarray(x, jnp.float32))
        assert_close(closed, grid, mass, system)


@pytest.mark.parametrize(
    "implication, aggregation", [c[:2] for c in CASES_BY_RESOLUTION[::3]]
)
def test_crafted_activations(implication, aggregation):
    """Clip points on grid points and on knots, one set fully active, none firing."""
    system = random_system(implication, aggregation, 101)
    n_items = [len(fj.firing.items(system, o)) for o in range(2)]
    levels = np.array([0.0, 1.0, 0.5, 0.25, 0.1, 0.75, 0.3, 1e-3])
    for case in range(CASES):
        params = in_reach(system, 50 + case)
        rng = np.random.default_rng(case)
        acts = []
        for n in n_items:
            a = rng.choice(levels, (64, n))
            a[0], a[1] = 0.0, 1.0  # nothing fires; every set fully active
            a[2 : 2 + n] = np.eye(n)  # one set fully active
            acts.append(jnp.asarray(a, jnp.float32))
        closed, grid, mass = from_activations(system, params, tuple(acts))
        assert_close(closed[1:], grid[1:], mass[1:], system)
        np.testing.assert_array_equal(closed[0], system.default_values())
        np.testing.assert_array_equal(grid[0], system.default_values())


def test_nothing_fires_gives_the_default():
    system = random_system("min", "max", 201)
    params = in_reach(system, 5)
    system = fj.FuzzySystem(
        system.inputs, system.outputs, system.rules, defaults=(1.5, None)
    )
    x = jnp.full((4, 2), 50.0, jnp.float32)  # off every input term
    for y in both(system, params, x)[:2]:
        np.testing.assert_array_equal(y, np.tile([1.5, 1.0], (4, 1)))


def test_systems_outside_the_reach_are_bit_identical_to_the_grid():
    system, params = presets.paper_controller()
    x = jnp.asarray(paper_inputs(2 * inference.CLOSED_FORM_ROWS, 3), jnp.float32)
    gaussian = fj.Variable(
        "V",
        (0.0, 20.0),
        tuple(
            fj.Term(n, "gaussian", (5.0 * i, 2.0))
            for i, n in enumerate(presets.SPEED_TERMS)
        ),
    )
    crowded = fj.Variable(  # a non-neighbour overlap: the grid, decided statically
        "omega",
        (-180.0, 180.0),
        tuple(
            fj.Term(
                n,
                "triangle",
                (-180.0 + 90 * i - 100, -180.0 + 90 * i, -180.0 + 90 * i + 100),
            )
            for i, n in enumerate(presets.YAW_RATE_TERMS)
        ),
    )
    probor = fj.FuzzySystem(
        system.inputs, system.outputs, system.rules, aggregation="probor"
    )
    bisector = fj.FuzzySystem(
        system.inputs, system.outputs, system.rules, defuzzifier="bisector"
    )
    for other in (
        fj.FuzzySystem(system.inputs, (gaussian, crowded), system.rules),
        probor,
        bisector,
    ):
        assert not closed_form.reach(other, 0) and not closed_form.reach(other, 1)
        p = other.init_params()._replace(inputs=params.inputs)
        np.testing.assert_array_equal(fj.evaluate(other, p, x), grid_only(other, p, x))


def test_traced_parameters_out_of_order_take_the_grid():
    system, params = presets.paper_controller()
    x = jnp.asarray(paper_inputs(2 * inference.CLOSED_FORM_ROWS, 4), jnp.float32)
    wide = dict(params.outputs["omega"])
    wide["ZAV"] = jnp.array([-170.0, 0.0, 170.0])  # overlaps beyond its neighbours
    crowded = params._replace(outputs={**params.outputs, "omega": wide})
    assert not bool(closed_form.guard(system, crowded))
    assert not bool(closed_form.guard(system, crowded, (1,)))
    assert bool(closed_form.guard(system, crowded, (0,)))  # V keeps its order
    assert bool(closed_form.guard(system, params))
    y, expected = fj.evaluate(system, crowded, x), grid_only(system, crowded, x)
    np.testing.assert_array_equal(y[:, 1], expected[:, 1])  # omega: the grid's
    assert np.abs(np.asarray(y[:, 0] - expected[:, 0])).max() > 0  # V: closed form
    np.testing.assert_allclose(y[:, 0], expected[:, 0], rtol=0, atol=1e-5 * 20.0)
    a = jnp.asarray([[0.9, 0.05, 1.0, 0.3, 0.2]], jnp.float32)
    closed, grid, _ = from_activations(system, crowded, (a, a))
    np.testing.assert_array_equal(closed[:, 1], grid[:, 1])  # guarded: the grid
    unguarded = closed_form.centroid(system, crowded, a, 1, 0.0)  # (no grid_path)
    assert np.abs(np.asarray(unguarded - grid[:, 1])).max() > 1.0  # it is needed


def test_gradients_match_the_grid_and_finite_differences():
    with jax.enable_x64(True):
        system, params = presets.paper_controller(dtype=jnp.float64)
        # the speed sets moved off the grid points (a knot on one is a kink)
        shifted = {k: p + 0.0123 for k, p in params.outputs["V"].items()}
        params = params._replace(outputs={**params.outputs, "V": shifted})
        x = jnp.asarray(np.random.default_rng(4).uniform([2, -150], [70, 150], (64, 2)))

        def cost(p, closed):
            y = inference._evaluate_rows(system, p, x, closed)
            return jnp.sum(y * jnp.array([1.0, 0.01]))

        value_and_grad = jax.jit(jax.value_and_grad(cost), static_argnums=1)
        g_closed, g_grid = (value_and_grad(params, c)[1] for c in (True, False))
        for a, b in zip(*map(jax.tree.leaves, (g_closed, g_grid)), strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-7, atol=1e-9)
        h = 1e-6
        for name in ("MS", "FS"):
            for i in range(3):
                e = jnp.zeros(3).at[i].set(h)

                def at(p, name=name, e=e):
                    block = {**p.outputs["V"], name: p.outputs["V"][name] + e}
                    return p._replace(outputs={**p.outputs, "V": block})

                fd = value_and_grad(at(params), True)[0]  # (one program: no cost apart)
                fd = (fd - value_and_grad(at(params, e=-e), True)[0]) / (2 * h)
                np.testing.assert_allclose(
                    g_closed.outputs["V"][name][i], fd, rtol=1e-5, atol=1e-8
                )


def test_gradients_finite_at_kinks_and_where_nothing_fires():
    system = random_system("min", "max", 101)
    params = in_reach(system, 11)
    knots = [float(p) for p in jnp.concatenate(list(params.inputs["x0"].values()))]
    x = jnp.asarray([[k, k] for k in knots] + [[50.0, 50.0]], jnp.float32)
    g = jax.jit(jax.grad(lambda p: inference._evaluate_rows(system, p, x, True).sum()))(
        params
    )
    for leaf in jax.tree.leaves(g):
        assert np.isfinite(np.asarray(leaf)).all()
    acts = tuple(
        jnp.asarray(np.r_[[0.0] * n, [1.0] * n, [0.5] * n].reshape(3, n), jnp.float32)
        for n in (len(fj.firing.items(system, o)) for o in range(2))
    )
    g = jax.jit(jax.grad(lambda p, a: from_activations(system, p, a)[0].sum(), (0, 1)))(
        params, acts
    )
    for leaf in jax.tree.leaves(g):
        assert np.isfinite(np.asarray(leaf)).all()


def test_paper_shoulders_and_rectangles():
    """Open shoulders and rectangles as output terms."""
    terms = (
        fj.Term("L", "trapezoid", (-INF, -INF, 2.0, 4.0)),
        fj.Term("M", "rectangle", (4.0, 6.0)),
        fj.Term("H", "trapezoid", (6.0, 8.0, INF, INF)),
    )
    system = random_system("min", "max", 101)
    params = in_reach(system, 3)
    out = fj.Variable("y0", (0.0, 10.0), terms)
    rules = [
        f"if x0 is A{k} then y0 is {t}" for k, t in zip(range(3), "LMH", strict=True)
    ]
    for imp in ("min", "product"):
        s = fj.FuzzySystem(system.inputs[:1], (out,), rules, implication=imp)
        assert closed_form.reach(s, 0)
        p = s.init_params()._replace(inputs={"x0": params.inputs["x0"]})
        x = jnp.linspace(-0.2, 1.2, 301)[:, None].astype(jnp.float32)
        closed, grid, mass = both(s, p, x)
        assert_close(closed, grid, mass, s)
