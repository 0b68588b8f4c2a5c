"""``tests/tiers.py``: the measured list of slow tests, read and written."""

import ast
import pathlib

import tiers

ROOT = pathlib.Path(__file__).resolve().parents[1]

REPORT = """<?xml version="1.0" encoding="utf-8"?>
<testsuites><testsuite name="pytest">
<testcase classname="tests.test_a" name="test_cheap" time="0.1"/>
<testcase classname="tests.test_a" name="test_long[x]" time="2.5"/>
<testcase classname="tests.test_a" name="test_edge" time="1.9"/>
<testcase classname="tests.test_b" name="test_only_long" time="30"/>
<testcase classname="tests.test_b" name="test_also_long" time="9"/>
<testcase classname="tests.test_c.TestGroup" name="test_method" time="4"/>
<testcase classname="tests.test_c" name="test_other" time="0.5"/>
</testsuite></testsuites>
"""


def test_the_list_is_the_tests_at_the_threshold_but_each_modules_cheapest(
    tmp_path, monkeypatch
):
    report = tmp_path / "all.xml"
    report.write_text(REPORT)
    monkeypatch.setattr(tiers, "LIST", tmp_path / "slow_tests.txt")
    slow = tiers.write(report)
    assert sorted(slow) == [
        "tests/test_a.py::test_long[x]",
        "tests/test_b.py::test_only_long",  # test_b keeps its cheaper test quick
        "tests/test_c.py::TestGroup::test_method",
    ]
    assert tiers.slow_ids() == frozenset(slow)
    # A second report (the quick tier's) adds what took long there.
    quick = tmp_path / "quick.xml"
    quick.write_text(
        REPORT.replace('name="test_edge" time="1.9"', 'name="test_edge" time="3"')
    )
    assert "tests/test_a.py::test_edge" in tiers.write(report, quick)
    monkeypatch.setenv("FUZZYJAX_SLOW_LIST", "off")
    assert tiers.slow_ids() == frozenset()


def test_every_listed_test_exists():
    """A renamed or removed test leaves a stale line: measure again (``make
    tiers``)."""
    listed = tiers.slow_ids()
    assert listed
    functions = {}
    for nodeid in listed:
        file, *names = nodeid.split("::")
        if file not in functions:
            tree = ast.parse((ROOT / file).read_text(encoding="utf-8"))
            functions[file] = {
                n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)
            }
        assert names[-1].split("[")[0] in functions[file], nodeid
