"""Names are labels: any string in .fis and .fll files and in text rules; how files
are decoded; the malformed-but-common .fis files MATLAB reads."""

from __future__ import annotations

import codecs
import warnings

import fuzzylite as fl
import numpy as np
import pytest
from io_systems import HAND_WRITTEN_MAMDANI

import fuzzyjax as fj
from fuzzyjax.io import FormatError, load_fis, load_fll, save_fll
from fuzzyjax.io import fis as fisio
from fuzzyjax.io import fll as fllio
from fuzzyjax.variable import unique_names

# MATLAB accepts all of these: spaces, punctuation, a number, accents, two MFs with
# one name (rules use indices), an input and an output with the same name.
ODD_NAMES = """\
[System]
Name='mon contrôleur'
Type='mamdani'
NumInputs=2
NumOutputs=1
NumRules=3
AndMethod='min'
OrMethod='max'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='centroid'

[Input1]
Name='far left'
Range=[0 10]
NumMFs=3
MF1='Neg.Big':'trimf',[-5 0 5]
MF2='-200':'trimf',[0 5 10]
MF3='Neg.Big':'trimf',[5 10 15]

[Input2]
Name='média'
Range=[0 10]
NumMFs=2
MF1='then':'trapmf',[-1 0 3 6]
MF2='very':'trapmf',[4 7 10 11]

[Output1]
Name='média'
Range=[0 30]
NumMFs=2
MF1='low':'trimf',[0 5 15]
MF2='high':'trimf',[15 25 30]

[Rules]
1 1, 1 (1) : 1
3 -2, 2 (1) : 1
2 0, 2 (0.5) : 1
"""

ASCII_NAMES = (
    ODD_NAMES.replace("'far left'", "'x'")
    .replace("'Neg.Big'", "'a'", 1)
    .replace("'-200'", "'b'")
    .replace("'Neg.Big'", "'c'")
    .replace("Name='média'", "Name='y'", 1)
    .replace("'then'", "'d'")
    .replace("'very'", "'e'")
    .replace("Name='média'", "Name='z'")
)

X = np.random.default_rng(0).uniform(0, 10, (200, 2))


def outputs(system, params, x=X):
    return np.asarray(fj.evaluate(system, params, x))


def test_any_name_loads_with_the_meaning_of_the_same_file_in_plain_names():
    system, params = fisio.loads(ODD_NAMES)
    plain, plain_params = fisio.loads(ASCII_NAMES)
    assert system.name == "mon contrôleur"
    assert system.input_names == ("far left", "média")
    assert system.output_names == ("média",)
    x = system.inputs[0]
    assert [t.label for t in x.terms] == ["Neg.Big", "-200", "Neg.Big"]
    assert x.term_names == ("Neg.Big", "-200", "Neg.Big (3)")
    assert system.rules[1].antecedent == (
        ("far left", "Neg.Big (3)", False),
        ("média", "very", True),
    )
    np.testing.assert_array_equal(outputs(system, params), outputs(plain, plain_params))


def test_unique_names_keys_duplicates_by_position():
    assert unique_names(["a", "b", "a", "a"]) == ("a", "b", "a (3)", "a (4)")
    # a key never takes a label used later in the variable
    assert unique_names(["a", "a", "a (2)"]) == ("a", "a (2) (2)", "a (2)")
    assert len(set(unique_names(["x"] * 50))) == 50


def test_text_rules_quote_such_names_and_print_back():
    rule = fj.parse_rule(
        """if "far left" is 'Neg.Big (3)' and média is not 'very' """
        "then 'média' is high with 0.5"
    )
    assert rule.antecedent == (
        ("far left", "Neg.Big (3)", False),
        ("média", "very", True),
    )
    assert rule.consequent == (("média", "high"),)
    assert str(rule) == (
        "if 'far left' is 'Neg.Big (3)' and média is not very then média is high "
        "with 0.5"
    )
    assert fj.parse_rule(str(rule)) == rule
    odd = fj.Rule((("it's", "and", False), ("x", "-200", True)), (("if", "a b"),))
    assert str(odd) == "if 'it''s' is 'and' and x is not -200 then 'if' is 'a b'"
    assert fj.parse_rule(str(odd)) == odd
    # a label names its term in a rule when it is the only term with that label
    system, _ = fisio.loads(ODD_NAMES)
    text = "if 'far left' is -200 then média is low"
    built = fj.FuzzySystem(system.inputs, system.outputs, (text,))
    assert built.tables.antecedent[0].tolist() == [1, -1]
    with pytest.raises(ValueError, match="has no term 'Neg.Big \\(2\\)'"):
        fj.FuzzySystem(
            system.inputs,
            system.outputs,
            ("if 'far left' is 'Neg.Big (2)' then média is low",),
        )


@pytest.mark.parametrize(
    "text, message",
    [
        ("if 'far left is a then y is b", "unbalanced quote"),
        ("if x is a) then y is b", "unbalanced parentheses"),
        ("if x is then then y is b", "expected 'if"),
        ("if x is and then y is b", "cannot read clause"),
    ],
)
def test_bad_quoting_is_named(text, message):
    with pytest.raises(ValueError, match=message):
        fj.parse_rule(text)


def test_two_inputs_with_one_name_are_refused_with_the_line():
    text = ODD_NAMES.replace("Name='média'", "Name='far left'", 1)
    with pytest.raises(FormatError, match=r"line 22: \[Input2\] has the name"):
        fisio.loads(text, "two.fis")


# --------------------------------------------------------------------- .fll names
def test_fll_identifier_mangling_is_documented_and_deterministic():
    ident = fllio.fll_identifier
    assert ident("far left") == "far_left"
    assert ident("Neg.Big") == "Neg_Big"
    assert ident("-200") == "_200"
    assert ident("média") == "media"
    assert ident("then") == "then_" and ident("Very") == "Very_"
    assert ident("") == "unnamed" and ident("!!!") == "unnamed"
    assert ident("a b", taken=("a_b", "a_b_2")) == "a_b_3"


def test_fll_writes_identifiers_fuzzylite_reads_and_loads_back_the_names(tmp_path):
    system, params = fisio.loads(ODD_NAMES)
    path = tmp_path / "odd.fll"
    save_fll(system, params, path)
    text = path.read_text()
    assert 'InputVariable: far_left  # fuzzyjax: name="far left"' in text
    assert "term: Neg_Big_3 Triangle 5 10 15" in text
    assert "OutputVariable: media_2" in text  # unique over all variables
    loaded, loaded_params = load_fll(path)
    assert loaded.inputs == system.inputs and loaded.rules == system.rules
    assert loaded.name == system.name
    assert loaded.outputs[0].terms == system.outputs[0].terms
    # fuzzylite reads the file and computes the same outputs (its own grid)
    engine = fl.FllImporter().from_string(text)
    theirs = []
    for row in X[:40]:
        for v, value in zip(engine.input_variables, row, strict=True):
            v.value = float(value)
        engine.process()
        theirs.append(engine.output_variables[0].value)
    ours = outputs(loaded, loaded_params, X[:40])[:, 0]
    np.testing.assert_allclose(ours, theirs, atol=1e-3 * 30)


# --------------------------------------------------------------------- encodings
ENCODED = HAND_WRITTEN_MAMDANI.replace("'tipper'", "'pourboire café'").replace(
    "'cheap'", "'bon marché'"
)


@pytest.mark.parametrize(
    "encode",
    [
        lambda t: t.encode("utf-8"),
        lambda t: codecs.BOM_UTF8 + t.encode("utf-8"),
        lambda t: codecs.BOM_UTF16_LE + t.encode("utf-16-le"),
        lambda t: codecs.BOM_UTF16_BE + t.encode("utf-16-be"),
        lambda t: t.encode("cp1252"),
        lambda t: t.replace("\n", "\r\n").encode("cp1252"),
        lambda t: t.replace("\n", "\r").encode("utf-8"),
    ],
    ids=["utf8", "utf8-bom", "utf16le", "utf16be", "cp1252", "crlf", "cr"],
)
def test_every_common_encoding_reads_the_same(tmp_path, encode):
    for name, text in (("a.fis", ENCODED), ("a.fll", None)):
        if text is None:
            system, params = fisio.loads(ENCODED)
            text = fllio.dumps(system, params)
        path = tmp_path / name
        path.write_bytes(encode(text))
        loaded, _ = (load_fis if name.endswith("fis") else load_fll)(path)
        assert loaded.name == "pourboire café"
        assert loaded.outputs[0].terms[0].label == "bon marché"


def test_undecodable_bytes_name_the_file(tmp_path):
    path = tmp_path / "bad.fis"
    path.write_bytes(codecs.BOM_UTF16_LE + b"[\x00S\x00y")  # odd length
    with pytest.raises(FormatError, match=r"bad\.fis: cannot read the bytes as UTF-16"):
        load_fis(path)
    path.write_bytes(ENCODED.encode("cp1252") + b"\x81\x8d")  # undefined in cp1252
    with pytest.raises(FormatError, match=r"bad\.fis: .*cp1252"):
        load_fis(path)


def test_bytes_and_a_bom_in_text_are_read_too():
    system, _ = fisio.loads("\ufeff" + ENCODED)
    assert system.name == "pourboire café"
    system, _ = fisio.loads(codecs.BOM_UTF8 + ENCODED.encode())
    assert system.name == "pourboire café"


# -------------------------------------------------------- malformed but common files
def test_comments_after_headers_and_values_are_ignored():
    text = (
        HAND_WRITTEN_MAMDANI.replace("[System]", "[System]  % the system")
        .replace("Range=[0 30]", "Range=[0 30] % percent")
        .replace("MF1='poor':'gaussmf',[1.5 0]", "MF1='poor%':'gaussmf',[1.5 0] %x")
        .replace("2 0, 2 (1) : 1", "2 0, 2 (1) : 1   % average")
    )
    system, params = fisio.loads(text)
    plain, plain_params = fisio.loads(HAND_WRITTEN_MAMDANI)
    assert system.inputs[0].terms[0].name == "poor%"
    np.testing.assert_array_equal(outputs(system, params), outputs(plain, plain_params))


@pytest.mark.parametrize("number", ["1_00", "\uff11\uff10", "infinity", "0x1A"])
def test_only_ascii_numerals_are_numbers(number):
    text = HAND_WRITTEN_MAMDANI.replace("Range=[0 30]", f"Range=[0 {number}]")
    with pytest.raises(FormatError, match="is not a number"):
        fisio.loads(text, "n.fis")
    fll = fllio.dumps(*fisio.loads(HAND_WRITTEN_MAMDANI)).replace(
        "Triangle 0 5 10", f"Triangle 0 5 {number}"
    )
    with pytest.raises(FormatError, match="is not a number"):
        fllio.loads(fll, "n.fll")


def test_no_warning_for_a_well_formed_file():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fisio.loads(HAND_WRITTEN_MAMDANI)


def test_two_fll_terms_of_one_name_load_and_rules_find_the_first():
    """As fuzzylite reads them: the later term keeps the name as its label."""
    text = "\n".join(
        [
            "InputVariable: food",
            "  range: 0 10",
            "  term: rancid Trapezoid -inf -inf 1 3",
            "  term: rancid Trapezoid 7 9 inf inf",
            "OutputVariable: tip",
            "  range: 0 30",
            "  aggregation: Maximum",
            "  defuzzifier: Centroid 100",
            "  term: cheap Triangle 0 5 10",
            "RuleBlock: rules",
            "  implication: Minimum",
            "  rule: if food is rancid then tip is cheap",
        ]
    )
    system, _ = fllio.loads(text)
    food = system.inputs[0]
    assert food.term_names == ("rancid", "rancid (2)")
    assert [t.label for t in food.terms] == ["rancid", "rancid"]
    assert system.rules[0].antecedent == (("food", "rancid", False),)
    assert fllio.loads(fllio.dumps(system, system.init_params()))[0] == system
