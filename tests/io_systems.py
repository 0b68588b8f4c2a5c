"""Shared by the io tests: random valid systems of every shape, exact round-trip
checks, and two hand-written MATLAB files (the tipping problem, Mamdani and Sugeno)."""

from __future__ import annotations

import math
from dataclasses import replace

import jax
import numpy as np

import fuzzyjax as fj
from fuzzyjax.io.common import bake

# ----------------------------------------------------------------- random systems
MATLAB_SHAPES = (
    "triangle",
    "trapezoid",
    "gaussian",
    "bell",
    "sigmoid",
    "gaussian2",
    "sshape",
    "zshape",
    "pishape",
    "sigmoid_difference",
    "sigmoid_product",
)
FUZZYLITE_ONLY_SHAPES = ("rectangle", "ramp", "cosine", "spike", "concave")
# fuzzylite's Triangle / Trapezoid with vertices out of order (.fll and C, not .fis)
UNORDERED_SHAPES = ("unordered_triangle", "unordered_trapezoid")


def random_parameters(rng, shape, lo, hi):
    """Valid parameters of ``shape`` for a universe ``(lo, hi)``, well inside it."""
    span = hi - lo
    u = lambda n: np.sort(rng.uniform(lo + 0.05 * span, hi - 0.05 * span, n))  # noqa: E731
    width = lambda: rng.uniform(0.1, 0.3) * span  # noqa: E731
    if shape == "triangle":
        return tuple(u(3))
    if shape == "trapezoid":
        p = list(u(4))
        side = rng.integers(3)
        if side == 1:
            p[0] = p[1] = -math.inf
        elif side == 2:
            p[2] = p[3] = math.inf
        return tuple(p)
    if shape == "gaussian":
        return (u(1)[0], width())
    if shape == "bell":
        return (width(), rng.uniform(1.0, 3.0), u(1)[0])
    if shape == "sigmoid":
        return (rng.choice([-1, 1]) * 10.0 / span, u(1)[0])
    if shape == "gaussian2":
        c1, c2 = u(2)
        return (c1, width(), c2, width())
    if shape in ("sshape", "zshape", "rectangle"):
        return tuple(u(2))
    if shape == "pishape":
        return tuple(u(4))
    if shape in ("sigmoid_difference", "sigmoid_product"):
        c1, c2 = u(2)
        s = 20.0 / span
        return (s, c1, s if shape == "sigmoid_difference" else -s, c2)
    if shape == "ramp":
        return tuple(u(2)[:: rng.choice([-1, 1])])
    if shape in ("cosine", "spike"):
        return (u(1)[0], 2 * width())
    if shape == "concave":
        return tuple(u(2)[:: rng.choice([-1, 1])])
    if shape in UNORDERED_SHAPES:  # any order but the sorted one
        n = 3 if shape == "unordered_triangle" else 4
        order = rng.permutation(n)
        if (order == np.arange(n)).all():
            order = order[::-1]
        return tuple(u(n)[order])
    raise AssertionError(shape)


def random_system(
    rng,
    kind="mamdani",
    shapes=MATLAB_SHAPES,
    defaults=False,
    sugeno_operators=True,
    defuzzifiers=("centroid", "bisector", "mom", "som", "lom"),
    complements=False,
):
    """A random, valid system and its parameters (the terms' own values); with
    ``complements`` (Mamdani), about a quarter of the consequents complemented
    (MATLAB's negated consequents)."""
    n_in, n_out = int(rng.integers(1, 4)), int(rng.integers(1, 3))

    def variable(name, lo, hi, term_shapes):
        n = int(rng.integers(2, 5))
        terms = []
        for j in range(n):
            shape = term_shapes[int(rng.integers(len(term_shapes)))]
            if shape == "constant":
                p = (rng.uniform(lo, hi),)
            elif shape == "linear":
                p = tuple(rng.uniform(-1, 1, n_in + 1))
            else:
                p = random_parameters(rng, shape, lo, hi)
            terms.append(fj.Term(f"t{j}", shape, p))
        return fj.Variable(name, (lo, hi), tuple(terms))

    def universe():
        lo = rng.uniform(-10, 10)
        return lo, lo + rng.uniform(1, 20)

    inputs = tuple(variable(f"x{i}", *universe(), shapes) for i in range(n_in))
    out_shapes = shapes if kind == "mamdani" else ("constant", "linear")
    outputs = tuple(variable(f"y{o}", *universe(), out_shapes) for o in range(n_out))
    rules = []
    for _ in range(int(rng.integers(2, 8))):
        chosen = [i for i in range(n_in) if rng.random() < 0.7] or [0]
        antecedent = tuple(
            (
                inputs[i].name,
                inputs[i].terms[int(rng.integers(len(inputs[i].terms)))].name,
                bool(rng.random() < 0.3),
            )
            for i in chosen
        )
        targets = [o for o in range(n_out) if rng.random() < 0.7] or [0]
        if not rules:  # every output is concluded on by some rule
            targets = list(range(n_out))
        consequent = tuple(
            (
                outputs[o].name,
                outputs[o].terms[int(rng.integers(len(outputs[o].terms)))].name,
            )
            for o in targets
        )
        weight = 1.0 if rng.random() < 0.5 else float(rng.uniform(0.1, 1.0))
        # (one clause reads the same with either connective; .fll writes none)
        connective = "or" if len(chosen) > 1 and rng.random() < 0.3 else "and"
        complemented = ()
        if complements and kind == "mamdani":
            complemented = tuple(bool(rng.random() < 0.25) for _ in consequent)
        rules.append(
            fj.Rule(
                antecedent, consequent, connective, weight, complemented=complemented
            )
        )
    options = dict(
        and_method=str(rng.choice(["min", "product"])),
        or_method=str(rng.choice(["max", "probor"])),
    )
    if kind == "mamdani":
        options.update(
            implication=str(rng.choice(["min", "product"])),
            aggregation=str(rng.choice(["max", "sum", "probor"])),
            defuzzifier=str(rng.choice(list(defuzzifiers))),
            resolution=int(rng.integers(11, 102)),
            grid=str(rng.choice(["endpoints", "midpoints"])),
        )
    else:
        options["defuzzifier"] = str(rng.choice(["weighted_average", "weighted_sum"]))
        if sugeno_operators:
            options["implication"] = str(rng.choice(["min", "product"]))
            options["aggregation"] = str(rng.choice(["max", "sum", "probor"]))
    if defaults:  # (None, ..., None) is written and read back as None
        values = tuple(
            None if rng.random() < 0.5 else float(rng.uniform(*v.universe))
            for v in outputs
        )
        options["defaults"] = None if values == (None,) * n_out else values
    system = fj.FuzzySystem(inputs, outputs, rules, kind=kind, name="random", **options)
    return system, system.init_params()


def same_params(a, b) -> bool:
    leaves_a, tree_a = jax.tree_util.tree_flatten(a)
    leaves_b, tree_b = jax.tree_util.tree_flatten(b)
    return tree_a == tree_b and all(
        np.array_equal(np.asarray(x), np.asarray(y))
        for x, y in zip(leaves_a, leaves_b, strict=True)
    )


def without_units(system):
    """``system`` with every variable's unit dropped (neither format stores units)."""
    strip = lambda vs: tuple(replace(v, unit="") for v in vs)  # noqa: E731
    return replace(system, inputs=strip(system.inputs), outputs=strip(system.outputs))


def assert_round_trip(system, params, loaded):
    """``loaded`` is ``system`` with the values of ``params``, exactly."""
    system2, params2 = loaded
    assert system2 == without_units(bake(system, params, "test"))
    assert same_params(params2, bake(system, params, "test").init_params())


# ---------------------------------------------------------------- hand-written files
HAND_WRITTEN_MAMDANI = """\
% The tipping problem, as in MATLAB's documentation, written by hand.
%   two inputs, one output, three rules

[System]
Name = 'tipper'
Type='mamdani'
Version=2.0
NumInputs=2
NumOutputs=1
NumRules=3
AndMethod='min'
OrMethod='max'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='centroid'

[Input1]
Name='service'
Range=[0 10]
NumMFs=3
MF1='poor':'gaussmf',[1.5 0]
MF2='good':'gaussmf',[1.5 5]
MF3='excellent':'gaussmf',[1.5 10]

   [Input2]
Name='food'
Range=[0,10]
NumMFs=2
# a comment in the middle
MF1 = 'rancid' : 'trapmf' , [ -Inf -Inf 1 3 ]
MF2='delicious':'trapmf',[7 9 Inf Inf]

[Output1]
Name='tip'
Range=[0 30]
NumMFs=3
MF1='cheap':'trimf',[0 5 10]
MF2='average':'trimf',[10 15 20]
MF3='generous':'trimf',[20 25 30]

[Rules]
1 1, 1 (1) : 2
2 0, 2 (1) : 1
3 2, 3 (0.5) : 2
"""

HAND_WRITTEN_SUGENO = """\
[System]
Name='tippersg'
Type='sugeno'
NumInputs=2
NumOutputs=1
NumRules=3
DefuzzMethod='wtaver'

[Input1]
Name='service'
Range=[0 10]
NumMFs=2
MF1='poor':'gbellmf',[2 4 0]
MF2='good':'sigmf',[2 5]

[Input2]
Name='food'
Range=[0 10]
NumMFs=2
MF1='rancid':'zmf',[1 4]
MF2='delicious':'smf',[6 9]

[Output1]
Name='tip'
Range=[0 30]
NumMFs=2
MF1='cheap':'constant',[5]
MF2='generous':'linear',[1 0.5 10]

[Rules]
1 -2, 1 (1) : 1
2 2, 2 (1) : 2
0 1, 1 (0.25) : 1
"""
