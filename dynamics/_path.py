"""A reference path's samples, and the checks a rollout makes of them (see
``dynamics.paths``)."""

from __future__ import annotations

import math
from typing import NamedTuple

import jax
import numpy as np


class Reference(NamedTuple):
    """Reference samples: one row (scalars) or a whole path (leading axis ``N``).

    Attributes:
        time: ``t_k`` (s).
        position: ``(x_d, y_d)`` (m), shape ``(..., 2)``.
        velocity: ``(x_d', y_d')`` (m/s), shape ``(..., 2)``.
        heading: tangent angle ``phi_d`` (rad) in ``(-pi, pi]``.
        heading_rate: ``phi_d'`` (rad/s).
        speed: reference speed ``v_r = |p_d'|`` (m/s).
    """

    time: jax.Array
    position: jax.Array
    velocity: jax.Array
    heading: jax.Array
    heading_rate: jax.Array
    speed: jax.Array


class Path(NamedTuple):
    """A reference path: per-step samples and the step length.

    Attributes:
        samples: a ``Reference`` whose fields have a leading axis of ``N`` steps
            (after the batch axes of a stacked path).
        dt: the step length (s), a scalar (or one per stacked path).
    """

    samples: Reference
    dt: jax.Array

    @property
    def num_steps(self) -> int:
        """Number of steps ``N``."""
        return self.samples.time.shape[-1]

    @property
    def duration(self):
        """``N dt`` (s)."""
        return self.num_steps * self.dt


def num_steps(duration: float, dt: float) -> int:
    """Number of steps of a run of ``duration`` seconds at step ``dt``.

    Raises:
        ValueError: ``dt`` or ``duration`` not positive and finite, or shorter than
            one step.
    """
    for name, value in (("dt", dt), ("duration", duration)):
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ValueError(
                f"{name} must be a positive number, got {value!r}"
            ) from None
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be positive and finite, got {value!r}")
    n = int(round(float(duration) / float(dt)))
    if n < 1:
        raise ValueError(f"duration {duration} is shorter than one step of dt = {dt}")
    return n


def _concrete(tree) -> bool:
    return not any(isinstance(x, jax.core.Tracer) for x in jax.tree.leaves(tree))


# Trailing shape of each field of a path's samples, after the leading (N,).
_FIELD_SHAPES = {
    "time": (),
    "position": (2,),
    "velocity": (2,),
    "heading": (),
    "heading_rate": (),
    "speed": (),
}


def check_path(path) -> Path:
    """Refuse a malformed path: what a rollout checks before tracing.

    Shapes are always checked (every field has the leading axis of ``N >= 1``
    steps, positions and velocities ``(N, 2)``, the others ``(N,)``, ``dt`` one
    number); values (finite samples, a positive ``dt``) where they are concrete,
    i.e. outside a caller's ``jit`` or ``vmap``.

    Raises:
        ValueError: naming the field and its shape, or the bad value.
    """
    if not isinstance(path, Path):
        raise ValueError(f"path must be a dynamics Path, got {type(path).__name__}")
    if not isinstance(path.samples, Reference):
        raise ValueError(
            "path.samples must be a dynamics Reference, got "
            f"{type(path.samples).__name__}"
        )
    time_shape = np.shape(path.samples.time)
    if len(time_shape) != 1:
        raise ValueError(
            "rollout takes one path (samples of shape (N, ...)); got a batch of "
            f"shape {time_shape[:-1]}: jax.vmap over the stacked path instead"
        )
    (n,) = time_shape
    if n < 1:
        raise ValueError("the path has no steps")
    for name, trailing in _FIELD_SHAPES.items():
        shape = np.shape(getattr(path.samples, name))
        if shape != (n, *trailing):
            want = ", ".join(["N", *map(str, trailing)])
            raise ValueError(
                f"path {name} must have shape ({want}) with N = {n} steps, got {shape}"
            )
    if np.shape(path.dt) != ():
        raise ValueError(f"path.dt must be one number, got shape {np.shape(path.dt)}")
    if _concrete(path.dt):
        dt = np.asarray(path.dt, dtype=float)
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"path.dt must be one positive number, got {path.dt}")
    for name in _FIELD_SHAPES:
        value = getattr(path.samples, name)
        if _concrete(value) and not np.all(np.isfinite(np.asarray(value, float))):
            raise ValueError(f"path {name} must be finite, got a NaN or infinity")
    return path
