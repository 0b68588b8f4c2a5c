""".fll premises nesting ``and`` and ``or`` (fuzzylite's tree, ``and`` binding
tighter), or naming an input twice in a disjunction: loaded as one rule per
conjunction of the disjunctive normal form where that is exact (a Mamdani engine
with disjunction and aggregation Maximum and activation General), checked against
pyfuzzylite on random trees (``FUZZYJAX_PREMISE_SEEDS`` of them, 4 by default);
refused, with the reason and the line, elsewhere."""

from __future__ import annotations

import os
import re

import fuzzylite as fl
import jax
import numpy as np
import pytest
from test_function_terms import pyfuzzylite

import fuzzyjax as fj
from fuzzyjax.io import FormatError, fll
from fuzzyjax.io._fll_premise import MAX_CONJUNCTIONS, PremiseError, conjunctions

INPUTS = {
    "a": ("lo Triangle 0 0.2 0.6", "mid Gaussian 0.5 0.15", "hi Trapezoid 0.4 0.8 1 1"),
    "b": ("lo Ramp 0.7 0", "mid Triangle 0.2 0.5 0.8", "hi Ramp 0.3 1"),
    "c": ("lo ZShape 0.1 0.6", "mid Bell 0.5 0.2 2", "hi SShape 0.4 0.9"),
    "d": ("lo Triangle 0 0 0.5", "mid Cosine 0.5 0.6", "hi Triangle 0.5 1 1"),
}
OUTPUT = ("z1 Triangle 0 0.2 0.4", "z2 Triangle 0.2 0.4 0.6", "z3 Gaussian 0.6 0.1",
          "z4 Trapezoid 0.6 0.8 1 1")  # fmt: skip
TNORMS = ("Minimum", "AlgebraicProduct", "BoundedDifference", "EinsteinProduct",
          "HamacherProduct", "NilpotentMinimum", "DrasticProduct")  # fmt: skip


def engine(rules, conjunction="Minimum", disjunction="Maximum", implication="Minimum",
           aggregation="Maximum", activation="General"):  # fmt: skip
    text = "Engine: premises\n"
    for name, terms in INPUTS.items():
        text += f"InputVariable: {name}\n  enabled: true\n  range: 0 1\n"
        text += "".join(f"  term: {t}\n" for t in terms)
    text += (
        "OutputVariable: y\n  enabled: true\n  range: 0 1\n"
        f"  aggregation: {aggregation}\n  defuzzifier: Centroid 200\n  default: nan\n"
    )
    text += "".join(f"  term: {t}\n" for t in OUTPUT)
    text += (
        f"RuleBlock: rules\n  enabled: true\n  conjunction: {conjunction}\n"
        f"  disjunction: {disjunction}\n  implication: {implication}\n"
        f"  activation: {activation}\n"
    )
    return text + "".join(f"  rule: {r}\n" for r in rules)


X = np.random.default_rng(1).uniform(0.0, 1.0, (80, 4))


def compare(text, monkeypatch):
    monkeypatch.setattr(fl.lib, "abs_tolerance", 0.0)  # every rule, as we do
    system, _ = fll.loads(text)
    with jax.enable_x64(True):
        ours = np.asarray(fj.evaluate(system, system.init_params(np.float64), X))[:, 0]
    theirs = pyfuzzylite(text, X)[:, 0]
    fired = ~np.isnan(theirs)
    assert fired.mean() > 0.5
    np.testing.assert_allclose(ours[fired], theirs[fired], atol=1e-9)
    return system


def random_premise(rng, names, depth=3) -> str:
    """A random tree whose conjunctions join disjoint inputs (so that every
    conjunction of its normal form names each input once) and whose disjunctions
    join any, printed with the parentheses ``and``'s precedence needs, and now and
    then more."""

    def tree(names, depth):
        if depth == 0 or len(names) == 1 and rng.random() < 0.5 or rng.random() < 0.25:
            name = names[rng.integers(len(names))]
            term = ("lo", "mid", "hi")[rng.integers(3)]
            hedge = ("", "", "not ", "very ", "somewhat ")[rng.integers(5)]
            return ("leaf", f"{name} is {hedge}{term}")
        if len(names) == 1 or rng.random() < 0.5:
            return ("or", [tree(names, depth - 1) for _ in range(rng.integers(2, 4))])
        cut = rng.integers(1, len(names))
        shuffled = list(rng.permutation(names))
        return (
            "and",
            [tree(shuffled[:cut], depth - 1), tree(shuffled[cut:], depth - 1)],
        )

    def text(node, parent):
        kind, body = node
        if kind == "leaf":
            return f"({body})" if rng.random() < 0.1 else body
        inner = f" {kind} ".join(text(child, kind) for child in body)
        needs = parent == "and" and kind == "or"
        return f"({inner})" if needs or rng.random() < 0.2 else inner

    return text(tree(names, depth), None)


SEEDS = int(os.environ.get("FUZZYJAX_PREMISE_SEEDS", "4"))


@pytest.mark.parametrize("seed", range(SEEDS))
def test_random_trees_agree_with_pyfuzzylite(seed, monkeypatch):
    rng = np.random.default_rng(seed)
    rules = [
        f"if {random_premise(rng, list(INPUTS))} then y is "
        f"{('', 'very ', 'somewhat ', 'extremely ', 'seldom ')[rng.integers(5)]}"
        f"z{rng.integers(1, 5)}"
        + (f" with {rng.uniform(0.2, 1):.3f}" if rng.random() < 0.3 else "")
        for _ in range(6)
    ]
    conjunction = TNORMS[seed % len(TNORMS)]
    implication = ("Minimum", "AlgebraicProduct")[seed % 2]
    system = compare(engine(rules, conjunction, implication=implication), monkeypatch)
    assert len(system.rules) > len(rules)  # some premises were split
    # written back as flat rules, which fuzzylite reads to the same outputs
    with jax.enable_x64(True):
        written = fll.dumps(system, system.init_params(np.float64))
    assert fll.loads(written)[0] == system
    compare(written, monkeypatch)


def test_and_binds_tighter_than_or():
    assert conjunctions("p or q and r".split()) == [[["p"]], [["q"], ["r"]]]
    assert conjunctions("( p or q ) and r".split()) == [[["p"], ["r"]], [["q"], ["r"]]]
    system, _ = fll.loads(engine(["if a is lo or b is hi and c is mid then y is z1"]))
    assert [r.antecedent for r in system.rules] == [
        (("a", "lo", False),),
        (("b", "hi", False), ("c", "mid", False)),
    ]
    assert {r.connective for r in system.rules} == {"and"}


def test_an_input_twice_in_a_disjunction_is_split_else_one_rule_stays():
    system, _ = fll.loads(engine(["if a is lo or a is hi then y is z1"]))
    assert len(system.rules) == 2
    system, _ = fll.loads(engine(["if a is lo or b is hi then y is z1"]))
    assert len(system.rules) == 1 and system.rules[0].connective == "or"


def test_a_proposition_twice_in_a_conjunction_needs_the_minimum(monkeypatch):
    rule = "if (a is lo or b is hi) and (a is lo or c is mid) then y is z2"
    system = compare(engine([rule, "if d is hi then y is z4"]), monkeypatch)
    assert len(system.rules) == 5  # (a lo), (a lo, c mid), (b hi, a lo), (b hi, c mid)
    with pytest.raises(FormatError, match="names 'a' twice in one conjunction"):
        fll.loads(engine([rule], conjunction="AlgebraicProduct"))
    with pytest.raises(FormatError, match="names 'b' twice in one conjunction"):
        fll.loads(engine(["if b is lo and c is hi and b is mid then y is z1"]))


@pytest.mark.parametrize(
    "change, reason",
    [
        (dict(disjunction="AlgebraicSum"), "disjunction 'probor'"),
        (dict(aggregation="AlgebraicSum"), "aggregation 'probor'"),
        (dict(activation="Highest 2"), "activation 'highest'"),
    ],
)
def test_where_the_split_is_not_exact_the_rule_is_refused(change, reason):
    rules = [
        "if a is lo then y is z1",
        "if (a is lo or b is hi) and c is mid then y is z2",
    ]
    text = engine(rules, **change)
    with pytest.raises(FormatError, match="disjunctive normal form") as info:
        fll.loads(text)
    assert reason in info.value.reason
    assert info.value.line == text.splitlines().index(f"  rule: {rules[1]}") + 1
    fll.loads(engine(rules[:1], **change))  # flat rules load with these operators


def test_a_takagi_sugeno_engine_refuses_a_nested_premise():
    text = (
        engine(["if a is lo then y is k1"])
        .replace("aggregation: Maximum\n", "")
        .replace("Centroid 200", "WeightedAverage")
    )
    text = (
        text[: text.index("  term: z1")]
        + "  term: k1 Constant 0.2\n"
        + ("  term: k2 Constant 0.8\n" + text[text.index("RuleBlock") :])
    )
    assert fll.loads(text)[0].kind == "sugeno"
    nested = text + "  rule: if (a is lo or b is hi) and c is mid then y is k2\n"
    with pytest.raises(FormatError, match="a Takagi-Sugeno engine"):
        fll.loads(nested)


def test_premises_that_do_not_parse_name_the_reason():
    for words, reason in [
        ("( a is lo", "unbalanced parentheses"),
        ("a is lo )", "unexpected ')'"),
        ("a is lo and", "found the end of the premise"),
        ("or a is lo", "found 'or'"),
        ("( )", "found ')'"),
        ("( " * 65 + "a is lo" + " )" * 65, "nested deeper than 64"),
        ("( " * 20000 + "a is lo" + " )" * 20000, "nested deeper than 64"),
    ]:
        with pytest.raises(PremiseError, match=re.escape(reason)):
            conjunctions(words.split())
    assert conjunctions(("( " * 64 + "a is lo" + " )" * 64).split()) == [
        [["a", "is", "lo"]]
    ]
    pairs = " and ".join(f"( a is lo or b is {t} )" for t in ["hi", "mid"] * 5)
    with pytest.raises(PremiseError, match=str(MAX_CONJUNCTIONS)):
        conjunctions(pairs.split())
    with pytest.raises(FormatError, match="more than 256 conjunctions"):
        fll.loads(engine([f"if {pairs} then y is z1"]))
