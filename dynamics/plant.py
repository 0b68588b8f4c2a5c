"""The plant protocol: what a closed-loop rollout needs from a plant.

A plant is a static description (a frozen dataclass of hashable settings, a pytree
with no leaves, so ``jax.jit`` caches by it) plus a separate pytree of traced
physical parameters, ``plant.init_params()``. At every step ``k`` of
``dynamics.closed_loop``::

    error    = plant.error(params, state, reference_k)       # what the cost counts
    measured = plant.measure(params, state, noise, key_k)    # with noise only
    obs      = plant.observe(params, measured, reference_k)  # what the controller sees
    command  = controller(controller_params, params, obs, reference_k)
    applied  = plant.actuate(params, command)                # saturation
    state    = plant.step(params, state, applied, dt)

Besides those six functions a plant gives its default run: ``initial_state()``,
``reference()`` (a pytree whose leaves have a leading axis of ``num_steps``),
``dt`` and ``duration``; ``command_shape`` (what a controller must return); and
``fuzzy_controller(system)``, which wraps a fuzzyjax system as a controller of
this plant. The closed-loop cost of a run is the RMS of ``plant.error`` over its
steps (``dynamics.closed_loop_cost``).

Every field of a plant's dataclass is an option that ``dynamics.plants.make`` sets
by name from ``name=value`` text.
"""

from __future__ import annotations

import dataclasses
import math
import re
import types
import typing
from collections.abc import Mapping, Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Plant(Protocol):
    """A plant of the closed loop (see the module docstring)."""

    name: str
    dt: float
    duration: float
    command_shape: tuple[int, ...]

    @property
    def num_steps(self) -> int: ...

    def init_params(self, dtype=None) -> Any: ...

    def initial_state(self, dtype=None) -> Any: ...

    def reference(self, dtype=None) -> Any: ...

    def error(self, params, state, reference): ...

    def measure(self, params, state, noise, key): ...

    def observe(self, params, state, reference): ...

    def actuate(self, params, command): ...

    def step(self, params, state, command, dt): ...

    def fuzzy_controller(self, system, fuzzy_params=None, dtype=None): ...


def options(plant_class) -> dict[str, dataclasses.Field]:
    """The options of a plant class: its dataclass fields by name."""
    return {f.name: f for f in dataclasses.fields(plant_class)}


_NUMBER = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")


def _parse_float(text: str) -> float:
    if not _NUMBER.fullmatch(text):
        raise ValueError("not a number")
    value = float(text)
    if not math.isfinite(value):
        raise ValueError("not finite")
    return value


def _parse_int(text: str) -> int:
    if not re.fullmatch(r"[+-]?[0-9]+", text):
        raise ValueError("not an integer")
    return int(text)


def _parse(text: str, annotation: str):
    """One option value from its text, by the field's annotation."""
    text = text.strip()
    if annotation == "float":
        return _parse_float(text)
    if annotation == "int":
        return _parse_int(text)
    if annotation == "str":
        return text
    if annotation.startswith("tuple[float"):
        parts = [p for p in text.replace(" ", "").split(",") if p]
        if not parts:
            raise ValueError("needs at least one number")
        return tuple(_parse_float(p) for p in parts)
    raise ValueError(f"options of type {annotation} cannot be set by name")


def _real(value) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.number):
        raise ValueError("not a number")
    if not math.isfinite(value):
        raise ValueError("not finite")
    return float(value)


def _coerce(value, annotation: str):
    """An option value given already typed: checked against the annotation."""
    if annotation == "float":
        return _real(value)
    if annotation == "int":
        if isinstance(value, bool) or not isinstance(value, int | np.integer):
            raise ValueError("not an integer")
        return int(value)
    if annotation == "str":
        raise ValueError("not a string")
    if annotation.startswith("tuple[float"):
        values = value if isinstance(value, list | tuple | np.ndarray) else (value,)
        if not len(values):
            raise ValueError("needs at least one number")
        return tuple(_real(v) for v in values)
    raise ValueError(f"options of type {annotation} cannot be set by name")


def _type_name(annotation) -> str:
    if isinstance(annotation, str):
        return annotation
    if isinstance(annotation, type):
        return annotation.__name__
    if isinstance(annotation, types.GenericAlias) or typing.get_origin(annotation):
        return str(annotation)
    return str(annotation)


def parse_options(
    plant_class, settings: Mapping[str, Any] | Sequence[str] | None
) -> dict[str, Any]:
    """Validated option values of ``plant_class`` from ``name=value`` settings.

    Args:
        plant_class: a plant's class (from ``dynamics.plants.PLANTS``).
        settings: ``["name=value", ...]`` strings or a ``{name: value}`` mapping
            (values as text or already typed).

    Returns:
        ``{name: value}`` of the right types; the plant's own checks run when the
        plant is built.

    Raises:
        ValueError: a setting without ``=``, an unknown option (the message lists
            the known ones), an option given twice, or a value that does not parse.
    """
    if settings is None:
        return {}
    if isinstance(settings, str):
        settings = [settings]
    if not isinstance(settings, Mapping):
        pairs = []
        for item in settings:
            if not isinstance(item, str) or "=" not in item:
                raise ValueError(f"a plant option is written name=value, got {item!r}")
            name, _, value = item.partition("=")
            pairs.append((name.strip(), value))
    else:
        pairs = list(settings.items())
    known = options(plant_class)
    plant = getattr(plant_class, "name", plant_class.__name__)
    out: dict[str, Any] = {}
    for name, value in pairs:
        if name not in known:
            raise ValueError(
                f"unknown option {name!r} of plant {plant!r}; its options are "
                f"{', '.join(known)}"
            )
        if name in out:
            raise ValueError(f"option {name!r} of plant {plant!r} is given twice")
        annotation = _type_name(known[name].type)
        try:
            value = (_parse if isinstance(value, str) else _coerce)(value, annotation)
        except ValueError as error:
            raise ValueError(
                f"option {name!r} of plant {plant!r} takes a {annotation}, "
                f"got {value!r} ({error})"
            ) from None
        out[name] = value
    return out
