"""Localisation noise (Section 4.2).

The controller sees the pose ``p + n`` with ``n`` drawn afresh every step on ``x`` and
``y`` independently; the true pose integrates. The paper's "0.01 randomly generated
noise" is pinned as ``n ~ U(-0.01, 0.01)`` m (``paper_noise()``); Gaussian noise is the
alternative. Keys are explicit: a rollout takes one key and folds in the step index,
so a Monte Carlo over seeds is one ``jax.vmap`` over keys.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import jax
import jax.numpy as jnp

NOISE_KINDS = ("uniform", "gaussian")
PAPER_AMPLITUDE = 0.01


@dataclass(frozen=True)
class Noise:
    """Additive noise on the measured position.

    Attributes:
        kind: ``"uniform"`` (``n ~ U(-scale, scale)``) or ``"gaussian"``
            (``n ~ N(0, scale^2)``); static.
        scale: amplitude or standard deviation (m); a traced leaf, so one can vmap
            over noise levels.
    """

    kind: str = field(default="uniform", metadata={"static": True})
    scale: jax.Array | float = PAPER_AMPLITUDE

    def __post_init__(self):
        if self.kind not in NOISE_KINDS:
            raise ValueError(
                f"unknown noise kind {self.kind!r}; choose one of "
                f"{', '.join(NOISE_KINDS)}"
            )
        if isinstance(self.scale, int | float) and not (
            math.isfinite(self.scale) and self.scale >= 0
        ):
            raise ValueError(f"noise scale must be non-negative, got {self.scale!r}")


jax.tree_util.register_dataclass(Noise, data_fields=["scale"], meta_fields=["kind"])


def uniform(amplitude: float = PAPER_AMPLITUDE) -> Noise:
    """``U(-amplitude, amplitude)`` on x and y, every step."""
    return Noise("uniform", amplitude)


def gaussian(std: float = PAPER_AMPLITUDE) -> Noise:
    """``N(0, std^2)`` on x and y, every step."""
    return Noise("gaussian", std)


def paper_noise() -> Noise:
    """The pinned localisation noise: ``U(-0.01, 0.01)`` m on x and y."""
    return uniform(PAPER_AMPLITUDE)


def sample(noise: Noise, key, dtype=None):
    """One draw of the pose offset ``(n_x, n_y, 0)``.

    Args:
        noise: the noise model.
        key: a PRNG key.
        dtype: float dtype of the draw.

    Returns:
        ``(3,)`` array; the heading is not perturbed.
    """
    dtype = jnp.result_type(float) if dtype is None else dtype
    scale = jnp.asarray(noise.scale, dtype)
    if noise.kind == "uniform":
        n = jax.random.uniform(key, (2,), dtype, minval=-1.0, maxval=1.0)
    else:
        n = jax.random.normal(key, (2,), dtype)
    return jnp.concatenate([scale * n, jnp.zeros((1,), dtype)])


def step_key(key, step):
    """The key of step ``step`` of a rollout seeded with ``key``."""
    return jax.random.fold_in(key, step)


def draw(noise: Noise, key, shape=(), dtype=None):
    """Noise of any shape: ``U(-scale, scale)`` or ``N(0, scale^2)`` per entry.

    Args:
        noise: the noise model.
        key: a PRNG key.
        shape: the draw's shape.
        dtype: float dtype of the draw.
    """
    dtype = jnp.result_type(float) if dtype is None else dtype
    scale = jnp.asarray(noise.scale, dtype)
    if noise.kind == "uniform":
        n = jax.random.uniform(key, shape, dtype, minval=-1.0, maxval=1.0)
    else:
        n = jax.random.normal(key, shape, dtype)
    return scale * n
