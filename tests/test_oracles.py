"""fuzzyjax against simpful, pyfuzzylite and scikit-fuzzy (Mamdani, sampled centroid).

Every system here is written once as a plain description (``SystemSpec``) and built
from it in all four libraries, so the comparison checks inference, not transcription.

- simpful samples each output universe at ``resolution`` points from lo to hi
  inclusive (fuzzyjax ``grid="endpoints"``); pyfuzzylite's centroid is a midpoint
  rule over ``resolution`` cells (fuzzyjax ``grid="midpoints"``). Both form the same
  sums as fuzzyjax, so in float64 the outputs agree to rounding: the tolerance is
  1e-6 relative (plus 1e-9 of the universe width for values near zero).
- scikit-fuzzy adds every clip point to its universe and integrates the
  piecewise-linear set exactly, where fuzzyjax sums samples; the two differ by up to
  about half a grid step (0.04 cm/s and 0.72 deg/s on the paper's controller), so
  they are compared within one step of the output universe, ``(hi - lo) / (N - 1)``.

Conventions of the oracles that the helpers below take care of: where no rule fires,
simpful returns 0 and pyfuzzylite NaN (or fails dividing by a zero area) while fuzzyjax
returns the universe's midpoint, so such points are checked apart; simpful carries one
output per rule, so multi-output rules are split; scikit-fuzzy clips inputs to its
universe and interpolates memberships sampled on it, so its inputs stay inside the
universe and its input universes contain every kink.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import NamedTuple

import fuzzylite as fl
import jax
import jax.numpy as jnp
import numpy as np
import pytest
import simpful as sf
import skfuzzy as fuzz
from skfuzzy import control as skctrl

import fuzzyjax as fj

INF = math.inf
RESOLUTION = 201
EXACT_RTOL = 1e-6  # simpful and pyfuzzylite compute the same sums as fuzzyjax
EXACT_ATOL = 1e-9  # times the universe width, for values near zero
FIRING_ATOL = 1e-12  # simpful and pyfuzzylite evaluate the same closed forms
# scikit-fuzzy fuzzifies by linear interpolation of memberships sampled on its input
# universe; with the kinks among the samples this is exact for piecewise-linear sets
# and within h^2 / (8 sigma^2) ~ 1e-5 for the smooth ones on 2001 points.
SKFUZZY_FIRING_ATOL = 1e-4
SKFUZZY_INPUT_POINTS = 2001
EMPTY = 1e-9  # total sampled membership below which a point counts as "no rule fired"


@pytest.fixture(scope="module", autouse=True)
def _float64():
    """Run this module's JAX code in float64, leaving other test modules alone."""
    with jax.enable_x64(True):
        yield


@pytest.fixture(scope="module", autouse=True)
def _fuzzylite_exact():
    """pyfuzzylite triggers a rule only when its degree exceeds ``abs_tolerance``
    (1e-5 by default) and compares with that slack elsewhere; fuzzyjax keeps every
    degree, so this module sets the tolerance to 0."""
    saved = fl.lib.abs_tolerance
    fl.lib.abs_tolerance = 0.0
    yield
    fl.lib.abs_tolerance = saved


# ---------------------------------------------------------------- descriptions
class VarSpec(NamedTuple):
    name: str
    universe: tuple[float, float]
    terms: tuple[tuple[str, str, tuple[float, ...]], ...]  # (name, shape, params)


class RuleSpec(NamedTuple):
    clauses: tuple[tuple[str, str, bool], ...]  # (input, term, negated)
    connective: str  # "and" | "or"
    consequents: tuple[tuple[str, str], ...]  # (output, term)
    weight: float


class SystemSpec(NamedTuple):
    name: str
    inputs: tuple[VarSpec, ...]
    outputs: tuple[VarSpec, ...]
    rules: tuple[RuleSpec, ...]
    and_method: str = "min"
    or_method: str = "max"
    implication: str = "min"
    aggregation: str = "max"


def _partition(name, universe, term_names, peaks):
    """Strong partition: triangles on the neighbours' peaks, open shoulders."""
    p = [float(q) for q in peaks]
    terms = [(term_names[0], "trapezoid", (-INF, -INF, p[0], p[1]))]
    terms += [
        (term_names[i], "triangle", (p[i - 1], p[i], p[i + 1]))
        for i in range(1, len(p) - 1)
    ]
    terms.append((term_names[-1], "trapezoid", (p[-2], p[-1], INF, INF)))
    return VarSpec(name, universe, tuple(terms))


def _evenly_spaced(name, universe, term_names, half_width):
    centres = np.linspace(*universe, len(term_names))
    terms = tuple(
        (t, "triangle", (float(c - half_width), float(c), float(c + half_width)))
        for t, c in zip(term_names, centres, strict=True)
    )
    return VarSpec(name, universe, terms)


def paper_spec(vector) -> SystemSpec:
    """The paper's controller, written out from shared/spec/paper-setup.md."""
    a0, a1, a2, a3, a4, b1, b2, b3, b4 = vector
    heading = ("VNA", "NA", "ZA", "PA", "VPA")
    inputs = (
        _partition(
            "e_d", (0.0, 100.0), ("ZD", "SD", "MD", "LD", "VLD"), (0, b1, b2, b3, b4)
        ),
        _partition("e_theta", (-180.0, 180.0), heading, (a4, a3, a0, a1, a2)),
    )
    outputs = (
        _evenly_spaced("V", (0.0, 20.0), ("ZS", "SS", "MS", "FS", "VFS"), 5.0),
        _evenly_spaced(
            "omega", (-180.0, 180.0), ("LNAV", "MNAV", "ZAV", "MPAV", "LPAV"), 90.0
        ),
    )
    omega = {"ZA": "ZAV", "PA": "MPAV", "NA": "MNAV", "VPA": "LPAV", "VNA": "LNAV"}
    speed = {"SD": "SS", "MD": "MS", "LD": "FS", "VLD": "VFS"}
    rules = []
    for d in ("ZD", "SD", "MD", "LD", "VLD"):
        for a in ("ZA", "PA", "NA", "VPA", "VNA"):
            v = ("SS" if a == "ZA" else "ZS") if d == "ZD" else speed[d]
            rules.append(
                RuleSpec(
                    (("e_d", d, False), ("e_theta", a, False)),
                    "and",
                    (("V", v), ("omega", omega[a])),
                    1.0,
                )
            )
    return SystemSpec("paper", inputs, outputs, tuple(rules))


def _random_term(rng, name, lo, hi, shape):
    w = hi - lo
    if shape == "triangle":
        b = rng.uniform(lo, hi)
        params = (b - rng.uniform(0.05, 0.6) * w, b, b + rng.uniform(0.05, 0.6) * w)
    elif shape == "trapezoid":
        b, c = np.sort(rng.uniform(lo, hi, 2))
        a, d = b - rng.uniform(0.05, 0.4) * w, c + rng.uniform(0.05, 0.4) * w
        kind = rng.integers(3)  # closed, left shoulder, right shoulder
        params = (
            (a, b, c, d)
            if kind == 0
            else (-INF, -INF, c, d)
            if kind == 1
            else (a, b, INF, INF)
        )
    elif shape == "gaussian":
        params = (rng.uniform(lo, hi), rng.uniform(0.05, 0.4) * w)
    elif shape == "bell":
        params = (
            rng.uniform(0.05, 0.4) * w,
            rng.uniform(0.5, 4.0),
            rng.uniform(lo, hi),
        )
    else:  # sigmoid: slope, center
        params = (rng.choice([-1, 1]) * rng.uniform(2.0, 20.0) / w, rng.uniform(lo, hi))
    return (name, shape, tuple(float(p) for p in params))


SHAPES = ("triangle", "trapezoid", "gaussian", "bell", "sigmoid")


def _random_variable(rng, name, shapes):
    lo = float(rng.uniform(-50.0, 50.0))
    hi = lo + float(rng.uniform(1.0, 100.0))
    n = int(rng.integers(2, 8))
    extra = rng.choice(shapes, max(0, n - len(shapes)))
    if n >= len(shapes):  # every shape at least once
        picks = rng.permutation([*shapes, *extra])
    else:
        picks = rng.choice(shapes, n)
    terms = tuple(
        _random_term(rng, "t" + "abcdefg"[j], lo, hi, str(s))
        for j, s in enumerate(picks)
    )
    return VarSpec(name, (lo, hi), terms)


def random_spec(seed: int, **operators) -> SystemSpec:
    """A random Mamdani system: 1-3 inputs, 1-2 outputs, 2-7 terms of mixed shapes,
    AND and OR rules with don't-care and NOT clauses, shared consequents, weights."""
    rng = np.random.default_rng(seed)
    n_in = 1 + seed % 3
    inputs = tuple(_random_variable(rng, "in_" + "abc"[i], SHAPES) for i in range(n_in))
    outputs = tuple(
        _random_variable(
            rng, "out_" + "ab"[o], ("triangle", "trapezoid", "gaussian", "bell")
        )
        for o in range(1 + seed % 2)
    )
    rules = []
    for r in range(int(rng.integers(6, 13))):
        used = [v for v in inputs if rng.random() > 0.3] or [inputs[r % n_in]]
        clauses = tuple(
            (v.name, v.terms[rng.integers(len(v.terms))][0], bool(rng.random() < 0.2))
            for v in used
        )
        connective = "or" if len(clauses) > 1 and rng.random() < 0.3 else "and"
        targets = [o for o in outputs if rng.random() > 0.3] or [
            outputs[r % len(outputs)]
        ]
        consequents = tuple(
            (o.name, o.terms[rng.integers(len(o.terms))][0]) for o in targets
        )
        weight = 1.0 if rng.random() < 0.4 else float(rng.uniform(0.2, 1.0))
        rules.append(RuleSpec(clauses, connective, consequents, weight))
    # Several rules with one consequent (they must combine, not overwrite), and every
    # output named by at least one rule.
    rules[1] = rules[1]._replace(consequents=rules[0].consequents)
    rules[2] = rules[2]._replace(consequents=rules[0].consequents)
    for o in outputs:
        if not any(o.name == c[0] for r in rules for c in r.consequents):
            rules.append(
                RuleSpec(
                    ((inputs[0].name, inputs[0].terms[0][0], False),),
                    "and",
                    ((o.name, o.terms[0][0]),),
                    1.0,
                )
            )
    defaults = dict(
        and_method=("min", "product")[seed % 2],
        or_method=("max", "probor")[(seed // 2) % 2],
    )
    defaults.update(operators)
    return SystemSpec(f"random{seed}", inputs, outputs, tuple(rules), **defaults)


# ---------------------------------------------------------------- builders
def to_fuzzyjax(spec: SystemSpec, grid="endpoints", resolution=RESOLUTION):
    def variable(v):
        return fj.Variable(v.name, v.universe, tuple(fj.Term(*t) for t in v.terms))

    rules = tuple(
        fj.Rule(r.clauses, r.consequents, r.connective, r.weight) for r in spec.rules
    )
    return fj.FuzzySystem(
        tuple(variable(v) for v in spec.inputs),
        tuple(variable(v) for v in spec.outputs),
        rules,
        and_method=spec.and_method,
        or_method=spec.or_method,
        implication=spec.implication,
        aggregation=spec.aggregation,
        resolution=resolution,
        grid=grid,
        name=spec.name,
    )


class _SimpfulBell(sf.MF_object):
    """Generalised bell for simpful, which has none built in."""

    def __init__(self, a, b, c):
        self._a, self._b, self._c = a, b, c

    def _execute(self, x):
        return 1.0 / (1.0 + abs((x - self._c) / self._a) ** (2.0 * self._b))


def _simpful_mf(shape, p):
    if shape == "triangle":
        return sf.Triangular_MF(*p)
    if shape == "trapezoid":
        return sf.Trapezoidal_MF(*p)
    if shape == "gaussian":
        return sf.Gaussian_MF(mu=p[0], sigma=p[1])
    if shape == "bell":
        return _SimpfulBell(*p)
    return sf.Sigmoid_MF(c=p[1], a=p[0])


class SimpfulSystem(NamedTuple):
    system: sf.FuzzySystem
    rule_of: list[int]  # spec rule index of each simpful rule (one output each)


def to_simpful(spec: SystemSpec) -> SimpfulSystem:
    assert spec.implication == "min", "simpful's Mamdani implication is min"
    operators = ["AND_PRODUCT"] if spec.and_method == "product" else None
    system = sf.FuzzySystem(operators=operators, show_banner=False, verbose=False)
    for v in spec.inputs + spec.outputs:
        sets = [
            sf.FuzzySet(function=_simpful_mf(shape, p), term=t)
            for t, shape, p in v.terms
        ]
        lv = sf.LinguisticVariable(
            sets, concept=v.name, universe_of_discourse=list(v.universe)
        )
        system.add_linguistic_variable(v.name, lv)
    # simpful's text operators: AND is min (product with AND_PRODUCT), OR is max and
    # OR_p the probabilistic sum.
    join = {"and": "AND", "or": "OR" if spec.or_method == "max" else "OR_p"}
    texts, rule_of = [], []
    for i, r in enumerate(spec.rules):
        parts = []
        for var, term, negated in r.clauses:
            clause = f"({var} IS {term})"
            # doubled parentheses: simpful reads a leading "(NOT" as negating
            # everything that follows
            parts.append(f"((NOT {clause}))" if negated else clause)
        expression = parts[0]
        for part in parts[1:]:
            expression = f"({expression} {join[r.connective]} {part})"
        for out, term in r.consequents:
            texts.append(f"IF {expression} THEN ({out} IS {term}) WEIGHT {r.weight!r}")
            rule_of.append(i)
    system.add_rules(texts)
    return SimpfulSystem(system, rule_of)


_AGGREGATE = {"max": max, "sum": sum, "probor": sf.probor}


def run_simpful(spec: SystemSpec, oracle: SimpfulSystem, x):
    """Outputs (NaN where no rule for the output fired: simpful returns 0 there) and
    weighted firings."""
    names = [v.name for v in spec.inputs]
    outputs = [v.name for v in spec.outputs]
    weights = np.array([r.weight for r in spec.rules])
    y = np.full((len(x), len(outputs)), np.nan)
    firing = np.zeros((len(x), len(spec.rules)))
    for k, row in enumerate(x):
        for name, value in zip(names, row, strict=True):
            oracle.system.set_variable(name, value)
        strengths = oracle.system.get_firing_strengths()
        for s, i in zip(strengths, oracle.rule_of, strict=True):
            firing[k, i] = s * weights[i]
        result = oracle.system.Mamdani_inference(
            subdivisions=RESOLUTION,
            aggregation_function=_AGGREGATE[spec.aggregation],
            ignore_warnings=True,
        )
        for o, name in enumerate(outputs):
            rules = [i for i, r in enumerate(spec.rules) if name in dict(r.consequents)]
            if firing[k, rules].any():
                y[k, o] = result[name]
            else:
                assert result[name] == 0.0  # simpful's value for an empty set
    return y, firing


def _fuzzylite_term(name, shape, p):
    if shape == "triangle":
        return fl.Triangle(name, *p)
    if shape == "trapezoid":
        return fl.Trapezoid(name, *p)  # infinite ends are open shoulders in fuzzylite
    if shape == "gaussian":
        return fl.Gaussian(name, p[0], p[1])
    if shape == "bell":
        a, b, c = p
        return fl.Bell(name, c, a, b)  # center, width, slope
    return fl.Sigmoid(name, p[1], p[0])  # inflection, slope


_FL_TNORM = {"min": fl.Minimum, "product": fl.AlgebraicProduct}
_FL_SNORM = {"max": fl.Maximum, "probor": fl.AlgebraicSum, "sum": fl.UnboundedSum}


def to_fuzzylite(spec: SystemSpec, resolution=RESOLUTION) -> fl.Engine:
    engine = fl.Engine(name=spec.name)
    engine.input_variables = [
        fl.InputVariable(
            name=v.name,
            minimum=v.universe[0],
            maximum=v.universe[1],
            lock_range=False,
            terms=[_fuzzylite_term(*t) for t in v.terms],
        )
        for v in spec.inputs
    ]
    engine.output_variables = [
        fl.OutputVariable(
            name=v.name,
            minimum=v.universe[0],
            maximum=v.universe[1],
            lock_range=False,
            lock_previous=False,
            default_value=math.nan,
            aggregation=_FL_SNORM[spec.aggregation](),
            defuzzifier=fl.Centroid(resolution),
            terms=[_fuzzylite_term(*t) for t in v.terms],
        )
        for v in spec.outputs
    ]
    texts = []
    for r in spec.rules:
        premise = f" {r.connective} ".join(
            f"{var} is {'not ' if negated else ''}{term}"
            for var, term, negated in r.clauses
        )
        conclusion = " and ".join(f"{out} is {term}" for out, term in r.consequents)
        texts.append(f"if {premise} then {conclusion} with {r.weight!r}")
    engine.rule_blocks = [
        fl.RuleBlock(
            name="rules",
            conjunction=_FL_TNORM[spec.and_method](),
            disjunction=_FL_SNORM[spec.or_method](),
            implication=_FL_TNORM[spec.implication](),
            activation=fl.General(),
            rules=[fl.Rule.create(text, engine) for text in texts],
        )
    ]
    return engine


def run_fuzzylite(spec: SystemSpec, engine: fl.Engine, x, grid=None):
    """Outputs (NaN where no rule fired), weighted firings, and optionally the
    aggregated output sets sampled at ``grid[o]``."""
    names = [v.name for v in spec.inputs]
    outputs = [engine.output_variable(v.name) for v in spec.outputs]
    rules = engine.rule_blocks[0].rules
    y = np.full((len(x), len(outputs)), np.nan)
    firing = np.zeros((len(x), len(rules)))
    sets = None if grid is None else np.zeros((len(x), len(outputs), grid.shape[1]))
    for k, row in enumerate(x):
        for name, value in zip(names, row, strict=True):
            engine.input_variable(name).value = float(value)
        try:
            engine.process()
        except ZeroDivisionError:  # a rule fired but its sets have no area on the grid
            pass
        firing[k] = [rule.activation_degree for rule in rules]
        for o, out in enumerate(outputs):
            y[k, o] = out.value
            if sets is not None:
                sets[k, o] = [out.fuzzy.membership(float(z)) for z in grid[o]]
    return y, firing, sets


def _skfuzzy_mf(universe, shape, p):
    if shape == "triangle":
        return fuzz.trimf(universe, list(p))
    if shape == "trapezoid":
        a, b, c, d = p  # open shoulders: feet beyond the universe
        if math.isinf(a):
            a = b = universe[0] - 1.0
        if math.isinf(d):
            c = d = universe[-1] + 1.0
        return fuzz.trapmf(universe, [a, b, c, d])
    if shape == "gaussian":
        return fuzz.gaussmf(universe, p[0], p[1])
    if shape == "bell":
        return fuzz.gbellmf(universe, *p)
    return fuzz.sigmf(universe, p[1], p[0])


def _probor(a, b):
    return a + b - a * b


class SkfuzzySystem(NamedTuple):
    simulation: skctrl.ControlSystemSimulation
    rules: list


def to_skfuzzy(spec: SystemSpec) -> SkfuzzySystem:
    assert spec.implication == "min" and spec.aggregation == "max"
    variables = {}
    for v in spec.inputs:
        lo, hi = v.universe
        kinks = [q for _, s, p in v.terms if s in ("triangle", "trapezoid") for q in p]
        kinks = [q for q in kinks if lo <= q <= hi]
        universe = np.union1d(np.linspace(lo, hi, SKFUZZY_INPUT_POINTS), kinks)
        variables[v.name] = skctrl.Antecedent(universe, v.name)
    for v in spec.outputs:
        universe = np.linspace(*v.universe, RESOLUTION)  # the shared output grid
        variables[v.name] = skctrl.Consequent(
            universe, v.name, defuzzify_method="centroid"
        )
    for v in spec.inputs + spec.outputs:
        var = variables[v.name]
        for t, shape, p in v.terms:
            var[t] = _skfuzzy_mf(var.universe, shape, p)
    and_func = np.fmin if spec.and_method == "min" else np.multiply
    or_func = np.fmax if spec.or_method == "max" else _probor
    rules = []
    for r in spec.rules:
        expression = None
        for var, term, negated in r.clauses:
            clause = ~variables[var][term] if negated else variables[var][term]
            if expression is None:
                expression = clause
            elif r.connective == "and":
                expression = expression & clause
            else:
                expression = expression | clause
        consequents = [variables[out][term] % r.weight for out, term in r.consequents]
        rules.append(
            skctrl.Rule(expression, consequents, and_func=and_func, or_func=or_func)
        )
    return SkfuzzySystem(
        skctrl.ControlSystemSimulation(skctrl.ControlSystem(rules)), rules
    )


def run_skfuzzy(spec: SystemSpec, oracle: SkfuzzySystem, x):
    """Outputs (NaN where scikit-fuzzy finds an empty set) and weighted firings."""
    sim = oracle.simulation
    weights = np.array([r.weight for r in spec.rules])
    y = np.full((len(x), len(spec.outputs)), np.nan)
    firing = np.zeros((len(x), len(spec.rules)))
    for k, row in enumerate(x):
        for v, value in zip(spec.inputs, row, strict=True):
            sim.input[v.name] = float(value)
        sim.compute()
        firing[k] = [float(rule.aggregate_firing[sim]) for rule in oracle.rules]
        for o, v in enumerate(spec.outputs):
            y[k, o] = sim.output.get(v.name, np.nan)
    return y, firing * weights


# ---------------------------------------------------------------- inputs and checks
def sample_inputs(spec: SystemSpec, n: int, seed: int, inside: bool = False):
    """Random inputs, about a fifth of them exactly at a term's kink or centre; off
    the universe by up to a tenth of its width unless ``inside``."""
    rng = np.random.default_rng(seed)
    columns = []
    for v in spec.inputs:
        lo, hi = v.universe
        margin = 0.0 if inside else 0.1 * (hi - lo)
        column = rng.uniform(lo - margin, hi + margin, n)
        special = [
            q
            for _, shape, p in v.terms
            for q in {"gaussian": p[:1], "bell": p[2:], "sigmoid": p[1:]}.get(shape, p)
            if math.isfinite(q) and lo - margin <= q <= hi + margin
        ]
        if special:
            at = rng.random(n) < 0.2
            column[at] = rng.choice(special, at.sum())
        columns.append(column)
    return np.stack(columns, axis=-1)


class Ours(NamedTuple):
    y: np.ndarray  # (B, n_outputs)
    firing: np.ndarray  # (B, n_rules), weighted
    sets: np.ndarray  # (B, n_outputs, G), aggregated output sets
    grid: np.ndarray  # (n_outputs, G)
    defaults: tuple[float, ...]

    @property
    def empty(self):
        """Per point and output, whether no rule fired (numerically)."""
        return self.sets.sum(axis=-1) <= EMPTY


@jax.jit
def _inspect(system, params, x):
    # One compilation for the three public entry points (the suites' main cost).
    sets = fj.aggregated_output(system, params, x)
    y = fj.evaluate(system, params, x)
    return y, fj.firing_strengths(system, params, x), sets.membership, sets.grid


def run_fuzzyjax(system, params, x) -> Ours:
    out = jax.device_get(_inspect(system, params, jnp.asarray(x)))
    return Ours(*(np.asarray(a) for a in out), system.default_values())


def _report(label, ours, theirs, scale=1.0):
    """Print the largest differences (relative ones where the value is not near 0)."""
    diff = np.abs(ours - theirs)
    rel = diff / np.maximum(np.abs(theirs), 1e-3 * scale)
    print(f"{label}: max abs {diff.max():.3g}, max rel {rel.max():.3g}")
    return diff


def check_exact(spec, ours: Ours, y_ref, label):
    """fuzzyjax equals an exact oracle where a rule fired, and its default elsewhere.

    ``y_ref`` is NaN where the oracle's aggregated set is empty."""
    y, empty = ours.y, ours.empty
    assert np.isfinite(y).all()
    defaults = np.broadcast_to(ours.defaults, y.shape)
    np.testing.assert_array_equal(y[empty], defaults[empty])
    assert (np.isfinite(y_ref) | empty).all(), f"{label}: oracle empty, fuzzyjax not"
    fired = ~empty & np.isfinite(y_ref)
    assert fired.mean() > 0.5, f"{label}: too few points where a rule fired"
    for o, v in enumerate(spec.outputs):
        f = fired[:, o]
        width = v.universe[1] - v.universe[0]
        _report(f"{label} {v.name}", y[f, o], y_ref[f, o], width)
        np.testing.assert_allclose(
            y[f, o], y_ref[f, o], rtol=EXACT_RTOL, atol=EXACT_ATOL * width
        )


def check_firing(ours: Ours, firing_ref, atol, label):
    _report(f"{label} firing", ours.firing, firing_ref)
    np.testing.assert_allclose(ours.firing, firing_ref, rtol=0, atol=atol)


# ---------------------------------------------------------------- the systems
PAPER_VECTORS = {
    "published": fj.presets.PUBLISHED_VECTOR,
    "default": fj.presets.DEFAULT_VECTOR,
}
RANDOM_SEEDS = (0, 1, 2)
CASES = [f"paper-{w}" for w in PAPER_VECTORS] + [f"random{s}" for s in RANDOM_SEEDS]
# Inputs per system: the first ones inside the input universes (scikit-fuzzy clips
# to them), the rest up to a tenth of the width beyond.
N_INSIDE = {"paper": 30, "random": 24}
N_OUTSIDE = {"paper": 15, "random": 12}


@functools.cache
def _case(name):
    """The description, the fuzzyjax system and params (endpoints grid), inputs."""
    if name.startswith("paper"):
        which = name.split("-")[1]
        spec = paper_spec(PAPER_VECTORS[which])
        system, params = fj.presets.paper_controller(
            optimised=which == "published", dtype=jnp.float64
        )
        kind = "paper"
    else:
        spec = random_spec(int(name.removeprefix("random")))
        system = to_fuzzyjax(spec)
        params = system.init_params(jnp.float64)
        kind = "random"
    x = np.concatenate(
        [
            sample_inputs(spec, N_INSIDE[kind], seed=11, inside=True),
            sample_inputs(spec, N_OUTSIDE[kind], seed=12),
        ]
    )
    return spec, system, params, x, N_INSIDE[kind]


@functools.cache
def _ours(name, grid) -> Ours:
    _, system, params, x, _ = _case(name)
    return run_fuzzyjax(dataclasses.replace(system, grid=grid), params, x)


def test_random_specs_cover_the_features():
    """The random systems exercise what the oracle comparison is meant to cover."""
    specs = [random_spec(s) for s in RANDOM_SEEDS]
    assert {len(s.inputs) for s in specs} == {1, 2, 3}
    assert {s.and_method for s in specs} == {"min", "product"}
    assert {s.or_method for s in specs} == {"max", "probor"}
    shapes = {t[1] for s in specs for v in s.inputs + s.outputs for t in v.terms}
    assert shapes == set(SHAPES)
    assert all(2 <= len(v.terms) <= 7 for s in specs for v in s.inputs + s.outputs)
    rules = [r for s in specs for r in s.rules]
    assert any(r.connective == "or" for r in rules)
    assert any(neg for r in rules for _, _, neg in r.clauses)
    assert any(len(r.clauses) < len(s.inputs) for s in specs for r in s.rules)
    assert any(r.weight < 1 for r in rules)
    for s in specs:
        consequents = [c for r in s.rules for c in r.consequents]
        assert len(set(consequents)) < len(consequents)  # shared consequents


def test_paper_spec_is_the_preset():
    """The written-out description and ``fj.presets`` describe the same system."""
    for which, optimised in (("published", True), ("default", False)):
        spec = paper_spec(PAPER_VECTORS[which])
        system, params = fj.presets.paper_controller(optimised, dtype=jnp.float64)
        assert system.grid == "endpoints" and system.resolution == RESOLUTION
        assert (system.and_method, system.implication) == ("min", "min")
        assert system.aggregation == "max" and system.defuzzifier == "centroid"
        for block, variables in (
            (params.inputs, spec.inputs),
            (params.outputs, spec.outputs),
        ):
            for v in variables:
                for term, _, p in v.terms:
                    np.testing.assert_array_equal(np.asarray(block[v.name][term]), p)
        assert len(system.rules) == len(spec.rules)
        for rule, r in zip(system.rules, spec.rules, strict=True):
            assert (rule.antecedent, rule.consequent) == (r.clauses, r.consequents)


@pytest.mark.parametrize("name", CASES)
def test_simpful(name):
    spec, _, _, x, _ = _case(name)
    ours = _ours(name, "endpoints")
    y_ref, firing_ref = run_simpful(spec, to_simpful(spec), x)
    label = f"simpful {name}"
    check_firing(ours, firing_ref, FIRING_ATOL, label)
    check_exact(spec, ours, y_ref, label)


@pytest.mark.parametrize("name", CASES)
def test_fuzzylite(name):
    spec, _, _, x, _ = _case(name)
    ours = _ours(name, "midpoints")
    y_ref, firing_ref, _ = run_fuzzylite(spec, to_fuzzylite(spec), x)
    label = f"fuzzylite {name}"
    check_firing(ours, firing_ref, FIRING_ATOL, label)
    check_exact(spec, ours, y_ref, label)


@pytest.mark.parametrize("name", CASES)
def test_skfuzzy(name):
    spec, _, _, x, n_inside = _case(name)
    ours = _ours(name, "endpoints")
    y_ref, firing_ref = run_skfuzzy(spec, to_skfuzzy(spec), x[:n_inside])
    label = f"skfuzzy {name}"
    check_firing(
        ours._replace(firing=ours.firing[:n_inside]),
        firing_ref,
        SKFUZZY_FIRING_ATOL,
        label,
    )
    y = ours.y[:n_inside]
    empty = ours.empty[:n_inside]
    assert (np.isfinite(y_ref) | empty).all()
    fired = ~empty & np.isfinite(y_ref)
    assert fired.mean() > 0.5
    for o, v in enumerate(spec.outputs):
        step = (v.universe[1] - v.universe[0]) / (RESOLUTION - 1)
        f = fired[:, o]
        diff = _report(
            f"{label} {v.name} (step {step:.3g})", y[f, o], y_ref[f, o], step * 200
        )
        assert diff.max() <= step, (
            f"{v.name}: {diff.max()} exceeds one grid step {step}"
        )


# ---------------------------------------------------------------- operators
# Each implication / aggregation pair that takes its own path through fuzzyjax:
# pre-aggregated max with scaling, pre-aggregated (linear) sum with scaling, per-rule
# sum of clipped sets, per-rule probabilistic sum.
OPERATOR_VARIANTS = [
    ("product", "max", 1),
    ("product", "sum", 2),
    ("min", "sum", 1),
    ("product", "probor", 2),
]


@pytest.mark.parametrize(("implication", "aggregation", "seed"), OPERATOR_VARIANTS)
def test_operators_against_fuzzylite(implication, aggregation, seed):
    """Implication product and aggregation sum / probor, the aggregated sets too."""
    spec = random_spec(seed, implication=implication, aggregation=aggregation)
    system = to_fuzzyjax(spec, grid="midpoints")
    x = sample_inputs(spec, 16, seed=14)
    ours = run_fuzzyjax(system, system.init_params(jnp.float64), x)
    y_ref, firing_ref, sets_ref = run_fuzzylite(spec, to_fuzzylite(spec), x, ours.grid)
    label = f"fuzzylite {spec.name} {implication}/{aggregation}"
    check_firing(ours, firing_ref, FIRING_ATOL, label)
    _report(f"{label} sets", ours.sets, sets_ref)
    np.testing.assert_allclose(ours.sets, sets_ref, rtol=1e-12, atol=1e-12)
    check_exact(spec, ours, y_ref, label)


def test_no_rule_fires_gives_the_default():
    """Where no rule fires simpful says 0 and pyfuzzylite NaN; fuzzyjax gives the
    midpoint (or the default it is given), and the oracles agree nothing fired."""
    spec = SystemSpec(
        "gap",
        (
            VarSpec(
                "x",
                (0.0, 10.0),
                (
                    ("lo", "triangle", (0.0, 1.0, 2.0)),
                    ("hi", "triangle", (8.0, 9.0, 10.0)),
                ),
            ),
        ),
        (
            VarSpec(
                "y",
                (-4.0, 6.0),
                (
                    ("a", "triangle", (-4.0, -2.0, 0.0)),
                    ("b", "triangle", (2.0, 4.0, 6.0)),
                ),
            ),
        ),
        (
            RuleSpec((("x", "lo", False),), "and", (("y", "a"),), 1.0),
            RuleSpec((("x", "hi", False),), "and", (("y", "b"),), 0.5),
        ),
    )
    x = np.array([[5.0], [1.0], [9.0], [2.0], [-3.0], [20.0], [8.5]])
    gap = np.array([True, False, False, True, True, True, False])
    y_simpful, firing = run_simpful(spec, to_simpful(spec), x)  # asserts its 0 there
    y_fl, _, _ = run_fuzzylite(spec, to_fuzzylite(spec), x)
    assert (firing[gap] == 0).all() and (firing[~gap].sum(1) > 0).all()
    assert np.isnan(y_simpful[gap]).all() and np.isnan(y_fl[gap]).all()
    system = to_fuzzyjax(spec)
    params = system.init_params(jnp.float64)
    y = np.asarray(fj.evaluate(system, params, jnp.asarray(x)))
    np.testing.assert_array_equal(y[gap, 0], 1.0)
    np.testing.assert_allclose(y[~gap], y_simpful[~gap], rtol=EXACT_RTOL)
    given = dataclasses.replace(system, defaults=(-3.5,))
    y_given = np.asarray(fj.evaluate(given, params, jnp.asarray(x)))
    np.testing.assert_array_equal(y_given[gap, 0], -3.5)
    np.testing.assert_array_equal(y_given[~gap], y[~gap])
