"""The paper's controllers ``python -m tuning`` can tune, each with its search space.

Every controller is tuned on the same cost as the paper's FLC (eq. 3.1c over the
chosen paths, plain or robust: ``tuning.paper.objectives.tracking_objective``) by
the same ``tuning.tune``; only the search space (``tuning.paper.spaces``: bounds,
decoder, repair, reference points) differs.

- ``"fuzzy"``: the paper's FLC, its nine peaks (Section 3.1).
- ``"sliding_mode"``: the fuzzy sliding-mode controller (``dynamics.sliding_mode``),
  its seven gains in log space; the switching system keeps its default sets.
- ``"fuzzy_type2"``: the paper's FLC with interval type-2 sets
  (``dynamics.fuzzy_type2``), its nine peaks and one shared footprint.

The space's reference points (``"default"``, and ``"published"`` where the paper
gives one) are evaluated beside the tuned controller in the summary; for the
sliding-mode and type-2 controllers they are the swarm's first particles
(``ControllerSpec.seed_points``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import jax

from dynamics import controllers as dc
from dynamics import fuzzy_type2, sliding_mode

from ..space import SearchSpace
from . import objectives, spaces


@jax.tree_util.register_dataclass
@dataclass(frozen=True, eq=False)
class Decode:
    """``vector -> params``: a space's ``decode`` as a pytree (``params_fn``)."""

    space: SearchSpace

    def __call__(self, vector):
        return self.space.decode(vector)


def _fuzzy(dtype):
    controller, base = dc.paper_fuzzy(dtype=dtype)
    return controller, spaces.flc_space(base, dtype)


def _sliding_mode(dtype):
    controller, base = sliding_mode.fuzzy_sliding_mode(dtype=dtype)
    return controller, spaces.smc_space(base, dtype)


def _fuzzy_type2(dtype):
    controller, base = fuzzy_type2.paper_fuzzy_type2(
        spaces.TYPE2_DEFAULT_FOOTPRINT,
        type_reduction=spaces.TYPE2_REDUCTION,
        dtype=dtype,
    )
    return controller, spaces.type2_space(base, dtype)


@dataclass(frozen=True)
class ControllerSpec:
    """What the tuning script needs to know of a controller.

    Attributes:
        name: one of ``CONTROLLERS``.
        title: a human name.
        make: ``dtype -> (dynamics controller, SearchSpace)``.
        seed_points: the space's points placed as the swarm's first particles.
        learning_rate: the refinement's default Adam step, in decision units.
        units: the decision's units, in words.
    """

    name: str
    title: str
    make: Callable
    seed_points: tuple[str, ...]
    learning_rate: float
    units: str

    def space(self, dtype=None) -> SearchSpace:
        """The controller's search space."""
        return self.make(dtype)[1]

    def problem(self, paths, *, dtype=None, **kwargs):
        """``(space, cost)``: the space and the eq. (3.1c) cost of the controller's
        parameters (``kwargs`` as for ``objectives.tracking_objective``), the two
        that ``tuning.tune`` takes."""
        controller, space = self.make(dtype)
        cost = objectives.tracking_objective(
            controller, objectives.IDENTITY, paths, dtype=dtype, **kwargs
        )
        return space, cost

    def objective(self, paths, *, dtype=None, **kwargs):
        """The eq. (3.1c) cost of a decision vector: ``cost(space.decode(x))``."""
        controller, space = self.make(dtype)
        return objectives.tracking_objective(
            controller, Decode(space), paths, dtype=dtype, **kwargs
        )


SPECS = {
    "fuzzy": ControllerSpec(
        "fuzzy",
        "the paper's fuzzy controller",
        _fuzzy,
        (),
        0.2,
        "peaks in deg (e_theta) and mm (e_d)",
    ),
    "sliding_mode": ControllerSpec(
        "sliding_mode",
        "the fuzzy sliding-mode controller",
        _sliding_mode,
        ("default",),
        0.01,
        "log10 of each gain over its default",
    ),
    "fuzzy_type2": ControllerSpec(
        "fuzzy_type2",
        "the interval type-2 fuzzy controller",
        _fuzzy_type2,
        ("default", "published"),
        0.2,
        "peaks in deg (e_theta) and mm (e_d); the shared footprint in percent",
    ),
}
# The tunable controllers, in the order of the dynamics registry.
CONTROLLERS = tuple(name for name in dc.CONTROLLER_NAMES if name in SPECS)


def spec(name: str) -> ControllerSpec:
    """The ``ControllerSpec`` of ``name``; ``ValueError`` for an unknown one."""
    if name not in SPECS:
        raise ValueError(
            f"unknown controller {name!r}; choose one of {', '.join(CONTROLLERS)}"
        )
    return SPECS[name]
