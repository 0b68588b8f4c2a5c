"""The .fll format's vocabulary: term types and their parameter order, norm and
defuzzifier names, the keys of each block, and the identifiers fuzzylite reads
(``fll_identifier``)."""

from __future__ import annotations

import re
import unicodedata

from ..unordered import UNORDERED

# fuzzylite term -> (our shape, order): order[i] is the FLL position of our
# parameter i; None: any count (Linear: one per input and a constant; Discrete:
# x y pairs).
_TERMS: dict[str, tuple[str, tuple[int, ...] | None]] = {
    "Triangle": ("triangle", (0, 1, 2)),
    "Trapezoid": ("trapezoid", (0, 1, 2, 3)),
    "Gaussian": ("gaussian", (0, 1)),
    "GaussianProduct": ("gaussian2", (0, 1, 2, 3)),
    "Bell": ("bell", (1, 2, 0)),
    "Sigmoid": ("sigmoid", (1, 0)),
    "SigmoidDifference": ("sigmoid_difference", (1, 0, 2, 3)),
    "SigmoidProduct": ("sigmoid_product", (1, 0, 2, 3)),
    "SShape": ("sshape", (0, 1)),
    "ZShape": ("zshape", (0, 1)),
    "PiShape": ("pishape", (0, 1, 2, 3)),
    "Rectangle": ("rectangle", (0, 1)),
    "Ramp": ("ramp", (0, 1)),
    "Cosine": ("cosine", (0, 1)),
    "Spike": ("spike", (0, 1)),
    "Concave": ("concave", (0, 1)),
    "Discrete": ("discrete", None),
    "Binary": ("binary", (0, 1)),
    "Constant": ("constant", (0,)),
    "Linear": ("linear", None),
}
_SHAPE_TO_TERM = {shape: name for name, (shape, _) in _TERMS.items()}
# fuzzylite evaluates a Triangle or Trapezoid whose vertices are out of order branch
# by branch: such a term loads as ``fuzzyjax.unordered``'s shape, and is written back
# as the Triangle or Trapezoid it came as.
_SHAPE_TO_TERM.update(
    {ours: _SHAPE_TO_TERM[shape] for shape, ours in UNORDERED.items()}
)

_TNORMS = {
    "Minimum": "min",
    "AlgebraicProduct": "product",
    "BoundedDifference": "bounded_difference",
    "DrasticProduct": "drastic_product",
    "EinsteinProduct": "einstein_product",
    "HamacherProduct": "hamacher_product",
    "NilpotentMinimum": "nilpotent_minimum",
}
_SNORMS = {
    "Maximum": "max",
    "AlgebraicSum": "probor",
    "BoundedSum": "bounded_sum",
    "DrasticSum": "drastic_sum",
    "EinsteinSum": "einstein_sum",
    "HamacherSum": "hamacher_sum",
    "NilpotentMaximum": "nilpotent_maximum",
    "NormalizedSum": "normalized_sum",
    "UnboundedSum": "sum",
}
_AGGREGATIONS = _SNORMS
_ACTIVATIONS = {
    "General": "general",
    "Proportional": "proportional",
    "Threshold": "threshold",
    "First": "first",
    "Last": "last",
    "Highest": "highest",
    "Lowest": "lowest",
}
_INTEGRAL = {
    "Centroid": "centroid",
    "Bisector": "bisector",
    "MeanOfMaximum": "middle_of_first_maximum",
    "SmallestOfMaximum": "leftmost_maximum",
    "LargestOfMaximum": "rightmost_maximum",
}
_WEIGHTED = {"WeightedAverage": "weighted_average", "WeightedSum": "weighted_sum"}
DEFAULT_RESOLUTION = 100  # fuzzylite's, when a defuzzifier names none
HEDGES = ("very", "somewhat", "seldom", "extremely", "any")

_KEYS = {
    "Engine": ("description",),
    "InputVariable": ("description", "enabled", "range", "lock-range", "term"),
    "OutputVariable": (
        "description",
        "enabled",
        "range",
        "lock-range",
        "aggregation",
        "accumulation",
        "defuzzifier",
        "default",
        "lock-previous",
        "lock-valid",
        "term",
    ),
    "RuleBlock": (
        "description",
        "enabled",
        "conjunction",
        "disjunction",
        "implication",
        "activation",
        "rule",
    ),
}
_GRID_COMMENT = re.compile(r"#\s*fuzzyjax:\s*(.*)$")
_OPTION = re.compile(r'([A-Za-z_]+)=("(?:[^"\\]|\\.)*"|\S*)')
# Words a fuzzylite rule gives a meaning to: never written as names.
RESERVED = ("if", "then", "is", "and", "or", "with", "not", "none", *HEDGES)


def _widen(universe, resolution):
    """The range over which ``resolution`` cell midpoints are the end-point grid."""
    lo, hi = universe
    half = 0.5 * (hi - lo) / (resolution - 1)
    return lo - half, hi + half


def fll_identifier(name: str, taken=()) -> str:
    """The fuzzylite identifier ``save_fll`` writes for ``name``.

    Accents are dropped (``média`` -> ``media``), every run of characters other than
    ASCII letters, digits and ``_`` becomes one ``_`` (``far left`` -> ``far_left``,
    ``Neg.Big`` -> ``Neg_Big``) and ``_`` at the ends goes; an empty result is
    ``unnamed``, one that starts with a digit gets a leading ``_`` (``-200`` ->
    ``_200``), and a word fuzzylite's rules give a meaning to (``RESERVED``) gets a
    trailing ``_``. If the result is in ``taken`` (names already written in the same
    scope), ``_2``, ``_3``, ... is appended. The original name is kept in a
    ``# fuzzyjax:`` comment, from which ``load_fll`` restores it.
    """
    text = unicodedata.normalize("NFKD", name)
    text = "".join(c for c in text if not unicodedata.combining(c))
    text = re.sub(r"[^A-Za-z0-9_]+", "_", text).strip("_") or "unnamed"
    if text[0].isdigit():
        text = "_" + text
    if text.lower() in RESERVED:
        text += "_"
    out, k = text, 1
    while out in taken:
        k += 1
        out = f"{text}_{k}"
    return out
