"""The closed form of a large rule base whose every rule is its own item (min
implication, sum aggregation): one tent per output term, not one per rule, so the
program does not grow with the rules; the centroid is the grid pass's to rounding."""

import jax
import jax.numpy as jnp
import numpy as np

import fuzzyjax as fj
from fuzzyjax import closed_form, inference

N_INPUTS = 6


def system_of(n_rules, seed=0):
    """``n_rules`` random min / sum rules over 6 inputs, one output of 7 triangles
    and trapezoids (in the closed form's reach)."""
    rng = np.random.default_rng(seed)
    names = [f"t{k}" for k in range(5)]
    inputs = tuple(
        fj.partition.strong_partition(f"x{i}", (0.0, 1.0), names, np.linspace(0, 1, 5))
        for i in range(N_INPUTS)
    )
    terms = []
    for j in range(7):
        c = j / 6
        if j % 2:
            terms.append(fj.Term(f"c{j}", "triangle", (c - 0.2, c, c + 0.2)))
        else:
            terms.append(fj.Term(f"c{j}", "trapezoid", (c - 0.3, c - 0.05, c, c + 0.1)))
    rules = []
    for _ in range(n_rules):
        used = sorted(rng.choice(N_INPUTS, int(rng.integers(2, 4)), replace=False))
        clauses = tuple(
            (f"x{i}", inputs[i].terms[rng.integers(5)].name, bool(rng.random() < 0.2))
            for i in used
        )
        rules.append(fj.Rule(clauses, (("y", f"c{rng.integers(7)}"),)))
    output = fj.Variable("y", (0.0, 1.0), tuple(terms))
    return fj.FuzzySystem(
        inputs, (output,), tuple(rules), implication="min", aggregation="sum"
    )


def equations(jaxpr) -> int:
    """Equations of a jaxpr, those of its sub-jaxprs included."""
    n = 0
    for e in jaxpr.eqns:
        n += 1
        for p in e.params.values():
            for sub in p if isinstance(p, tuple | list) else (p,):
                inner = getattr(sub, "jaxpr", sub)  # (a closed jaxpr, or a jaxpr)
                if hasattr(inner, "eqns"):
                    n += equations(inner)
    return n


@jax.jit
def both(system, params, x):
    return (
        inference._evaluate_rows(system, params, x, True),
        inference._evaluate_rows(system, params, x, False),
    )


def test_the_program_does_not_grow_with_the_rules():
    x = jnp.zeros((600, N_INPUTS), jnp.float32)
    sizes = []
    for n_rules in (80, 640):
        system = system_of(n_rules)
        assert closed_form.reach(system, 0)
        params = system.init_params()
        jaxpr = jax.make_jaxpr(lambda p, x, s=system: fj.evaluate(s, p, x))(params, x)
        sizes.append(equations(jaxpr.jaxpr))
    # One tent per rule made the program 8x larger for 8x the rules.
    assert sizes[1] < 1.3 * sizes[0], sizes


def test_the_closed_form_of_many_rules_is_the_grid_pass():
    system = system_of(300, seed=1)
    params = system.init_params()
    rng = np.random.default_rng(2)
    x = rng.uniform(0, 1, (512, N_INPUTS))
    x[:64] = np.round(x[:64] * 4) / 4  # on the input sets' knots
    closed, grid = both(system, params, jnp.asarray(x, jnp.float32))
    assert np.all(np.isfinite(closed))
    np.testing.assert_allclose(closed, grid, atol=1e-5)
    assert np.std(np.asarray(grid)) > 0.01  # (the outputs do vary)
    # fj.evaluate takes the closed form on this batch, with the same numbers.
    np.testing.assert_allclose(
        fj.evaluate(system, params, jnp.asarray(x, jnp.float32)), closed, atol=1e-6
    )
