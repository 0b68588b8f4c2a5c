"""The two tiers of the suite. ``make test`` runs the quick tier; ``make
test-slow`` runs the tests marked ``slow``: the end-to-end ones marked in their
modules, and those listed in ``tests/slow_tests.txt``, the tests measured at
``THRESHOLD`` seconds or more (nearly all of it XLA compiles of gradients, type-2
reductions and rollouts). CI runs both tiers, so every test runs there.

The list is measured, not chosen: ``python tests/tiers.py REPORT.xml ...`` writes
it from JUnit reports (``make tiers`` runs the whole suite, then the quick tier,
and writes it from both). Every module keeps its cheapest test in the quick tier.
A test missing from the list (a new one) is in the quick tier until the list is
measured again.
"""

from __future__ import annotations

import collections
import os
import pathlib
import sys
import xml.etree.ElementTree as ET

LIST = pathlib.Path(__file__).with_name("slow_tests.txt")
THRESHOLD = 2.0  # seconds of one test on 2 cores, two test processes


def slow_ids() -> frozenset[str]:
    """The node ids listed in ``slow_tests.txt`` (none with the environment's
    ``FUZZYJAX_SLOW_LIST=off``: ``make tiers`` measures every test)."""
    if not LIST.exists() or os.environ.get("FUZZYJAX_SLOW_LIST") == "off":
        return frozenset()
    lines = LIST.read_text(encoding="utf-8").splitlines()
    return frozenset(line for line in lines if line and not line.startswith("#"))


def measured(report: pathlib.Path) -> list[tuple[str, float]]:
    """``(node id, seconds)`` of each test case of a JUnit report from pytest
    (class names ``tests.test_x`` or ``tests.test_x.TestClass``)."""
    cases = []
    for case in ET.parse(report).getroot().iter("testcase"):
        parts = case.get("classname").split(".")
        k = next(i for i, p in enumerate(parts) if p.startswith("test_"))
        file = "/".join(parts[: k + 1]) + ".py"
        nodeid = "::".join([file, *parts[k + 1 :], case.get("name")])
        cases.append((nodeid, float(case.get("time") or 0.0)))
    return cases


def write(*reports: pathlib.Path) -> list[str]:
    """The slow list from ``reports``: the tests at ``THRESHOLD`` seconds or more in
    any of them, less each module's cheapest test. (A report of the quick tier
    alone shows the tests that paid for a compile or a fixture that a slow test
    paid for in the whole suite's.)"""
    longest = collections.defaultdict(float)
    for report in reports:
        for nodeid, seconds in measured(report):
            longest[nodeid] = max(longest[nodeid], seconds)
    by_file = collections.defaultdict(list)
    for nodeid, seconds in longest.items():
        by_file[nodeid.split("::")[0]].append((seconds, nodeid))
    slow = []
    for cases in by_file.values():
        cases.sort()
        slow += [nodeid for seconds, nodeid in cases[1:] if seconds >= THRESHOLD]
    header = (
        f"# The tests measured at {THRESHOLD:g} s or more (tests/tiers.py): "
        "`make test-slow` runs them, `make test` does not.\n"
    )
    LIST.write_text(header + "".join(f"{n}\n" for n in sorted(slow)), "utf-8")
    return slow


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: python tests/tiers.py REPORT.xml [REPORT.xml ...]")
    slow = write(*map(pathlib.Path, sys.argv[1:]))
    print(f"{len(slow)} slow tests written to {LIST}")
