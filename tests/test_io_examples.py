"""fuzzylite's example engines (shared test data beside the project, not part of it):
each .fll and .fis we support loads, and ``fj.evaluate`` reproduces the outputs
fuzzylite computed in the matching .fld table.

The examples we refuse are listed in ``REFUSED`` with the feature we lack; the test
checks that loading them fails naming that feature, and skips them with the reason.

``nan`` outputs, where no rule fired and the engine names no default (``default:
nan``), are checked to be our midpoint default instead. Elsewhere the outputs agree to
1e-6 of the output range, except in the engines listed in ``LOOSER``: there some rules
fire below 1e-6, which the fuzzylite that computed the tables leaves out (its
activation tolerance) and fuzzyjax keeps; pyfuzzylite with the tolerance at 0 agrees
with fuzzyjax (``test_differences_come_from_fuzzylites_activation_tolerance``), and
fuzzyjax with fuzzylite's tolerance as a threshold activation (``FUZZYLITE_GENERAL``:
rules above 1e-6) agrees with the tables within 1e-6 there too.
"""

from __future__ import annotations

import warnings
from dataclasses import replace
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzyjax as fj
from fuzzyjax.activation import Activation
from fuzzyjax.io import FormatError, load_fis, load_fll

ROOT = Path(__file__).parents[2] / "shared/oracles/fuzzylite-examples"
EXAMPLES = (
    sorted(str(p.relative_to(ROOT).with_suffix("")) for p in ROOT.rglob("*.fld"))
    if ROOT.is_dir()
    else []
)

# Example -> (what the .fll loader says, what the .fis loader says): features we lack.
REFUSED: dict[str, tuple[str, str]] = {}
WHY: dict[str, str] = {}
# Example -> what the .fis loader says: features MATLAB's format lacks (outputs in
# premises, chained engines; Function terms).
FLL_ONLY = {
    "mamdani/Laundry": "at least one input index",
    "mamdani/SimpleDimmerChained": "at least one input index",
    "mamdani/SimpleDimmerInverse": "at least one input index",
    "takagi-sugeno/approximation": "'function' is not supported",
}
FUZZYLITE_ACTIVATION_TOLERANCE = 1e-6
FUZZYLITE_GENERAL = Activation(
    "threshold", threshold=FUZZYLITE_ACTIVATION_TOLERANCE, comparison=">"
)
# Largest |ours - table| as a fraction of the output range, where it exceeds 1e-6:
# engines with Gaussian or bell tails, whose rules fire below fuzzylite's tolerance.
LOOSER = {
    "mamdani/matlab/tank": 1e-5,
    "mamdani/matlab/tipper1": 1e-5,
    "takagi-sugeno/matlab/tanksg": 1e-5,
    "takagi-sugeno/matlab/invkine1": 2e-3,
    "takagi-sugeno/matlab/invkine2": 2e-3,
}


def read_fld(path: Path):
    lines = [line.split() for line in path.read_text().splitlines() if line.strip()]
    return lines[0], np.array(lines[1:], dtype=float)


@pytest.fixture(scope="module", autouse=True)
def _oracle_data():
    if not ROOT.is_dir():
        pytest.skip(f"fuzzylite examples not found at {ROOT}")


def test_the_examples_are_there():
    assert len(EXAMPLES) > 30
    assert set(REFUSED) | set(FLL_ONLY) <= set(EXAMPLES)


@pytest.mark.parametrize("name", EXAMPLES or ["none"])
def test_example(name, record_property):
    fll, fis, fld = (ROOT / f"{name}.{ext}" for ext in ("fll", "fis", "fld"))
    if name in REFUSED:
        for path, loader, expected in zip(
            (fll, fis), (load_fll, load_fis), REFUSED[name], strict=True
        ):
            with pytest.raises(FormatError, match="line") as info:
                loader(path)
            assert expected in info.value.reason, (path.name, info.value.reason)
        pytest.skip(f"refused, as expected: {WHY[name]}")
    system, params = load_fll(fll)
    if name in FLL_ONLY:
        with pytest.raises(FormatError, match=FLL_ONLY[name]):
            load_fis(fis)
    else:
        # The .fis twin loads to the same system (its grid is not in the file;
        # Sugeno systems carry MATLAB's unused ImpMethod/AggMethod where .fll says
        # none).
        # (A twin whose rules have hedges codes them in the indices' fractions,
        # which MATLAB refuses: one FisWarning says how they are read.)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            twin, _ = load_fis(fis, resolution=system.resolution, grid=system.grid)
        hedged = any(r.hedges or r.consequent_hedges for r in system.rules)
        assert [str(w.message).count("hedge code") for w in caught] == [1] * hedged
        if system.kind == "sugeno":
            twin = replace(
                twin, implication=system.implication, aggregation=system.aggregation
            )
        assert twin == system  # (juggler's nine 'out1mf': both rules name the first)

    header, table = read_fld(fld)
    assert header == [*system.input_names, *system.output_names]
    n = len(system.inputs)
    x, expected = table[:, :n], table[:, n:]
    with jax.enable_x64(True):
        params = system.init_params(jnp.float64)  # the file's numbers, unrounded
        # (lock-previous: the table's rows in order, each after the one above)
        run = fj.evaluate_sequence if system.is_stateful else fj.evaluate
        ours = np.asarray(run(system, params, x))
    nan = np.isnan(expected)
    if system.defaults is not None:  # the engine names a default: compare with it
        assert not nan.any()
    # where no rule fired (nan in the table), fuzzyjax returns the midpoint
    defaults = np.broadcast_to(system.default_values(), ours.shape)
    np.testing.assert_array_equal(ours[nan], defaults[nan])
    span = np.array([v.universe[1] - v.universe[0] for v in system.outputs])
    span = np.where(span > 0, span, 1.0)  # juggler's output range is one point
    error = np.where(nan, 0.0, np.abs(ours - expected)) / span
    record_property("max_abs_error", float(np.nanmax(np.abs(ours - expected))))
    record_property("nan_rows", int(nan.any(axis=1).sum()))
    tolerance = LOOSER.get(name, 1e-6)
    assert error.max() <= tolerance, f"max error {error.max():.3g} of the range"
    if name in LOOSER:  # with fuzzylite's activation tolerance, within 1e-6 too
        assert system.activation.method == "general"
        with jax.enable_x64(True):
            ours = run(replace(system, activation=FUZZYLITE_GENERAL), params, x)
        error = np.where(nan, 0.0, np.abs(np.asarray(ours) - expected)) / span
        assert error.max() <= 1e-6, f"max error {error.max():.3g} of the range"


def test_differences_come_from_fuzzylites_activation_tolerance(monkeypatch):
    """On the rows of invkine1 where fuzzyjax and the table differ most, pyfuzzylite
    with its activation tolerance at the table's 1e-6 reproduces the table, and with
    the tolerance at 0 it reproduces fuzzyjax."""
    fl = pytest.importorskip("fuzzylite")
    name = "takagi-sugeno/matlab/invkine1"
    _, table = read_fld(ROOT / f"{name}.fld")
    engine = fl.FllImporter().from_string((ROOT / f"{name}.fll").read_text())
    system, params = load_fll(ROOT / f"{name}.fll")
    with jax.enable_x64(True):
        params = system.init_params(jnp.float64)  # the file's numbers, unrounded
        ours = np.asarray(fj.evaluate(system, params, table[:, :2]))[:, 0]
    worst = np.argsort(np.abs(ours - table[:, 2]))[-4:]
    rows, ours = table[worst], ours[worst]
    assert np.all(np.abs(ours - rows[:, 2]) > 1e-4)

    def fuzzylite(tolerance):
        monkeypatch.setattr(fl.lib, "abs_tolerance", tolerance)
        out = []
        for a, b in rows[:, :2]:
            engine.input_variables[0].value = float(a)
            engine.input_variables[1].value = float(b)
            engine.process()
            out.append(engine.output_variables[0].value)
        return np.array(out)

    np.testing.assert_allclose(
        fuzzylite(FUZZYLITE_ACTIVATION_TOLERANCE), rows[:, 2], atol=1e-8
    )
    np.testing.assert_allclose(fuzzylite(0.0), ours, rtol=1e-9)
