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

Any system, against data (PSO -> refinement -> GA, with checkpoints)::

    space = tuning.search_space(system, params)        # every parameter, ordered
    cost = tuning.data_cost(system, x, y)              # scaled RMSE per output
    result = tuning.tune(space, cost, key=0, checkpoint="run.npz", resume=True)
"""

from . import checkpoint as checkpoint
from . import ga as ga
from . import options as options
from . import pso as pso
from . import refine as refine
from . import rulebase as rulebase
from . import sharding as sharding
from . import space as space
from . import strategy as strategy
from .data import DataCost as DataCost
from .data import data_cost as data_cost
from .data import split as split
from .ga import GAHyper as GAHyper
from .ga import GAState as GAState
from .loop_cost import LoopCost as LoopCost
from .loop_cost import loop_cost as loop_cost
from .pso import PSOHyper as PSOHyper
from .pso import PSOState as PSOState
from .refine import RefineResult as RefineResult
from .rule_search import RuleSearch as RuleSearch
from .rulebase import candidates as candidates
from .rulebase import merge_index as merge_index
from .sharding import population_sharding as population_sharding
from .space import SearchSpace as SearchSpace
from .strategy import History as History
from .strategy import Strategy as Strategy
from .strategy import run as run
from .strategy import run_chunk as run_chunk
from .system_space import search_space as search_space
from .tune import TuneResult as TuneResult
from .tune import tune as tune
