"""--distributed: one swarm over two processes (loopback, forced CPU devices) gives
the same result as one process with as many devices."""

import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # two processes end to end: make test-slow

ROOT = Path(__file__).resolve().parents[1]
ARGS = [
    "-m",
    "tuning",
    "fit",
    "--fis",
    str(ROOT / "examples" / "tank.fis"),
    "--data",
    str(ROOT / "examples" / "tank_data.csv"),
    "--vary",
    "inputs",
    "--particles",
    "8",
    "--iterations",
    "4",
    "--chunk",
    "2",
    "--refine-steps",
    "2",
    "--no-progress",
]


def env(devices):
    return {
        **os.environ,
        "PYTHONPATH": str(ROOT),
        "JAX_PLATFORMS": "cpu",
        "XLA_FLAGS": f"--xla_force_host_platform_device_count={devices}",
    }


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_two_processes_give_the_result_of_one(tmp_path):
    one = subprocess.run(
        [sys.executable, *ARGS, "--out", str(tmp_path / "one")],
        env=env(4),
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert one.returncode == 0, one.stderr
    address = f"127.0.0.1:{free_port()}"
    procs = [
        subprocess.Popen(
            [
                sys.executable,
                *ARGS,
                "--out",
                str(tmp_path / "two"),
                "--distributed",
                "--coordinator",
                address,
                "--num-processes",
                "2",
                "--process-id",
                str(i),
            ],
            env=env(2),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for i in range(2)
    ]
    for p in procs:
        _, err = p.communicate(timeout=600)
        assert p.returncode == 0, err
    single = json.loads((tmp_path / "one" / "best.json").read_text())
    spread = json.loads((tmp_path / "two" / "best.json").read_text())
    assert spread["vector"] == single["vector"]
    assert spread["cost"] == single["cost"]
    assert single["cost"] < single["initial_cost"]


def test_distributed_flags_without_distributed_are_refused(tmp_path, capsys):
    from tuning import cli_fit

    status = cli_fit.main([*ARGS[3:], "--out", str(tmp_path), "--num-processes", "2"])
    assert status == 2
    assert "need --distributed" in capsys.readouterr().err
