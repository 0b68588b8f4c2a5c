"""fuzzylite FuzzyLite Language ``.fll`` files: ``load_fll`` and ``save_fll``.

The format, as fuzzylite writes it::

    Engine: tipper
    InputVariable: service
      enabled: true
      range: 0.000 10.000
      lock-range: false
      term: poor Gaussian 0.000 1.500
    OutputVariable: tip
      enabled: true
      range: 0.000 30.000
      lock-range: false
      aggregation: Maximum
      defuzzifier: Centroid 200
      default: nan
      lock-previous: false
      term: cheap Triangle 0.000 5.000 10.000
    RuleBlock: rules
      enabled: true
      conjunction: Minimum
      disjunction: Maximum
      implication: Minimum
      activation: General
      rule: if service is poor or food is rancid then tip is cheap with 0.5

``#`` starts a comment; blank lines and indentation are free.

Terms (fuzzylite's parameter order -> ours, see ``fuzzyjax.membership``): Triangle,
Trapezoid, Gaussian (mean, sd), GaussianProduct (meanA, sdA, meanB, sdB) -> gaussian2,
SShape, ZShape, PiShape, Rectangle, Ramp, Cosine, Spike, Concave, Discrete (x y
pairs) as they are; a Triangle or Trapezoid whose vertices are out of order
(``Triangle 0.05 0.0 0.1``, as genetic tuners write them) as ``unordered_triangle``
or ``unordered_trapezoid``, fuzzylite's branches in turn (``fuzzyjax.unordered``:
where the order breaks, a jump), written back as they came;
Bell (center, width, slope) -> bell ``(width, slope, center)``; Sigmoid (inflection,
slope) -> sigmoid ``(slope, inflection)``; SigmoidDifference and SigmoidProduct (left,
rising, falling, right) -> ``(rising, left, falling, right)``; Sugeno outputs Constant
and Linear (one coefficient per input, then a constant). Function (fuzzylite's
expression, ``fuzzyjax.expression``; its numbers are the term's parameters) as a
membership term reading ``x`` and as a Sugeno consequent reading the inputs and the
outputs before its own; written back with fuzzylite's unary minus ``.-``. A trailing
height parameter is accepted when it is 1. Infinite parameters (our open shoulders)
are ``-inf``/``inf``.

Operators: every fuzzylite t-norm (Minimum, AlgebraicProduct, BoundedDifference,
DrasticProduct, EinsteinProduct, HamacherProduct, NilpotentMinimum) as conjunction or
implication and every s-norm (Maximum, AlgebraicSum, BoundedSum, DrasticSum,
EinsteinSum, HamacherSum, NilpotentMaximum, NormalizedSum, UnboundedSum) as
disjunction or aggregation (``fuzzyjax.norms``); ``none`` where unused.

Activation (``fuzzyjax.activation``): General, Proportional, Threshold (comparison
and value), First and Last (rules, threshold), Highest and Lowest (rules). fuzzylite's
General leaves out rules that fire within its tolerance of 0 (1e-6 in fuzzylite 6);
``load_fll`` keeps every rule, as MATLAB does. To reproduce fuzzylite's numbers to
the last digits, evaluate with ``replace(system, activation=Activation("threshold",
threshold=1e-6, comparison=">"))``.

Hedges: ``not``, ``very``, ``somewhat``, ``seldom``, ``extremely``
(``fuzzyjax.hedges``) before a term in premises, and all but ``not`` in conclusions,
where fuzzylite qualifies the rule's activation and carries a conclusion's hedges to
the conclusions after it: ``then a is very x and b is y`` gives ``b`` very's
activation too. ``load_fll`` reads that into each conclusion's own hedges
(``Rule.consequent_hedges``) and ``save_fll`` writes the conclusions fewest hedges
first so that fuzzylite reads the same back (refusing a rule where no order does).

Defuzzifiers: Centroid, Bisector, MeanOfMaximum (``middle_of_first_maximum``: the
middle of the first run of maximum points; MATLAB's ``mom``, the mean of all of them,
is written as MeanOfMaximum with a ``# fuzzyjax: defuzzifier=mom`` note that
``load_fll`` reads back), SmallestOfMaximum, LargestOfMaximum with a resolution N
(fuzzylite samples the midpoints of N cells: ``grid="midpoints"``, ``resolution=N``;
default 100); WeightedAverage and WeightedSum (TakagiSugeno or
Automatic) for Sugeno systems. Each output keeps its own defuzzifier and resolution
(``FuzzySystem.defuzzifier`` / ``resolution`` as tuples, one per output, where they
differ); all outputs must be Mamdani or all Takagi-Sugeno. (fuzzylite's Bisector and
MeanOfMaximum search the samples differently from ours and may differ by a cell.)
fuzzylite 5's ``activation: Minimum`` / ``accumulation: Maximum`` spellings of
implication and aggregation are read too.

Default values: ``default: nan`` (fuzzylite: NaN when no rule fires) loads as our
midpoint default, since our outputs are never NaN; ``save_fll`` always writes the
value we return (the midpoint or the system's default), so fuzzylite returns it too.
A RuleBlock with no rules yet loads: nothing fires, and every output is its default.

Output grids: fuzzylite's integral defuzzifiers sample cell midpoints. A system with
``grid="endpoints"`` (``N`` points from lo to hi inclusive) is written with its output
range widened by half a step on each side, over which fuzzylite's ``N`` cell midpoints
are exactly our ``N`` points, and a ``# fuzzyjax: grid=endpoints lo=.. hi=..``
comment from which ``load_fll`` restores the original range.

Outputs in premises (chained engines: ``if power is LOW then ...``) read the output
term's activation by the rules before them (``FuzzySystem.chained_clauses``);
``x is any`` is the ``any`` hedge (always 1); ``lock-previous: true`` makes the
system stateful (``FuzzySystem.lock_previous``, ``fuzzyjax.evaluate_sequence``);
``lock-range: true`` clips the variable's values to its range
(``Variable.lock_range``): an input before anything reads it, an output after it
is computed.

Premises: fuzzylite's tree of ``and`` / ``or`` (``and`` binding tighter, parentheses
grouping). One connective over distinct inputs is one rule (``Rule.connective``);
any other premise (nested, or naming an input twice in a disjunction) loads as one
rule per conjunction of its disjunctive normal form (``_fll_premise``), the same
conclusions and weight on each: exact where the disjunction and the aggregation
are Maximum, the engine Mamdani and the activation General, refused elsewhere.
A conjunction naming an input twice is refused too, but for a proposition repeated
under a Minimum conjunction (``min(a, a) = a``).

Refused when loading (with the file, line and feature named): the premises above,
``any`` in a conclusion, per-output differences in aggregation, terms we
lack, Function terms reading other names, a height other than 1, an activation other
than General over several RuleBlocks, disabled variables or rule blocks, an engine
with no InputVariable or no OutputVariable, an SShape, ZShape, PiShape or Rectangle
whose parameters are out of order. Refused when saving: parameters that break a
shape's rules.

Two terms of one variable may share a name, as in fuzzylite: a rule naming it finds
the first, and the later one keeps the name as its label under a key of its own
(``fuzzyjax.variable.unique_names``). An input may have no terms, and a range may be
one point (``range: 0 0``; not for a Mamdani output).

Names: fuzzylite reads identifiers only, so ``save_fll`` writes each name through
``fll_identifier`` (a documented, deterministic mangling, unique in its scope) and
keeps the original name, and a term's label, in a ``# fuzzyjax: name="..."
label="..."`` comment (JSON strings) on the same line, which fuzzylite ignores and
``load_fll`` reads back. Names read from a file may be any word without spaces or
parentheses. Variable units are not written (the format has no place for them).
"""

from __future__ import annotations

from ._fll_format import RESERVED as RESERVED
from ._fll_format import fll_identifier as fll_identifier
from ._fll_read import load_fll as load_fll
from ._fll_read import loads as loads
from ._fll_write import dumps as dumps
from ._fll_write import save_fll as save_fll

__all__ = ["load_fll", "save_fll", "loads", "dumps", "fll_identifier", "RESERVED"]
