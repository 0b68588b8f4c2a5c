"""The C export of real files: the corpus's ``.fis`` files (``tests/corpus``) that
load and have rules, exported in float32, compiled into one driver with gcc or clang
(``-Wall -Wextra -Werror -pedantic``) and run on random, knot, off-universe, huge and
NaN inputs (``test_io_c.inputs``), agree with ``fj.evaluate`` as ``test_io_c``'s
systems do (``test_io_c._compare``: 1e-5 of each output's range, with its allowance
for the maximum defuzzifiers' ties).

Every fourth file by default (in manifest order); ``FUZZYJAX_C_CORPUS=all`` takes
every one (323 files, a compile of about 100 s).
"""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest
from _c_build import build, c_compilers
from test_io_c import EPS32, FLOAT_TOLERANCE, _compare, inputs
from test_io_corpus import CORPUS, MANIFEST

import fuzzyjax as fj
from fuzzyjax.io import load_fis
from fuzzyjax.io.c import check_exportable

ROWS = 500
EVERY = 1 if os.environ.get("FUZZYJAX_C_CORPUS") == "all" else 4

pytestmark = [
    pytest.mark.skipif(not c_compilers(), reason="no C compiler (gcc, clang)"),
    pytest.mark.slow,  # one compile of many generated files: make test-slow
]


def _exportable():
    found = []
    for row in [r for r in MANIFEST if r["class"] == "loads"][::EVERY]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            system, params = load_fis(CORPUS / "fis" / row["file"])
        if system.rules:  # (the export refuses a system without rules)
            check_exportable(system)
            found.append((row["file"], system, params))
    return found


CASES = _exportable()


@pytest.fixture(scope="module")
def driver(tmp_path_factory):
    compiler = c_compilers()[0]
    folder = tmp_path_factory.mktemp(f"corpus-{compiler}")
    return build([(s, p) for _, s, p in CASES], "float", compiler, folder)


@pytest.mark.parametrize("index", range(len(CASES)), ids=[c[0] for c in CASES])
def test_corpus_file_exports_to_c_alike(index, driver):
    name, system, params = CASES[index]
    x = inputs(system, params, seed=index, n=ROWS)
    y_ref = np.asarray(fj.evaluate(system, params, x))
    y_c = driver.run(index, x)
    assert np.isfinite(y_c).all()
    _compare(system, params, x, y_c, y_ref, FLOAT_TOLERANCE, EPS32, name)
