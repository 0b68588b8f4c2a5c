"""tuning: PSO, GA and gradient refinement of fuzzy controllers (Sections 3.1-3.2).

The optimisers are generic (they see a cost over a flat vector or a pytree); the
objectives join them to ``dynamics``; ``python -m tuning`` is the tuning script.

The public API at a glance::

    import tuning
    objective = tuning.paper_objective()                 # eq. (3.1c), four paths
    lower, upper = tuning.paper_bounds()
    swarm = tuning.pso.pso(50, lower, upper, repair=tuning.project_vector)
    state, history = tuning.run(swarm, objective.batch_cost, key, 100)
    vector, cost = swarm.best(state)
    result = tuning.refine.refine(objective, vector, steps=100,
                                  project=tuning.project_vector)  # Adam, keep-best
    fitness, candidates = tuning.rule_objective(objective.params(result.params))
    rules = tuning.ga.ga(32, candidates.num_genes, seed=...)     # Section 3.2

The modules ``pso``, ``ga`` and ``refine`` hold the factories of the same name.
"""

from . import checkpoint as checkpoint
from . import controllers as controllers
from . import ga as ga
from . import objectives as objectives
from . import pso as pso
from . import refine as refine
from . import rulebase as rulebase
from . import sharding as sharding
from . import strategy as strategy
from .ga import GAHyper as GAHyper
from .ga import GAState as GAState
from .objectives import PAPER_LOWER as PAPER_LOWER
from .objectives import PAPER_UPPER as PAPER_UPPER
from .objectives import TrackingObjective as TrackingObjective
from .objectives import order_vector as order_vector
from .objectives import paper_bounds as paper_bounds
from .objectives import paper_objective as paper_objective
from .objectives import project_vector as project_vector
from .objectives import rule_objective as rule_objective
from .objectives import tracking_objective as tracking_objective
from .pso import PSOHyper as PSOHyper
from .pso import PSOState as PSOState
from .refine import RefineResult as RefineResult
from .rulebase import candidates as candidates
from .rulebase import merge_index as merge_index
from .sharding import population_sharding as population_sharding
from .strategy import History as History
from .strategy import Strategy as Strategy
from .strategy import run as run
from .strategy import run_chunk as run_chunk
