"""Fuzzy sliding-mode tracking controller (the FLC-based SMC comparator of the paper's
Table VI, ref. [36], and the discussion's way forward: SMC with its chattering
removed by a fuzzy switching term).

The tracking error in the robot frame (Kanayama's), with ``(ex, ey)`` the world-frame
position error and ``phi_d`` the path's tangent angle::

    e1 =  cos(phi) ex + sin(phi) ey          (along the heading)
    e2 = -sin(phi) ex + cos(phi) ey          (lateral)
    e3 = wrap(phi_d - phi)                   (heading)

obeys ``e1' = omega e2 - v + v_r cos e3``, ``e2' = -omega e1 + v_r sin e3`` and
``e3' = omega_r - omega``. Two sliding surfaces::

    s1 = e1
    s2 = e3 + atan(k0 e2)

On ``s2 = 0`` the lateral error obeys ``e2' = -v_r sin(atan(k0 e2))`` and decays;
on ``s1 = 0`` the robot keeps pace. The control makes each surface obey the reaching
law ``s' = -k s - q phi(s / width)``::

    omega = (omega_r + beta' v_r sin e3 + k2 s2 + q2 phi(s2 / width2))
            / (1 + beta' e1),                beta' = k0 / (1 + (k0 e2)^2)
    v     = v_r cos e3 + omega e2 + k1 s1 + q1 phi(s1 / width1)

(the denominator is kept at or above ``MIN_DENOMINATOR``). Classic SMC has
``phi = sign``, which in discrete time flips the command every step (chattering).
Here ``phi`` is a small fuzzyjax Sugeno system, one input ``s`` (the surface over
its boundary-layer width, clipped to [-1, 1]), three terms N / Z / P and three rules
``s is N -> u = -1``, ``Z -> 0``, ``P -> +1``; with its default sets it is exactly
``clip(s, -1, 1)``, smooth inside the layer, and its sets and levels are parameters
a tuner may move. ``switching="sign"`` gives the chattering classic for comparison.

Gains, widths and the fuzzy system's parameters are one NamedTuple pytree, all leaves
finite, so PSO (or ``jax.flatten_util.ravel_pytree``) can search it directly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp

import fuzzyjax as fj

from ..paths import Reference
from ..robot import Robot, wheel_speeds
from ._common import _array, robot_frame_error

SWITCHINGS = ("fuzzy", "sign")

# Default gains (chosen): reaching rates 5 1/s, switching amplitudes 0.02 m/s and
# 0.2 rad/s inside boundary layers of 5 mm and 0.05 rad, lateral gain 20 1/m (the
# lateral error then decays at about v_r k0 = 2 1/s at 0.1 m/s).
DEFAULT_GAINS = {
    "k_along": 5.0,
    "k_heading": 5.0,
    "switch_along": 0.02,
    "switch_heading": 0.2,
    "lateral_gain": 20.0,
    "width_along": 0.005,
    "width_heading": 0.05,
}
GAIN_NAMES = tuple(DEFAULT_GAINS)
# Lower bound of the heading law's denominator 1 + beta' e1.
MIN_DENOMINATOR = 0.5
# Smallest boundary-layer width (keeps s / width finite for any tuned width).
MIN_WIDTH = 1e-6


class SlidingModeParams(NamedTuple):
    """Parameters of the fuzzy sliding-mode controller.

    Attributes:
        k_along: reaching rate ``k1`` of ``s1`` (1/s).
        k_heading: reaching rate ``k2`` of ``s2`` (1/s).
        switch_along: switching amplitude ``q1`` (m/s).
        switch_heading: switching amplitude ``q2`` (rad/s).
        lateral_gain: ``k0`` of the surface ``s2 = e3 + atan(k0 e2)`` (1/m).
        width_along: boundary-layer width of ``s1`` (m).
        width_heading: boundary-layer width of ``s2`` (rad).
        fuzzy: the switching system's ``fuzzyjax.Params``.
    """

    k_along: jax.Array
    k_heading: jax.Array
    switch_along: jax.Array
    switch_heading: jax.Array
    lateral_gain: jax.Array
    width_along: jax.Array
    width_heading: jax.Array
    fuzzy: fj.Params


def switching_system() -> fj.FuzzySystem:
    """The fuzzy switching term: Sugeno, ``s`` in [-1, 1] -> ``u`` in [-1, 1].

    Triangles N ``(-2, -1, 0)``, Z ``(-1, 0, 1)``, P ``(0, 1, 2)`` (the outer feet lie
    beyond the clipped input, so every parameter is finite) and constants -1, 0, 1:
    ``u = clip(s, -1, 1)`` with these parameters.
    """
    s = fj.Variable(
        "s",
        (-1.0, 1.0),
        (
            fj.Term("N", "triangle", (-2.0, -1.0, 0.0)),
            fj.Term("Z", "triangle", (-1.0, 0.0, 1.0)),
            fj.Term("P", "triangle", (0.0, 1.0, 2.0)),
        ),
    )
    u = fj.Variable(
        "u",
        (-1.0, 1.0),
        (
            fj.Term("N", "constant", (-1.0,)),
            fj.Term("Z", "constant", (0.0,)),
            fj.Term("P", "constant", (1.0,)),
        ),
    )
    rules = ["if s is N then u is N", "if s is Z then u is Z", "if s is P then u is P"]
    return fj.FuzzySystem(
        (s,), (u,), rules, kind="sugeno", defuzzifier="weighted_average", name="smc"
    )


@dataclass(frozen=True)
class SlidingModeController:
    """Sliding-mode tracking control with a fuzzy (or sign) switching term.

    Args:
        switching: ``"fuzzy"`` (default) or ``"sign"`` (classic SMC, chatters).
        system: the switching system (default ``switching_system()``): one input,
            one output, Sugeno or Mamdani.
    """

    switching: str = "fuzzy"
    system: fj.FuzzySystem | None = None

    name = "sliding_mode"

    def __post_init__(self):
        if self.switching not in SWITCHINGS:
            raise ValueError(
                f"switching {self.switching!r} is not one of {', '.join(SWITCHINGS)}"
            )
        if self.system is None:
            object.__setattr__(self, "system", switching_system())
        if not isinstance(self.system, fj.FuzzySystem):
            raise ValueError(
                "system must be a fuzzyjax.FuzzySystem, got "
                f"{type(self.system).__name__}"
            )
        if (len(self.system.inputs), len(self.system.outputs)) != (1, 1):
            raise ValueError(
                "the switching system needs one input (s) and one output (u); "
                f"{self.system.name!r} has {len(self.system.inputs)} and "
                f"{len(self.system.outputs)}"
            )

    def init_params(self, fuzzy=None, dtype=None, **gains) -> SlidingModeParams:
        """Default gains (``DEFAULT_GAINS``, any of them overridden by keyword) and
        the switching system's own parameters (or ``fuzzy``)."""
        unknown = sorted(set(gains) - set(GAIN_NAMES))
        if unknown:
            raise ValueError(
                f"unknown gain {unknown[0]!r}; gains are {', '.join(GAIN_NAMES)}"
            )
        values = {**DEFAULT_GAINS, **gains}
        fuzzy = self.system.init_params(dtype) if fuzzy is None else fuzzy
        return SlidingModeParams(
            **{k: _array(values[k], dtype) for k in GAIN_NAMES}, fuzzy=fuzzy
        )

    def prepare(self, params: SlidingModeParams) -> SlidingModeParams:
        """``params`` with the switching system's output sets sampled
        (``fuzzyjax.prepare``): the closed loop calls it once, before its steps."""
        if self.switching == "sign":
            return params
        return params._replace(fuzzy=fj.prepare(self.system, params.fuzzy))

    def switch(self, params: SlidingModeParams, s):
        """The switching term ``phi(s)`` of normalised surfaces ``s`` (any shape)."""
        if self.switching == "sign":
            return jnp.sign(s)
        x = jnp.clip(s, -1.0, 1.0)[..., None]
        return fj.evaluate(self.system, params.fuzzy, x, closed_form=True)[..., 0]

    def surfaces(self, params: SlidingModeParams, pose, reference: Reference):
        """``(s1, s2)`` at this pose."""
        e1, e2, e3 = robot_frame_error(pose, reference)
        return e1, e3 + jnp.arctan(params.lateral_gain * e2)

    def body_velocity(self, params: SlidingModeParams, pose, reference: Reference):
        """``(v, omega)`` in m/s and rad/s."""
        e1, e2, e3 = robot_frame_error(pose, reference)
        k0 = params.lateral_gain
        s1 = e1
        s2 = e3 + jnp.arctan(k0 * e2)
        width = jnp.stack(
            [
                jnp.maximum(params.width_along, MIN_WIDTH),
                jnp.maximum(params.width_heading, MIN_WIDTH),
            ]
        )
        phi1, phi2 = self.switch(params, jnp.stack([s1, s2]) / width)
        v_r = reference.speed
        slope = k0 / (1.0 + jnp.square(k0 * e2))  # beta'(e2)
        omega = (
            reference.heading_rate
            + slope * v_r * jnp.sin(e3)
            + params.k_heading * s2
            + params.switch_heading * phi2
        ) / jnp.maximum(1.0 + slope * e1, MIN_DENOMINATOR)
        v = (
            v_r * jnp.cos(e3)
            + omega * e2
            + params.k_along * s1
            + params.switch_along * phi1
        )
        return v, omega

    def __call__(
        self, params: SlidingModeParams, robot: Robot, pose, reference: Reference
    ):
        v, omega = self.body_velocity(params, pose, reference)
        return wheel_speeds(robot, v, omega)


jax.tree_util.register_static(SlidingModeController)


def fuzzy_sliding_mode(switching: str = "fuzzy", dtype=None, **gains):
    """The fuzzy sliding-mode controller and its default parameters.

    Args:
        switching: ``"fuzzy"`` or ``"sign"``.
        dtype: parameter dtype.
        **gains: any of ``GAIN_NAMES`` to override.

    Returns:
        ``(controller, params)``.
    """
    controller = SlidingModeController(switching)
    return controller, controller.init_params(dtype=dtype, **gains)
