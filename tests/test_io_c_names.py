"""The C export's names, refusals and command line (no compiler needed).

Names that are not C identifiers (spaces, Unicode, keywords, leading digits) are
mangled deterministically and never collide; a feature the export does not know is
refused naming it, and nothing is written; ``python -m fuzzyjax.io.c`` converts files.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

import fuzzyjax as fj
from fuzzyjax.io import _c_names
from fuzzyjax.io import c as cexport

IDENTIFIER = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
EXAMPLES = Path(__file__).parents[2] / "shared/oracles/fuzzylite-examples"


@pytest.mark.parametrize(
    "name, expected",
    [
        ("e_d", "e_d"),
        ("heading error", "heading_error"),
        ("température", "temperature"),
        ("速度", "u901f_u5ea6"),
        ("int", "int_"),
        ("class", "class_"),
        ("2nd", "v_2nd"),
        ("", "v"),
        ("__x__", "x"),
        ("a-b/c", "a_b_c"),
    ],
)
def test_names_become_identifiers(name, expected):
    assert _c_names.identifier(name) == expected
    assert IDENTIFIER.match(expected)


def test_mangled_names_never_collide_and_are_deterministic():
    names = ["a b", "a_b", "a-b", "a_b_2", "a b", "int", "int_", "", "v", "é", "e"]
    first = _c_names.identifiers(names)
    assert first == _c_names.identifiers(names)
    assert len(set(first)) == len(names)
    assert all(IDENTIFIER.match(n) and n not in _c_names.KEYWORDS for n in first)
    assert first[:4] == ("a_b", "a_b_2", "a_b_3", "a_b_2_2")


def test_comments_stay_comments():
    text = _c_names.comment("x */ y /* ??/ \\ é\nz")
    assert "*/" not in text and "/*" not in text and "??" not in text
    assert "\\" not in text and "\n" not in text and text.isascii()


def test_header_names_inputs_and_outputs_by_index():
    system, params = fj.presets.paper_controller()
    code = fj.io.dumps_c(system, params, name="robot flc")
    assert code.name == "robot_flc"
    for line in (
        "#define robot_flc_N_INPUTS 2",
        "#define robot_flc_N_OUTPUTS 2",
        "#define robot_flc_N_RULES 25",
        "#define robot_flc_IN_e_d 0",
        "#define robot_flc_IN_e_theta 1",
        "#define robot_flc_OUT_V 0",
        "#define robot_flc_OUT_omega 1",
        "void robot_flc_evaluate(const float in[robot_flc_N_INPUTS], "
        "float out[robot_flc_N_OUTPUTS]);",
    ):
        assert line in code.header
    assert '#include "robot_flc.h"' in code.source
    # only the C library functions the shapes need: none for triangles
    assert "expf" not in code.source and "#include <math.h>" not in code.source
    double = fj.io.dumps_c(system, params, dtype="double")
    assert "const double in[paper_flc_N_INPUTS]" in double.header


def _with(system, **changes):
    clone = dataclasses.replace(system)
    for key, value in changes.items():
        object.__setattr__(clone, key, value)
    return clone


@pytest.mark.parametrize(
    "changes, named",
    [
        (dict(defuzzifier="centre_of_sums"), "'centre_of_sums'"),
        (dict(and_method="einstein"), "and_method 'einstein'"),
        (dict(aggregation="bounded_max"), "aggregation 'bounded_max'"),
        (dict(grid="gauss_legendre"), "grid 'gauss_legendre'"),
    ],
)
def test_unknown_features_are_refused_naming_them(changes, named, tmp_path):
    system, params = fj.presets.paper_controller()
    with pytest.raises(ValueError, match=re.escape(named)):
        fj.io.save_c(_with(system, **changes), params, tmp_path)
    assert not list(tmp_path.iterdir())


def test_an_unknown_shape_is_refused_naming_it(monkeypatch):
    system, params = fj.presets.paper_controller()
    monkeypatch.setattr(cexport, "INPUT_SHAPES", ("triangle",))
    with pytest.raises(ValueError, match="term 'ZD': shape 'trapezoid'"):
        fj.io.dumps_c(system, params)


def test_a_field_the_export_does_not_know_is_refused_unless_at_its_default(
    monkeypatch,
):
    """A setting added to the structure later: used (not at its default) means a
    feature the export lacks; at its default it changes nothing."""
    system, params = fj.presets.paper_controller()
    known = dict(cexport.FIELDS)
    known[fj.FuzzySystem] = known[fj.FuzzySystem] - {"name", "resolution"}
    monkeypatch.setattr(cexport, "FIELDS", known)
    with pytest.raises(ValueError, match="name = 'paper_flc'"):
        fj.io.dumps_c(system, params)
    unnamed = dataclasses.replace(system, name="fuzzy")  # the default name
    assert fj.io.dumps_c(unnamed, params).name == "fuzzy"


def test_nan_parameters_are_refused():
    system, params = fj.presets.paper_controller()
    params.outputs["V"]["SS"] = params.outputs["V"]["SS"].at[1].set(float("nan"))
    with pytest.raises(ValueError, match="output 'V', term 'SS'"):
        fj.io.dumps_c(system, params)


def test_bad_dtype_is_refused():
    system, params = fj.presets.paper_controller()
    with pytest.raises(ValueError, match="dtype 'half'"):
        fj.io.dumps_c(system, params, dtype="half")


@pytest.mark.skipif(not EXAMPLES.is_dir(), reason="fuzzylite examples not found")
def test_command_line_converts_a_file(tmp_path, capsys):
    source = EXAMPLES / "mamdani/SimpleDimmer.fll"
    assert cexport.main([str(source), "--out", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "SimpleDimmer.c",
        "SimpleDimmer.h",
    ]
    assert "SimpleDimmer_evaluate" in (tmp_path / "SimpleDimmer.h").read_text()
    assert str(tmp_path / "SimpleDimmer.c") in capsys.readouterr().out


def test_save_c_to_a_file_path_takes_its_stem(tmp_path):
    system, params = fj.presets.paper_controller()
    header, source = fj.io.save_c(system, params, tmp_path / "out" / "tuned.c")
    assert (header.name, source.name) == ("tuned.h", "tuned.c")
    assert "void tuned_evaluate(" in header.read_text()
