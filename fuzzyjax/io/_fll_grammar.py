"""Tokenising and grammar of .fll text: blocks, ``key: value`` lines, comments
(and the ``# fuzzyjax:`` ones), booleans, numbers and ranges; every error names the
file and the line."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

from ._fll_format import _GRID_COMMENT, _KEYS, _OPTION
from .common import (
    FormatError,
    lines,
    parse_number,
)


@dataclass
class _Block:
    kind: str  # a key of _KEYS
    name: str
    line: int
    keys: dict = field(default_factory=dict)  # key -> (value, line)
    terms: list = field(default_factory=list)  # (line, text after 'term:', options)
    rules: list = field(default_factory=list)  # (line, text after 'rule:')
    options: dict = field(default_factory=dict)  # from a '# fuzzyjax:' comment


class _Grammar:
    """Splits one .fll text into blocks; every error names ``source`` and a line."""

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
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            self.fail(line, f"range needs finite lo <= hi, got {value!r}")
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
