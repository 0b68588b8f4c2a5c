"""GA and rule-base reduction (Section 3.2): planted masks, merge rule, reduced
systems."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
from fuzzyjax.activation import Activation
from tuning import ga, rulebase, strategy

PLANTED = np.array([1, 0, 0, 1, 1, 0, 1, 0, 1, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1], bool)


def hamming(population):
    return jnp.sum(population != jnp.asarray(PLANTED), axis=-1).astype(jnp.float32)


def test_ga_recovers_planted_bits():
    strat = ga.ga(24, PLANTED.size)
    state, history = strategy.jit_run(strat, hamming, jax.random.key(0), 40)
    best, cost = strat.best(state)
    np.testing.assert_array_equal(np.asarray(best), PLANTED)
    assert float(cost) == 0.0
    assert np.all(np.diff(np.asarray(history.best_cost)) <= 0)


def test_ga_nan_never_wins_and_seed_is_member_zero():
    seed = ~PLANTED

    def poisoned(population):
        c = hamming(population)
        return jnp.where(c < 3, jnp.nan, c)  # the near-optimal ones are NaN

    strat = ga.ga(16, PLANTED.size, seed=seed, seed_flip=0.1)
    init = strat.init(jax.random.key(1))
    np.testing.assert_array_equal(np.asarray(init.population[0]), seed)
    state, history = strategy.jit_run(strat, poisoned, jax.random.key(1), 30)
    assert float(state.best_cost) >= 3.0
    assert np.all(np.isfinite(np.asarray(history.best_cost)))
    assert float(hamming(state.best[None])[0]) == float(state.best_cost)


def test_ga_bad_configuration():
    with pytest.raises(ValueError, match="population_size"):
        ga.ga(1, 4)
    with pytest.raises(ValueError, match="elitism"):
        ga.ga(4, 4, elitism=4)
    with pytest.raises(ValueError, match="genes"):
        ga.ga(4, 4, seed=np.ones(5, bool))


@pytest.mark.parametrize(
    ("kept", "expected"),
    [
        ([0, 0, 0, 0, 0], -1),  # nothing kept: the rule gives this output nothing
        ([0, 0, 0, 1, 0], 3),  # one consequent: kept as it is
        ([1, 0, 1, 0, 0], 1),  # centres 0, 10: mean 5 -> SS (5)
        ([1, 0, 0, 0, 1], 2),  # 0, 20: mean 10 -> MS
        ([1, 1, 0, 0, 1], 2),  # 0, 5, 20: mean 8.33 -> MS (10)
        ([0, 1, 1, 0, 0], 1),  # 5, 10: mean 7.5, a tie -> the first term
        ([1, 1, 1, 1, 1], 2),  # all: mean 10 -> MS
    ],
)
def test_merge_rule_hand_cases(kept, expected):
    centres = jnp.array([0.0, 5.0, 10.0, 15.0, 20.0])
    assert int(rulebase.merge_index(np.array(kept, bool), centres)) == expected


def test_merge_rule_uneven_centres_and_batches():
    centres = jnp.array([-1.0, 0.0, 4.0])
    kept = np.array([[1, 0, 1], [1, 1, 0], [0, 0, 1], [0, 0, 0]], bool)
    # means 1.5 -> 0.0 (index 1); -0.5 -> tie of -1 and 0 -> index 0; 4 -> 2; none.
    np.testing.assert_array_equal(
        np.asarray(rulebase.merge_index(kept, centres)), [1, 0, 2, -1]
    )


def test_term_centres_of_the_paper_outputs():
    system, params = fj.presets.paper_controller()
    cands = rulebase.candidates(system)
    speed, omega = cands.centres(params)
    np.testing.assert_allclose(np.asarray(speed), [0, 5, 10, 15, 20], atol=1e-5)
    np.testing.assert_allclose(np.asarray(omega), [-180, -90, 0, 90, 180], atol=1e-4)


# ---------------------------------------------------------------- paper rule base

SYSTEM, PARAMS = fj.presets.paper_controller()
CANDS = rulebase.candidates(SYSTEM)
PAPER_BITS = CANDS.chromosome_of(SYSTEM)
GRID = jnp.stack(
    jnp.meshgrid(jnp.linspace(0, 100, 41), jnp.linspace(-180, 180, 37)), -1
).reshape(-1, 2)


@jax.jit
def _candidate_outputs(bits):
    return fj.evaluate(CANDS.system, CANDS.candidate_params(bits, PARAMS), GRID)


def test_paper_chromosome_reproduces_the_paper_system():
    assert CANDS.num_rules == 25 and CANDS.num_genes == 250
    assert int(CANDS.num_active(PAPER_BITS)) == 25
    assert int(PAPER_BITS.sum()) == 50  # one consequent per rule and output
    full = fj.evaluate(SYSTEM, PARAMS, GRID)
    np.testing.assert_allclose(
        np.asarray(_candidate_outputs(PAPER_BITS)), np.asarray(full), atol=1e-4
    )
    reduced, _ = CANDS.reduced_system(PAPER_BITS, PARAMS)
    assert {str(r) for r in reduced.rules} == {str(r) for r in SYSTEM.rules}


def test_reduced_system_agrees_where_removed_rules_do_not_fire():
    bits = np.asarray(PAPER_BITS).reshape(25, 10).copy()
    removed = [i for i, a in enumerate(CANDS.antecedents) if a[0] == "VLD"]
    bits[removed] = False
    # and a merge: rule (MD, ZA) keeps MS and VFS -> mean 15 -> FS.
    md_za = CANDS.antecedents.index(("MD", "ZA"))
    bits[md_za, 4] = True
    bits = bits.reshape(-1)
    reduced, rparams = CANDS.reduced_system(bits, PARAMS)
    assert len(reduced.rules) == 20
    text = rulebase.format_rules(reduced)
    assert "if e_d is MD and e_theta is ZA then V is FS and omega is ZAV" in text
    assert all("e_d is VLD" not in line for line in text.splitlines())
    out_reduced = np.asarray(fj.evaluate(reduced, rparams, GRID))
    # The reduced system equals the candidate system with the same chromosome.
    np.testing.assert_allclose(
        out_reduced, np.asarray(_candidate_outputs(jnp.asarray(bits))), atol=1e-4
    )
    full = np.asarray(fj.evaluate(SYSTEM, PARAMS, GRID))
    e_d, e_theta = np.asarray(GRID).T
    # VLD fires only above the LD peak (34.58); the (MD, ZA) rule only where MD
    # (9.428 < e_d < 34.58) and ZA (-80 < e_theta < 50) do. Elsewhere they agree.
    merged = (e_d > 9.428) & (e_d < 34.58) & (e_theta > -80) & (e_theta < 50)
    quiet = (e_d <= 34.58) & ~merged
    np.testing.assert_allclose(out_reduced[quiet], full[quiet], atol=1e-4)
    vld = e_d >= 60
    assert np.abs(out_reduced[vld] - full[vld]).max() > 1.0


def test_holes_are_the_cells_a_reduced_rule_base_leaves_without_a_rule():
    assert rulebase.holes(SYSTEM, PARAMS) == ()
    # Random reductions of the paper's strong partitions: at a cell's core only that
    # cell's rule fires, so the holes are exactly the cells whose rule concludes
    # nothing on an output (the chromosome's table).
    rng = np.random.default_rng(3)
    for _ in range(4):
        bits = np.asarray(PAPER_BITS).copy()
        bits[rng.random(bits.size) < 0.15] = False
        reduced, rparams = CANDS.reduced_system(bits, PARAMS)
        table = np.asarray(CANDS.table(jnp.asarray(bits), PARAMS))
        want = [
            (
                tuple(zip(SYSTEM.input_names, a, strict=True)),
                tuple(
                    n for n, k in zip(SYSTEM.output_names, row, strict=True) if k < 0
                ),
            )
            for a, row in zip(CANDS.antecedents, table, strict=True)
            if (row < 0).any()
        ]
        found = rulebase.holes(reduced, rparams)
        assert [tuple(h) for h in found] == want and want
        # there, each output named takes its default value
        centres = {
            v.name: dict(
                zip(
                    v.term_names,
                    np.asarray(rulebase.term_centres(v, PARAMS.inputs[v.name])),
                    strict=True,
                )
            )
            for v in SYSTEM.inputs
        }
        x = jnp.asarray([[centres[v][t] for v, t in h.terms] for h in found])
        y = np.asarray(fj.evaluate(reduced, rparams, x))
        defaults = reduced.default_values()
        for h, row in zip(found, y, strict=True):
            for o, name in enumerate(SYSTEM.output_names):
                if name in h.outputs:
                    assert row[o] == np.float32(defaults[o])
    text = rulebase.format_holes(found)
    assert text.count("if e_d is") == len(found)
    assert rulebase.holes_record(found)[0]["inputs"] == dict(found[0].terms)


def _one_input(shape, lo, hi):
    x = fj.Variable(
        "x", (0.0, 1.0), (fj.Term("lo", shape, lo), fj.Term("hi", shape, hi))
    )
    y = fj.Variable("y", (0.0, 1.0), (fj.Term("a", "triangle", (0.0, 0.5, 1.0)),))
    return fj.FuzzySystem((x,), (y,), ("if x is lo then y is a",))


def test_holes_only_where_no_neighbour_fires():
    # Gaussian sets overlap everywhere: the missing rule leaves no hole.
    system = _one_input("gaussian", (0.0, 0.3), (1.0, 0.3))
    assert rulebase.holes(system, system.init_params()) == ()
    # Triangles that meet at 0.5: at the core of "hi" only its own rule could fire.
    system = _one_input("triangle", (-1.0, 0.0, 1.0), (0.0, 1.0, 2.0))
    assert rulebase.holes(system, system.init_params()) == (
        rulebase.Hole((("x", "hi"),), ("y",)),
    )
    # Any shape: a fuzzylite Function term (its core: where it is largest, x = 1).
    system, _ = fj.io.fll.loads(FUNCTION_TERM)
    assert rulebase.holes(system, system.init_params()) == (
        rulebase.Hole((("x", "hi"),), ("y",)),
    )


FUNCTION_TERM = """\
Engine: function_term
InputVariable: x
  range: 0.000 1.000
  term: lo Triangle -1.000 0.000 1.000
  term: hi Function x
OutputVariable: y
  range: 0.000 1.000
  aggregation: Maximum
  defuzzifier: Centroid 101
  term: a Triangle 0.000 0.500 1.000
RuleBlock:
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  rule: if x is lo then y is a
"""


THRESHOLD = Activation("threshold", threshold=0.3, comparison=">")


def _reducible_system(kind, **operators):
    """Two inputs of three sets; two outputs of four sets (Mamdani) or constants."""
    inputs = (
        _partition("x", ("L", "M", "H")),
        fj.Variable(
            "y",
            (0.0, 1.0),
            tuple(
                fj.Term(n, "gaussian", (c, 0.3))
                for n, c in zip("abc", (0.0, 0.5, 1.0), strict=True)
            ),
        ),
    )
    if kind == "mamdani":
        outputs = (_partition("u", "ABCD"), _partition("v", "ABCD"))
    else:
        outputs = tuple(
            fj.Variable(
                n,
                (-1.0, 2.0),
                tuple(
                    fj.Term(t, "constant", (c,))
                    for t, c in zip("ABCD", (-1.0, 0.1, 0.9, 2.0), strict=True)
                ),
            )
            for n in "uv"
        )
    rule = fj.parse_rule("if x is L and y is a then u is A and v is B")
    if kind == "sugeno":
        operators.setdefault("defuzzifier", "weighted_average")
    return fj.FuzzySystem(inputs, outputs, (rule,), kind=kind, **operators)


@pytest.mark.parametrize(
    "kind, operators",
    [
        ("mamdani", dict(implication="product", aggregation="sum")),
        ("mamdani", dict(implication="min", aggregation="probor")),
        ("mamdani", dict(aggregation="einstein_sum", activation=THRESHOLD)),
        ("sugeno", dict(and_method="product", defuzzifier="weighted_average")),
        ("sugeno", dict(defuzzifier="weighted_sum", activation=THRESHOLD)),
    ],
)
def test_candidate_weights_reproduce_the_reduced_rule_base(kind, operators):
    """A rule of weight 0 adds nothing for any implication and aggregation and in
    the weighted average, so the candidate system with a chromosome's 0/1 weights
    is the reduced rule base (merges included, of constants by their values)."""
    system = _reducible_system(kind, **operators)
    params = system.init_params()
    cands = rulebase.candidates(system)
    g = jnp.linspace(-0.1, 1.1, 25)
    x = jnp.stack(jnp.meshgrid(g, g), -1).reshape(-1, 2)
    rng = np.random.default_rng(0)
    for density in (0.15, 0.3, 0.6):
        bits = rng.random(cands.num_genes) < density
        reduced, rparams = cands.reduced_system(bits, params)
        got = fj.evaluate(cands.system, cands.candidate_params(bits, params), x)
        want = fj.evaluate(reduced, rparams, x)
        np.testing.assert_allclose(np.asarray(got), np.asarray(want), atol=3e-6)
    if kind == "sugeno":  # a merge of constants keeps the one nearest their mean
        table = cands.table(jnp.zeros(cands.num_genes).at[1:3].set(1), params)
        assert int(table[0, 0]) == 2  # mean(0.1, 0.9) = 0.5: nearer 0.9 than 0.1


def test_candidates_refuse_what_they_cannot_reproduce():
    from dataclasses import replace

    ranked = replace(SYSTEM, activation=Activation("highest", rules=2))
    with pytest.raises(ValueError, match="picks rules by rank"):
        rulebase.candidates(ranked)
    with pytest.raises(ValueError, match="divides by the sum"):
        rulebase.candidates(replace(SYSTEM, activation=Activation("proportional")))
    linear = _reducible_system("sugeno")
    v = linear.outputs[0]
    linear = replace(
        linear,
        outputs=(
            replace(v, terms=(fj.Term("A", "linear", (1.0, 1.0, 0.0)), *v.terms[1:])),
            linear.outputs[1],
        ),
    )
    with pytest.raises(ValueError, match="only a constant has one"):
        rulebase.candidates(linear)
    odd = replace(SYSTEM, rules=(fj.parse_rule("if e_d is ZD then V is ZS"),))
    with pytest.raises(ValueError, match="not a candidate rule"):
        CANDS.chromosome_of(odd)
    with pytest.raises(ValueError, match="removes every rule"):
        CANDS.reduced_system(np.zeros(250, bool), PARAMS)


# ---------------------------------------------------------------- synthetic problem


def _partition(name, names):
    return fj.strong_partition(name, (0.0, 1.0), names, np.linspace(0, 1, len(names)))


SYN_INPUTS = (_partition("x", ("L", "M", "H")), _partition("y", ("L", "M", "H")))
SYN_OUTPUT = fj.Variable(
    "z",
    (0.0, 1.0),
    tuple(
        fj.Term(n, "triangle", (c - 0.5, c, c + 0.5))
        for n, c in zip(("A", "B", "C"), (0.0, 0.5, 1.0), strict=True)
    ),
)
# Planted rule base: (x, y) -> z, None = removed.
PLANTED_TABLE = {
    ("L", "L"): "A",
    ("L", "M"): "A",
    ("L", "H"): None,
    ("M", "L"): "C",
    ("M", "M"): "A",
    ("M", "H"): "C",
    ("H", "L"): None,
    ("H", "M"): "C",
    ("H", "H"): "A",
}


def test_ga_recovers_a_planted_rule_base():
    rules = [
        fj.Rule((("x", x, False), ("y", y, False)), (("z", z),))
        for (x, y), z in PLANTED_TABLE.items()
        if z is not None
    ]
    # Where no rule fires the output is 0, which no single rule gives (A's centroid
    # on the universe is 1/6), so a removed rule is told apart from every kept one.
    target = fj.FuzzySystem(
        SYN_INPUTS, (SYN_OUTPUT,), rules, resolution=101, defaults=(0.0,)
    )
    tparams = target.init_params()
    cands = rulebase.candidates(target)
    g = jnp.linspace(0, 1, 11)
    x = jnp.stack(jnp.meshgrid(g, g), -1).reshape(-1, 2)
    want = fj.evaluate(target, tparams, x)

    def cost(bits):
        y = fj.evaluate(cands.system, cands.candidate_params(bits, tparams), x)
        return jnp.mean((y - want) ** 2) + 1e-4 * cands.num_active(bits)

    strat = ga.ga(48, cands.num_genes, tournament_size=3, elitism=2)
    state, _ = strategy.jit_run(strat, jax.vmap(cost), jax.random.key(0), 60)
    table = np.asarray(cands.table(state.best, tparams))[:, 0]
    names = SYN_OUTPUT.term_names
    found = {
        a: (None if k < 0 else names[k])
        for a, k in zip(cands.antecedents, table, strict=True)
    }
    assert found == PLANTED_TABLE
    assert int(cands.num_active(state.best)) == 7
