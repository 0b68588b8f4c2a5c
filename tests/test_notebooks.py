"""The notebooks run top to bottom, as stored, and their own checks pass.

Each notebook is executed in a fresh kernel with nbclient, from ``notebooks/`` (where
a reader would open it). Any cell that raises fails the test; the last code cell of
every notebook asserts a few numbers it has computed (for example the published
controller's RMS error on the circle) and prints ``all checks passed``. Notebooks
01-03 are stored without outputs; those in ``WITH_OUTPUTS`` are stored executed
(figures included, small enough to review), so that a reader on a code host sees the
plots, and the test still runs them from scratch.
"""

import re
import time
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

pytestmark = pytest.mark.slow  # end to end, minutes: make test-slow

NOTEBOOKS = Path(__file__).parents[1] / "notebooks"
PATHS = sorted(NOTEBOOKS.glob("*.ipynb"))
WITH_OUTPUTS = ("04_tune_your_own.ipynb",)
MAX_STORED_BYTES = 400_000
CELL_TIMEOUT = 300  # s per cell; each notebook takes well under two minutes
# A private name reached through the project's packages (the notebooks use only the
# public API), e.g. ``dyn.controllers._array`` or ``from fuzzyjax.firing import``.
PRIVATE = re.compile(
    r"\b(fj|fplot|dyn|tn|fuzzyjax|dynamics|tuning)(\.\w+)*\._\w"
    r"|from\s+(fuzzyjax|dynamics|tuning)(\.\w+)*\._\w"
)


def _code_cells(nb):
    return [c for c in nb.cells if c.cell_type == "code"]


def test_there_are_three_notebooks():
    assert [p.name for p in PATHS] == [
        "01_fuzzy_basics.ipynb",
        "02_batched_rollouts.ipynb",
        "03_tuning.ipynb",
        "04_tune_your_own.ipynb",
    ]


@pytest.mark.parametrize("path", PATHS, ids=lambda p: p.stem)
def test_stored_outputs_and_public_api_only(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    stored = path.name in WITH_OUTPUTS
    if stored:
        assert path.stat().st_size < MAX_STORED_BYTES, f"{path.name} is too large"
        assert any(
            o.output_type == "display_data" for c in _code_cells(nb) for o in c.outputs
        ), f"{path.name} is stored without its figures"
    for i, cell in enumerate(_code_cells(nb)):
        if not stored:
            assert not cell.outputs, f"{path.name}: code cell {i} has outputs"
            assert cell.execution_count is None, f"{path.name}: code cell {i} was run"
        else:
            assert cell.outputs, f"{path.name}: code cell {i} is stored without outputs"
        match = PRIVATE.search(cell.source)
        assert match is None, f"{path.name}: code cell {i} uses {match.group(0)!r}"


@pytest.mark.parametrize("path", PATHS, ids=lambda p: p.stem)
def test_notebook_runs_and_checks_pass(path):
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb,
        timeout=CELL_TIMEOUT,
        kernel_name="python3",
        resources={"metadata": {"path": str(NOTEBOOKS)}},
    )
    start = time.perf_counter()
    client.execute()  # raises CellExecutionError on the first failing cell
    elapsed = time.perf_counter() - start
    last = _code_cells(nb)[-1]
    printed = "".join(
        o.get("text", "") for o in last.outputs if o.output_type == "stream"
    )
    assert "all checks passed" in printed, f"{path.name}: the final checks did not run"
    print(f"{path.name}: {elapsed:.1f} s")
