"""Plants behind the plant protocol (``dynamics.plant``), in a registry.

``PLANTS`` maps each name to its class; ``make(name, options)`` builds one from
``name=value`` settings, checked (``ValueError`` for an unknown option or a bad
value). Every list of plant names (the command line's ``--plant`` choices) is
``tuple(PLANTS)``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ..plant import options as _options
from ..plant import parse_options
from .pendulum import Pendulum as Pendulum
from .pendulum import balancing_controller as balancing_controller
from .pendulum import balancing_system as balancing_system
from .robot import RobotPlant as RobotPlant
from .tank import Tank as Tank

PLANTS = {
    "robot": RobotPlant,
    "tank": Tank,
    "pendulum": Pendulum,
}


def plant_class(name: str):
    """The class of plant ``name``; ``ValueError`` for an unknown one."""
    if name not in PLANTS:
        raise ValueError(f"unknown plant {name!r}; choose one of {', '.join(PLANTS)}")
    return PLANTS[name]


def options(name: str) -> dict:
    """``{option: default}`` of plant ``name``."""
    return {k: f.default for k, f in _options(plant_class(name)).items()}


def make(name: str, settings: Mapping | Sequence[str] | None = None):
    """Plant ``name`` with options from ``["option=value", ...]`` (or a mapping).

    Raises:
        ValueError: an unknown plant or option, or a value the option refuses.
    """
    cls = plant_class(name)
    return cls(**parse_options(cls, settings))
