"""Test-session hygiene shared by every test module.

Every compiled XLA executable keeps a few memory mappings of its machine code
alive for as long as a jit cache holds it. One pytest process compiles tens of
thousands of them across the suite, and the kernel's limit on mappings per
process (``vm.max_map_count``, 65,530 by default) is reached near the end: the
next compile then fails inside LLVM with a segmentation fault. After a module,
JAX's caches are cleared once the process holds more than half that many
mappings (``MAPPINGS_CLEARED_AT``) or 3 GiB of memory; until then later
modules reuse what earlier ones compiled (the library's jitted functions on the
same systems, the operations run one by one outside ``jit``).

Many modules compile the same programs (the paper controller, its gradients, the
rollouts): a persistent compilation cache in a temporary directory of the run,
shared by the pytest-xdist workers, lets a later module load them instead of
compiling them again. It starts empty on every run (so a run never depends on an
earlier one) and is removed at the end; ``JAX_COMPILATION_CACHE_DIR`` set in the
environment is used as it is instead. The commands the tests run (``python -m
tuning`` and the others keep a cache of their own, ``tuning.compile_cache``) use the
run's directory too (``FUZZYJAX_CACHE``), never the user's.
"""

import gc
import os
import shutil
import tempfile

import jax
import pytest
import tiers

# Programs that compile in less than this are cheaper to compile than to store.
CACHE_MIN_COMPILE_SECONDS = 0.2


def _max_map_count(default=65530):
    try:
        with open("/proc/sys/vm/max_map_count") as f:
            return int(f.read())
    except (OSError, ValueError):
        return default


# The caches are cleared after a module once the process holds this many mappings,
# or this much resident memory.
MAPPINGS_CLEARED_AT = _max_map_count() // 2
RESIDENT_BYTES_CLEARED_AT = 3 * 2**30


def _worth_clearing():
    """Whether this process holds too many mappings or too much memory (True where
    /proc cannot say)."""
    try:
        with open("/proc/self/maps", "rb") as f:
            mappings = sum(1 for _ in f)
        with open("/proc/self/statm") as f:
            resident = int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return True
    return mappings > MAPPINGS_CLEARED_AT or resident > RESIDENT_BYTES_CLEARED_AT


# The modules of the largest CPU time (measured), largest first: each tier hands
# whole modules to the workers in collection order (--no-loadscope-reorder), so
# these start early and the workers finish together; the rest follow as collected.
FIRST = (
    "test_io_corpus.py",
    "test_closed_form.py",
    "test_inference.py",
    "test_tuning_sharding.py",
    "test_paper_experiment.py",
    "test_prepared.py",
    "test_gathered_rows.py",
    "test_numerics_fuzz.py",
    "test_tuning_space.py",
    "test_aggregation.py",
    "test_dynamics_adjoint.py",
    "test_tuning_tune.py",
    "test_io_examples.py",
    "test_tuning_cli.py",
    "test_dynamics_rollout.py",
)


def pytest_configure(config):
    if os.environ.get("JAX_COMPILATION_CACHE_DIR"):
        return
    workerinput = getattr(config, "workerinput", None)
    if workerinput is not None:  # a pytest-xdist worker: the controller's directory
        directory = workerinput.get("fuzzyjax_jax_cache")
    else:
        directory = tempfile.mkdtemp(prefix="fuzzyjax-jax-cache-")
        config.fuzzyjax_jax_cache = directory
    if directory:
        os.environ["FUZZYJAX_CACHE"] = directory  # the commands the tests start
        jax.config.update("jax_compilation_cache_dir", directory)
        jax.config.update(
            "jax_persistent_cache_min_compile_time_secs", CACHE_MIN_COMPILE_SECONDS
        )


def pytest_collection_modifyitems(items):
    slow = tiers.slow_ids()  # measured: `make test-slow` runs them (tests/tiers.py)
    for item in items:
        if item.nodeid in slow:
            item.add_marker(pytest.mark.slow)
    rank = {name: k for k, name in enumerate(FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(FIRST)))  # stable


@pytest.hookimpl(optionalhook=True)
def pytest_configure_node(node):
    """pytest-xdist: hand each worker the run's cache directory."""
    node.workerinput["fuzzyjax_jax_cache"] = getattr(
        node.config, "fuzzyjax_jax_cache", None
    )


def pytest_unconfigure(config):
    directory = getattr(config, "fuzzyjax_jax_cache", None)
    if directory:
        shutil.rmtree(directory, ignore_errors=True)


@pytest.fixture(autouse=True, scope="module")
def _release_compiled_code():
    yield
    if _worth_clearing():
        jax.clear_caches()
        gc.collect()
