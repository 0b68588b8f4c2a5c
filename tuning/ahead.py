"""Compiling ahead: programs whose arguments are known in advance, compiled in a
background thread while the caller goes on.

The tuning runs keep about one core busy with the swarm's rollouts; on a machine
with a second core, the refinement's program (``Ahead``, ``tune(...,
compile_ahead=True)``) and the report's (``in_background``, ``tuning.paper.run``)
compile there meanwhile, and the experiment's controllers run two at a time
(``in_callers_setting``, ``tuning.paper.experiment.run_all``).
The results are the same as without: a program compiled ahead is used only for
arguments of the shapes and dtypes it was compiled for.
"""

from __future__ import annotations

import threading

import jax
import jax.numpy as jnp


def in_callers_setting(fn):
    """``fn`` to be run in another thread with the caller's dtype setting
    (``jax.enable_x64`` is also a thread-local context)."""
    x64 = jax.dtypes.canonicalize_dtype(jnp.float64) == jnp.float64

    def run(*args):
        with jax.enable_x64(x64):
            return fn(*args)

    return run


def in_background(work) -> threading.Thread:
    """Start ``work()`` in a daemon thread (``in_callers_setting``) and return the
    thread. An exception in ``work`` ends it quietly: the caller's own call of the
    same program raises it again where it matters."""
    work = in_callers_setting(work)

    def run():
        try:
            work()
        except Exception:
            pass

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    return thread


def _signature(args):
    return jax.tree.structure(args), tuple(jax.typeof(a) for a in jax.tree.leaves(args))


class Ahead:
    """``jitted(*dynamic, *static)`` lowered and compiled in a background thread.

    Args:
        jitted: a ``jax.jit`` function whose static arguments come last.
        dynamic: its other arguments: arrays, pytrees of them, or
            ``jax.ShapeDtypeStruct`` s of the values it will be called with.
        static: its static arguments, in order.

    Calling the ``Ahead`` with values for ``dynamic`` waits for the compile and
    runs the compiled program; where the values' shapes or dtypes differ from
    those compiled for, or the compile failed, it calls ``jitted`` instead.
    """

    def __init__(self, jitted, dynamic: tuple, static: tuple = ()):
        self._jitted, self._static = jitted, static
        self._expected = _signature(dynamic)
        self._compiled = None

        def compile_():
            self._compiled = jitted.lower(*dynamic, *static).compile()

        self._thread = in_background(compile_)

    def __call__(self, *dynamic):
        self._thread.join()
        if self._compiled is not None and _signature(dynamic) == self._expected:
            return self._compiled(*dynamic)
        return self._jitted(*dynamic, *self._static)
