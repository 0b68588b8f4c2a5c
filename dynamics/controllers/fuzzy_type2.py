"""The paper's fuzzy tracking controller (Section 3) with interval type-2 sets, the
higher-type comparator of Table VI (a type-3 FLC there, ref. [31]).

``Type2FuzzyController`` is ``dynamics.controllers.FuzzyController`` with
``fuzzyjax.evaluate_type2`` in place of ``fuzzyjax.evaluate``: the same inputs
``(e_d, e_theta)``, outputs ``(V, omega)`` and wheel map (eq. 2f). The footprint of
each variable is a traced parameter; footprint 0 commands what the type-1 controller
commands.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp

import fuzzyjax as fj

from ..paths import Reference
from ..robot import Robot, wheel_speeds
from ._common import CM, MM, _array
from .fuzzy import fuzzy_inputs


class Type2FuzzyParams(NamedTuple):
    """Parameters of the type-2 fuzzy controller.

    Attributes:
        fuzzy: the type-2 system's ``fuzzyjax.Type2Params`` (principal parameters
            and footprints).
        distance_scale: metres -> the controller's e_d unit (1000 for mm).
    """

    fuzzy: fj.Type2Params
    distance_scale: jax.Array


@dataclass(frozen=True)
class Type2FuzzyController:
    """The fuzzy tracking controller around an interval type-2 system.

    Args:
        system: a ``fuzzyjax.Type2System`` whose base has the paper's meaning (inputs
            e_d, e_theta; outputs V in cm/s, omega in deg/s). Default: the paper's
            controller with Karnik-Mendel type reduction.
    """

    system: fj.Type2System | None = None

    name = "fuzzy_type2"

    def __post_init__(self):
        if self.system is None:
            object.__setattr__(
                self, "system", fj.Type2System(fj.presets.paper_system())
            )
        if not isinstance(self.system, fj.Type2System):
            raise ValueError(
                "system must be a fuzzyjax.Type2System, got "
                f"{type(self.system).__name__}"
            )
        base = self.system.base
        if (len(base.inputs), len(base.outputs)) != (2, 2):
            raise ValueError(
                "a fuzzy tracking controller needs 2 inputs (e_d, e_theta) and 2 "
                f"outputs (V, omega); system {base.name!r} has {len(base.inputs)} "
                f"and {len(base.outputs)}"
            )

    def init_params(self, fuzzy=None, distance_scale: float = MM, dtype=None):
        """Parameters: the system's own with footprint 0 (or ``fuzzy``), and the
        e_d input scale."""
        fuzzy = self.system.init_params(dtype=dtype) if fuzzy is None else fuzzy
        return Type2FuzzyParams(fuzzy, _array(distance_scale, dtype))

    def prepare(self, params: Type2FuzzyParams) -> Type2FuzzyParams:
        """``params`` with the lower and upper output sets sampled
        (``fuzzyjax.prepare``): the closed loop calls it once, before its steps."""
        return params._replace(fuzzy=fj.prepare(self.system, params.fuzzy))

    def body_velocity(self, params: Type2FuzzyParams, pose, reference: Reference):
        """``(V, omega)`` in m/s and rad/s from the type-2 system."""
        x = fuzzy_inputs(params.distance_scale, pose, reference)
        y = fj.evaluate_type2(self.system, params.fuzzy, x)
        return y[..., 0] / CM, jnp.radians(y[..., 1])

    def __call__(
        self, params: Type2FuzzyParams, robot: Robot, pose, reference: Reference
    ):
        v, omega = self.body_velocity(params, pose, reference)
        return wheel_speeds(robot, v, omega)


jax.tree_util.register_static(Type2FuzzyController)


def paper_fuzzy_type2(
    footprint=0.1,
    optimised: bool = True,
    type_reduction: str = "km",
    distance_scale: float = MM,
    dtype=None,
):
    """The paper's controller with interval type-2 sets.

    Args:
        footprint: one number for every variable, or ``{variable: f}``.
        optimised: the published PSO optimum or the evenly spaced default peaks.
        type_reduction: ``"km"``, ``"eiasc"`` or ``"exhaustive"``.
        distance_scale: metres -> e_d unit.
        dtype: parameter dtype.

    Returns:
        ``(controller, params)``; the nine-number PSO vector maps into
        ``params.fuzzy.base`` with ``fuzzyjax.presets.vector_to_params``.
    """
    system, fuzzy = fj.paper_controller_type2(
        footprint, optimised=optimised, type_reduction=type_reduction, dtype=dtype
    )
    controller = Type2FuzzyController(system)
    return controller, controller.init_params(fuzzy, distance_scale, dtype)
