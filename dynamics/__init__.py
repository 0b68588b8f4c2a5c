"""dynamics: the differential-drive robot, reference paths, controllers, rollouts,
localisation noise and metrics of the paper's experiments (Sections 2-4).

The public API at a glance::

    import dynamics as dyn
    paths = dyn.paths.paper_paths()                  # straight, circular, ...
    controller, params = dyn.controllers.paper_fuzzy()
    traj = dyn.rollout(controller, params, paths["circular"])
    report = dyn.metrics(traj)                       # rms, max, std, efforts, ...
    cost = dyn.rollout_cost(controller, params, paths["circular"])   # eq. (3.1c)

Everything is unbatched; ``jax.vmap`` over parameters, ``dyn.paths.stack(...)``-ed
paths, initial poses and noise keys.
"""

from . import controllers as controllers
from . import fuzzy_type2 as fuzzy_type2
from . import noise as noise
from . import paths as paths
from . import robot as robot
from . import sliding_mode as sliding_mode
from ._metrics import Metrics as Metrics
from ._metrics import metrics as metrics
from ._metrics import settling_time as settling_time
from ._rollout import INITIAL_POSE as INITIAL_POSE
from ._rollout import Trajectory as Trajectory
from ._rollout import rollout as rollout
from ._rollout import rollout_cost as rollout_cost
from .fuzzy_type2 import Type2FuzzyController as Type2FuzzyController
from .fuzzy_type2 import paper_fuzzy_type2 as paper_fuzzy_type2
from .paths import Path as Path
from .paths import Reference as Reference
from .robot import Robot as Robot
from .sliding_mode import SlidingModeController as SlidingModeController
from .sliding_mode import fuzzy_sliding_mode as fuzzy_sliding_mode
