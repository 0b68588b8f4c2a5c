"""Reference paths sampled per step (Section 4, pinned in the project's setup).

Every path gives, at ``t_k = k dt`` for ``k = 0..N-1``: the reference position
``p_d``, its velocity ``p_d'`` (analytic, or by automatic differentiation for a
user's function), the tangent angle ``phi_d = atan2(y_d', x_d')``, its rate
``phi_d' = wrap(phi_d[k+1] - phi_d[k]) / dt`` (a sharp corner is a one-step impulse)
and the reference speed ``v_r = |p_d'|``.

The paper's four paths (30 s at ``dt = 0.01`` s, all starting at the origin):
straight (0.1 m/s at 30 deg), circular (radius 0.4 m, centre (0, 0.4), 0.1 m/s,
counter-clockwise), triangular (equilateral, side 1 m, counter-clockwise, 0.1 m/s) and
lissajous (``x = 0.4 sin(w t)``, ``y = 0.4 sin(2 w t)``, ``w = 2 pi / 30``).

Paths are pytrees; paths with the same number of steps ``stack`` into one batched
path, so one ``jax.vmap`` runs all four.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import jax
import jax.numpy as jnp
import numpy as np

from ._path import Path as Path
from ._path import Reference as Reference
from ._path import check_path as check_path
from ._path import num_steps as num_steps

PATH_NAMES = ("straight", "circular", "triangular", "lissajous")

# The paper's setup (chosen).
DT = 0.01
DURATION = 30.0
SPEED = 0.1


def _dtype(dtype):
    return jnp.result_type(float) if dtype is None else jnp.dtype(dtype)


def _wrap(a):
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)


def from_samples(position, velocity, dt: float, heading=None, dtype=None) -> Path:
    """A path from ``N + 1`` samples of position and velocity at ``t_k = k dt``.

    The last sample only serves the heading rate of step ``N - 1``.

    Args:
        position: ``(N + 1, 2)`` reference positions (m).
        velocity: ``(N + 1, 2)`` reference velocities (m/s).
        dt: step length (s).
        heading: optional ``(N + 1,)`` tangent angles (rad), where the velocity alone
            does not define them (a standstill); default ``atan2(y_d', x_d')``.
        dtype: array dtype (default: JAX's default float).

    Returns:
        The ``Path`` of ``N`` steps.
    """
    position = np.asarray(position, dtype=np.float64)
    velocity = np.asarray(velocity, dtype=np.float64)
    if position.ndim != 2 or position.shape[1] != 2 or position.shape[0] < 2:
        raise ValueError(f"position must have shape (N + 1, 2), got {position.shape}")
    if velocity.shape != position.shape:
        raise ValueError(
            f"velocity shape {velocity.shape} differs from position {position.shape}"
        )
    num_steps(dt * (position.shape[0] - 1), dt)
    if not (np.all(np.isfinite(position)) and np.all(np.isfinite(velocity))):
        raise ValueError("a path's positions and velocities must be finite")
    if heading is None:
        heading = np.arctan2(velocity[:, 1], velocity[:, 0])
    heading = np.asarray(heading, dtype=np.float64)
    if heading.shape != position.shape[:1]:
        raise ValueError(
            f"heading must have shape ({position.shape[0]},), one angle per position "
            f"sample, got {heading.shape}"
        )
    if not np.all(np.isfinite(heading)):
        raise ValueError("a path's headings must be finite, got a NaN or infinity")
    heading = _wrap(heading)
    rate = _wrap(np.diff(heading)) / dt
    n = position.shape[0] - 1
    dt_ = float(dt)
    dtype = _dtype(dtype)
    samples = Reference(
        time=np.arange(n) * dt_,
        position=position[:n],
        velocity=velocity[:n],
        heading=heading[:n],
        heading_rate=rate,
        speed=np.linalg.norm(velocity[:n], axis=-1),
    )
    return Path(
        jax.tree.map(lambda a: jnp.asarray(a, dtype), samples), jnp.asarray(dt_, dtype)
    )


def from_function(
    position_fn: Callable, duration: float = DURATION, dt: float = DT, dtype=None
) -> Path:
    """A path from any differentiable function of time.

    Args:
        position_fn: ``t -> (x_d, y_d)``, a JAX-traceable function of a scalar time;
            its velocity is taken by automatic differentiation.
        duration: length of the run (s).
        dt: step length (s).
        dtype: array dtype (default: JAX's default float).

    Returns:
        The sampled ``Path``. Where the velocity is zero the heading is 0.
    """
    n = num_steps(duration, dt)
    t = jnp.arange(n + 1) * dt

    def sample(ti):
        p, v = jax.jvp(
            lambda s: jnp.asarray(position_fn(s)), (ti,), (jnp.ones_like(ti),)
        )
        return p, v

    position, velocity = jax.vmap(sample)(t)
    if position.shape != (n + 1, 2):
        raise ValueError(
            f"position_fn must return 2 numbers (x, y), got shape {position.shape[1:]}"
        )
    return from_samples(np.asarray(position), np.asarray(velocity), dt, dtype=dtype)


def from_waypoints(
    waypoints,
    speed: float = SPEED,
    dt: float = DT,
    duration: float | None = None,
    loop: bool = False,
    dtype=None,
) -> Path:
    """A polyline followed at constant speed, with sharp corners.

    Args:
        waypoints: ``(M, 2)`` points (m), ``M >= 2``; repeated points are dropped.
        speed: speed along the polyline (m/s), positive.
        dt: step length (s).
        duration: length of the run (s); default: the time to reach the last point.
        loop: after the last point, start again from the first (the polyline should
            then be closed); otherwise stay at the last point, at rest.
        dtype: array dtype (default: JAX's default float).

    Returns:
        The sampled ``Path``.
    """
    points = np.asarray(waypoints, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f"waypoints must have shape (M, 2), got {points.shape}")
    if not np.all(np.isfinite(points)):
        raise ValueError("waypoints must be finite")
    keep = np.concatenate([[True], np.linalg.norm(np.diff(points, axis=0), axis=1) > 0])
    points = points[keep]
    if len(points) < 2:
        raise ValueError("waypoints need at least two distinct points")
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f"speed must be positive and finite, got {speed!r}")
    segments = np.diff(points, axis=0)
    lengths = np.linalg.norm(segments, axis=1)
    directions = segments / lengths[:, None]
    ends = np.cumsum(lengths)
    total = ends[-1]
    if duration is None:
        duration = total / speed
    n = num_steps(duration, dt)
    s = speed * np.arange(n + 1) * float(dt)
    moving = np.ones(n + 1, dtype=bool)
    if loop:
        s = np.mod(s, total)
    else:
        moving = s < total
        s = np.minimum(s, total)
    # Right-continuous: at a corner the new side's direction applies.
    index = np.minimum(
        np.searchsorted(ends, s + 1e-12 * total, side="right"), len(ends) - 1
    )
    starts = ends - lengths
    position = points[index] + (s - starts[index])[:, None] * directions[index]
    velocity = np.where(moving[:, None], speed * directions[index], 0.0)
    heading = np.arctan2(directions[index, 1], directions[index, 0])
    return from_samples(position, velocity, dt, heading=heading, dtype=dtype)


def _analytic(fn, duration, dt, dtype):
    n = num_steps(duration, dt)
    t = np.arange(n + 1) * float(dt)
    position, velocity = fn(t)
    return from_samples(position, velocity, dt, dtype=dtype)


def straight(
    speed: float = SPEED,
    angle: float = math.radians(30.0),
    duration: float = DURATION,
    dt: float = DT,
    dtype=None,
) -> Path:
    """A straight line from the origin at ``angle`` (rad), ``speed`` m/s."""

    def fn(t):
        u = np.array([math.cos(angle), math.sin(angle)])
        return speed * t[:, None] * u, np.broadcast_to(speed * u, (len(t), 2))

    return _analytic(fn, duration, dt, dtype)


def circular(
    radius: float = 0.4,
    speed: float = SPEED,
    duration: float = DURATION,
    dt: float = DT,
    dtype=None,
) -> Path:
    """A counter-clockwise circle through the origin, centre ``(0, radius)``."""
    if not radius > 0:
        raise ValueError(f"radius must be positive, got {radius!r}")

    def fn(t):
        theta = -0.5 * math.pi + speed / radius * t
        c, s = np.cos(theta), np.sin(theta)
        position = np.stack([radius * c, radius + radius * s], axis=-1)
        velocity = speed * np.stack([-s, c], axis=-1)
        return position, velocity

    return _analytic(fn, duration, dt, dtype)


def triangular(
    side: float = 1.0,
    speed: float = SPEED,
    duration: float = DURATION,
    dt: float = DT,
    dtype=None,
) -> Path:
    """An equilateral triangle, first vertex at the origin, first side along +x,
    counter-clockwise, followed at ``speed`` with sharp corners (repeating)."""
    if not side > 0:
        raise ValueError(f"side must be positive, got {side!r}")
    h = side * math.sqrt(3.0) / 2.0
    vertices = [(0.0, 0.0), (side, 0.0), (0.5 * side, h), (0.0, 0.0)]
    return from_waypoints(
        vertices, speed=speed, dt=dt, duration=duration, loop=True, dtype=dtype
    )


def lissajous(
    amplitude: float = 0.4,
    period: float = DURATION,
    duration: float = DURATION,
    dt: float = DT,
    dtype=None,
) -> Path:
    """The figure-eight ``x = A sin(w t)``, ``y = A sin(2 w t)``, ``w = 2 pi / T``
    with ``T = period``."""
    if not period > 0:
        raise ValueError(f"period must be positive, got {period!r}")
    w = 2.0 * math.pi / period

    def fn(t):
        position = amplitude * np.stack([np.sin(w * t), np.sin(2 * w * t)], axis=-1)
        velocity = (
            amplitude * w * np.stack([np.cos(w * t), 2.0 * np.cos(2 * w * t)], axis=-1)
        )
        return position, velocity

    return _analytic(fn, duration, dt, dtype)


_BUILDERS = {
    "straight": straight,
    "circular": circular,
    "triangular": triangular,
    "lissajous": lissajous,
}


def path(name: str, **kwargs) -> Path:
    """One of the paper's paths by name (``PATH_NAMES``), with optional overrides.

    Raises:
        ValueError: an unknown name.
    """
    if name not in _BUILDERS:
        raise ValueError(
            f"unknown path {name!r}; choose one of {', '.join(PATH_NAMES)}"
        )
    return _BUILDERS[name](**kwargs)


def paper_paths(duration: float = DURATION, dt: float = DT, dtype=None) -> dict:
    """The paper's four paths, ``{name: Path}`` in ``PATH_NAMES`` order."""
    return {
        name: _BUILDERS[name](duration=duration, dt=dt, dtype=dtype)
        for name in PATH_NAMES
    }


def stack(paths: Sequence[Path] | Mapping[str, Path]) -> Path:
    """Stack paths of the same length into one path with a leading batch axis.

    Args:
        paths: a sequence of paths, or a mapping (its values, in order).

    Returns:
        A ``Path`` whose fields have a leading axis of ``len(paths)``.

    Raises:
        ValueError: no paths, something that is not a path, or unequal lengths.
    """
    if isinstance(paths, Mapping):
        names, paths = list(paths), list(paths.values())
    else:
        paths = list(paths)
        names = [str(i) for i in range(len(paths))]
    if not paths:
        raise ValueError("stack needs at least one path")
    for name, p in zip(names, paths, strict=True):
        if not isinstance(p, Path):
            raise ValueError(
                f"path {name} is a {type(p).__name__}, not a dynamics Path"
            )
    lengths = {name: p.num_steps for name, p in zip(names, paths, strict=True)}
    if len(set(lengths.values())) > 1:
        detail = ", ".join(f"{k}: {v}" for k, v in lengths.items())
        raise ValueError(f"paths of unequal length cannot be stacked ({detail} steps)")
    return jax.tree.map(lambda *a: jnp.stack(a), *paths)
