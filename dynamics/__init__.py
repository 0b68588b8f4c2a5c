"""dynamics: plants behind one protocol (``dynamics.plant``), the paper's
differential-drive robot, reference paths, controllers, closed-loop rollouts,
localisation noise and metrics of the paper's experiments (Sections 2-4).

The public API at a glance::

    import dynamics as dyn
    paths = dyn.paths.paper_paths()                  # straight, circular, ...
    controller, params = dyn.controllers.paper_fuzzy()
    traj = dyn.rollout(controller, params, paths["circular"])
    report = dyn.metrics(traj)                       # rms, max, std, efforts, ...
    cost = dyn.rollout_cost(controller, params, paths["circular"])   # eq. (3.1c)

    plant = dyn.plants.make("tank", ["levels=1,2"])      # robot, tank, pendulum
    system, fuzzy = fj.io.load_fis("tank.fis")             # any fuzzyjax system
    controller, params = plant.fuzzy_controller(system, fuzzy)
    run = dyn.closed_loop(plant, controller, params)      # one lax.scan
    cost = dyn.closed_loop_cost(plant, controller, params)  # RMS of plant.error

Everything is unbatched; ``jax.vmap`` over parameters, ``dyn.paths.stack(...)``-ed
paths, initial poses and noise keys.

Gradients through a closed loop are always finite: at every step of the scan the
backward pass sets non-finite adjoints to zero and clips the state's adjoint (and
each step's parameter cotangent) to a global norm of ``ADJOINT_BOUND`` (1e3), so a
sensitive loop of thousands of steps cannot overflow into ``inf`` or NaN
(``dynamics._adjoint``). Below the bound the gradient is exact; the forward values
are untouched, bit for bit. ``truncate=k`` still cuts the gradient every ``k`` steps.
"""

from . import controllers as controllers
from . import noise as noise
from . import paths as paths
from . import plant as plant
from . import plants as plants
from . import robot as robot
from ._adjoint import ADJOINT_BOUND as ADJOINT_BOUND
from ._closed_loop import Run as Run
from ._closed_loop import closed_loop as closed_loop
from ._closed_loop import closed_loop_cost as closed_loop_cost
from ._metrics import Metrics as Metrics
from ._metrics import metrics as metrics
from ._metrics import settling_time as settling_time
from ._rollout import INITIAL_POSE as INITIAL_POSE
from ._rollout import Trajectory as Trajectory
from ._rollout import rollout as rollout
from ._rollout import rollout_cost as rollout_cost
from .controllers import fuzzy_type2 as fuzzy_type2
from .controllers import sliding_mode as sliding_mode
from .controllers.fuzzy_type2 import Type2FuzzyController as Type2FuzzyController
from .controllers.fuzzy_type2 import paper_fuzzy_type2 as paper_fuzzy_type2
from .controllers.sliding_mode import SlidingModeController as SlidingModeController
from .controllers.sliding_mode import fuzzy_sliding_mode as fuzzy_sliding_mode
from .paths import Path as Path
from .paths import Reference as Reference
from .plant import Plant as Plant
from .robot import Robot as Robot
