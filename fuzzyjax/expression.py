"""fuzzylite's Function terms: a small expression language, parsed once into a static
tree and evaluated as JAX operations (never through ``eval``).

Grammar: numbers (``2``, ``0.5``, ``.5``, ``1e-3``), names (``[A-Za-z_][A-Za-z0-9_]*``),
``+ - * / % ^ **``, unary ``-`` and ``+``, parentheses, and calls of fuzzylite's
functions (``FUNCTIONS``; ``pi`` with or without ``()``); fuzzylite's ``.-``, ``~``
and ``.+`` are read as unary minus and plus. Precedence, highest first:
``^`` / ``**`` (right-associative), unary minus and plus, ``* / %``, ``+ -`` (so
``-2^2`` is -4 and ``2^-1`` is 0.5, as in mathematics).

The numbers of an expression are its parameters (traced, tunable); the tree refers to
them by position. ``evaluate`` computes a tree in JAX; ``evaluate_python`` computes the
same tree, with the same guards, with Python floats (the reference in the tests).

Evaluation: ``fuzzyjax.expression_ops.evaluate`` (guarded, never NaN).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache

MAX_DEPTH = 64  # deeper nesting is refused (a ValueError, not a recursion error)


@dataclass(frozen=True)
class Number:
    index: int  # position in the expression's parameters


@dataclass(frozen=True)
class Name:
    name: str


@dataclass(frozen=True)
class Call:
    function: str  # an operator ("+", "neg", ...) or a name in FUNCTIONS
    arguments: tuple


# name -> arity
FUNCTIONS = {
    "abs": 1, "fabs": 1, "acos": 1, "acosh": 1, "asin": 1, "asinh": 1, "atan": 1,
    "atanh": 1, "ceil": 1, "cos": 1, "cosh": 1, "exp": 1, "floor": 1, "log": 1,
    "log10": 1, "log1p": 1, "round": 1, "sin": 1, "sinh": 1, "sqrt": 1, "tan": 1,
    "tanh": 1, "atan2": 2, "fmod": 2, "max": 2, "min": 2, "pow": 2, "eq": 2, "neq": 2,
    "gt": 2, "ge": 2, "lt": 2, "le": 2, "pi": 0,
}  # fmt: skip
BINARY = {"+": "add", "-": "sub", "*": "mul", "/": "div", "%": "fmod", "^": "pow"}

_TOKEN = re.compile(
    r"\s*(?:(?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_]*)|(?P<op>\*\*|\.-|\.\+|[-+~*/%^(),]))"
)


@dataclass(frozen=True)
class Expression:
    """A parsed expression: its tree, its numbers (in order) and the names it reads."""

    tree: object
    numbers: tuple[float, ...]
    names: tuple[str, ...]


class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.tokens = self._tokens(text)
        self.k = 0
        self.numbers: list[float] = []
        self.depths: dict[int, int] = {}

    def call(self, function, arguments):
        """A ``Call`` node, refused where the tree would grow deeper than
        ``MAX_DEPTH`` (long chains as well as nesting)."""
        depth = 1 + max((self.depths.get(id(a), 0) for a in arguments), default=0)
        if depth > MAX_DEPTH:
            raise ValueError(f"the expression is deeper than {MAX_DEPTH} operations")
        node = Call(function, tuple(arguments))
        self.depths[id(node)] = depth
        return node

    @staticmethod
    def _tokens(text):
        tokens, at = [], 0
        while True:
            while at < len(text) and text[at].isspace():
                at += 1
            if at == len(text):
                return tokens
            m = _TOKEN.match(text, at)
            if not m or m.end() == at:
                raise ValueError(f"unexpected {text[at]!r} at character {at + 1}")
            kind = m.lastgroup
            tokens.append((kind, m.group(kind), at))
            at = m.end()

    def peek(self):
        return self.tokens[self.k] if self.k < len(self.tokens) else (None, None, None)

    def fail(self, what):
        kind, value, at = self.peek()
        found = "the end" if kind is None else f"{value!r} at character {at + 1}"
        raise ValueError(f"expected {what}, found {found}")

    def take(self, op):
        if self.peek()[:2] != ("op", op):
            self.fail(repr(op))
        self.k += 1

    def parse(self):
        if not self.tokens:
            raise ValueError("the expression is empty")
        tree = self.sum(0)
        if self.k != len(self.tokens):
            self.fail("an operator or the end")
        return tree

    def sum(self, depth):
        left = self.product(depth)
        while self.peek()[:2] in (("op", "+"), ("op", "-")):
            op = self.peek()[1]
            self.k += 1
            left = self.call(BINARY[op], (left, self.product(depth)))
        return left

    def product(self, depth):
        left = self.unary(depth)
        while self.peek()[:2] in (("op", "*"), ("op", "/"), ("op", "%")):
            op = self.peek()[1]
            self.k += 1
            left = self.call(BINARY[op], (left, self.unary(depth)))
        return left

    def unary(self, depth):
        if depth > MAX_DEPTH:
            raise ValueError(f"the expression nests deeper than {MAX_DEPTH} levels")
        if self.peek()[:2] in (("op", "-"), ("op", ".-"), ("op", "~")):
            self.k += 1
            after = self.tokens[self.k + 1 : self.k + 2]
            if self.peek()[0] == "number" and not (
                after and after[0][:2] in (("op", "^"), ("op", "**"))
            ):  # a negative number (not a power's base: -2^2 is -(2^2))
                return self.atom(depth, sign=-1.0)
            return self.call("neg", (self.unary(depth + 1),))
        if self.peek()[:2] in (("op", "+"), ("op", ".+")):
            self.k += 1
            return self.unary(depth + 1)
        return self.power(depth)

    def power(self, depth):
        base = self.atom(depth)
        if self.peek()[:2] in (("op", "^"), ("op", "**")):
            self.k += 1
            return self.call("pow", (base, self.unary(depth + 1)))  # right-assoc.
        return base

    def atom(self, depth, sign=1.0):
        kind, value, _ = self.peek()
        if kind == "number":
            self.k += 1
            number = sign * float(value)
            if not math.isfinite(number):
                raise ValueError(f"number {value!r} is not finite")
            self.numbers.append(number)
            return Number(len(self.numbers) - 1)
        if kind == "name":
            self.k += 1
            if value not in FUNCTIONS:
                if self.peek()[:2] == ("op", "("):
                    raise ValueError(
                        f"unknown function {value!r} (functions: "
                        f"{', '.join(sorted(FUNCTIONS))})"
                    )
                return Name(value)
            arity = FUNCTIONS[value]
            if arity == 0:
                if self.peek()[:2] == ("op", "("):
                    self.k += 1
                    self.take(")")
                return self.call(value, ())
            if self.peek()[:2] != ("op", "("):
                self.fail(f"'(' after the function {value!r}")
            self.k += 1
            arguments = [self.sum(depth + 1)]
            for _ in range(arity - 1):
                self.take(",")
                arguments.append(self.sum(depth + 1))
            if self.peek()[:2] == ("op", ","):
                raise ValueError(f"{value!r} takes {arity} argument(s)")
            self.take(")")
            return self.call(value, arguments)
        if (kind, value) == ("op", "("):
            self.k += 1
            inner = self.sum(depth + 1)
            self.take(")")
            return inner
        self.fail("a number, a name, '(' or '-'")


def _names(tree, found):
    if isinstance(tree, Name) and tree.name not in found:
        found.append(tree.name)
    elif isinstance(tree, Call):
        for a in tree.arguments:
            _names(a, found)
    return found


@lru_cache(maxsize=4096)
def parse(text: str) -> Expression:
    """The expression of ``text``; a ``ValueError`` says what and where otherwise."""
    if not isinstance(text, str):
        raise ValueError(f"an expression must be a string, got {text!r}")
    parser = _Parser(text)
    tree = parser.parse()
    return Expression(tree, tuple(parser.numbers), tuple(_names(tree, [])))


_PRECEDENCE = {"add": 1, "sub": 1, "mul": 2, "div": 2, "fmod": 2, "neg": 3, "pow": 4}
_SYMBOL = {v: k for k, v in BINARY.items()}


def rename(tree, names: dict):
    """The tree with its names replaced through ``names`` (others kept)."""
    if isinstance(tree, Name):
        return Name(names.get(tree.name, tree.name))
    if isinstance(tree, Call):
        return Call(tree.function, tuple(rename(a, names) for a in tree.arguments))
    return tree


def text(tree, numbers, minus: str = "-") -> str:
    """The expression written back, with ``numbers`` in its number slots (parsing the
    result gives the same tree). ``minus``: the unary minus, ``".-"`` for fuzzylite,
    whose parser reads ``-`` as subtraction only."""

    def write(node, parent=0, right=False):
        if isinstance(node, Number):
            value = float(numbers[node.index])
            s = repr(value) if math.isfinite(value) else "0.0"
            if s.startswith("-"):
                return f"({minus}{s[1:]})"
            return s
        if isinstance(node, Name):
            return node.name
        f, args = node.function, node.arguments
        if f in _PRECEDENCE:
            p = _PRECEDENCE[f]
            if f == "neg":
                inner = write(args[0], p)
                # (-(2.0), not -2.0, which reads back as the number -2.0)
                s = (
                    f"{minus}({inner})"
                    if isinstance(args[0], Number)
                    else f"{minus}{inner}"
                )
            else:
                left = write(args[0], p + (f == "pow"))
                s = f"{left} {_SYMBOL[f]} {write(args[1], p, right=True)}"
            # (a left-associative operator's right operand of equal precedence, and
            # a power's base, need parentheses)
            tight = parent > p or (right and parent == p and f != "pow")
            return f"({s})" if tight else s
        return f"{f}({', '.join(write(a) for a in args)})"

    return write(tree)
