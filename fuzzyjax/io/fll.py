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
SShape, ZShape, PiShape, Rectangle, Ramp, Cosine, Spike, Concave as they are;
Bell (center, width, slope) -> bell ``(width, slope, center)``; Sigmoid (inflection,
slope) -> sigmoid ``(slope, inflection)``; SigmoidDifference and SigmoidProduct (left,
rising, falling, right) -> ``(rising, left, falling, right)``; Sugeno outputs Constant
and Linear (one coefficient per input, then a constant). A trailing height parameter
is accepted when it is 1. Infinite parameters (our open shoulders) are ``-inf``/``inf``.

Operators: Minimum / AlgebraicProduct (conjunction, implication), Maximum /
AlgebraicSum (disjunction), Maximum / AlgebraicSum / UnboundedSum (aggregation);
``none`` where unused. Defuzzifiers: Centroid, Bisector, MeanOfMaximum,
SmallestOfMaximum, LargestOfMaximum with a resolution N (fuzzylite samples the midpoints
of N cells: ``grid="midpoints"``, ``resolution=N``; default 100); WeightedAverage and
WeightedSum (TakagiSugeno or Automatic) for Sugeno systems. (fuzzylite's Bisector and
MeanOfMaximum search the samples differently from ours and may differ by a cell.)
fuzzylite 5's ``activation: Minimum`` / ``accumulation: Maximum`` spellings of
implication and aggregation are read too.

Default values: ``default: nan`` (fuzzylite: NaN when no rule fires) loads as our
midpoint default, since our outputs are never NaN; ``save_fll`` always writes the
value we return (the midpoint or the system's default), so fuzzylite returns it too.

Output grids: fuzzylite's integral defuzzifiers sample cell midpoints. A system with
``grid="endpoints"`` (``N`` points from lo to hi inclusive) is written with its output
range widened by half a step on each side, over which fuzzylite's ``N`` cell midpoints
are exactly our ``N`` points, and a ``# fuzzyjax: grid=endpoints lo=.. hi=..``
comment from which ``load_fll`` restores the original range.

Refused when loading (with the file, line and feature named): hedges other than
``not`` (very, somewhat, seldom, extremely, any), rules mixing ``and`` and ``or``,
outputs used as inputs (chained engines), per-output differences in defuzzifier,
resolution or aggregation, terms we lack (Discrete, Binary, Function, ...), a height
other than 1, other norms (Einstein, Hamacher, Drastic, Bounded, Nilpotent, ...),
activation methods other than General, lock-previous, lock-range on inputs or Sugeno
outputs, disabled variables or rule blocks. Refused when saving: parameters that break
a shape's rules.

Names: fuzzylite reads identifiers only, so ``save_fll`` writes each name through
``fll_identifier`` (a documented, deterministic mangling, unique in its scope) and
keeps the original name, and a term's label, in a ``# fuzzyjax: name="..."
label="..."`` comment (JSON strings) on the same line, which fuzzylite ignores and
``load_fll`` reads back. Names read from a file may be any word without spaces or
parentheses. Variable units are not written (the format has no place for them).
"""

from __future__ import annotations

import json
import math
import re
import unicodedata
from dataclasses import dataclass, field, replace

from ..rules import Rule
from ..system import FuzzySystem, Params
from ..variable import Term, Variable
from .common import (
    FormatError,
    bake,
    lines,
    maximum_as,
    number,
    parse_number,
    read_source,
    text_of,
    write_text,
)

__all__ = ["load_fll", "save_fll", "loads", "dumps"]

# fuzzylite term -> (our shape, order): order[i] is the FLL position of our
# parameter i; None: any count (Linear).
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
    "Constant": ("constant", (0,)),
    "Linear": ("linear", None),
}
_SHAPE_TO_TERM = {shape: name for name, (shape, _) in _TERMS.items()}

_TNORMS = {"Minimum": "min", "AlgebraicProduct": "product"}
_SNORMS = {"Maximum": "max", "AlgebraicSum": "probor"}
_AGGREGATIONS = {"Maximum": "max", "AlgebraicSum": "probor", "UnboundedSum": "sum"}
_INTEGRAL = {
    "Centroid": "centroid",
    "Bisector": "bisector",
    "MeanOfMaximum": "mom",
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


@dataclass
class _Block:
    kind: str  # a key of _KEYS
    name: str
    line: int
    keys: dict = field(default_factory=dict)  # key -> (value, line)
    terms: list = field(default_factory=list)  # (line, text after 'term:', options)
    rules: list = field(default_factory=list)  # (line, text after 'rule:')
    options: dict = field(default_factory=dict)  # from a '# fuzzyjax:' comment


class _Reader:
    """Parses one .fll text; every error names ``source`` and a line."""

    def __init__(self, text: str, source: str):
        self.source = source
        self.lines = lines(text)
        self.blocks: list[_Block] = []

    def fail(self, line, reason):
        raise FormatError(self.source, line, reason)

    def fail_end(self, reason):
        raise FormatError(
            self.source, max(len(self.lines), 1), f"{reason}, but the file ends here"
        )

    # ------------------------------------------------------------------ lexing
    def split(self) -> None:
        current = None
        for n, raw in enumerate(self.lines, start=1):
            options = _options(raw)
            line = raw.split("#", 1)[0].strip()
            if not line:
                if current is not None:
                    current.options.update(options)
                continue
            key, colon, value = line.partition(":")
            key, value = key.strip(), value.strip()
            if not colon:
                self.fail(n, f"expected 'key: value', got {line!r}")
            if key in _KEYS:
                current = _Block(key, value, n, options=options)
                self.blocks.append(current)
                continue
            if current is None:
                self.fail(n, f"expected 'Engine:' or a variable before {line!r}")
            if key not in _KEYS[current.kind]:
                self.fail(
                    n,
                    f"{key!r} is not a key of {current.kind} (expected "
                    f"{', '.join(_KEYS[current.kind])})",
                )
            if key == "term":
                current.terms.append((n, value, options))
            elif key == "rule":
                current.rules.append((n, value))
            elif key in current.keys:
                self.fail(n, f"{key!r} repeats line {current.keys[key][1]}")
            else:
                current.keys[key] = (value, n)

    # ----------------------------------------------------------------- values
    def boolean(self, block: _Block, key: str, default: bool) -> bool:
        if key not in block.keys:
            return default
        value, line = block.keys[key]
        if value not in ("true", "false"):
            self.fail(line, f"{key} must be true or false, got {value!r}")
        return value == "true"

    def numbers(self, text: str, line: int, what: str) -> list[float]:
        out = []
        for word in text.split():
            try:
                out.append(parse_number(word))
            except ValueError:
                self.fail(line, f"{what}: {word!r} is not a number")
        return out

    def universe(self, block: _Block) -> tuple[float, float]:
        if "range" not in block.keys:
            self.fail(block.line, f"{block.kind} {block.name!r} has no 'range: lo hi'")
        value, line = block.keys["range"]
        lo_hi = self.numbers(value, line, "range")
        if len(lo_hi) != 2:
            self.fail(line, f"range needs 2 numbers 'lo hi', got {value!r}")
        lo, hi = lo_hi
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            self.fail(line, f"range needs finite lo < hi, got {value!r}")
        return lo, hi

    def norm(self, block: _Block, keys, table: dict, what: str):
        """The operator under the first of ``keys`` present, or None (absent/none)."""
        for key in keys:
            if key in block.keys:
                value, line = block.keys[key]
                if value in ("", "none"):
                    return None
                if value not in table:
                    self.fail(
                        line,
                        f"{what} {value!r} is not supported (supported: "
                        f"{', '.join(table)})",
                    )
                return table[value], line
        return None

    # ------------------------------------------------------------------ parts
    def variable(self, block: _Block, label: str, kind: str, n_inputs: int) -> Variable:
        name = block.name
        if not name or any(c.isspace() or c in "()" for c in name):
            self.fail(
                block.line,
                f"variable name {name!r} must be one word (no spaces or parentheses)",
            )
        if not self.boolean(block, "enabled", True):
            self.fail(block.keys["enabled"][1], f"disabled {label} {name!r}")
        if self.boolean(block, "lock-range", False) and (
            label == "input" or kind == "sugeno"
        ):
            self.fail(
                block.keys["lock-range"][1],
                f"lock-range: true (clipping {label} {name!r} to its range) is not "
                "supported",
            )
        universe = self.universe(block)
        if not block.terms:
            self.fail(block.line, f"{label} {name!r} has no terms")
        terms = [
            self.term(line, text, name, label, kind, n_inputs)
            for line, text, _ in block.terms
        ]
        names = [t.name for t in terms]
        for k, t in enumerate(names):
            if names.index(t) != k:
                self.fail(block.terms[k][0], f"{name!r} has two terms named {t!r}")
        return Variable(name, universe, tuple(terms))

    def originals(self, block: _Block, v: Variable):
        """``v`` with the names and labels a ``# fuzzyjax:`` comment kept, and the
        map from the file's term names to the terms' names."""
        renamed = {}
        terms = []
        for t, (_, _, options) in zip(v.terms, block.terms, strict=True):
            name = options.get("name", t.name)
            terms.append(Term(name, t.shape, t.parameters, options.get("label", name)))
            renamed[t.name] = name
        try:
            v = Variable(block.options.get("name", v.name), v.universe, tuple(terms))
        except ValueError as e:
            self.fail(block.line, f"the names a '# fuzzyjax:' comment gives: {e}")
        return v, renamed

    def term(self, line, text, var, label, kind, n_inputs) -> Term:
        words = text.split()
        if len(words) < 2:
            self.fail(line, f"expected 'term: name Type parameters', got {text!r}")
        name, type_ = words[0], words[1]
        if type_ not in _TERMS:
            self.fail(
                line,
                f"term {name!r} of {var!r}: {type_} is not supported (supported: "
                f"{', '.join(_TERMS)})",
            )
        shape, order = _TERMS[type_]
        sugeno_term = shape in ("constant", "linear")
        if sugeno_term and (label == "input" or kind == "mamdani"):
            self.fail(
                line,
                f"term {name!r}: {type_} is a Takagi-Sugeno output term; a {kind} "
                f"{label} needs a membership function",
            )
        if label == "output" and kind == "sugeno" and not sugeno_term:
            self.fail(
                line,
                f"term {name!r}: a Takagi-Sugeno output (WeightedAverage or "
                f"WeightedSum) needs Constant or Linear terms, not {type_}",
            )
        params = self.numbers(" ".join(words[2:]), line, f"term {name!r}")
        expected = n_inputs + 1 if order is None else len(order)
        if not sugeno_term and len(params) == expected + 1:
            height = params.pop()
            if height != 1.0:
                self.fail(
                    line, f"term {name!r}: height {height:g} (only 1) is not supported"
                )
        if len(params) != expected:
            what = (
                f"one coefficient per input ({n_inputs}), then a constant"
                if order is None
                else f"{expected} parameters"
            )
            self.fail(
                line,
                f"term {name!r} of {var!r}: {type_} takes {what}, got {len(params)}",
            )
        ours = params if order is None else [params[i] for i in order]
        try:
            return Term(name, shape, tuple(ours))
        except ValueError as e:
            self.fail(line, f"{var!r}: {e}")

    def defuzzifier(self, block: _Block):
        """``(kind, defuzzifier, resolution, line)`` of an output block."""
        if "defuzzifier" not in block.keys:
            self.fail(block.line, f"output {block.name!r} has no 'defuzzifier:'")
        value, line = block.keys["defuzzifier"]
        words = value.split()
        if not words or words[0] == "none":
            self.fail(line, f"output {block.name!r} needs a defuzzifier")
        name, rest = words[0], words[1:]
        if name in _INTEGRAL:
            resolution = DEFAULT_RESOLUTION
            if rest:
                try:
                    resolution = int(rest[0])
                except ValueError:
                    self.fail(line, f"{name} resolution {rest[0]!r} is not an integer")
                if resolution < 2 or len(rest) > 1:
                    self.fail(line, f"expected '{name} N' with N >= 2, got {value!r}")
            return "mamdani", _INTEGRAL[name], resolution, line
        if name in _WEIGHTED:
            if rest and rest != ["TakagiSugeno"] and rest != ["Automatic"]:
                self.fail(
                    line,
                    f"{name} {' '.join(rest)} is not supported (TakagiSugeno or "
                    "Automatic)",
                )
            return "sugeno", _WEIGHTED[name], None, line
        self.fail(
            line,
            f"defuzzifier {name!r} is not supported (supported: "
            f"{', '.join((*_INTEGRAL, *_WEIGHTED))})",
        )

    def rule(self, line, text, inputs, outputs) -> Rule:
        tokens = text.replace("(", " ( ").replace(")", " ) ").split()
        if not tokens or tokens[0] != "if" or "then" not in tokens:
            self.fail(line, f"expected 'if ... then ... [with w]', got {text!r}")
        t = tokens.index("then")
        premise, conclusion = tokens[1:t], tokens[t + 1 :]
        weight = 1.0
        if "with" in conclusion:
            w = len(conclusion) - 1 - conclusion[::-1].index("with")
            if w != len(conclusion) - 2:
                self.fail(line, "expected one number after 'with'")
            try:
                weight = parse_number(conclusion[-1])
            except ValueError:
                self.fail(line, f"rule weight {conclusion[-1]!r} is not a number")
            if not (math.isfinite(weight) and 0.0 <= weight <= 1.0):
                self.fail(line, f"rule weight must be in [0, 1], got {conclusion[-1]}")
            conclusion = conclusion[:w]
        joins = {w for w in premise if w in ("and", "or")}
        if len(joins) > 1:
            self.fail(
                line,
                "a rule mixing 'and' and 'or' is not supported; split it into rules "
                "with one connective each",
            )
        depth = 0
        for word in premise:
            depth += {"(": 1, ")": -1}.get(word, 0)
            if depth < 0:
                break
        if depth != 0:
            self.fail(line, "unbalanced parentheses in the rule's premise")
        # With a single connective, parentheses do not change the meaning.
        premise = [w for w in premise if w not in ("(", ")")]
        connective = joins.pop() if joins else "and"
        by_name = {v.name: v for v in inputs}
        output_names = {v.name: v for v in outputs}
        antecedent = []
        for clause in _split(premise, connective):
            var, negated, term = self.clause(line, clause, allow_not=True)
            if var in output_names:
                self.fail(
                    line,
                    f"output {var!r} used in a premise (a chained engine) is not "
                    "supported",
                )
            if var not in by_name:
                self.fail(
                    line, f"no input variable {var!r} (inputs: {', '.join(by_name)})"
                )
            self.check_term(line, by_name[var], term)
            antecedent.append((var, term, negated))
        consequent = []
        for clause in _split(conclusion, "and"):
            var, _, term = self.clause(line, clause, allow_not=False)
            if var not in output_names:
                self.fail(
                    line,
                    f"no output variable {var!r} (outputs: {', '.join(output_names)})",
                )
            self.check_term(line, output_names[var], term)
            consequent.append((var, term))
        try:
            return Rule(tuple(antecedent), tuple(consequent), connective, weight)
        except ValueError as e:
            self.fail(line, str(e))

    def clause(self, line, words, allow_not):
        if len(words) < 3 or words[1] != "is":
            self.fail(line, f"expected 'variable is term', got {' '.join(words)!r}")
        var, middle, term = words[0], words[2:-1], words[-1]
        negated = False
        for hedge in middle:
            if hedge == "not" and allow_not and not negated:
                negated = True
                continue
            self.fail(
                line,
                f"hedge {hedge!r} in {' '.join(words)!r} is not supported"
                + (" (only 'not')" if allow_not else " in a consequent"),
            )
        if term in HEDGES:
            self.fail(line, f"hedge {term!r} in {' '.join(words)!r} is not supported")
        return var, negated, term

    def check_term(self, line, variable: Variable, term: str) -> None:
        if term not in variable.term_names:
            self.fail(
                line,
                f"{variable.name!r} has no term {term!r} (terms: "
                f"{', '.join(variable.term_names)})",
            )

    # ------------------------------------------------------------------ whole
    def system(self) -> FuzzySystem:
        self.split()
        engines = [b for b in self.blocks if b.kind == "Engine"]
        if len(engines) > 1:
            self.fail(
                engines[1].line, f"second Engine (first on line {engines[0].line})"
            )
        name = engines[0].name if engines and engines[0].name else "fuzzy"
        in_blocks = [b for b in self.blocks if b.kind == "InputVariable"]
        out_blocks = [b for b in self.blocks if b.kind == "OutputVariable"]
        rule_blocks = [b for b in self.blocks if b.kind == "RuleBlock"]
        if not in_blocks:
            self.fail_end("expected an InputVariable")
        if not out_blocks:
            self.fail_end("expected an OutputVariable")
        if not rule_blocks:
            self.fail_end("expected a RuleBlock")
        for b in out_blocks:
            if self.boolean(b, "lock-previous", False):
                self.fail(
                    b.keys["lock-previous"][1],
                    "lock-previous: true (keeping the last value when no rule fires) "
                    "is not supported",
                )
        defuzz = [self.defuzzifier(b) for b in out_blocks]
        first = defuzz[0]
        for b, d in zip(out_blocks, defuzz, strict=True):
            if d[:3] != first[:3]:
                self.fail(
                    d[3],
                    f"output {b.name!r} has defuzzifier {b.keys['defuzzifier'][0]!r}, "
                    f"output {out_blocks[0].name!r} has "
                    f"{out_blocks[0].keys['defuzzifier'][0]!r} (line {first[3]}): one "
                    "defuzzifier and resolution for all outputs is supported",
                )
        kind, defuzzifier, resolution, _ = first
        aggregation = "max"
        if kind == "mamdani":
            found = []
            for b in out_blocks:
                a = self.norm(
                    b, ("aggregation", "accumulation"), _AGGREGATIONS, "aggregation"
                )
                if a is None:
                    self.fail(b.line, f"Mamdani output {b.name!r} needs an aggregation")
                found.append(a)
            for b, a in zip(out_blocks, found, strict=True):
                if a[0] != found[0][0]:
                    self.fail(
                        a[1],
                        f"output {b.name!r} aggregates with a different operator from "
                        f"{out_blocks[0].name!r} (line {found[0][1]}): one aggregation "
                        "for all outputs is supported",
                    )
            aggregation = found[0][0]
        n_in = len(in_blocks)
        inputs = tuple(self.variable(b, "input", kind, n_in) for b in in_blocks)
        outputs = [self.variable(b, "output", kind, n_in) for b in out_blocks]
        names = [v.name for v in (*inputs, *outputs)]
        blocks = in_blocks + out_blocks
        for k, v in enumerate(names):
            if names.index(v) != k:
                self.fail(
                    blocks[k].line,
                    f"variable name {v!r} is used twice (first on line "
                    f"{blocks[names.index(v)].line})",
                )
        defaults = []
        grid = "midpoints"
        restored = []
        for b, v in zip(out_blocks, outputs, strict=True):
            restored.append(self.restore_grid(b, v, kind, resolution))
        if kind == "mamdani" and all(r is not None for r in restored):
            grid = "endpoints"
            outputs = [
                replace(v, universe=r) for v, r in zip(outputs, restored, strict=True)
            ]
        for b, v in zip(out_blocks, outputs, strict=True):
            defaults.append(self.default(b, v))
        methods = self.operators(rule_blocks, kind)
        rules = []
        for rb in rule_blocks:
            for line, text in rb.rules:
                rules.append(self.rule(line, text, inputs, outputs))
        if not rules:
            self.fail_end("expected at least one 'rule:'")
        inputs, outputs, rules = self.restore_names(
            in_blocks, inputs, out_blocks, outputs, rules
        )
        if engines and "name" in engines[0].options:
            name = engines[0].options["name"]
        try:
            return FuzzySystem(
                inputs,
                tuple(outputs),
                tuple(rules),
                kind=kind,
                aggregation=aggregation,
                defuzzifier=defuzzifier,
                **(
                    {"resolution": resolution, "grid": grid}
                    if kind == "mamdani"
                    else {}
                ),
                defaults=None if all(d is None for d in defaults) else tuple(defaults),
                name=name,
                **methods,
            )
        except ValueError as e:
            self.fail(None, str(e))

    def restore_names(self, in_blocks, inputs, out_blocks, outputs, rules):
        """Variables, terms and rules under the names ``save_fll`` kept in comments
        (fuzzylite reads identifiers only; see ``fll_identifier``)."""
        maps = []
        for blocks, variables in ((in_blocks, inputs), (out_blocks, outputs)):
            restored = [
                self.originals(b, v) for b, v in zip(blocks, variables, strict=True)
            ]
            maps.append({v.name: r for v, r in zip(variables, restored, strict=True)})
        ins, outs = maps
        rules = [
            Rule(
                tuple((ins[v][0].name, ins[v][1][t], n) for v, t, n in rule.antecedent),
                tuple((outs[v][0].name, outs[v][1][t]) for v, t in rule.consequent),
                rule.connective,
                rule.weight,
            )
            for rule in rules
        ]
        return (
            tuple(ins[v.name][0] for v in inputs),
            tuple(outs[v.name][0] for v in outputs),
            rules,
        )

    def restore_grid(self, block: _Block, v: Variable, kind, resolution):
        """The original universe of an output written for an end-point grid, if any."""
        options = block.options
        if kind != "mamdani" or options.get("grid") != "endpoints":
            return None
        try:
            lo, hi = parse_number(options["lo"]), parse_number(options["hi"])
        except (KeyError, ValueError):
            return None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            return None
        widened = _widen((lo, hi), resolution)
        tolerance = 1e-9 * (hi - lo)
        if any(
            abs(a - b) > tolerance for a, b in zip(widened, v.universe, strict=True)
        ):
            return None  # the range was edited since: the written range rules
        return lo, hi

    def default(self, block: _Block, v: Variable):
        if "default" not in block.keys:
            return None
        value, line = block.keys["default"]
        try:
            d = parse_number(value)
        except ValueError:
            self.fail(line, f"default {value!r} is not a number")
        if math.isnan(d) or d == v.midpoint:
            return None
        if not math.isfinite(d):
            self.fail(line, f"default {value!r} must be finite (or nan)")
        return d

    def operators(self, rule_blocks, kind) -> dict:
        settings = []
        for rb in rule_blocks:
            if not self.boolean(rb, "enabled", True):
                self.fail(
                    rb.keys["enabled"][1], "a disabled RuleBlock is not supported"
                )
            implication_keys = ("implication",)
            if "activation" in rb.keys:
                value, line = rb.keys["activation"]
                if value in _TNORMS and "implication" not in rb.keys:
                    implication_keys = ("activation",)  # fuzzylite 5
                elif (value.split() or [""])[0] != "General":
                    self.fail(
                        line,
                        f"activation {value!r} is not supported (only General: "
                        "every rule fires)",
                    )
            conj = self.norm(rb, ("conjunction",), _TNORMS, "conjunction")
            disj = self.norm(rb, ("disjunction",), _SNORMS, "disjunction")
            imp = self.norm(rb, implication_keys, _TNORMS, "implication")
            if kind == "mamdani" and imp is None:
                self.fail(rb.line, "a Mamdani RuleBlock needs an implication")
            settings.append(
                tuple(None if x is None else x[0] for x in (conj, disj, imp))
            )
        used = {}
        for rb, s in zip(rule_blocks, settings, strict=True):
            for key, value in zip(
                ("and_method", "or_method", "implication"), s, strict=True
            ):
                if kind == "sugeno" and key == "implication":
                    continue
                if value is None:
                    continue
                if used.setdefault(key, (value, rb.line))[0] != value:
                    self.fail(
                        rb.line,
                        f"RuleBlocks with different operators ({key}: {value!r} here, "
                        f"{used[key][0]!r} on line {used[key][1]}) are not supported",
                    )
        return {key: value for key, (value, _) in used.items()}


def _options(raw: str) -> dict:
    """The ``key=value`` pairs of a ``# fuzzyjax:`` comment on a line (values in
    double quotes are JSON strings)."""
    m = _GRID_COMMENT.search(raw)
    if not m:
        return {}
    out = {}
    for key, value in _OPTION.findall(m.group(1)):
        if value.startswith('"'):
            try:
                value = json.loads(value)
            except ValueError:
                continue
        out[key] = value
    return out


def _split(words, connective):
    clauses, current = [], []
    for w in words:
        if w == connective:
            clauses.append(current)
            current = []
        else:
            current.append(w)
    clauses.append(current)
    return clauses


def _widen(universe, resolution):
    """The range over which ``resolution`` cell midpoints are the end-point grid."""
    lo, hi = universe
    half = 0.5 * (hi - lo) / (resolution - 1)
    return lo - half, hi + half


def loads(text: str, source: str = "<string>") -> tuple[FuzzySystem, Params]:
    """A system and its parameters from the text of a .fll file (see ``load_fll``)."""
    system = _Reader(text_of(text, source), source).system()
    return system, system.init_params()


def load_fll(path) -> tuple[FuzzySystem, Params]:
    """Read a fuzzylite ``.fll`` file.

    Returns:
        ``(system, params)``, as ``fuzzyjax.presets.paper_controller`` returns them.
        A Mamdani system gets ``grid="midpoints"`` and the defuzzifier's resolution
        (fuzzylite's sampling), unless the file was written by ``save_fll`` from an
        end-point grid.

    Raises:
        FormatError: naming the file, the line and what was expected; nothing is
            returned from a file with any error.
    """
    text, source = read_source(path)
    return loads(text, source)


# ---------------------------------------------------------------------- writing
def _refuse(reason: str):
    raise ValueError(f"cannot write .fll: {reason}")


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


def _kept(name: str, written: str, label: str | None = None) -> str:
    """The ``# fuzzyjax:`` comment that keeps a name fuzzylite cannot read."""
    parts = [] if name == written else [f"name={json.dumps(name)}"]
    if label is not None and label != name:
        parts.append(f"label={json.dumps(label)}")
    return f"  # fuzzyjax: {' '.join(parts)}" if parts else ""


def _inverse(table: dict, value: str, what: str) -> str:
    for k, v in table.items():
        if v == value:
            return k
    _refuse(f"{what} {value!r} has no fuzzylite name")


def _term_line(v: Variable, t: Term, label: str, written: str) -> str:
    type_ = _SHAPE_TO_TERM.get(t.shape)
    if type_ is None:
        _refuse(
            f"{label} {v.name!r}, term {t.name!r}: shape {t.shape!r} has no FLL term"
        )
    order = _TERMS[type_][1]
    values = list(t.parameters)
    if order is not None:
        values = [None] * len(order)
        for ours, theirs in enumerate(order):
            values[theirs] = t.parameters[ours]
    text = " ".join(number(x) for x in values)
    return f"  term: {written} {type_} {text}{_kept(t.name, written, t.label)}"


def _rule_text(rule: Rule, ins: dict, outs: dict) -> str:
    premise = f" {rule.connective} ".join(
        f"{ins[v][0]} is {'not ' if n else ''}{ins[v][1][t]}"
        for v, t, n in rule.antecedent
    )
    conclusion = " and ".join(
        f"{outs[v][0]} is {outs[v][1][t]}" for v, t in rule.consequent
    )
    weight = "" if rule.weight == 1.0 else f" with {number(rule.weight)}"
    return f"if {premise} then {conclusion}{weight}"


def _written_names(s: FuzzySystem):
    """``{variable: (identifier, {term: identifier})}`` for the inputs and the
    outputs; identifiers are unique over all variables and within each variable."""
    taken = []
    maps = []
    for variables in (s.inputs, s.outputs):
        names = {}
        for v in variables:
            ident = fll_identifier(v.name, taken)
            taken.append(ident)
            terms = []
            for t in v.terms:
                terms.append(fll_identifier(t.name, terms))
            names[v.name] = (ident, dict(zip(v.term_names, terms, strict=True)))
        maps.append(names)
    return maps


def dumps(system: FuzzySystem, params: Params) -> str:
    """The .fll text of ``system`` with the values in ``params`` (see ``save_fll``)."""
    s = bake(system, params, ".fll")
    ins, outs = _written_names(s)
    engine = fll_identifier(s.name)
    lines = [f"Engine: {engine}{_kept(s.name, engine)}"]
    for v in s.inputs:
        lo, hi = v.universe
        ident, terms = ins[v.name]
        lines += [
            f"InputVariable: {ident}{_kept(v.name, ident)}",
            "  enabled: true",
            f"  range: {number(lo)} {number(hi)}",
            "  lock-range: false",
        ]
        lines += [_term_line(v, t, "input", terms[t.name]) for t in v.terms]
    mamdani = s.kind == "mamdani"
    for v, default in zip(s.outputs, s.default_values(), strict=True):
        ident, terms = outs[v.name]
        lines.append(f"OutputVariable: {ident}{_kept(v.name, ident)}")
        universe = v.universe
        if mamdani and s.grid == "endpoints":
            lo, hi = universe
            lines.append(
                f"  # fuzzyjax: grid=endpoints lo={number(lo)} hi={number(hi)} "
                f"(the range below is widened by half a step so that fuzzylite's "
                f"{s.resolution} cell midpoints are these end-point samples)"
            )
            universe = _widen(universe, s.resolution)
        if mamdani:
            aggregation = _inverse(_AGGREGATIONS, s.aggregation, "aggregation")
            method = maximum_as(s.defuzzifier, v.universe, "position")
            if method is None:
                _refuse(
                    f"defuzzifier {s.defuzzifier!r} (MATLAB's, by absolute value) "
                    f"differs from fuzzylite's on output {v.name!r}, whose range "
                    f"{v.universe} holds both signs"
                )
            defuzzifier = f"{_inverse(_INTEGRAL, method, 'defuzzifier')} "
            defuzzifier += str(s.resolution)
        else:
            aggregation = "none"
            defuzzifier = f"{_inverse(_WEIGHTED, s.defuzzifier, 'defuzzifier')} "
            defuzzifier += "TakagiSugeno"
        lines += [
            "  enabled: true",
            f"  range: {number(universe[0])} {number(universe[1])}",
            "  lock-range: false",
            f"  aggregation: {aggregation}",
            f"  defuzzifier: {defuzzifier}",
            f"  default: {number(default)}",
            "  lock-previous: false",
        ]
        lines += [_term_line(v, t, "output", terms[t.name]) for t in v.terms]
    implication = _inverse(_TNORMS, s.implication, "implication") if mamdani else "none"
    lines += [
        "RuleBlock: rules",
        "  enabled: true",
        f"  conjunction: {_inverse(_TNORMS, s.and_method, 'and_method')}",
        f"  disjunction: {_inverse(_SNORMS, s.or_method, 'or_method')}",
        f"  implication: {implication}",
        "  activation: General",
    ]
    lines += [f"  rule: {_rule_text(r, ins, outs)}" for r in s.rules]
    return "\n".join(lines) + "\n"


def save_fll(system: FuzzySystem, params: Params, path) -> None:
    """Write ``system`` with the parameter values in ``params`` as a fuzzylite ``.fll``.

    The terms and rule weights written are those of ``params`` (tuned values), not the
    system's initial ones; weights are clipped to [0, 1] as ``evaluate`` clips them.
    Each output's default is written as the value ``evaluate`` returns when no rule
    fires, so that fuzzylite returns it too.

    Raises:
        ValueError: naming what the .fll format cannot express; nothing is written.
    """
    write_text(path, dumps(system, params))
