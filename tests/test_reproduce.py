"""``python -m tuning.reproduce --quick`` end to end: every file, every controller
and path, no NaN, and the report's numbers equal direct calls of the API."""

import json

import jax
import numpy as np
import pytest

import dynamics as dyn
from tuning.paper import reproduce

pytestmark = pytest.mark.slow  # end to end, minutes: make test-slow


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    results = reproduce.run(["--quick", "--out", str(out), "--no-progress"])
    return out, results


def test_every_table_and_figure_is_written(run):
    out, _ = run
    for name in ("tables.md", "results.json", "table_v.csv", "table_vi.csv"):
        assert (out / name).stat().st_size > 500, name
    for name in reproduce.FIGURES:
        assert (out / name).stat().st_size > 10_000, name
    for name in (
        "flc_tuned.fis",
        "flc_tuned.fll",
        "flc_tuned.c",
        "flc_tuned.h",
        "flc_default.fis",
    ):
        assert (out / name).is_file()
    text = (out / "tables.md").read_text()
    for heading in ("Table IV", "Table V", "Table VI", "unit of e_d"):
        assert heading in text
    assert "Cells of the input term grid where the reduced rule base" in text


def test_tables_hold_every_controller_and_path_without_nan(run):
    out, results = run
    keys = {
        "mns",
        "clik",
        "jacobian_transpose",
        "kanayama",
        "flc_default",
        "flc_published",
        "flc_tuned",
        "flc_reduced",
        "fuzzy_smc",
        "type2_flc",
        "flc_robust",
        "type2_tuned",
    }
    assert set(results["noise_free"]) == keys
    assert set(results["noise"]) == keys
    text = (out / "tables.md").read_text()
    for key in keys:
        label = results["labels"][key]
        for path in results["paths"]:
            assert f"| {label} | {path} |" in text
            assert f"| {label} (noise) | {path} |" in text
    for m in results["noise_free"].values():
        for field in ("rms", "max", "std", "max_right", "max_left", "effort"):
            assert all(np.isfinite(v) for v in m[field]), field
    for m in results["noise"].values():
        assert all(np.isfinite(v) for v in m["rms"]["mean"])
    assert "nan" not in text.lower().replace("nanos", "")
    # the two runs beyond the paper: the robust FLC's nine peaks, the type-2 FLC's
    # nine peaks and its footprint (in percent, inside the bounds)
    assert len(results["tuned_robust"]["vector"]) == 9
    type2 = results["tuned_type2"]["vector"]
    assert len(type2) == 10 and 0 <= type2[9] <= 50
    assert "robust cost (4 noise seeds)" in results["labels"]["flc_robust"]
    assert f"footprint {type2[9] / 100:.3g}" in results["labels"]["type2_tuned"]
    json.loads((out / "results.json").read_text())


def test_report_numbers_equal_direct_api_calls(run):
    _, results = run
    paths = dyn.paths.paper_paths()
    # CLIK on the circle, RMS and effort
    controller, params = dyn.controllers.make("clik")
    m = dyn.metrics(dyn.rollout(controller, params, paths["circular"]))
    i = results["paths"].index("circular")
    assert results["noise_free"]["clik"]["rms"][i] == pytest.approx(float(m.rms), 1e-5)
    assert results["noise_free"]["clik"]["effort"][i] == pytest.approx(
        float(m.effort), 1e-5
    )
    # the tuned FLC on the Lissajous path
    controller, base = dyn.controllers.paper_fuzzy()
    vector = jax.numpy.asarray(results["tuned"]["vector"], jax.numpy.float32)
    tuned = dyn.controllers.params_from_vector(vector, base)
    m = dyn.metrics(dyn.rollout(controller, tuned, paths["lissajous"]))
    i = results["paths"].index("lissajous")
    got = results["noise_free"]["flc_tuned"]["rms"][i]
    assert got == pytest.approx(float(m.rms), rel=1e-4)
    # the mm/cm table: the cm reading is far worse for the published FLC
    cm = results["e_d_in_cm"]["flc_published"]["rms"]
    mm = results["noise_free"]["flc_published"]["rms"]
    assert np.mean(cm) > 3 * np.mean(mm)


def test_bad_options_are_refused_with_a_message(tmp_path, capsys):
    afile = tmp_path / "file"
    afile.write_text("x")
    assert reproduce.main(["--out", str(afile)]) == 2
    assert "not a folder" in capsys.readouterr().err
    bad = tmp_path / "best.json"
    bad.write_text(json.dumps({"vector": [1, 2]}))
    assert reproduce.main(["--tuned", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "9 numbers" in capsys.readouterr().err
    assert reproduce.main(["--seeds", "0", "--out", str(tmp_path / "o")]) == 2
