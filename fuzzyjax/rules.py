"""Rules such as ``if e_d is ZD and e_theta is ZA then V is SS and omega is ZAV``.

Section 3.2 of the paper.

A ``Rule`` refers to variables and terms by name; ``fuzzyjax.system.FuzzySystem``
checks the names against its variables and compiles the rules into index tables. Rules
come from text (``parse_rule``) or from a table with a term per input
(``rules_from_table``), where ``None`` is "don't care" and ``"not X"`` negates.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

CONNECTIVES = ("and", "or")


@dataclass(frozen=True)
class Rule:
    """One rule.

    Attributes:
        antecedent: ``(variable, term, negated)`` triples; inputs not named are
            "don't care".
        consequent: ``(variable, term)`` pairs; outputs not named get nothing from
            this rule.
        connective: ``"and"`` (the system's t-norm) or ``"or"`` (its s-norm).
        weight: the rule's initial weight in [0, 1] (a traced parameter later).
    """

    antecedent: tuple[tuple[str, str, bool], ...]
    consequent: tuple[tuple[str, str], ...]
    connective: str = "and"
    weight: float = 1.0

    def __post_init__(self):
        object.__setattr__(
            self,
            "antecedent",
            tuple((str(v), str(t), bool(n)) for v, t, n in self.antecedent),
        )
        object.__setattr__(
            self, "consequent", tuple((str(v), str(t)) for v, t in self.consequent)
        )
        object.__setattr__(self, "weight", float(self.weight))
        if self.connective not in CONNECTIVES:
            raise ValueError(
                f"connective must be 'and' or 'or', got {self.connective!r}"
            )
        if not self.antecedent:
            raise ValueError("a rule needs at least one antecedent clause")
        if not self.consequent:
            raise ValueError("a rule needs at least one consequent")
        if not (math.isfinite(self.weight) and 0.0 <= self.weight <= 1.0):
            raise ValueError(f"rule {self}: weight {self.weight} is not in [0, 1]")
        for label, names in (
            ("input", [v for v, _, _ in self.antecedent]),
            ("output", [v for v, _ in self.consequent]),
        ):
            repeated = sorted({n for n in names if names.count(n) > 1})
            if repeated:
                raise ValueError(f"rule {self}: {label} {repeated[0]!r} appears twice")

    def __str__(self) -> str:
        clauses = f" {self.connective} ".join(
            f"{v} is {'not ' if n else ''}{t}" for v, t, n in self.antecedent
        )
        outputs = " and ".join(f"{v} is {t}" for v, t in self.consequent)
        weight = "" if self.weight == 1.0 else f" with {self.weight:g}"
        return f"if {clauses} then {outputs}{weight}"


_CLAUSE = re.compile(r"^\(?\s*(\w+)\s+is\s+(not\s+)?(\w+)\s*\)?$", re.IGNORECASE)


def parse_rule(text: str) -> Rule:
    """Parse ``if A is X [and|or B is [not] Y ...] then C is Z [and ...] [with w]``.

    Keywords are case-insensitive; clauses may be wrapped in parentheses. One rule uses
    one connective throughout (as MATLAB's rules do).

    Raises:
        ValueError: naming the rule text and what could not be read.
    """
    source = " ".join(str(text).split())
    match = re.match(
        r"^if\s+(.+?)\s+then\s+(.+?)(?:\s+with\s+(\S+))?$", source, re.IGNORECASE
    )
    if not match:
        raise ValueError(f"rule {source!r}: expected 'if ... then ... [with w]'")
    premise, conclusion, weight = match.groups()
    words = re.split(r"\s+(and|or)\s+", premise, flags=re.IGNORECASE)
    clauses, joins = words[::2], {w.lower() for w in words[1::2]}
    if len(joins) > 1:
        raise ValueError(
            f"rule {source!r}: mixes 'and' and 'or'; split it into several rules"
        )
    antecedent = []
    for clause in clauses:
        m = _CLAUSE.match(clause.strip())
        if not m:
            raise ValueError(f"rule {source!r}: cannot read clause {clause!r}")
        antecedent.append((m.group(1), m.group(3), m.group(2) is not None))
    consequent = []
    for clause in re.split(r"\s+and\s+", conclusion, flags=re.IGNORECASE):
        m = _CLAUSE.match(clause.strip())
        if not m or m.group(2):
            raise ValueError(f"rule {source!r}: cannot read consequent {clause!r}")
        consequent.append((m.group(1), m.group(3)))
    try:
        w = 1.0 if weight is None else float(weight)
    except ValueError:
        raise ValueError(
            f"rule {source!r}: weight {weight!r} is not a number"
        ) from None
    return Rule(
        tuple(antecedent), tuple(consequent), joins.pop() if joins else "and", w
    )


def rules_from_table(
    input_names, output_names, rows, weights=None, connective: str = "and"
) -> tuple[Rule, ...]:
    """Rules from a table with one row per rule: a term per input, then per output.

    Args:
        input_names: the input variables, in column order.
        output_names: the output variables, in column order after the inputs.
        rows: sequences of ``len(input_names) + len(output_names)`` entries. An input
            entry is a term name, ``"not NAME"`` for its negation, or ``None`` for
            don't care; an output entry is a term name or ``None`` for no consequent.
        weights: optional weight per row.
        connective: ``"and"`` or ``"or"`` for every row.
    """
    input_names, output_names = tuple(input_names), tuple(output_names)
    width = len(input_names) + len(output_names)
    rules = []
    for i, row in enumerate(rows):
        row = tuple(row)
        if len(row) != width:
            raise ValueError(
                f"rule table row {i}: {len(row)} entries, expected {width}"
            )
        antecedent = []
        for name, entry in zip(input_names, row[: len(input_names)], strict=True):
            if entry is None:
                continue
            parts = str(entry).split()
            negated = len(parts) == 2 and parts[0].lower() == "not"
            if len(parts) != (2 if negated else 1):
                raise ValueError(f"rule table row {i}: cannot read {entry!r}")
            antecedent.append((name, parts[-1], negated))
        consequent = [
            (name, entry)
            for name, entry in zip(output_names, row[len(input_names) :], strict=True)
            if entry is not None
        ]
        w = 1.0 if weights is None else weights[i]
        rules.append(Rule(tuple(antecedent), tuple(consequent), connective, w))
    return tuple(rules)
