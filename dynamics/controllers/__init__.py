"""Controllers, one per file, in a registry (Sections 3 and 4.1 of the paper).

Every controller is the same kind of pure function,
``controller(params, plant_params, observation, reference) -> command``. For the
robot the plant parameters are the ``dynamics.Robot``, the observation the measured
pose ``(x, y, phi)``, the reference one row of a path (``dynamics.paths.Reference``)
and the command the wheel speeds ``(wR, wL)`` (rad/s), not yet saturated: the
rollout passes every command through the plant's actuator
(``dynamics.robot.saturate``).

A controller object holds only static structure (hashable, a pytree with no leaves);
its gains are a separate pytree of arrays, ``controller.init_params()``, which
``jax.vmap``, ``jax.grad`` and the tuners see.

``REGISTRY`` maps each of the robot's tracking controllers to its label and factory;
every list of controller names (``CONTROLLER_NAMES``, the tuner's choices) derives
from it, and ``make(name)`` builds one:

- ``fuzzy``: the paper's fuzzy controller around any fuzzyjax system (``fuzzy.py``).
- ``mns``, ``clik``, ``jacobian_transpose``: the paper's baselines.
- ``kanayama``: Kanayama's tracking law (not in the paper).
- ``sliding_mode``: the fuzzy sliding-mode controller (Table VI's comparator).
- ``fuzzy_type2``: the paper's controller with interval type-2 sets.

``ScaledFuzzyController`` (``scaled_fuzzy.py``) wraps any fuzzyjax system, between
input and output scalings, as the controller of any plant.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

from . import fuzzy_type2 as fuzzy_type2
from . import sliding_mode as sliding_mode
from ._common import CM as CM
from ._common import MM as MM
from ._common import _array as _array
from ._common import pinv_command as pinv_command
from ._common import robot_frame_error as robot_frame_error
from ._common import tracking_error as tracking_error
from .clik import CLIK as CLIK
from .clik import CLIK_GAIN as CLIK_GAIN
from .clik import CLIKParams as CLIKParams
from .fuzzy import FuzzyController as FuzzyController
from .fuzzy import FuzzyParams as FuzzyParams
from .fuzzy import fuzzy_inputs as fuzzy_inputs
from .fuzzy import paper_fuzzy as paper_fuzzy
from .fuzzy import params_from_vector as params_from_vector
from .fuzzy_type2 import Type2FuzzyController as Type2FuzzyController
from .fuzzy_type2 import Type2FuzzyParams as Type2FuzzyParams
from .fuzzy_type2 import paper_fuzzy_type2 as paper_fuzzy_type2
from .jacobian_transpose import JACOBIAN_TRANSPOSE_GAIN as JACOBIAN_TRANSPOSE_GAIN
from .jacobian_transpose import JacobianTranspose as JacobianTranspose
from .jacobian_transpose import JacobianTransposeParams as JacobianTransposeParams
from .kanayama import KANAYAMA_GAINS as KANAYAMA_GAINS
from .kanayama import Kanayama as Kanayama
from .kanayama import KanayamaParams as KanayamaParams
from .mns import MNS as MNS
from .mns import MNSParams as MNSParams
from .scaled_fuzzy import ScaledFuzzyController as ScaledFuzzyController
from .scaled_fuzzy import ScaledFuzzyParams as ScaledFuzzyParams
from .sliding_mode import SlidingModeController as SlidingModeController
from .sliding_mode import SlidingModeParams as SlidingModeParams
from .sliding_mode import fuzzy_sliding_mode as fuzzy_sliding_mode


class Entry(NamedTuple):
    """A registered controller.

    Attributes:
        label: its name in tables and figures.
        factory: ``factory(dtype=None, **kwargs) -> (controller, params)``.
    """

    label: str
    factory: Callable


def _baseline(cls):
    def factory(dtype=None, **kwargs):
        controller = cls()
        return controller, controller.init_params(dtype=dtype, **kwargs)

    return factory


REGISTRY: dict[str, Entry] = {
    "fuzzy": Entry("FLC", paper_fuzzy),
    "mns": Entry("MNS", _baseline(MNS)),
    "clik": Entry("CLIK", _baseline(CLIK)),
    "jacobian_transpose": Entry("Jacobian transpose", _baseline(JacobianTranspose)),
    "kanayama": Entry("Kanayama", _baseline(Kanayama)),
    "sliding_mode": Entry("Fuzzy sliding-mode controller", fuzzy_sliding_mode),
    "fuzzy_type2": Entry("Interval type-2 FLC", paper_fuzzy_type2),
}
CONTROLLER_NAMES = tuple(REGISTRY)

Controller = (
    FuzzyController
    | MNS
    | CLIK
    | JacobianTranspose
    | Kanayama
    | SlidingModeController
    | Type2FuzzyController
)


def make(name: str, dtype=None, **kwargs):
    """A controller and its default parameters by name.

    Args:
        name: one of ``CONTROLLER_NAMES``.
        dtype: parameter dtype.
        **kwargs: for ``"fuzzy"``: ``optimised`` (default ``True``) and
            ``distance_scale``; for ``"sliding_mode"``: ``switching`` and gains (see
            ``dynamics.controllers.sliding_mode.fuzzy_sliding_mode``); for
            ``"fuzzy_type2"``: ``footprint``, ``optimised``, ``type_reduction``,
            ``distance_scale``; for the others, the gains of their ``init_params``.

    Returns:
        ``(controller, params)``.

    Raises:
        ValueError: an unknown name.
    """
    if name not in REGISTRY:
        raise ValueError(
            f"unknown controller {name!r}; choose one of {', '.join(CONTROLLER_NAMES)}"
        )
    return REGISTRY[name].factory(dtype=dtype, **kwargs)
