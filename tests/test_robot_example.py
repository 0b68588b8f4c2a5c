"""examples/robot_controller: the exported paper controller in closed loop with the
robot's kinematics in C prints the RMS error of the Python rollout (to 1e-4 m)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import dynamics as dyn

EXAMPLE = Path(__file__).parents[1] / "examples/robot_controller"
# The example built with make and cc and run against a Python rollout: make
# test-slow.
pytestmark = pytest.mark.slow


@pytest.mark.skipif(
    not (shutil.which("make") and shutil.which("cc")),
    reason="no make or C compiler (cc) on this machine",
)
def test_c_closed_loop_equals_the_python_rollout(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(EXAMPLE.parents[1]))
    done = subprocess.run(
        [
            "make",
            "-s",
            "-C",
            str(EXAMPLE),
            "run",
            f"PYTHON={sys.executable}",
            f"BUILD={tmp_path}",
        ],
        capture_output=True,
        text=True,
        env=env,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    printed = float(re.search(r"RMS position error ([0-9.]+) m", done.stdout)[1])
    controller, params = dyn.controllers.paper_fuzzy()
    path = dyn.paths.paper_paths()["circular"]
    expected = float(dyn.metrics(dyn.rollout(controller, params, path)).rms)
    assert 0.01 < expected < 0.03  # the published parameters' steady lag
    assert abs(printed - expected) <= 1e-4, (printed, expected)
