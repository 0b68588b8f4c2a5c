"""What the robot's tracking controllers share: the tracking error, the closed-form
``pinv(J)`` command, units and parameter arrays.

``J(phi)`` is the 3x2 matrix of eq. (2d); ``pinv(J)`` has the closed form used here
(forward speed = the commanded planar velocity projected on the heading, yaw rate =
the commanded heading rate), which ``tests`` check against ``numpy.linalg.pinv``.
"""

from __future__ import annotations

import jax.numpy as jnp

from .._math import wrap_angle
from ..paths import Reference
from ..robot import Robot, wheel_speeds

# e_d enters the paper's controller in mm (see the setup's "unit of e_d").
MM = 1000.0
CM = 100.0


def _array(value, dtype):
    return jnp.asarray(value, jnp.result_type(float) if dtype is None else dtype)


def tracking_error(pose, reference: Reference):
    """Position error in the world frame and heading error.

    Returns:
        ``(ex, ey, ephi)`` with ``ex = x_d - x``, ``ey = y_d - y`` and
        ``ephi = wrap(phi_d - phi)``.
    """
    ex = reference.position[..., 0] - pose[..., 0]
    ey = reference.position[..., 1] - pose[..., 1]
    ephi = wrap_angle(reference.heading - pose[..., 2])
    return ex, ey, ephi


def robot_frame_error(pose, reference: Reference):
    """``(e1, e2, e3)``: the tracking error along, across and in heading."""
    ex, ey, e3 = tracking_error(pose, reference)
    phi = pose[..., 2]
    c, s = jnp.cos(phi), jnp.sin(phi)
    return c * ex + s * ey, -s * ex + c * ey, e3


def pinv_command(robot: Robot, pose, x_rate, y_rate, phi_rate):
    """Wheel speeds ``pinv(J(phi)) (x', y', phi')`` in closed form."""
    phi = pose[..., 2]
    v = jnp.cos(phi) * x_rate + jnp.sin(phi) * y_rate
    return wheel_speeds(robot, v, phi_rate)
