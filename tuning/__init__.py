"""tuning: PSO, GA and gradient refinement of fuzzy controllers (Sections 3.1-3.2).

Generic: the optimisers see a cost over a flat vector or a pytree. The seed
paper's experiment (its objective, search spaces, the tuning run of ``python -m
tuning`` and the reproduction) is the application in ``tuning.paper``.

The public API at a glance::

    import tuning
    from tuning import paper
    objective = paper.paper_objective()                  # eq. (3.1c), four paths
    lower, upper = paper.paper_bounds()
    swarm = tuning.pso.pso(50, lower, upper, repair=paper.project_vector)
    state, history = tuning.run(swarm, objective.batch_cost, key, 100)
    vector, cost = swarm.best(state)
    result = tuning.refine.refine(objective, vector, steps=100,
                                  project=paper.project_vector)   # Adam, keep-best
    fitness, candidates = paper.rule_objective(objective.params(result.params))
    rules = tuning.ga.ga(32, candidates.num_genes, seed=...)     # Section 3.2

The modules ``pso``, ``ga`` and ``refine`` hold the factories of the same name.
"""

from . import checkpoint as checkpoint
from . import ga as ga
from . import options as options
from . import pso as pso
from . import refine as refine
from . import rulebase as rulebase
from . import sharding as sharding
from . import strategy as strategy
from .ga import GAHyper as GAHyper
from .ga import GAState as GAState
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
