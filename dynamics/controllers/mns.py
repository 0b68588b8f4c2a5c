"""The minimum norm solution ``q' = pinv(J) p_d'`` (Section 4.1 baseline):
feed-forward only, no feedback."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax

from ..paths import Reference
from ..robot import Robot
from ._common import pinv_command


class MNSParams(NamedTuple):
    """The minimum norm solution has no gains."""


@dataclass(frozen=True)
class MNS:
    """Minimum norm solution ``q' = pinv(J) p_d'``: feed-forward, no feedback."""

    name = "mns"

    def init_params(self, dtype=None) -> MNSParams:
        """No parameters."""
        return MNSParams()

    def __call__(self, params: MNSParams, robot: Robot, pose, reference: Reference):
        return pinv_command(
            robot,
            pose,
            reference.velocity[..., 0],
            reference.velocity[..., 1],
            reference.heading_rate,
        )


jax.tree_util.register_static(MNS)
