"""Closed-loop inverse kinematics ``q' = pinv(J) (p_d' + K e)`` (Section 4.1
baseline)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax

from ..paths import Reference
from ..robot import Robot
from ._common import _array, pinv_command, tracking_error

# Pinned gain (chosen in the project's setup).
CLIK_GAIN = (5.0, 5.0, 5.0)


class CLIKParams(NamedTuple):
    """Attributes: gain: the diagonal of ``K`` for ``(x, y, phi)``, shape ``(3,)``."""

    gain: jax.Array


@dataclass(frozen=True)
class CLIK:
    """Closed-loop inverse kinematics ``q' = pinv(J) (p_d' + K e)``."""

    name = "clik"

    def init_params(self, gain=CLIK_GAIN, dtype=None) -> CLIKParams:
        """Default ``K = diag(5, 5, 5)``."""
        return CLIKParams(_array(gain, dtype))

    def __call__(self, params: CLIKParams, robot: Robot, pose, reference: Reference):
        ex, ey, ephi = tracking_error(pose, reference)
        k = params.gain
        return pinv_command(
            robot,
            pose,
            reference.velocity[..., 0] + k[0] * ex,
            reference.velocity[..., 1] + k[1] * ey,
            reference.heading_rate + k[2] * ephi,
        )


jax.tree_util.register_static(CLIK)
