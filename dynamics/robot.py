"""The differential-drive robot of the paper (Section 2, Table III).

Kinematics eq. (2d), ``x' = r/2 (wR + wL) cos phi``, ``y' = r/2 (wR + wL) sin phi``,
``phi' = r/b (wR - wL)``; the body-to-wheel map eq. (2f), ``wR = (V + b/2 omega) / r``,
``wL = (V - b/2 omega) / r``; the wheel speed limit (saturation) and the optional dead
zone ("minimum active operating condition"); explicit Euler and exact arc (unicycle)
integration over one step.

A pose is an array ``(x, y, phi)`` (m, m, rad); wheel speeds are ``(wR, wL)`` (rad/s).
``Robot`` is a pytree of floats, so a caller can ``jax.vmap`` over robots or
differentiate with respect to their dimensions.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from ._math import cosc, sinc

INTEGRATORS = ("euler", "exact")

# Table III.
WHEEL_RADIUS = 0.035
AXLE_LENGTH = 0.12
BODY_LENGTH = 0.15
MASS = 0.35
MAX_WHEEL_SPEED = 4.0 * math.pi
# The paper's minimum active operating condition; the dead zone is off by default.
PAPER_DEAD_ZONE = 0.5 * math.pi


class Robot(NamedTuple):
    """Parameters of the differential-drive robot (Table III).

    Attributes:
        wheel_radius: ``r`` (m).
        axle_length: ``b``, the distance between the wheels (m).
        body_length: ``l`` (m); not used by the kinematics, kept for plots.
        mass: ``m`` (kg); not used by the kinematics.
        max_wheel_speed: the saturation limit, ``|w| <= max_wheel_speed`` (rad/s).
        dead_zone: wheel speeds with ``|w| < dead_zone`` give no motion (rad/s); 0
            switches the dead zone off (the default); ``PAPER_DEAD_ZONE`` is the
            paper's.
    """

    wheel_radius: float = WHEEL_RADIUS
    axle_length: float = AXLE_LENGTH
    body_length: float = BODY_LENGTH
    mass: float = MASS
    max_wheel_speed: float = MAX_WHEEL_SPEED
    dead_zone: float = 0.0


def _is_concrete(x) -> bool:
    return not any(isinstance(leaf, jax.core.Tracer) for leaf in jax.tree.leaves(x))


def check_robot(robot: Robot) -> Robot:
    """Refuse a robot with impossible parameters (where its values are known).

    Args:
        robot: the robot; traced values (under ``jit`` or ``vmap``) are not checked.

    Returns:
        The robot, unchanged.

    Raises:
        ValueError: a negative or non-finite wheel limit or dead zone, or a
            non-positive wheel radius or axle length.
    """
    if not isinstance(robot, Robot):
        raise ValueError(f"robot must be a dynamics.Robot, got {type(robot).__name__}")
    if not _is_concrete(robot):
        return robot
    checks = (
        ("max_wheel_speed", robot.max_wheel_speed, "a non-negative wheel limit", False),
        ("dead_zone", robot.dead_zone, "non-negative", False),
        ("wheel_radius", robot.wheel_radius, "positive", True),
        ("axle_length", robot.axle_length, "positive", True),
    )
    for name, value, what, strict in checks:
        v = np.asarray(value, dtype=float)
        bad = ~np.isfinite(v) | ((v <= 0) if strict else (v < 0))
        if np.any(bad):
            raise ValueError(f"robot.{name} must be {what} and finite, got {value}")
    return robot


def body_velocity(robot: Robot, wheel_speeds):
    """Forward speed and yaw rate from the wheel speeds (eq. 2d).

    Args:
        robot: the robot.
        wheel_speeds: ``(..., 2)`` array ``(wR, wL)`` in rad/s.

    Returns:
        ``(v, omega)``: forward speed (m/s) and yaw rate (rad/s), each ``(...)``.
    """
    w_right, w_left = wheel_speeds[..., 0], wheel_speeds[..., 1]
    v = 0.5 * robot.wheel_radius * (w_right + w_left)
    omega = robot.wheel_radius / robot.axle_length * (w_right - w_left)
    return v, omega


def wheel_speeds(robot: Robot, v, omega):
    """Wheel speeds from the body velocity (eq. 2f), before saturation.

    Args:
        robot: the robot.
        v: forward speed (m/s).
        omega: yaw rate (rad/s).

    Returns:
        ``(..., 2)`` array ``(wR, wL)`` in rad/s.
    """
    half_axle = 0.5 * robot.axle_length
    v_right = v + half_axle * omega
    v_left = v - half_axle * omega
    return jnp.stack([v_right, v_left], axis=-1) / robot.wheel_radius


def jacobian(robot: Robot, phi):
    """The 3x2 matrix ``J(phi)`` of eq. (2d): ``(x', y', phi') = J(phi) (wR, wL)``.

    Args:
        robot: the robot.
        phi: heading (rad), shape ``(...)``.

    Returns:
        ``(..., 3, 2)`` array.
    """
    half_r = 0.5 * robot.wheel_radius
    c, s = jnp.cos(phi), jnp.sin(phi)
    yaw = jnp.broadcast_to(robot.wheel_radius / robot.axle_length, jnp.shape(phi))
    rows = [
        jnp.stack([half_r * c, half_r * c], axis=-1),
        jnp.stack([half_r * s, half_r * s], axis=-1),
        jnp.stack([yaw, -yaw], axis=-1),
    ]
    return jnp.stack(rows, axis=-2)


def pose_derivative(robot: Robot, pose, wheel_speeds_):
    """The right-hand side of eq. (2d).

    Args:
        robot: the robot.
        pose: ``(..., 3)`` array ``(x, y, phi)``.
        wheel_speeds_: ``(..., 2)`` array ``(wR, wL)`` (rad/s).

    Returns:
        ``(..., 3)`` array ``(x', y', phi')``.
    """
    v, omega = body_velocity(robot, wheel_speeds_)
    phi = pose[..., 2]
    return jnp.stack([v * jnp.cos(phi), v * jnp.sin(phi), omega], axis=-1)


def saturate(robot: Robot, wheel_speeds_):
    """Clip each wheel speed to ``[-max_wheel_speed, max_wheel_speed]``, then apply
    the dead zone (``|w| < dead_zone`` gives 0).

    Every controller's command passes through this function before it reaches the
    robot.

    Args:
        robot: the robot.
        wheel_speeds_: commanded ``(..., 2)`` wheel speeds (rad/s).

    Returns:
        The applied wheel speeds, same shape.
    """
    limit = robot.max_wheel_speed
    clipped = jnp.clip(wheel_speeds_, -limit, limit)
    return jnp.where(jnp.abs(clipped) < robot.dead_zone, 0.0, clipped)


def euler_step(robot: Robot, pose, wheel_speeds_, dt):
    """One explicit Euler step of eq. (2d) with the wheel speeds held over ``dt``."""
    return pose + dt * pose_derivative(robot, pose, wheel_speeds_)


def exact_step(robot: Robot, pose, wheel_speeds_, dt):
    """One exact step of eq. (2d) with the wheel speeds held over ``dt``.

    Constant wheel speeds move the robot along a circular arc of radius
    ``v / omega`` (a straight segment when ``omega = 0``); the closed form uses
    ``sin(t)/t`` and ``(1 - cos t)/t``, which stay finite (with finite gradients) as
    ``omega -> 0``.
    """
    v, omega = body_velocity(robot, wheel_speeds_)
    phi = pose[..., 2]
    turn = omega * dt
    along = v * dt * sinc(turn)
    across = v * dt * cosc(turn)
    c, s = jnp.cos(phi), jnp.sin(phi)
    dx = c * along - s * across
    dy = s * along + c * across
    return pose + jnp.stack([dx, dy, turn], axis=-1)


def check_integrator(integrator: str) -> str:
    """Refuse an unknown integrator name."""
    if integrator not in INTEGRATORS:
        raise ValueError(
            f"unknown integrator {integrator!r}; choose one of {', '.join(INTEGRATORS)}"
        )
    return integrator


def step(robot: Robot, pose, wheel_speeds_, dt, integrator: str = "euler"):
    """Advance the pose by one step with the given (already applied) wheel speeds.

    Args:
        robot: the robot.
        pose: ``(..., 3)`` pose.
        wheel_speeds_: ``(..., 2)`` wheel speeds held over the step (rad/s).
        dt: step length (s).
        integrator: ``"euler"`` (the paper's setup) or ``"exact"`` (circular arc).

    Returns:
        The pose after ``dt``; the heading is not wrapped.
    """
    check_integrator(integrator)
    if integrator == "euler":
        return euler_step(robot, pose, wheel_speeds_, dt)
    return exact_step(robot, pose, wheel_speeds_, dt)
