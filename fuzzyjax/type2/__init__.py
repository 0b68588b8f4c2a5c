"""Interval type-2 Mamdani inference: the higher-type fuzzy controller beside which
the paper's Table VI sets its optimised FLC (a type-3 FLC there, ref. [31]; interval
type-2 here). Type reduction after Karnik and Mendel, "Centroid of a type-2 fuzzy
set", Information Sciences 132, 2001, and Wu and Nie, "Comparison and practical
implementation of type-reduction algorithms for type-2 fuzzy sets and systems",
FUZZ-IEEE 2011 (EIASC).

An interval type-2 term is a pair of type-1 membership functions, a lower and an
upper one, with the term's own (principal) function between them; the area between
the two is the footprint of uncertainty. Here the footprint is derived from a type-1
system's terms by one traced number per variable, ``f`` in [0, 1]:

- ``blur="support"`` (default): a triangle or trapezoid keeps its peak (or top) and
  moves each foot outwards by ``f`` times its flank's width for the upper function and
  inwards by as much for the lower one (a blurred support); a Gaussian's, bell's or
  two-sided Gaussian's width is ``sigma (1 +- f)`` (an uncertain width). Any other
  shape takes the height blur below.
- ``blur="height"``: the upper function is the term's own, the lower one the same
  scaled by ``1 - f``.

``f = 0`` makes the lower and upper functions equal to the term's, and the system
computes exactly what the type-1 system computes on its grid (``fuzzyjax.evaluate``,
which takes the closed form for piecewise-linear sets, to rounding).

Inference: every rule fires over an interval ``[lower, upper]`` (the t-norm or s-norm
of its clauses' lower and upper degrees; a negated clause swaps them); implication
and aggregation, as in the type-1 system, give a lower and an upper aggregated set
sampled on the output grid; centroid type reduction gives the interval ``[y_l, y_r]``
of centroids of all embedded type-1 sets; the crisp output is its midpoint.

Type reduction finds, for ``y_l``, the switch point ``s`` below which the samples
take their upper degree and from which their lower one (the reverse for ``y_r``):

- ``"km"``: Karnik-Mendel iterations from the centroid of the mid-degrees until the
  switch point repeats (a handful of iterations);
- ``"eiasc"``: the enhanced iterative algorithm with stop condition, which moves the
  switch point one sample at a time from the end and stops at the first fixed point;
- ``"exhaustive"``: the extreme centroids over every switch point, without a loop:
  Karnik and Mendel's switch-point condition is false on one side of the optimum
  and true on the other, so it is evaluated at the starts of blocks of about
  ``sqrt(G)`` samples (from the blocks' sums of the gap ``upper - lower``) and then
  at every sample of the one block that holds the switch point.

On the paper controller's 201-point grids Karnik-Mendel takes 3 to 5 iterations and
EIASC about 90 (EIASC is at its best with a few points, such as rule centroids);
all three give the same interval. Under ``vmap`` (a rollout's rows) the exhaustive
search is the fastest: a loop's rows wait for the slowest one.

The loops (``jax.lax.while_loop``) only *find* the switch point, on values with the
gradient stopped; the centroid is then recomputed from it outside the loop. The
result is the same number, and reverse-mode differentiation never enters a loop (the
switch point is piecewise constant, so this is the exact derivative wherever it is
defined). Where nothing fires the output is the type-1 system's default (the
universe's midpoint unless set), never NaN.
"""

from .footprint import term_bounds as term_bounds
from .inference import Type2Prepared as Type2Prepared
from .inference import evaluate_type2 as evaluate_type2
from .inference import firing_intervals as firing_intervals
from .inference import output_sets_type2 as output_sets_type2
from .inference import paper_controller_type2 as paper_controller_type2
from .inference import prepare_type2 as prepare_type2
from .inference import type_reduce as type_reduce
from .reduction import interval_centroid as interval_centroid
from .system import BLURS as BLURS
from .system import TYPE_REDUCTIONS as TYPE_REDUCTIONS
from .system import Type2OutputSets as Type2OutputSets
from .system import Type2Params as Type2Params
from .system import Type2System as Type2System
from .system import TypeReduced as TypeReduced
