"""The differential-drive robot as a plant (Sections 2 and 4 of the paper).

State: the pose ``(x, y, phi)`` (m, m, rad); command: wheel speeds ``(wR, wL)``
(rad/s), clipped to the wheel limit (and the dead zone) by
``dynamics.robot.saturate``; step: eq. (2d), explicit Euler or the exact arc;
observation: the measured pose (localisation noise on ``x`` and ``y``); reference:
the rows of a ``dynamics.paths.Path``; error: ``e_xy = |p_d - p|`` (m), so the
closed-loop cost is the paper's PSO cost, eq. (3.1c). ``dynamics.rollout`` is this
plant through ``dynamics.closed_loop``.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp

from .. import noise as noise_
from .. import paths as paths_
from .. import robot as robot_
from .._math import safe_norm
from ..controllers import MM, FuzzyController

# Section 4.1: x0 = 0.01 m, y0 = 0.01 m, phi0 = -0.2 rad.
INITIAL_POSE = (0.01, 0.01, -0.2)


@dataclass(frozen=True)
class RobotPlant:
    """The robot tracking one of the paper's paths.

    Args:
        path: the reference path, one of ``dynamics.paths.PATH_NAMES``.
        duration: length of the run (s).
        dt: step length (s).
        integrator: ``"euler"`` (the paper's setup) or ``"exact"``.
        max_wheel_speed: the wheel limit (rad/s), Table III.
        dead_zone: wheel speeds below it give no motion (rad/s); 0 is off.
        x0: initial ``x`` (m).
        y0: initial ``y`` (m).
        phi0: initial heading (rad).
    """

    path: str = "circular"
    duration: float = paths_.DURATION
    dt: float = paths_.DT
    integrator: str = "euler"
    max_wheel_speed: float = robot_.MAX_WHEEL_SPEED
    dead_zone: float = 0.0
    x0: float = INITIAL_POSE[0]
    y0: float = INITIAL_POSE[1]
    phi0: float = INITIAL_POSE[2]

    name = "robot"
    command_shape = (2,)
    error_unit = "m"

    def __post_init__(self):
        if self.path not in paths_.PATH_NAMES:
            raise ValueError(
                f"unknown path {self.path!r}; choose one of "
                f"{', '.join(paths_.PATH_NAMES)}"
            )
        robot_.check_integrator(self.integrator)
        paths_.num_steps(self.duration, self.dt)
        robot_.check_robot(self.init_params())

    @property
    def num_steps(self) -> int:
        return paths_.num_steps(self.duration, self.dt)

    def init_params(self, dtype=None) -> robot_.Robot:
        """``dynamics.Robot`` (Table III) with this plant's wheel limit and dead
        zone."""
        return robot_.Robot(
            max_wheel_speed=self.max_wheel_speed, dead_zone=self.dead_zone
        )

    def initial_state(self, dtype=None):
        """The initial pose ``(x0, y0, phi0)``."""
        dtype = jnp.result_type(float) if dtype is None else dtype
        return jnp.asarray((self.x0, self.y0, self.phi0), dtype)

    def reference(self, dtype=None) -> paths_.Reference:
        """The rows of the path."""
        return self.reference_path(dtype).samples

    def reference_path(self, dtype=None) -> paths_.Path:
        """The path itself."""
        return paths_.path(self.path, duration=self.duration, dt=self.dt, dtype=dtype)

    def error(self, params, pose, reference: paths_.Reference):
        """``e_xy = |p_d - p|`` (m)."""
        return safe_norm(reference.position - pose[:2])

    def measure(self, params, pose, noise: noise_.Noise, key):
        """The pose with localisation noise on ``x`` and ``y``."""
        return pose + noise_.sample(noise, key, pose.dtype)

    def observe(self, params, pose, reference: paths_.Reference):
        """The controllers of ``dynamics.controllers`` see the pose itself."""
        return pose

    def actuate(self, params, command):
        """Wheel limit and dead zone (``dynamics.robot.saturate``)."""
        return robot_.saturate(params, command)

    def step(self, params, pose, wheel_speeds, dt):
        """Eq. (2d) over ``dt`` with the wheel speeds held."""
        return robot_.step(params, pose, wheel_speeds, dt, self.integrator)

    def fuzzy_controller(self, system, fuzzy_params=None, dtype=None):
        """The fuzzy tracking controller of Section 3 around ``system`` (inputs
        e_d in mm and e_theta in deg, outputs V in cm/s and omega in deg/s).

        Returns:
            ``(controller, params)``.
        """
        controller = FuzzyController(system)
        return controller, controller.init_params(fuzzy_params, MM, dtype)


jax.tree_util.register_static(RobotPlant)
