"""The Jacobian transpose law ``q' = J(phi)^T K e`` (Section 4.1 baseline, no
feed-forward)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp

from ..paths import Reference
from ..robot import Robot
from ._common import _array, tracking_error

# Pinned gain (chosen in the project's setup).
JACOBIAN_TRANSPOSE_GAIN = (1400.0, 1400.0, 200.0)


class JacobianTransposeParams(NamedTuple):
    """Attributes: gain: the diagonal of ``K`` for ``(x, y, phi)``, shape ``(3,)``."""

    gain: jax.Array


@dataclass(frozen=True)
class JacobianTranspose:
    """Jacobian transpose ``q' = J(phi)^T K e`` (no feed-forward)."""

    name = "jacobian_transpose"

    def init_params(self, gain=JACOBIAN_TRANSPOSE_GAIN, dtype=None):
        """Default ``K = diag(1400, 1400, 200)``."""
        return JacobianTransposeParams(_array(gain, dtype))

    def __call__(
        self, params: JacobianTransposeParams, robot: Robot, pose, reference: Reference
    ):
        ex, ey, ephi = tracking_error(pose, reference)
        k = params.gain
        phi = pose[..., 2]
        along = jnp.cos(phi) * k[0] * ex + jnp.sin(phi) * k[1] * ey
        turn = k[2] * ephi
        half_r = 0.5 * robot.wheel_radius
        yaw = robot.wheel_radius / robot.axle_length
        return jnp.stack([half_r * along + yaw * turn, half_r * along - yaw * turn], -1)


jax.tree_util.register_static(JacobianTranspose)
