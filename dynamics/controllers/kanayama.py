"""Kanayama's tracking law in the robot frame (a baseline beside the paper's)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp

from ..paths import Reference
from ..robot import Robot, wheel_speeds
from ._common import _array, robot_frame_error

_KANAYAMA_SPEED = 0.1  # the nominal speed the gains are tuned for (m/s)
KANAYAMA_GAINS = (10.0, (2.0 / _KANAYAMA_SPEED) ** 2, 4.0 / _KANAYAMA_SPEED)


class KanayamaParams(NamedTuple):
    """Gains of Kanayama's law: ``kx`` (1/s), ``ky`` (1/m^2), ``ktheta`` (1/m)."""

    kx: jax.Array
    ky: jax.Array
    ktheta: jax.Array


@dataclass(frozen=True)
class Kanayama:
    """Kanayama's tracking law ``v = v_r cos e3 + kx e1``,
    ``omega = omega_r + v_r (ky e2 + ktheta sin e3)``, with ``(e1, e2, e3)`` the
    tracking error in the robot frame and ``omega_r = phi_d'``."""

    name = "kanayama"

    def init_params(self, gains=KANAYAMA_GAINS, dtype=None) -> KanayamaParams:
        """Default ``(kx, ky, ktheta) = (10, 400, 40)``: critically damped at
        about 2 rad/s for ``v_r = 0.1`` m/s."""
        return KanayamaParams(*(_array(g, dtype) for g in gains))

    def __call__(
        self, params: KanayamaParams, robot: Robot, pose, reference: Reference
    ):
        e1, e2, e3 = robot_frame_error(pose, reference)
        v_r = reference.speed
        v = v_r * jnp.cos(e3) + params.kx * e1
        omega = reference.heading_rate + v_r * (
            params.ky * e2 + params.ktheta * jnp.sin(e3)
        )
        return wheel_speeds(robot, v, omega)


jax.tree_util.register_static(Kanayama)
