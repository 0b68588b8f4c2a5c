"""What the ``.fis`` and ``.fll`` readers and writers share.

- ``FormatError``: a ``ValueError`` that names the file, the line and what was expected.
- ``bake``: a system whose terms and rule weights hold the values of a ``Params``, the
  form both writers serialise (a file stores numbers, not a system plus a pytree).
- ``number`` and ``parse_number``: floats as text and back, exactly (shortest repr,
  infinities spelled the way each format wants).
- ``read_source`` / ``write_text``: file access with the path kept for messages.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..system import FuzzySystem, Params
from ..variable import Term, Variable


class FormatError(ValueError):
    """A file that cannot be read (or a system that cannot be written).

    Attributes:
        source: the file (or a label such as ``"<string>"``).
        line: the 1-based line number, or ``None`` when the problem is the whole file.
        reason: what was wrong and what was expected.
    """

    def __init__(self, source, line: int | None, reason: str):
        self.source = str(source)
        self.line = line
        self.reason = reason
        where = self.source if line is None else f"{self.source}, line {line}"
        super().__init__(f"{where}: {reason}")


def number(value: float, inf: str = "inf") -> str:
    """``value`` as the shortest text that reads back to the same float.

    Integral values are written without a fraction (``-180``); infinities as
    ``inf``/``-inf`` or, with ``inf="Inf"``, as ``Inf``/``-Inf`` (MATLAB).
    """
    value = float(value)
    if math.isinf(value):
        return inf if value > 0 else f"-{inf}"
    if math.isnan(value):
        return "nan"
    if value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


def parse_number(text: str) -> float:
    """A float from text; accepts ``inf``, ``Inf``, ``-Inf``, ``nan`` and ``NaN``.

    Raises:
        ValueError: when ``text`` is not a number.
    """
    word = text.strip()
    lowered = word.lower()
    if lowered in ("inf", "+inf", "-inf", "nan", "+nan", "-nan"):
        return float(lowered)
    return float(word)


def bake(system: FuzzySystem, params: Params, fmt: str) -> FuzzySystem:
    """``system`` with the values of ``params`` as its terms' parameters and weights.

    Rule weights are clipped to [0, 1], the weights ``fuzzyjax.evaluate`` applies.

    Raises:
        ValueError: naming the term, when a parameter is NaN or breaks its shape's
            rules (e.g. a triangle whose tuned knots crossed): ``fmt`` says which
            format could not be written.
    """
    system.check_params(params)

    def values(a) -> tuple[float, ...]:
        return tuple(float(v) for v in np.asarray(a, dtype=np.float64).reshape(-1))

    def variables(vs, block, label):
        out = []
        for v in vs:
            terms = []
            for t in v.terms:
                p = values(block[v.name][t.name])
                try:
                    terms.append(Term(t.name, t.shape, p))
                except ValueError as e:
                    raise ValueError(
                        f"cannot write {fmt}: {label} {v.name!r}, term {t.name!r} "
                        f"({t.shape}) has parameters {p}: {e}"
                    ) from None
            out.append(Variable(v.name, v.universe, tuple(terms)))
        return tuple(out)

    weights = np.asarray(params.rule_weights, dtype=np.float64).reshape(-1)
    if np.isnan(weights).any():
        r = int(np.flatnonzero(np.isnan(weights))[0])
        raise ValueError(f"cannot write {fmt}: rule {r + 1} has weight NaN")
    weights = np.clip(weights, 0.0, 1.0)
    rules = tuple(
        replace(rule, weight=float(w))
        for rule, w in zip(system.rules, weights, strict=True)
    )
    return replace(
        system,
        inputs=variables(system.inputs, params.inputs, "input"),
        outputs=variables(system.outputs, params.outputs, "output"),
        rules=rules,
    )


def read_source(path) -> tuple[str, str]:
    """The text of ``path`` and the label errors use for it."""
    p = Path(path)
    return p.read_text(encoding="utf-8"), str(p)


def write_text(path, text: str) -> None:
    """Write ``text`` to ``path`` (UTF-8, ``\\n`` line ends), whole or not at all."""
    p = Path(path)
    tmp = p.with_name(p.name + ".tmp")
    tmp.write_text(text, encoding="utf-8", newline="\n")
    tmp.replace(p)
