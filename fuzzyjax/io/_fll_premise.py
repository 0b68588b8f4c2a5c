"""A .fll rule's premise as fuzzylite reads it, and its disjunctive normal form.

fuzzylite parses a premise into a tree of ``and`` / ``or`` over propositions
(``variable is [hedges] term``), ``and`` binding tighter than ``or``, both
left-associative, parentheses grouping (its ``Function::toPostfix`` precedences).
``conjunctions`` returns the tree's disjunctive normal form: a list of
conjunctions, each a list of propositions (their words), so that the premise is
``c1 or c2 or ...`` with ``ci = p1 and p2 and ...``.

The normal form has the tree's value whenever the disjunction is the maximum: any
t-norm ``T`` is nondecreasing in each argument, so ``T(max(a, b), c) = max(T(a, c),
T(b, c))``. A Mamdani engine whose disjunction and aggregation are both the maximum
(and whose rules all fire, fuzzylite's General activation) then gives the same
output with one rule per conjunction: the implication and the conclusion's hedges
(other than ``not``) are nondecreasing in the activation too, so the maximum over
the conjunctions moves out through them into the aggregation.
"""

from __future__ import annotations

# More conjunctions than this from one rule is refused (the normal form of a
# conjunction of n disjunctions of two has 2^n of them), and so are parentheses
# nested deeper than MAX_DEPTH (a PremiseError, not a recursion error).
MAX_CONJUNCTIONS = 256
MAX_DEPTH = 64


class PremiseError(ValueError):
    """A premise that does not parse (the reason, without the file and line)."""


def conjunctions(words: list[str]) -> list[list[list[str]]]:
    """The disjunctive normal form of a premise's words (``(`` and ``)`` as words
    of their own): conjunctions of propositions, in the premise's order."""
    parser = _Parser(words)
    form = parser.disjunction()
    if parser.at < len(words):
        raise PremiseError(f"unexpected {words[parser.at]!r} in the rule's premise")
    return form


class _Parser:
    def __init__(self, words):
        self.words, self.at, self.depth = words, 0, 0

    def peek(self):
        return self.words[self.at] if self.at < len(self.words) else None

    def disjunction(self):
        form = self.conjunction()
        while self.peek() == "or":
            self.at += 1
            form = form + self.conjunction()
            if len(form) > MAX_CONJUNCTIONS:
                raise PremiseError(_TOO_MANY)
        return form

    def conjunction(self):
        form = self.operand()
        while self.peek() == "and":
            self.at += 1
            right = self.operand()
            if len(form) * len(right) > MAX_CONJUNCTIONS:
                raise PremiseError(_TOO_MANY)
            form = [a + b for a in form for b in right]
        return form

    def operand(self):
        word = self.peek()
        if word == "(":
            self.at, self.depth = self.at + 1, self.depth + 1
            if self.depth > MAX_DEPTH:
                raise PremiseError(
                    f"parentheses nested deeper than {MAX_DEPTH} in the rule's premise"
                )
            form = self.disjunction()
            if self.peek() != ")":
                raise PremiseError("unbalanced parentheses in the rule's premise")
            self.at, self.depth = self.at + 1, self.depth - 1
            return form
        proposition = []
        while self.peek() not in (None, "and", "or", "(", ")"):
            proposition.append(self.peek())
            self.at += 1
        if not proposition:
            found = "the end of the premise" if word is None else repr(word)
            raise PremiseError(f"expected a proposition, found {found}")
        return [[proposition]]


_TOO_MANY = (
    f"the premise's disjunctive normal form has more than {MAX_CONJUNCTIONS} "
    "conjunctions"
)
