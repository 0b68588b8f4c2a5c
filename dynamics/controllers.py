"""Tracking controllers (Sections 3 and 4.1): the fuzzy controller and the baselines.

Every controller is the same kind of pure function,
``controller(params, robot, pose, reference) -> wheel speeds`` (rad/s, ``(wR, wL)``),
where ``pose`` is the measured ``(x, y, phi)`` and ``reference`` one row of a path
(``dynamics.paths.Reference``). The command is not yet saturated: the rollout passes
every controller's output through the same ``dynamics.robot.saturate``.

A controller object holds only static structure (hashable, a pytree with no leaves);
its gains are a separate pytree of arrays, ``controller.init_params()``, which
``jax.vmap``, ``jax.grad`` and the tuners see.

- ``FuzzyController``: any fuzzyjax system with the paper's meaning (inputs ``e_d``,
  ``e_theta`` in the controller's units, outputs ``V`` in cm/s and ``omega`` in
  deg/s), Section 3; the e_d input scale (m -> controller unit, 1000 for mm) is a
  parameter. Body velocity to wheels by eq. (2f).
- ``MNS``: minimum norm solution ``q' = pinv(J) p_d'`` (feed-forward only).
- ``CLIK``: closed-loop inverse kinematics ``q' = pinv(J) (p_d' + K e)``.
- ``JacobianTranspose``: ``q' = J^T K e``.
- ``Kanayama``: Kanayama's tracking law in the robot frame (not in the paper).

``J(phi)`` is the 3x2 matrix of eq. (2d); ``pinv(J)`` has the closed form used below
(forward speed = the commanded planar velocity projected on the heading, yaw rate =
the commanded heading rate), which ``tests`` check against ``numpy.linalg.pinv``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp

import fuzzyjax as fj

from ._math import safe_atan2, safe_norm, wrap_angle
from .paths import Reference
from .robot import Robot, wheel_speeds

CONTROLLER_NAMES = (
    "fuzzy",
    "mns",
    "clik",
    "jacobian_transpose",
    "kanayama",
    "sliding_mode",
    "fuzzy_type2",
)

# Pinned gains (chosen in the project's setup).
CLIK_GAIN = (5.0, 5.0, 5.0)
JACOBIAN_TRANSPOSE_GAIN = (1400.0, 1400.0, 200.0)
_KANAYAMA_SPEED = 0.1  # the nominal speed the gains are tuned for (m/s)
KANAYAMA_GAINS = (10.0, (2.0 / _KANAYAMA_SPEED) ** 2, 4.0 / _KANAYAMA_SPEED)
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


def _pinv_command(robot: Robot, pose, x_rate, y_rate, phi_rate):
    """Wheel speeds ``pinv(J(phi)) (x', y', phi')`` in closed form."""
    phi = pose[..., 2]
    v = jnp.cos(phi) * x_rate + jnp.sin(phi) * y_rate
    return wheel_speeds(robot, v, phi_rate)


# --- fuzzy controller (Section 3) -------------------------------------------------


class FuzzyParams(NamedTuple):
    """Parameters of the fuzzy controller.

    Attributes:
        fuzzy: the fuzzyjax system's ``Params``.
        distance_scale: metres -> the controller's e_d unit (1000 for mm, 100 for cm).
    """

    fuzzy: fj.Params
    distance_scale: jax.Array


def fuzzy_inputs(distance_scale, pose, reference: Reference):
    """The fuzzy controller's crisp inputs ``(e_d, e_theta)`` (Section 3).

    ``e_d = |p_T - p| * distance_scale`` and ``e_theta = wrap(atan2(y_T - y,
    x_T - x) - phi)`` in degrees, with the target ``p_T`` the reference position at
    the same time. At zero distance the heading error is 0 (with a finite gradient).

    Returns:
        ``(..., 2)`` array.
    """
    delta = reference.position - pose[..., :2]
    distance = safe_norm(delta)
    bearing = safe_atan2(delta[..., 1], delta[..., 0])
    heading_error = jnp.where(distance > 0, wrap_angle(bearing - pose[..., 2]), 0.0)
    return jnp.stack([distance * distance_scale, jnp.degrees(heading_error)], axis=-1)


@dataclass(frozen=True)
class FuzzyController:
    """The fuzzy tracking controller of Section 3 around any fuzzyjax system.

    Args:
        system: a ``fuzzyjax.FuzzySystem`` with two inputs (e_d, e_theta: the
            distance error in the unit set by ``distance_scale`` and the heading
            error in degrees) and two outputs (V in cm/s, omega in deg/s), in that
            order. Default: the paper's controller.
    """

    system: fj.FuzzySystem | None = None

    def __post_init__(self):
        if self.system is None:
            object.__setattr__(self, "system", fj.presets.paper_system())
        if not isinstance(self.system, fj.FuzzySystem):
            raise ValueError(
                "system must be a fuzzyjax.FuzzySystem, got "
                f"{type(self.system).__name__}"
            )
        n_in, n_out = len(self.system.inputs), len(self.system.outputs)
        if (n_in, n_out) != (2, 2):
            raise ValueError(
                "a fuzzy tracking controller needs 2 inputs (e_d, e_theta) and 2 "
                f"outputs (V, omega); system {self.system.name!r} has {n_in} and "
                f"{n_out}"
            )

    name = "fuzzy"

    def init_params(self, fuzzy=None, distance_scale: float = MM, dtype=None):
        """Parameters: the system's own (or ``fuzzy``) and the e_d input scale."""
        fuzzy = self.system.init_params(dtype) if fuzzy is None else fuzzy
        return FuzzyParams(fuzzy, _array(distance_scale, dtype))

    def body_velocity(self, params: FuzzyParams, pose, reference: Reference):
        """``(V, omega)`` in m/s and rad/s from the fuzzy system."""
        x = fuzzy_inputs(params.distance_scale, pose, reference)
        y = fj.evaluate(self.system, params.fuzzy, x)
        return y[..., 0] / CM, jnp.radians(y[..., 1])

    def __call__(self, params: FuzzyParams, robot: Robot, pose, reference: Reference):
        v, omega = self.body_velocity(params, pose, reference)
        return wheel_speeds(robot, v, omega)


def paper_fuzzy(optimised: bool = True, distance_scale: float = MM, dtype=None):
    """The paper's fuzzy controller with the published (or evenly spaced) peaks.

    Args:
        optimised: the published PSO optimum (``True``) or the evenly spaced default.
        distance_scale: metres -> e_d unit: ``MM`` (default) or ``CM``.
        dtype: parameter dtype.

    Returns:
        ``(controller, params)``.
    """
    system, fuzzy = fj.presets.paper_controller(optimised=optimised, dtype=dtype)
    controller = FuzzyController(system)
    return controller, controller.init_params(fuzzy, distance_scale, dtype)


def params_from_vector(vector, params: FuzzyParams) -> FuzzyParams:
    """Put the paper's nine-number PSO vector into fuzzy controller parameters.

    Differentiable; ``params`` gives the output sets, rule weights and e_d scale.
    """
    return params._replace(fuzzy=fj.presets.vector_to_params(vector, params.fuzzy))


# --- baselines (Section 4.1) ------------------------------------------------------


class MNSParams(NamedTuple):
    """The minimum norm solution has no gains."""


class CLIKParams(NamedTuple):
    """Attributes: gain: the diagonal of ``K`` for ``(x, y, phi)``, shape ``(3,)``."""

    gain: jax.Array


class JacobianTransposeParams(NamedTuple):
    """Attributes: gain: the diagonal of ``K`` for ``(x, y, phi)``, shape ``(3,)``."""

    gain: jax.Array


class KanayamaParams(NamedTuple):
    """Gains of Kanayama's law: ``kx`` (1/s), ``ky`` (1/m^2), ``ktheta`` (1/m)."""

    kx: jax.Array
    ky: jax.Array
    ktheta: jax.Array


@dataclass(frozen=True)
class MNS:
    """Minimum norm solution ``q' = pinv(J) p_d'``: feed-forward, no feedback."""

    name = "mns"

    def init_params(self, dtype=None) -> MNSParams:
        """No parameters."""
        return MNSParams()

    def __call__(self, params: MNSParams, robot: Robot, pose, reference: Reference):
        return _pinv_command(
            robot,
            pose,
            reference.velocity[..., 0],
            reference.velocity[..., 1],
            reference.heading_rate,
        )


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
        return _pinv_command(
            robot,
            pose,
            reference.velocity[..., 0] + k[0] * ex,
            reference.velocity[..., 1] + k[1] * ey,
            reference.heading_rate + k[2] * ephi,
        )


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
        ex, ey, e3 = tracking_error(pose, reference)
        phi = pose[..., 2]
        c, s = jnp.cos(phi), jnp.sin(phi)
        e1 = c * ex + s * ey
        e2 = -s * ex + c * ey
        v_r = reference.speed
        v = v_r * jnp.cos(e3) + params.kx * e1
        omega = reference.heading_rate + v_r * (
            params.ky * e2 + params.ktheta * jnp.sin(e3)
        )
        return wheel_speeds(robot, v, omega)


for _cls in (FuzzyController, MNS, CLIK, JacobianTranspose, Kanayama):
    jax.tree_util.register_static(_cls)

Controller = FuzzyController | MNS | CLIK | JacobianTranspose | Kanayama

_BASELINES = {
    "mns": MNS,
    "clik": CLIK,
    "jacobian_transpose": JacobianTranspose,
    "kanayama": Kanayama,
}


def make(name: str, dtype=None, **kwargs):
    """A controller and its default parameters by name.

    Args:
        name: one of ``CONTROLLER_NAMES``.
        dtype: parameter dtype.
        **kwargs: for ``"fuzzy"``: ``optimised`` (default ``True``) and
            ``distance_scale``; for ``"sliding_mode"``: ``switching`` and gains (see
            ``dynamics.sliding_mode.fuzzy_sliding_mode``); for ``"fuzzy_type2"``:
            ``footprint``, ``optimised``, ``type_reduction``, ``distance_scale``;
            for the others, the gains of their ``init_params``.

    Returns:
        ``(controller, params)``.

    Raises:
        ValueError: an unknown name.
    """
    if name == "fuzzy":
        return paper_fuzzy(dtype=dtype, **kwargs)
    if name == "sliding_mode":  # imported here: sliding_mode imports this module
        from .sliding_mode import fuzzy_sliding_mode

        return fuzzy_sliding_mode(dtype=dtype, **kwargs)
    if name == "fuzzy_type2":
        from .fuzzy_type2 import paper_fuzzy_type2

        return paper_fuzzy_type2(dtype=dtype, **kwargs)
    if name not in _BASELINES:
        raise ValueError(
            f"unknown controller {name!r}; choose one of {', '.join(CONTROLLER_NAMES)}"
        )
    controller = _BASELINES[name]()
    return controller, controller.init_params(dtype=dtype, **kwargs)
