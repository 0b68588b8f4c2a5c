"""Mapping .fll variable blocks to ``Variable``s: terms, defuzzifiers, defaults,
the end-point grid a ``# fuzzyjax:`` comment restores, and the kept names."""

from __future__ import annotations

import math
from dataclasses import replace

from ..membership import FUNCTION
from ..unordered import UNORDERED
from ..variable import Term, Variable, in_order, unique_names
from ._fll_format import (
    _INTEGRAL,
    _TERMS,
    _WEIGHTED,
    DEFAULT_RESOLUTION,
    _widen,
)
from ._fll_grammar import _Block, _Grammar
from .common import (
    parse_number,
)


class _Variables(_Grammar):
    """Variables and terms of the parsed blocks."""

    def variable(self, block: _Block, label: str, kind: str, n_inputs: int) -> Variable:
        name = block.name
        if not name or any(c.isspace() or c in "()" for c in name):
            self.fail(
                block.line,
                f"variable name {name!r} must be one word (no spaces or parentheses)",
            )
        if not self.boolean(block, "enabled", True):
            self.fail(block.keys["enabled"][1], f"disabled {label} {name!r}")
        lock_range = self.boolean(block, "lock-range", False)
        universe = self.universe(block)
        if not block.terms and label == "output":
            self.fail(block.line, f"{label} {name!r} has no terms")
        terms = [
            self.term(line, text, name, label, kind, n_inputs)
            for line, text, _ in block.terms
        ]
        # fuzzylite keeps two terms of one name, and a rule naming it finds the
        # first: the later one keeps the name as its label under a key of its own
        # (variable.unique_names), so the rules' names select the first.
        keys = unique_names(t.name for t in terms)
        terms = [
            t if k == t.name else replace(t, name=k, label=t.name)
            for k, t in zip(keys, terms, strict=True)
        ]
        return Variable(name, universe, tuple(terms), lock_range=lock_range)

    def function_names(self, in_blocks, inputs, out_blocks, outputs, kind):
        """Refuse, with the term's line, a Function reading a name it cannot: a
        membership function reads ``x``, a Takagi-Sugeno consequent the inputs and
        the outputs before its own."""
        names = [v.name for v in inputs]
        for label, blocks, variables in (
            ("input", in_blocks, inputs),
            ("output", out_blocks, outputs),
        ):
            for b, v in zip(blocks, variables, strict=True):
                for (line, _, _), t in zip(b.terms, v.terms, strict=True):
                    if t.shape != FUNCTION:
                        continue
                    consequent = label == "output" and kind == "sugeno"
                    readable = names if consequent else ["x"]
                    unknown = [n for n in t.expression.names if n not in readable]
                    if unknown:
                        self.fail(
                            line,
                            f"term {t.name!r} of {v.name!r}: the Function reads "
                            f"{unknown[0]!r}, which is not "
                            + (
                                "an input or an output before this one (inputs "
                                "and outputs before it: " + ", ".join(readable) + ")"
                                if consequent
                                else "'x' (a Function membership term reads x only)"
                            ),
                        )
                if label == "output":
                    names.append(v.name)

    def originals(self, block: _Block, v: Variable):
        """``v`` with the names and labels a ``# fuzzyjax:`` comment kept, and the
        map from the file's term names to the terms' names."""
        renamed = {}
        terms = []
        for t, (_, _, options) in zip(v.terms, block.terms, strict=True):
            name = options.get("name", t.name)
            label = options.get("label", name if "name" in options else t.label)
            terms.append(replace(t, name=name, label=label))
            renamed[t.name] = name
        try:
            v = replace(v, name=block.options.get("name", v.name), terms=tuple(terms))
        except ValueError as e:
            self.fail(block.line, f"the names a '# fuzzyjax:' comment gives: {e}")
        return v, renamed

    def term(self, line, text, var, label, kind, n_inputs) -> Term:
        words = text.split()
        if len(words) < 2:
            self.fail(line, f"expected 'term: name Type parameters', got {text!r}")
        name, type_ = words[0], words[1]
        if type_ == "Function":
            formula = text.split(None, 2)[2] if len(words) > 2 else ""
            try:
                return Term(name, FUNCTION, (), formula=formula)
            except ValueError as e:
                self.fail(line, f"{var!r}: {e}")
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
        if shape == "discrete":  # x y pairs, then an optional height
            expected = max(2, len(params) - len(params) % 2)
        if not sugeno_term and len(params) == expected + 1:
            height = params.pop()
            if height != 1.0:
                self.fail(
                    line, f"term {name!r}: height {height:g} (only 1) is not supported"
                )
        if len(params) != expected:
            what = (
                "x y pairs (at least one)"
                if shape == "discrete"
                else f"one coefficient per input ({n_inputs}), then a constant"
                if order is None
                else f"{expected} parameters"
            )
            self.fail(
                line,
                f"term {name!r} of {var!r}: {type_} takes {what}, got {len(params)}",
            )
        ours = params if order is None else [params[i] for i in order]
        if shape in UNORDERED and not in_order(ours):
            shape = UNORDERED[shape]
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
            method = _INTEGRAL[name]
            if (
                method == "middle_of_first_maximum"
                and block.options.get("defuzzifier") == "mom"
            ):  # (save_fll's note: MATLAB's mean of all maximum points)
                method = "mom"
            return "mamdani", method, resolution, line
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
