"""The C export (fuzzyjax.io.c) computes what fj.evaluate computes.

Every system below is exported, all of them compiled into one driver per compiler
and precision (``-Wall -Wextra -Werror -pedantic``, C99 with gcc and clang, C++ with
g++ and clang++, where installed), and run on ``N_INPUTS`` inputs per system: random
ones over and beyond the universes, every knot of every input set (and its float
neighbours), huge values and NaN. Outputs agree with ``fj.evaluate`` within 1e-5 of
each output's range in float32, and within 1e-12 with ``double`` against float64.

The systems: the paper's controller (published and default peaks), the property
tests' mixed systems, random Mamdani systems with every shape, operator and
defuzzifier, random Sugeno systems, the oracle tests' random systems, and every
fuzzylite example engine that fuzzyjax loads. ``FUZZYJAX_C_SEEDS`` sets the number of
random systems of each kind (default 3).
"""

from __future__ import annotations

import dataclasses
import functools
import os
import subprocess
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _c_build import build, c_compilers, compilers, flags
from io_systems import UNORDERED_SHAPES
from test_io_fis import FUZZYLITE_ONLY_SHAPES, MATLAB_SHAPES, random_system
from test_log_firing import anfis, far_clusters
from test_oracles import random_spec, to_fuzzyjax
from test_properties import mixed_system
from test_underflow import ROWS, narrow_system, underflowed

import fuzzyjax as fj
from fuzzyjax.io import FormatError, load_fll
from fuzzyjax.io.c import check_exportable

N_INPUTS = 10_000
SEEDS = int(os.environ.get("FUZZYJAX_C_SEEDS", "3"))
FLOAT_TOLERANCE = 1e-5  # of each output's range, float32
DOUBLE_TOLERANCE = 1e-12  # of each output's range, double against float64
EPS32, EPS64 = float(np.finfo(np.float32).eps), float(np.finfo(np.float64).eps)
EXAMPLES = Path(__file__).parents[2] / "shared/oracles/fuzzylite-examples"
ALL_SHAPES = MATLAB_SHAPES + FUZZYLITE_ONLY_SHAPES + UNORDERED_SHAPES
DEFUZZIFIERS = fj.defuzzify.MAMDANI_DEFUZZIFIERS

pytestmark = [
    pytest.mark.skipif(
        not compilers(),
        reason="no C compiler (gcc, g++, clang, clang++) on this machine",
    ),
    pytest.mark.slow,  # compiles every system with every compiler: make test-slow
]


def _examples():
    """The fuzzylite example engines that fuzzyjax loads."""
    found = []
    for path in sorted(EXAMPLES.rglob("*.fll")) if EXAMPLES.is_dir() else []:
        try:
            system, _ = load_fll(path)
            check_exportable(system)
        except (FormatError, ValueError):  # refusals: test_norms, test_hedges
            continue
        found.append((f"fll:{path.relative_to(EXAMPLES).with_suffix('')}", system))
    return found


def _systems():
    """``{name: system}`` of every case; parameters are the terms' own values."""
    cases = {}
    for ops in (
        dict(and_method="min", or_method="max", implication="min", aggregation="max"),
        dict(
            and_method="product",
            or_method="probor",
            implication="product",
            aggregation="sum",
        ),
        dict(
            and_method="min",
            or_method="max",
            implication="min",
            aggregation="probor",
            defuzzifier="bisector",
        ),
    ):
        cases[f"mixed-{ops['aggregation']}"] = mixed_system(**ops)
    for seed in range(SEEDS):
        rng = np.random.default_rng(seed)
        system, _ = random_system(
            rng, shapes=ALL_SHAPES, defaults=seed % 2 == 1, complements=seed % 2 == 0
        )
        cases[f"mamdani{seed}"] = system
        system, _ = random_system(rng, kind="sugeno", defaults=seed % 2 == 0)
        cases[f"sugeno{seed}"] = system
    for seed, defuzzifier in enumerate(DEFUZZIFIERS):  # each on a system of its own
        rng = np.random.default_rng(100 + seed)
        system, _ = random_system(rng, shapes=ALL_SHAPES, defuzzifiers=(defuzzifier,))
        cases[f"mamdani{seed}-{defuzzifier}"] = system
    for seed in range(3):
        cases[f"oracle{seed}"] = to_fuzzyjax(random_spec(seed))
    # product AND over many inputs: the strengths underflow, the log path decides
    cases["anfis-sugeno"] = anfis("sugeno", n=12)
    cases["anfis-mamdani"] = anfis("mamdani", n=12, n_rules=4, seed=3)
    cases["far-clusters"] = far_clusters()  # logs below a double's range: no firing
    # min AND of narrow Gaussians: rows below float's range, taken in log space
    for ops in (
        dict(),
        dict(implication="product", aggregation="sum"),
        dict(aggregation="probor", defuzzifier="mom"),
        dict(connective="or"),  # (OR rules: their clauses' largest log)
    ):
        cases["underflow-" + "-".join(ops.values())] = narrow_system(**ops)
    cases["inverted-bells"] = _inverted_bells()
    cases["termless-input"] = _termless_input()
    for kind in ("mamdani", "sugeno"):
        cases[f"unconcluded-{kind}"] = _unconcluded(kind)
        cases[f"lock-range-{kind}"] = _lock_range(kind)
    cases.update(_examples())
    return cases


def _termless_input():
    """A Sugeno system with an input that has no terms, read by the linear
    consequents only (MATLAB's NumMFs=0, as in its slcp1 demo)."""
    x = fj.Variable(
        "x",
        (-1.0, 1.0),
        (
            fj.Term("neg", "triangle", (-2.0, -1.0, 1.0)),
            fj.Term("pos", "triangle", (-1.0, 1.0, 2.0)),
        ),
    )
    u = fj.Variable("u", (-200.0, 600.0), ())
    y = fj.Variable(
        "y",
        (-10.0, 10.0),
        (
            fj.Term("a", "linear", (1.0, 0.01, 0.0)),
            fj.Term("b", "linear", (-2.0, 0.002, 1.0)),
        ),
    )
    rules = ("if x is neg then y is a", "if x is pos then y is b")
    return fj.FuzzySystem(
        (x, u), (y,), rules, kind="sugeno", defuzzifier="weighted_average"
    )


def _inverted_bells():
    """Bells with ``b < 0`` (inverted: 0 at the centre) and ``b == 0`` (1/2)."""
    x = fj.Variable(
        "x",
        (0.0, 10.0),
        (
            fj.Term("dip", "bell", (2.0, -1.5, 4.0)),
            fj.Term("flat", "bell", (1.0, 0.0, 6.0)),
            fj.Term("bump", "bell", (1.5, 2.0, 8.0)),
        ),
    )
    y = fj.Variable(
        "y",
        (0.0, 1.0),
        (
            fj.Term("lo", "triangle", (0.0, 0.2, 0.5)),
            fj.Term("hi", "bell", (0.2, -1.0, 0.7)),
        ),
    )
    rules = (
        "if x is dip then y is lo",
        "if x is flat then y is hi",
        "if x is bump then y is hi",
    )
    return fj.FuzzySystem((x,), (y,), rules)


def _lock_range(kind: str):
    """A random system whose first input and first output lock their range."""
    system, _ = random_system(np.random.default_rng(300), kind=kind, defaults=True)

    def lock(variables):
        return (dataclasses.replace(variables[0], lock_range=True), *variables[1:])

    return dataclasses.replace(
        system, inputs=lock(system.inputs), outputs=lock(system.outputs)
    )


def _unconcluded(kind: str):
    """A random two-output system whose second output no rule concludes on (it is
    its default)."""
    seed = 200
    while True:
        system, _ = random_system(np.random.default_rng(seed), kind=kind)
        if len(system.outputs) == 2:
            break
        seed += 1
    first, last = (v.name for v in system.outputs)
    fallback = ((first, system.outputs[0].terms[0].name),)
    rules = tuple(
        dataclasses.replace(
            r, consequent=tuple(c for c in r.consequent if c[0] != last) or fallback
        )
        for r in system.rules
    )
    return dataclasses.replace(system, rules=rules)


HEDGED_RULES = (
    "if u is very left and v is somewhat plateau then p is low and q is extremely neg",
    "if u is not seldom mid or w is very neg then p is somewhat centre with 0.7",
    "if v is extremely spike then q is zero",
    "if u is round and v is not very step and w is wide then p is high and q is pos "
    "with 0.4",
    "if u is bell or v is somewhat narrow then p is very low",
    "if w is pos then q is seldom pos",
    "if u is rise and v is fall then p is centre and q is seldom zero with 0.9",
    "if v is step or w is not neg then q is neg",
    # the 'not' hedge (fuzzylite's Not), which rule text reads as a negation
    fj.Rule(
        (("u", "mid", False), ("w", "neg", False), ("v", "step", False)),
        (("p", "low"), ("q", "zero")),
        hedges=(("not", "very"), ("not",), ("any",)),
        consequent_hedges=((), ("not",)),
    ),
)
ACTIVATIONS = (
    fj.activation.Activation("general"),
    fj.activation.Activation("proportional"),
    fj.activation.Activation("threshold", threshold=0.3, comparison=">"),
    fj.activation.Activation("first", rules=2, threshold=0.1),
    fj.activation.Activation("last", rules=3),
    fj.activation.Activation("highest", rules=2),
    fj.activation.Activation("lowest", rules=3),
    fj.activation.Activation("threshold", threshold=0.5, comparison="<="),
    fj.activation.Activation("general"),
)


def _fuzzylite_cases():
    """fuzzylite's operators: every t-norm as AND and as implication, every s-norm
    as OR and as aggregation, with hedges on clauses and conclusions and every
    activation method, Mamdani and Sugeno."""
    tnorms, snorms = list(fj.norms.TNORMS), list(fj.norms.SNORMS)
    base = mixed_system()
    cases = {}
    for k, s_name in enumerate(snorms):
        ops = dict(
            and_method=tnorms[k % len(tnorms)],
            or_method=s_name,
            implication=tnorms[(k + 3) % len(tnorms)],
            aggregation=snorms[(k + 4) % len(snorms)],
            defuzzifier=DEFUZZIFIERS[k % len(DEFUZZIFIERS)],
            activation=ACTIVATIONS[k],
        )
        cases[f"norms{k}"] = fj.FuzzySystem(
            base.inputs, base.outputs, HEDGED_RULES, **ops
        )
    sugeno, _ = random_system(np.random.default_rng(7), kind="sugeno")
    for k, (t_name, s_name) in enumerate(zip(tnorms, snorms[2:], strict=False)):
        cases[f"sugeno-norms{k}"] = dataclasses.replace(
            sugeno,
            and_method=t_name,
            or_method=s_name,
            activation=ACTIVATIONS[(k + 1) % len(ACTIVATIONS)],
        )
    return cases


SYSTEMS = {**_systems(), **_fuzzylite_cases()}
NAMES = ["paper", "paper-default", *SYSTEMS]
# Built and run as C++ too (the others are compiled as C++ without running).
CXX_NAMES = ["paper", "mixed-sum", "sugeno1", "fll:mamdani/SimpleDimmer"]
# Float64 on a few of each kind (each float64 evaluation compiles anew).
DOUBLE_NAMES = [
    "paper",
    "mixed-sum",
    "mamdani0",
    "mamdani1-bisector",
    "mamdani3-som",
    "mamdani6-rightmost_maximum",
    "sugeno0",
    "termless-input",
    "oracle1",
    "anfis-sugeno",
    "far-clusters",
    "underflow-",
    "underflow-or",
    "fll:mamdani/SimpleDimmer",
    "norms1",
    "norms4",
    "sugeno-norms2",
]


def case(name: str, dtype):
    """``(system, params)`` with parameters of ``dtype``."""
    if name.startswith("paper"):
        return fj.presets.paper_controller(optimised=name == "paper", dtype=dtype)
    system = SYSTEMS[name]
    return system, system.init_params(dtype)


def inputs(system, params, seed: int, n: int = N_INPUTS, dtype=np.float32):
    """Random, knot, off-universe, huge and NaN inputs, shape ``(n, n_inputs)``."""
    rng = np.random.default_rng(seed)
    columns = []
    for v in system.inputs:
        lo, hi = v.universe
        width = hi - lo
        knots = [lo, hi]
        for t in v.terms:
            knots += [float(p) for p in np.asarray(params.inputs[v.name][t.name])]
        knots = np.asarray([k for k in knots if np.isfinite(k)], dtype)
        knots = np.concatenate(
            [knots, np.nextafter(knots, knots + 1), np.nextafter(knots, knots - 1)]
        )
        column = rng.uniform(lo - 0.5 * width, hi + 0.5 * width, n).astype(dtype)
        pick = rng.random(n)
        column[pick < 0.3] = rng.choice(knots, int((pick < 0.3).sum()))
        far = (pick >= 0.3) & (pick < 0.34)
        column[far] = rng.choice([-1e30, 1e30, -1e6, 1e6, lo - 1e3 * width], far.sum())
        column[(pick >= 0.34) & (pick < 0.355)] = np.nan
        columns.append(column)
    return np.stack(columns, axis=-1)


@functools.cache
def reference(name: str, dtype_name: str):
    """``(x, fj.evaluate(x), fj.firing_strengths(x))`` of one case."""
    dtype = jnp.float32 if dtype_name == "float" else jnp.float64
    system, params = case(name, dtype)
    x = inputs(system, params, seed=NAMES.index(name), dtype=np.dtype(dtype))
    y = np.asarray(fj.evaluate(system, params, x))
    assert np.isfinite(y).all()
    return x, y


def _drivers(tmp_path_factory, dtype_name, names, dtype):
    """Drivers built by the C compilers for every case, and by the C++ compilers
    for ``CXX_NAMES`` (every source compiles as C++: ``test_compiles_as_cxx``)."""
    found = {}
    for compiler in compilers():
        subset = [n for n in names if n in CXX_NAMES or not compiler.endswith("++")]
        folder = tmp_path_factory.mktemp(f"{dtype_name}-{compiler}")
        driver = build([case(n, dtype) for n in subset], dtype_name, compiler, folder)
        found[compiler] = (driver, subset)
    return found


@pytest.fixture(scope="module")
def float_drivers(tmp_path_factory):
    return _drivers(tmp_path_factory, "float", NAMES, jnp.float32)


@pytest.fixture(scope="module")
def double_drivers(tmp_path_factory):
    with jax.enable_x64(True):
        return _drivers(tmp_path_factory, "double", DOUBLE_NAMES, jnp.float64)


def _aggregated(system, params, x):
    """fuzzyjax's aggregated output sets at rows ``x`` (padded: one compile)."""
    n = len(x)
    padded = np.concatenate([x, np.zeros((-n % 256, x.shape[1]), x.dtype)])
    sets = fj.aggregated_output(system, params, padded)
    return np.asarray(sets.membership, np.float64)[:n], np.asarray(sets.grid)


def _near_peak(mu, z, got, slack):
    """Whether ``got`` is a sample where ``mu`` reaches its maximum, within 1e-6
    and ``slack`` (``_valid_choice``'s loose maximum)."""
    k = int(np.argmin(np.abs(z - got)))
    return bool(mu[k] >= mu.max() * (1.0 - 1e-6) * (1 - slack))


def _valid_choice(method, mu, z, got, slack):
    """Whether ``got`` is what ``method`` picks on ``mu`` with every comparison
    loosened by ``slack`` (relative): a tie that rounding may break either way."""
    total, peak = mu.sum(), mu.max()
    k = int(np.argmin(np.abs(z - got)))
    if method == "bisector":
        area, half = np.cumsum(mu), 0.5 * total
        return area[k] >= half * (1 - slack) and (
            k == 0 or area[k - 1] <= half * (1 + slack)
        )
    cut = peak * (1.0 - 1e-6)
    loose, strict = mu >= cut * (1 - slack), mu >= cut * (1 + slack)
    if method == "leftmost_maximum":
        return loose[k] and not strict[:k].any()
    if method == "rightmost_maximum":
        return loose[k] and not strict[k + 1 :].any()
    if method == "middle_of_first_maximum":  # between two loose ends of a first run
        first = int(np.argmax(loose))
        return any(
            abs(got - 0.5 * (z[a] + z[b])) <= slack * max(1.0, abs(got))
            for a in range(first, int(np.argmax(strict)) + 1)
            for b in range(a, len(z))
            if loose[a : b + 1].all() and not strict[:a].any()
        )
    size = np.abs(z)
    if method == "som":
        return loose[k] and not (strict & (size < size[k] * (1 - slack))).any()
    if method == "lom":
        return loose[k] and not (strict & (size > size[k] * (1 + slack))).any()
    means = [z[m].mean() for m in (loose, strict) if m.any()]
    return min(means) - slack <= got <= max(means) + slack


def _compare(system, params, x, y_c, y_ref, tolerance, eps, label):
    """``y_c`` within ``tolerance`` of each output's range of ``y_ref``, except where
    the reference is ill-conditioned, as its own rounding bounds it:

    - a centroid: ``sum(mu z)`` rounds relative to ``|z|``, so the tolerance is of
      ``max(range, |universe end|)``; and a centroid of a set whose total
      membership is tiny: XLA rounds the grid inside its fused kernel differently
      from the grid it reports (by up to ~5e-7 in float32), so the sets' feet
      differ by ``delta`` of that order and the centroid by
      ``delta * range / total``;
    - ties of bisector, mom, som and lom, which rounding breaks either way: the C
      choice must be a valid one on fuzzyjax's own aggregated set;
    - Sugeno weighted averages of large consequent values (far-off inputs), which
      cancel: within ``eps`` times the largest value.
    """
    ranges = np.array([v.universe[1] - v.universe[0] for v in system.outputs])
    if system.kind == "mamdani" and system.defuzzifier == "centroid":
        # sum(mu z) rounds relative to |z|, not to the range
        ranges = np.maximum(ranges, [np.abs(v.universe).max() for v in system.outputs])
    error = np.abs(y_c.astype(np.float64) - y_ref)
    bad = np.flatnonzero((error > tolerance * ranges).any(-1))
    if len(bad) and system.kind == "mamdani":
        mu, z = _aggregated(system, params, x[bad])
    elif len(bad):
        xs = np.where(np.isnan(x[bad]), 0.0, x[bad]).astype(np.float64)
    for j, r in enumerate(bad):
        for o, v in enumerate(system.outputs):
            if error[r, o] <= tolerance * ranges[o]:
                continue
            ok = False
            if system.kind == "mamdani" and system.defuzzifier == "centroid":
                delta = 8 * eps
                ok = error[r, o] <= delta * ranges[o] / max(mu[j, o].sum(), 1e-30)
            elif system.kind == "mamdani":
                method, slack = system.defuzzifier, 64 * eps
                ok = _valid_choice(method, mu[j, o], z[o], y_c[r, o], slack)
                if not ok and method in ("som", "lom"):
                    # A maximum that rounding decides (a plateau at 1 - a few ulps,
                    # as probor leaves it), where fuzzyjax's own choice is not the
                    # exact one either: any point of the plateau is MATLAB's.
                    ok = _near_peak(mu[j, o], z[o], y_c[r, o], slack) and not (
                        _valid_choice(method, mu[j, o], z[o], y_ref[r, o], slack)
                    )
            else:
                block = params.outputs[v.name]
                largest = max(
                    abs(float(np.asarray(block[t.name])[0]))
                    if t.shape == "constant"
                    else float(
                        np.abs(np.asarray(block[t.name], np.float64))
                        @ np.append(np.abs(xs[j]), 1.0)
                    )
                    for t in v.terms
                )
                ok = error[r, o] <= tolerance * ranges[o] + 1e2 * eps * largest
            assert ok, (
                f"{label}, output {v.name!r}: C {y_c[r, o]!r} vs fuzzyjax "
                f"{y_ref[r, o]!r} at {x[r]} (row {r}), {error[r, o] / ranges[o]:.2e} "
                "of the range"
            )


def test_the_cases_cover_every_feature():
    systems = [case(n, jnp.float32)[0] for n in NAMES]
    shapes = {t.shape for s in systems for v in s.inputs for t in v.terms}
    assert set(ALL_SHAPES) <= shapes
    assert {s.defuzzifier for s in systems} >= set(DEFUZZIFIERS) | {
        "weighted_average",
        "weighted_sum",
    }
    for attribute, values in (
        ("and_method", set(fj.norms.TNORMS)),
        ("or_method", set(fj.norms.SNORMS)),
        ("implication", set(fj.norms.TNORMS)),
        ("aggregation", set(fj.norms.SNORMS)),
        ("grid", {"endpoints", "midpoints"}),
        ("kind", {"mamdani", "sugeno"}),
    ):
        assert {getattr(s, attribute) for s in systems} >= values, attribute
    assert {s.activation.method for s in systems} >= set(fj.activation.METHODS)
    hedges = {h for s in systems for r in s.rules for c in r.hedges for h in c}
    assert hedges >= set(fj.hedges.HEDGES)
    assert any(r.consequent_hedges for s in systems for r in s.rules)
    tables = [s.tables for s in systems]
    assert any(t.negated.any() for t in tables)
    assert any(t.is_or.any() for t in tables)
    assert any((t.antecedent < 0).any() for t in tables)
    assert any(s.defaults is not None for s in systems)
    assert any(t.consequent.max(0).min() < 0 for t in tables)  # an output unconcluded
    variables = [v for s in systems for v in (*s.inputs, *s.outputs)]
    assert any(v.lock_range for v in variables)
    assert any(not v.terms for s in systems for v in s.inputs)  # linear ones read it
    assert len([n for n in NAMES if n.startswith("fll:")]) > 20


def _selected_alike(system, params, driver, index, x, among=None):
    """The rows where an activation that selects rules (threshold, first, last,
    highest, lowest) keeps the same rules from the C strengths as from fuzzyjax's.
    Elsewhere a rounding difference in a near tie decides which rules fire, and
    the outputs may differ by a whole rule: those rows (at most 1 % of the rows
    ``among``) are left out."""
    among = np.ones(len(x), bool) if among is None else among
    if system.activation.method in ("general", "proportional"):
        return among
    s_c = driver.run(index, x, firing=True)
    s_ref = np.asarray(fj.firing_strengths(system, params, x))
    kept_c = np.asarray(fj.activation.activate(system.activation, s_c)) > 0
    kept_ref = np.asarray(fj.activation.activate(system.activation, s_ref)) > 0
    alike = (kept_c == kept_ref).all(axis=-1)
    assert alike[among].mean() >= 0.99, f"{(~alike).sum()} rows select other rules"
    return alike & among


# Norms with a jump (drastic: only an exact 1 passes; nilpotent: a + b against 1).
JUMPING_NORMS = {
    "drastic_product",
    "drastic_sum",
    "nilpotent_minimum",
    "nilpotent_maximum",
}


def _jumps(system) -> bool:
    """Whether one of the system's norms jumps, so that an ulp decides an output."""
    used = {system.and_method, system.or_method, system.implication, system.aggregation}
    return bool(used & JUMPING_NORMS)


def _strengths_alike(system, params, driver, index, x):
    """The rows where the C strengths are fuzzyjax's bit for bit. With a jumping
    norm, an ulp of difference in a strength (XLA fuses the degrees' arithmetic as
    it sees fit, and jax 0.8.0 rounds 1 row in 4 differently from jax 0.10.2) moves
    an output by a whole rule or set: those rows are compared in
    ``test_firing_strengths_equal_fuzzyjax`` (to 1e-6), the others here."""
    s_c = driver.run(index, x, firing=True)
    s_ref = np.asarray(fj.firing_strengths(system, params, x))
    alike = ((s_c == s_ref) | (np.isnan(s_c) & np.isnan(s_ref))).all(axis=-1)
    assert alike.mean() >= 0.6, f"{(~alike).sum()} rows have other strengths"
    return alike


@pytest.mark.parametrize("name", NAMES)
def test_float_export_equals_evaluate(name, float_drivers):
    x, y_ref = reference(name, "float")
    system, params = case(name, jnp.float32)
    tolerance = FLOAT_TOLERANCE
    if _jumps(system):
        # On equal strengths the output stage can still jump: a drastic implication
        # passes a set only where it is exactly 1, and XLA rounds the grid inside
        # its fused kernel by up to ~5e-7 (see _compare).
        tolerance = 10 * FLOAT_TOLERANCE
    for compiler, (driver, subset) in float_drivers.items():
        if name not in subset:
            continue
        y_c = driver.run(subset.index(name), x)
        assert np.isfinite(y_c).all(), compiler
        index = subset.index(name)
        rows = None
        if _jumps(system):
            rows = _strengths_alike(system, params, driver, index, x)
        rows = _selected_alike(system, params, driver, index, x, among=rows)
        _compare(
            system,
            params,
            x[rows],
            y_c[rows],
            y_ref[rows],
            tolerance,
            EPS32,
            f"{name} ({compiler})",
        )


@pytest.mark.parametrize("name", [n for n in NAMES if n.startswith("underflow-")])
def test_rows_that_fire_below_floats_range_equal_evaluate(name, float_drivers):
    """Where every rule fires below float's range (min AND of narrow Gaussians),
    the C code takes the set in log space as ``fj.evaluate`` does: the outputs of
    MATLAB's doubles, not the default (which ``_compare``'s allowance for sets of
    tiny total would let pass)."""
    system, params = case(name, jnp.float32)
    x = ROWS.astype(np.float32)
    if name.endswith("-or"):  # (OR rules fire above float's range more often)
        x = np.random.default_rng(1).uniform(0, 1, (2000, 2)).astype(np.float32)
    low = underflowed(system, x)
    assert low.sum() >= 40  # the case is there
    y_ref = np.asarray(fj.evaluate(system, params, x))
    assert np.abs(y_ref[low] - 0.5).max() > 0.2  # (the default is 0.5)
    built = [(c, d, n) for c, (d, n) in float_drivers.items() if name in n]
    assert built  # (a compiler built it)
    for compiler, driver, subset in built:
        y_c = driver.run(subset.index(name), x)
        np.testing.assert_allclose(y_c[low], y_ref[low], atol=1e-5, err_msg=compiler)
        np.testing.assert_allclose(y_c, y_ref, atol=1e-5, err_msg=compiler)


@pytest.mark.parametrize("name", DOUBLE_NAMES)
def test_double_export_equals_float64_evaluate(name, double_drivers):
    with jax.enable_x64(True):
        x, y_ref = reference(name, "double")
        system, params = case(name, jnp.float64)
        for compiler, (driver, subset) in double_drivers.items():
            if name not in subset:
                continue
            y_c = driver.run(subset.index(name), x)
            label = f"{name} ({compiler}, double)"
            rows = _selected_alike(system, params, driver, subset.index(name), x)
            x_, y_c, y_ref_ = x[rows], y_c[rows], y_ref[rows]
            _compare(system, params, x_, y_c, y_ref_, DOUBLE_TOLERANCE, EPS64, label)


@pytest.mark.parametrize(
    "name",
    ["paper", "mixed-sum", "mamdani2", "sugeno1"]
    + [n for n in SYSTEMS if n.startswith("norms") and _jumps(SYSTEMS[n])],
)
def test_firing_strengths_equal_fuzzyjax(name, float_drivers):
    system, params = case(name, jnp.float32)
    x = inputs(system, params, seed=7, n=2000)
    expected = np.asarray(fj.firing_strengths(system, params, x))
    for compiler, (driver, subset) in float_drivers.items():
        if name not in subset:
            continue
        got = driver.run(subset.index(name), x, firing=True)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-6, err_msg=compiler)


def test_compiles_as_cxx(float_drivers, tmp_path):
    """Every exported source compiles as C++ (g++, else clang++) with all warnings."""
    cxx = [c for c in compilers() if c.endswith("++")][:1]  # (the others: CXX_NAMES)
    if not cxx:
        pytest.skip("no C++ compiler (g++, clang++) on this machine")
    folder = next(d for d, n in float_drivers.values() if n == NAMES).binary.parent
    sources = sorted(str(p) for p in folder.glob("s*.c"))
    assert len(sources) == len(NAMES)
    for compiler in cxx:
        command = [compiler, *flags(compiler), "-fsyntax-only", *sources]
        done = subprocess.run(command, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr[-4000:]


def test_c_compilers_are_there():
    """gcc (and clang where installed) compile the export; record which ran."""
    assert c_compilers(), "no C compiler; the comparison tests above are skipped"
