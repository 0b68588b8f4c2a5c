"""Costs of input-output data: what MATLAB's ``tunefis`` and ANFIS minimise.

``data_cost(system, x, y)`` is the RMSE of every output, each divided by the span of
that output's universe (so outputs in different units weigh alike), averaged over
the outputs. The samples are pytree leaves of the cost and the system is static, so
a jitted function that takes the cost as an argument compiles once per shape.
``split(x, y, validation, key)`` draws a train / validation split.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import jax
import jax.numpy as jnp
import numpy as np

import fuzzyjax as fj


@dataclass(frozen=True)
class DataCost:
    """Scaled RMSE of a system on samples ``x`` (inputs) and ``y`` (targets).

    Attributes:
        system: the fuzzy system (static).
        x: inputs, ``(N, n_inputs)``.
        y: targets, ``(N, n_outputs)``.
        scale: per output, the span its error is divided by, ``(n_outputs,)``.
    """

    system: fj.FuzzySystem
    x: jax.Array
    y: jax.Array
    scale: jax.Array

    def predict(self, params):
        """The system's outputs on ``x``, ``(N, n_outputs)``."""
        return fj.evaluate(self.system, params, self.x)

    def per_output(self, params):
        """The RMSE of each output divided by its span, ``(n_outputs,)``."""
        residual = self.predict(params) - self.y
        return jnp.sqrt(jnp.mean(jnp.square(residual), axis=0)) / self.scale

    def __call__(self, params):
        """The mean scaled RMSE over the outputs (a scalar)."""
        return jnp.mean(self.per_output(params))

    def with_system(self, system: fj.FuzzySystem) -> DataCost:
        """The same samples on another system of the same variables."""
        return replace(self, system=system)


jax.tree_util.register_pytree_node(
    DataCost,
    lambda c: ((c.x, c.y, c.scale), c.system),
    lambda system, leaves: DataCost(system, *leaves),
)


def _checked(system, x, y):
    x = np.asarray(x)
    y = np.asarray(y)
    if x.ndim != 2 or x.shape[1] != len(system.inputs):
        raise ValueError(
            f"x must have shape (N, {len(system.inputs)}) for inputs "
            f"{', '.join(system.input_names)}, got {x.shape}"
        )
    if y.ndim != 2 or y.shape[1] != len(system.outputs):
        raise ValueError(
            f"y must have shape (N, {len(system.outputs)}) for outputs "
            f"{', '.join(system.output_names)}, got {y.shape}"
        )
    if x.shape[0] != y.shape[0] or x.shape[0] == 0:
        raise ValueError(
            f"x and y need the same number of rows (at least 1), got {x.shape[0]} "
            f"and {y.shape[0]}"
        )
    for name, a in (("x", x), ("y", y)):
        if not np.issubdtype(a.dtype, np.number):
            raise ValueError(f"{name} must be numeric, got dtype {a.dtype}")
        bad = np.argwhere(~np.isfinite(a))
        if bad.size:
            r, c = bad[0]
            raise ValueError(f"{name} row {int(r)} column {int(c)} is not finite")
    return x, y


def data_cost(system: fj.FuzzySystem, x, y, *, dtype=None) -> DataCost:
    """The scaled RMSE of ``system`` on the samples ``(x, y)``.

    Args:
        system: a Mamdani or Sugeno ``fuzzyjax.FuzzySystem``.
        x: inputs ``(N, n_inputs)``, in the order of ``system.inputs``.
        y: targets ``(N, n_outputs)``, in the order of ``system.outputs``.
        dtype: the arrays' dtype (default: JAX's default float).

    Returns:
        A ``DataCost``: ``cost(params)`` is a differentiable scalar.

    Raises:
        ValueError: shapes that do not match the system, or non-finite samples.
    """
    x, y = _checked(system, x, y)
    dtype = dtype or jnp.zeros(()).dtype
    spans = [v.universe[1] - v.universe[0] for v in system.outputs]
    return DataCost(
        system,
        jnp.asarray(x, dtype),
        jnp.asarray(y, dtype),
        jnp.asarray(spans, dtype),
    )


def split(x, y, validation: float, key):
    """A random train / validation split of the samples.

    Args:
        x: inputs ``(N, ...)``.
        y: targets ``(N, ...)``.
        validation: the fraction for validation, in ``[0, 1)``; ``0`` gives no
            validation set (``None``).
        key: a JAX PRNG key for the permutation.

    Returns:
        ``((x_train, y_train), (x_validation, y_validation) or None)``.

    Raises:
        ValueError: a fraction outside ``[0, 1)``, or too few rows to leave at
            least one row in each part.
    """
    x = np.asarray(x)
    y = np.asarray(y)
    if not (isinstance(validation, (int, float)) and 0 <= validation < 1):
        raise ValueError(f"validation must be a fraction in [0, 1), got {validation!r}")
    n = x.shape[0]
    if y.shape[0] != n:
        raise ValueError(f"x has {n} rows and y {y.shape[0]}")
    if validation == 0:
        return (x, y), None
    n_val = int(round(validation * n))
    if n_val < 1 or n - n_val < 1:
        raise ValueError(
            f"{n} rows are too few for a validation fraction of {validation}: each "
            "part needs at least one row"
        )
    order = np.asarray(jax.random.permutation(key, n))
    val, train = order[:n_val], order[n_val:]
    return (x[train], y[train]), (x[val], y[val])
