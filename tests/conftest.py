"""Test-session hygiene shared by every test module.

Every compiled XLA executable keeps a few memory mappings of its machine code
alive for as long as a jit cache holds it. One pytest process compiles tens of
thousands of them across the suite, and the kernel's limit on mappings per
process (``vm.max_map_count``, 65,530 by default) is reached near the end: the
next compile then fails inside LLVM with a segmentation fault. Clearing JAX's
caches after each module releases them (a module's own tests still share their
compiled functions).
"""

import gc

import jax
import pytest


@pytest.fixture(autouse=True, scope="module")
def _release_compiled_code():
    yield
    jax.clear_caches()
    gc.collect()
