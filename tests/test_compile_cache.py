"""``tuning.compile_cache``: where the command-line runs keep their compiled
programs, and that a second run loads them instead of compiling them again."""

import os
import subprocess
import sys
from pathlib import Path

import jax
import pytest

from tuning import compile_cache

ROOT = Path(__file__).resolve().parents[1]


def test_folder_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.delenv("FUZZYJAX_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert compile_cache.folder() == tmp_path / "fuzzyjax" / "xla"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert compile_cache.folder() == Path.home() / ".cache" / "fuzzyjax" / "xla"
    monkeypatch.setenv("FUZZYJAX_CACHE", str(tmp_path / "here"))
    assert compile_cache.folder() == tmp_path / "here"
    for off in ("off", "0", " OFF ", ""):
        monkeypatch.setenv("FUZZYJAX_CACHE", off)
        assert compile_cache.folder() is None


def test_enable_keeps_a_cache_jax_already_has(tmp_path):
    # (the test session's own cache, tests/conftest.py)
    before = jax.config.jax_compilation_cache_dir
    assert before
    assert compile_cache.enable() == Path(before)
    assert jax.config.jax_compilation_cache_dir == before


SCRIPT = """
import jax, jax.numpy as jnp
from tuning import compile_cache
jax.jit(lambda x: jnp.sin(x) + 1)(1.0)  # a compile before the cache is on
print("folder", compile_cache.enable())
f = jax.jit(lambda x: jax.lax.fori_loop(0, 50, lambda i, c: jnp.cos(c) * x, x))
f.lower(2.0).compile()
"""


def _run(env):
    return subprocess.run(
        [sys.executable, "-c", SCRIPT],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    ).stdout


@pytest.mark.parametrize("unwritable", [False, True])
def test_a_command_stores_its_programs_or_runs_without(tmp_path, unwritable):
    env = {k: v for k, v in os.environ.items() if k != "JAX_COMPILATION_CACHE_DIR"}
    folder = tmp_path / "cache"
    if unwritable:
        blocker = tmp_path / "file"
        blocker.write_text("not a folder")
        folder = blocker / "cache"
    env["FUZZYJAX_CACHE"] = str(folder)
    env["JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS"] = "0"
    out = _run(env)
    if unwritable:
        assert "folder None" in out
        return
    assert f"folder {folder}" in out
    stored = sorted(p.name for p in folder.iterdir())
    assert stored  # the programs of the run
    _run(env)
    assert sorted(p.name for p in folder.iterdir()) == stored  # loaded, not added
