"""tuning.paper: the seed paper's experiment as one application of ``tuning``.

Its search spaces (the nine membership peaks of Section 3.1, the fuzzy sliding-mode
gains, the type-2 peaks and footprint), its objective (eq. 3.1c over the four
paths, plain or robust), its published numbers, the tuning run of ``python -m
tuning`` and the reproduction of Tables IV-VI (``python -m tuning.reproduce``).
Nothing in ``tuning`` imports it.

The public API at a glance::

    from tuning import paper
    objective = paper.paper_objective()                   # eq. (3.1c), four paths
    lower, upper = paper.paper_bounds()
    swarm = tuning.pso.pso(50, lower, upper, repair=paper.project_vector)
    state, history = tuning.run(swarm, objective.batch_cost, key, 100)
    fitness, candidates = paper.rule_objective(objective.params(vector))  # 3.2
    space, cost = paper.controllers.spec("fuzzy").problem(("circular",))
    result = tuning.tune(space, cost, key=0, initial="default")  # PSO + refinement

Modules: ``spaces`` (the three decisions as ``tuning.SearchSpace`` instances),
``objectives`` (the costs), ``controllers`` (the three tunable controllers),
``published`` (the paper's tables), ``command``, ``run`` (``tuning.tune`` with the
paper's spaces and costs) and ``outputs`` (``python -m tuning``), ``reproduce``,
``experiment``, ``tables``, ``figures`` and ``report`` (``python -m
tuning.reproduce`` and the run's files).
"""

from . import controllers as controllers
from . import objectives as objectives
from . import published as published
from . import rules as rules
from . import spaces as spaces
from .objectives import TrackingObjective as TrackingObjective
from .objectives import paper_objective as paper_objective
from .objectives import tracking_objective as tracking_objective
from .objectives import with_truncation as with_truncation
from .rules import rule_objective as rule_objective
from .spaces import DEFAULT_VECTOR as DEFAULT_VECTOR
from .spaces import PAPER_LOWER as PAPER_LOWER
from .spaces import PAPER_UPPER as PAPER_UPPER
from .spaces import PUBLISHED_VECTOR as PUBLISHED_VECTOR
from .spaces import flc_space as flc_space
from .spaces import order_vector as order_vector
from .spaces import paper_bounds as paper_bounds
from .spaces import project_vector as project_vector
from .spaces import smc_space as smc_space
from .spaces import type2_space as type2_space
