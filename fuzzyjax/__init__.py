"""fuzzyjax: jitted, vectorised, differentiable fuzzy inference in JAX.

The public API at a glance::

    import fuzzyjax as fj
    system, params = fj.presets.paper_controller()
    y = fj.evaluate(system, params, x)      # x[..., n_inputs] -> y[..., n_outputs]
"""

from . import activation as activation
from . import defuzzify as defuzzify
from . import hedges as hedges
from . import io as io
from . import membership as membership
from . import norms as norms
from . import operators as operators
from . import presets as presets
from . import type2 as type2
from .closed_form.exact import continuous_centroid as continuous_centroid
from .inference import OutputSets as OutputSets
from .inference import aggregated_output as aggregated_output
from .inference import evaluate as evaluate
from .inference import firing_strengths as firing_strengths
from .inference import fuzzify as fuzzify
from .inference import output_grid as output_grid
from .membership import bell as bell
from .membership import gaussian as gaussian
from .membership import sigmoid as sigmoid
from .membership import trapezoid as trapezoid
from .membership import triangle as triangle
from .partition import ordered_peaks as ordered_peaks
from .partition import partition_term_parameters as partition_term_parameters
from .partition import strong_partition as strong_partition
from .partition import unordered_from_peaks as unordered_from_peaks
from .prepared import Prepared as Prepared
from .prepared import prepare as prepare
from .rules import Rule as Rule
from .rules import parse_rule as parse_rule
from .rules import rules_from_table as rules_from_table
from .sequence import evaluate_sequence as evaluate_sequence
from .system import FuzzySystem as FuzzySystem
from .system import Params as Params
from .type2 import Type2Params as Type2Params
from .type2 import Type2System as Type2System
from .type2 import evaluate_type2 as evaluate_type2
from .type2 import firing_intervals as firing_intervals
from .type2 import interval_centroid as interval_centroid
from .type2 import output_sets_type2 as output_sets_type2
from .type2 import paper_controller_type2 as paper_controller_type2
from .type2 import type_reduce as type_reduce
from .variable import Term as Term
from .variable import Variable as Variable

__version__ = "0.1.0"


def __getattr__(name):
    # ``fj.plot`` on first use, so that ``import fuzzyjax`` does not import matplotlib
    if name == "plot":
        import importlib

        return importlib.import_module(".plot", __name__)
    raise AttributeError(f"module 'fuzzyjax' has no attribute {name!r}")
