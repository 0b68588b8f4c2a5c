"""The persistent compilation cache of the command-line runs.

Most of a short run's wall time is XLA compiling its programs (the swarm's chunk,
the refinement, the report's rollouts). With the cache a second run of the same
command, or of one that compiles the same programs, loads them from disk instead.
The results are the same: only compiled code is stored, under a key of the program
and the compiler's version.

The folder is ``$FUZZYJAX_CACHE``, by default ``$XDG_CACHE_HOME/fuzzyjax/xla``
(``~/.cache/fuzzyjax/xla``); ``FUZZYJAX_CACHE=off`` turns it off, and a
cache that JAX already has (``JAX_COMPILATION_CACHE_DIR``, or set in ``jax.config``
by the caller) is kept as it is. Where the folder cannot be made or written, the run
goes on without a cache.
"""

from __future__ import annotations

import os
from pathlib import Path

# Programs that compile faster than this are not stored (cheaper to compile again).
MIN_COMPILE_SECONDS = 0.5
OFF = ("", "0", "off", "no", "false", "none")


def folder() -> Path | None:
    """The cache's folder under the environment's settings, or ``None`` (off)."""
    where = os.environ.get("FUZZYJAX_CACHE")
    if where is not None:
        return None if where.strip().lower() in OFF else Path(where).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "fuzzyjax" / "xla"


def enable() -> Path | None:
    """Turn the cache on for this process (before or after the first compile);
    returns its folder, or ``None`` where it stays off."""
    import jax

    if jax.config.jax_compilation_cache_dir:
        return Path(jax.config.jax_compilation_cache_dir)
    path = folder()
    if path is None:
        return None
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    if not os.access(path, os.W_OK | os.X_OK):
        return None
    from jax.experimental.compilation_cache import compilation_cache

    jax.config.update("jax_compilation_cache_dir", str(path))
    if "JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS" not in os.environ:
        jax.config.update(
            "jax_persistent_cache_min_compile_time_secs", MIN_COMPILE_SECONDS
        )
    compilation_cache.reset_cache()  # in case a compile has read the old setting
    return path
