"""Reading a .fll rule: its weight, its premise (``_fll_premise``: as one rule, or
one per conjunction of its disjunctive normal form) and its conclusions."""

from __future__ import annotations

import math

from ..activation import GENERAL
from ..hedges import HEDGES as SUPPORTED_HEDGES
from ..rules import Rule
from ..variable import Variable
from ._fll_format import HEDGES
from ._fll_grammar import _split
from ._fll_premise import PremiseError, conjunctions
from ._fll_variables import _Variables
from .common import carried_hedges, first_repeat, parse_number


class _Rules(_Variables):
    """The rules of the parsed blocks (``and_method`` and ``split_refused`` set by
    the reader from the engine's operators)."""

    and_method = "min"
    split_refused: str | None = None

    def rule(self, line, text, inputs, outputs) -> list[Rule]:
        """The rules of one ``rule:`` line: one, or one per conjunction of the
        premise's disjunctive normal form where fuzzylite's tree of ``and`` / ``or``
        is not one connective over distinct variables (``_fll_premise``)."""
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
        try:
            form = conjunctions(premise)
        except PremiseError as e:
            self.fail(line, str(e))
        by_name = {v.name: v for v in inputs}
        output_names = {v.name: v for v in outputs}
        propositions = {}  # a proposition's words -> its clause, parsed once
        for words in (tuple(p) for c in form for p in c):
            if words not in propositions:
                propositions[words] = self.proposition(
                    line, list(words), by_name, output_names
                )
        consequent, conclusion_hedges = [], []
        for clause in _split(conclusion, "and"):
            var, _, term, qualifiers = self.clause(line, clause, allow_not=False)
            conclusion_hedges.append(qualifiers)
            if var not in output_names:
                self.fail(
                    line,
                    f"no output variable {var!r} (outputs: {', '.join(output_names)})",
                )
            self.check_term(line, output_names[var], term)
            consequent.append((var, term))
        groups = _groups(form, propositions, by_name)
        if len(groups) > 1 and self.split_refused:
            self.fail(
                line,
                "a premise nesting 'and' and 'or' (or naming an input twice in a "
                "disjunction) loads as one rule per conjunction of its disjunctive "
                "normal form, which gives fuzzylite's result only in a Mamdani "
                "engine with disjunction and aggregation Maximum and activation "
                f"General; here: {self.split_refused}",
            )
        rules = []
        for connective, group in groups:
            clauses = [tuple(p) for p in group]
            if connective == "and" and self.and_method == "min":
                clauses = list(dict.fromkeys(clauses))  # min(a, a) = a
            parsed = [propositions[p] for p in clauses]
            twice = _repeats(parsed, by_name)
            if twice:
                self.fail(
                    line,
                    f"the premise names {twice!r} twice in one conjunction "
                    f"({' and '.join(' '.join(p) for p in clauses)}), which one rule "
                    "cannot hold",
                )
            try:
                rules.append(
                    Rule(
                        tuple((var, term, negated) for var, negated, term, _ in parsed),
                        tuple(consequent),
                        connective,
                        weight,
                        tuple(q for *_, q in parsed),
                        carried_hedges(conclusion_hedges),
                    )
                )
            except ValueError as e:
                self.fail(line, str(e))
        return rules

    def proposition(self, line, words, by_name, output_names):
        """``(variable, negated, term, hedges)`` of one proposition of a premise."""
        var, negated, term, qualifiers = self.clause(line, words, allow_not=True)
        if var not in by_name and var not in output_names:
            self.fail(
                line,
                f"no input or output variable {var!r} (inputs: "
                f"{', '.join(by_name)}; outputs: {', '.join(output_names)})",
            )
        # (an output in a premise: fuzzylite's chained engines)
        variable = by_name.get(var) or output_names[var]
        if term is None:  # 'x is any': the hedge on the first term
            if not variable.terms:
                self.fail(line, f"{var!r} has no terms for 'is any'")
            term = variable.term_names[0]
        self.check_term(line, variable, term)
        return var, negated, term, qualifiers

    def clause(self, line, words, allow_not):
        if len(words) < 3 or words[1] != "is":
            self.fail(line, f"expected 'variable is term', got {' '.join(words)!r}")
        var, middle, term = words[0], words[2:-1], words[-1]
        negated = bool(middle) and middle[0] == "not" and allow_not
        qualifiers = tuple(middle[1:] if negated else middle)
        if term == "any" and allow_not:  # 'x is any': any term, always 1
            qualifiers, term = (*qualifiers, "any"), None
        for hedge in qualifiers:
            consequent_only = hedge in ("not", "any")
            if hedge not in SUPPORTED_HEDGES or (consequent_only and not allow_not):
                self.fail(
                    line,
                    f"hedge {hedge!r} in {' '.join(words)!r} is not supported"
                    + (
                        f" (supported: {', '.join(SUPPORTED_HEDGES)})"
                        if allow_not
                        else " in a consequent"
                        if consequent_only
                        else ""
                    ),
                )
        if term in HEDGES:
            self.fail(line, f"hedge {term!r} in {' '.join(words)!r} is not supported")
        return var, negated, term, qualifiers

    def check_term(self, line, variable: Variable, term: str) -> None:
        if term not in variable.term_names:
            self.fail(
                line,
                f"{variable.name!r} has no term {term!r} (terms: "
                f"{', '.join(variable.term_names)})",
            )


def _groups(form, propositions, inputs):
    """``(connective, propositions)`` per rule from a premise's normal form: one
    rule where it is one conjunction, or one disjunction over distinct inputs;
    else one per conjunction."""
    if len(form) == 1:
        return [("and", form[0])]
    if all(len(c) == 1 for c in form):
        terms = [c[0] for c in form]
        if not _repeats([propositions[tuple(p)] for p in terms], inputs):
            return [("or", terms)]
    return [("and", c) for c in form]


def _repeats(clauses, inputs) -> str | None:
    """The first input that two of ``(variable, ...)`` clauses name, if any (an
    output, a chained premise, may be named more than once)."""
    named = [var for var, *_ in clauses if var in inputs]
    k = first_repeat(named)
    return None if k is None else named[k[0]]


def _split_refused(kind, aggregation, methods) -> str | None:
    """Why one rule per conjunction would not give fuzzylite's result (or None)."""
    why = []
    if kind != "mamdani":
        why.append("a Takagi-Sugeno engine (its weighted average counts each rule)")
    if methods.get("or_method", "max") != "max":
        why.append(f"disjunction {methods['or_method']!r}")
    if aggregation != "max":
        why.append(f"aggregation {aggregation!r}")
    if methods.get("activation", GENERAL) != GENERAL:
        why.append(f"activation {methods['activation'].method!r}")
    return ", ".join(why) or None
