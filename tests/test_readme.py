"""The README's Python examples run as written."""

import json
import re
from pathlib import Path

README = Path(__file__).parents[1] / "README.md"


def test_readme_examples_run():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.DOTALL)
    assert blocks, "the README shows no Python example"
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, str(README), "exec"), namespace)  # noqa: S102


# The README's results table, row by row: the start of its label and the key of
# the row in the reproduction's results.json.
ROWS = (
    ("MNS", "mns"),
    ("Jacobian transpose", "jacobian_transpose"),
    ("CLIK", "clik"),
    ("Kanayama", "kanayama"),
    ("FLC, evenly spaced default", "flc_default"),
    ("FLC, published PSO optimum", "flc_published"),
    ("FLC, tuned here", "flc_tuned"),
    ("FLC, tuned + GA", "flc_reduced"),
    ("FLC, tuned on the robust cost", "flc_robust"),
    ("fuzzy sliding-mode controller", "fuzzy_smc"),
    ("interval type-2 FLC (published peaks", "type2_flc"),
    ("interval type-2 FLC, peaks and footprint tuned", "type2_tuned"),
)


def test_results_table_is_the_reproductions():
    """Every number of the README's results table is the one that ``make
    reproduce`` wrote into ``docs/results.json``, as printed (rounded)."""
    results = json.loads((README.parent / "docs" / "results.json").read_text())
    text = README.read_text().split("## Results (from `make reproduce`)")[1]
    rows = re.findall(r"^\| ([^*|][^|]*) \|((?: [0-9.]+ \|){4})$", text, re.M)
    assert len(rows) == len(ROWS)
    for (label, cells), (start, key) in zip(rows, ROWS, strict=True):
        assert label.startswith(start), (label, start)
        for printed, value in zip(
            cells.split("|")[:4], results["noise_free"][key]["rms"], strict=True
        ):
            decimals = len(printed.strip().split(".")[1])
            assert abs(float(printed) - value) <= 0.5 * 10**-decimals, (label, value)
