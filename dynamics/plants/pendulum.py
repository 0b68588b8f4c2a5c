"""The inverted pendulum on a cart, balanced from an initial tilt (the classic
fuzzy-control benchmark; the model of Barto, Sutton and Anderson, 1983).

State ``(x, x', theta, theta')``: cart position (m) and velocity, pole angle from
the upright (rad, positive in the direction of ``+x``) and its rate. Command: the
horizontal force on the cart ``F`` (N), clipped to ``[-max_force, max_force]``.
With ``M = m_c + m_p``, the pole's half-length ``l`` and gravity ``g``::

    theta'' = (g sin theta - cos theta (F + m_p l theta'^2 sin theta) / M)
              / (l (4/3 - m_p cos^2 theta / M))
    x''     = (F + m_p l (theta'^2 sin theta - theta'' cos theta)) / M

integrated by one classic Runge-Kutta step per ``dt`` with the force held.
The denominator is at least ``l / 3``, so the model is defined for every angle.

Observation: ``(theta, theta')`` with ``observation="pole"`` (the default: the
preset controller balances the pole and lets the cart drift) or the whole state
``(theta, theta', x, x')`` with ``observation="full"``. Reference: the upright,
``theta = 0`` at every step. Error: ``|wrap(theta)|`` (rad), so the closed-loop
cost is the RMS tilt.

Defined behaviour: there are no track limits and the run does not stop when the
pole falls: a fallen pendulum swings about the pivot below the cart (the model
holds for any angle) and its wrapped angle keeps counting in the error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

import fuzzyjax as fj

from .. import noise as noise_
from .._math import wrap_angle
from ..controllers import ScaledFuzzyController
from ..paths import num_steps

OBSERVATIONS = ("pole", "full")
# Universes of the preset controller's inputs (rad, rad/s).
ANGLE_SPAN = 0.3
RATE_SPAN = 1.5


class PendulumParams(NamedTuple):
    """Physical parameters (traced): ``cart_mass`` (kg), ``pole_mass`` (kg),
    ``half_length`` (m), ``gravity`` (m/s^2), ``max_force`` (N)."""

    cart_mass: jax.Array
    pole_mass: jax.Array
    half_length: jax.Array
    gravity: jax.Array
    max_force: jax.Array


def derivative(params: PendulumParams, state, force):
    """``(x', x'', theta', theta'')`` of the model in the module docstring."""
    _, x_rate, theta, theta_rate = state[0], state[1], state[2], state[3]
    total = params.cart_mass + params.pole_mass
    sin, cos = jnp.sin(theta), jnp.cos(theta)
    push = (force + params.pole_mass * params.half_length * theta_rate**2 * sin) / total
    theta_acc = (params.gravity * sin - cos * push) / (
        params.half_length * (4.0 / 3.0 - params.pole_mass * cos**2 / total)
    )
    x_acc = push - params.pole_mass * params.half_length * theta_acc * cos / total
    return jnp.stack([x_rate, x_acc, theta_rate, theta_acc])


@dataclass(frozen=True)
class Pendulum:
    """The cart-pole (see the module docstring).

    Args:
        duration: length of the run (s).
        dt: step length (s).
        initial_angle: the tilt at ``t = 0`` (rad); the cart starts at rest at 0.
        observation: ``"pole"`` or ``"full"``.
        cart_mass, pole_mass, half_length, gravity, max_force: the model's
            parameters (kg, kg, m, m/s^2, N).
    """

    duration: float = 10.0
    dt: float = 0.02
    initial_angle: float = 0.2
    observation: str = "pole"
    cart_mass: float = 1.0
    pole_mass: float = 0.1
    half_length: float = 0.5
    gravity: float = 9.8
    max_force: float = 10.0

    name = "pendulum"
    command_shape = (1,)
    error_unit = "rad"

    def __post_init__(self):
        num_steps(self.duration, self.dt)
        if self.observation not in OBSERVATIONS:
            raise ValueError(
                f"unknown observation {self.observation!r}; choose one of "
                f"{', '.join(OBSERVATIONS)}"
            )
        for name in ("cart_mass", "pole_mass", "half_length", "gravity"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"pendulum {name} must be positive, got {value!r}")
        if not (math.isfinite(self.max_force) and self.max_force >= 0):
            raise ValueError(f"pendulum max_force must be >= 0, got {self.max_force!r}")
        if not math.isfinite(self.initial_angle):
            raise ValueError(
                f"pendulum initial_angle must be finite, got {self.initial_angle!r}"
            )

    @property
    def num_steps(self) -> int:
        return num_steps(self.duration, self.dt)

    def init_params(self, dtype=None) -> PendulumParams:
        dtype = jnp.result_type(float) if dtype is None else dtype
        return PendulumParams(
            *(jnp.asarray(getattr(self, k), dtype) for k in PendulumParams._fields)
        )

    def initial_state(self, dtype=None):
        dtype = jnp.result_type(float) if dtype is None else dtype
        return jnp.asarray((0.0, 0.0, self.initial_angle, 0.0), dtype)

    def reference(self, dtype=None):
        """The upright: ``theta = 0`` at every step, ``(N,)``."""
        dtype = jnp.result_type(float) if dtype is None else dtype
        return jnp.zeros(self.num_steps, dtype)

    def error(self, params, state, reference):
        return jnp.abs(wrap_angle(state[2] - reference))

    def measure(self, params, state, noise: noise_.Noise, key):
        """The angle with measurement noise."""
        return state.at[2].add(noise_.draw(noise, key, (), state.dtype))

    def observe(self, params, state, reference):
        angle = wrap_angle(state[2] - reference)
        if self.observation == "pole":
            return jnp.stack([angle, state[3]])
        return jnp.stack([angle, state[3], state[0], state[1]])

    def actuate(self, params, command):
        return jnp.clip(command, -params.max_force, params.max_force)

    def step(self, params, state, command, dt):
        force = command[0]
        k1 = derivative(params, state, force)
        k2 = derivative(params, state + 0.5 * dt * k1, force)
        k3 = derivative(params, state + 0.5 * dt * k2, force)
        k4 = derivative(params, state + dt * k3, force)
        return state + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    def fuzzy_controller(self, system, fuzzy_params=None, dtype=None):
        """``system`` (inputs: the observation's entries, in rad, rad/s, m, m/s;
        output: the force in N) as this plant's controller.

        Returns:
            ``(controller, params)``.

        Raises:
            ValueError: a system whose inputs do not match the observation, or
                with more than one output.
        """
        controller = ScaledFuzzyController(system)
        n_in = 2 if self.observation == "pole" else 4
        if (controller.num_inputs, controller.num_outputs) != (n_in, 1):
            raise ValueError(
                f"the pendulum's controller with observation={self.observation!r} "
                f"needs {n_in} inputs and 1 output (force); system "
                f"{controller.base.name!r} has {controller.num_inputs} and "
                f"{controller.num_outputs}"
            )
        return controller, controller.init_params(fuzzy_params, dtype=dtype)


jax.tree_util.register_static(Pendulum)


def _triangles(name, span, labels):
    peaks = np.linspace(-span, span, len(labels))
    step = peaks[1] - peaks[0]
    terms = tuple(
        fj.Term(label, "triangle", (p - step, p, p + step))
        for label, p in zip(labels, peaks, strict=True)
    )
    return fj.Variable(name, (-span, span), terms)


def balancing_system() -> fj.FuzzySystem:
    """The preset balancing controller: a Sugeno system with inputs ``angle``
    (rad, in [-0.3, 0.3]) and ``angular_velocity`` (rad/s, in [-1.5, 1.5]), three
    triangles each (N, Z, P), the product t-norm and nine rules of a PD table on
    the output ``force`` (N: -10, -5, 0, 5 or 10). Inside the universes it is
    ``F = 5 clip(theta / 0.3) + 5 clip(theta' / 1.5)`` (a bilinear interpolation
    of the table), steeper than the ``(m_c + m_p) g`` = 10.8 N/rad that
    balancing needs."""
    angle = _triangles("angle", ANGLE_SPAN, ("N", "Z", "P"))
    rate = _triangles("angular_velocity", RATE_SPAN, ("N", "Z", "P"))
    levels = {"NB": -10.0, "NS": -5.0, "Z": 0.0, "PS": 5.0, "PB": 10.0}
    force = fj.Variable(
        "force",
        (-10.0, 10.0),
        tuple(fj.Term(k, "constant", (v,)) for k, v in levels.items()),
    )
    table = {
        ("N", "N"): "NB",
        ("N", "Z"): "NS",
        ("N", "P"): "Z",
        ("Z", "N"): "NS",
        ("Z", "Z"): "Z",
        ("Z", "P"): "PS",
        ("P", "N"): "Z",
        ("P", "Z"): "PS",
        ("P", "P"): "PB",
    }
    rules = [
        f"if angle is {a} and angular_velocity is {r} then force is {f}"
        for (a, r), f in table.items()
    ]
    return fj.FuzzySystem(
        (angle, rate),
        (force,),
        rules,
        kind="sugeno",
        and_method="product",
        defuzzifier="weighted_average",
        name="cart_pole",
    )


def balancing_controller(plant: Pendulum | None = None, dtype=None):
    """The preset fuzzy controller on ``plant`` (default ``Pendulum()``).

    Returns:
        ``(controller, params)``.
    """
    plant = Pendulum() if plant is None else plant
    return plant.fuzzy_controller(balancing_system(), dtype=dtype)
