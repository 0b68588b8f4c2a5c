"""Linguistic variables: a name, a universe of discourse and named terms (Section 3.1).

These objects are static structure: frozen, hashable and compared by value, so that a
system built from them can be a static argument of ``jax.jit``. The numbers a term is
built with are its *initial* parameters; what an optimiser changes lives in the
parameter pytree (see ``fuzzyjax.system``).

Names are labels, not identifiers: any string (``"far left"``, ``"Neg.Big"``,
``"-200"``, ``"média"``). A term's ``name`` is its key in the parameter pytree and in
rules, so it is unique within its variable; its ``label`` (by default the name) is what
files and plots show, and two terms of one variable may share a label, as MATLAB allows.
``unique_names`` derives the keys the file readers give such terms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import jax.numpy as jnp
import numpy as np

from . import expression
from .membership import FUNCTION, SHAPES, SUGENO_SHAPES


def in_order(values) -> bool:
    """Whether ``values`` are non-decreasing (as an ordered shape's parameters)."""
    return not any(q < p for p, q in zip(values, values[1:], strict=False))


def _numbers(term) -> tuple[float, ...]:
    """A term's parameters as floats, or a ValueError naming the term.

    Piecewise shapes (``ordered``) may use -inf / +inf where the limit is defined (open
    shoulders); every other shape needs finite parameters.
    """
    try:
        return tuple(float(p) for p in term.parameters)
    except (TypeError, ValueError):
        raise ValueError(
            f"term {term.name!r}: parameters {term.parameters!r} must be a sequence "
            "of numbers"
        ) from None


@dataclass(frozen=True)
class Term:
    """A linguistic term: ``Term("ZD", "triangle", (-10.0, 0.0, 10.0))``.

    ``label`` is the name files and plots show (default: ``name``); see the module
    docstring.

    A ``"function"`` term is fuzzylite's Function: ``formula`` is its expression
    (``fuzzyjax.expression``), whose numbers are the parameters (leave
    ``parameters`` empty to take them from the formula; given ones replace them, and
    the formula is kept written with them). As a membership function it reads ``x``
    (its degree clipped to [0, 1]); as a Sugeno consequent, the inputs and the
    outputs before its own.
    """

    name: str
    shape: str
    parameters: tuple[float, ...]
    label: str | None = None
    formula: str | None = None

    def __post_init__(self):
        if not isinstance(self.name, str):
            raise ValueError(f"term name {self.name!r} must be a string")
        if self.label is None:
            object.__setattr__(self, "label", self.name)
        elif not isinstance(self.label, str):
            raise ValueError(
                f"term {self.name!r}: label {self.label!r} is not a string"
            )
        object.__setattr__(self, "parameters", _numbers(self))
        if self.shape == FUNCTION:
            self._check_formula()
        elif self.formula is not None:
            raise ValueError(
                f"term {self.name!r}: a formula is for function terms, not {self.shape}"
            )
        elif self.shape in SHAPES:
            spec = SHAPES[self.shape]
            expected = len(spec.parameters)
            if spec.variadic:
                self._check_points(expected)
            elif len(self.parameters) != expected:
                raise ValueError(
                    f"term {self.name!r}: a {self.shape} takes {expected} parameters "
                    f"{spec.parameters}, got {len(self.parameters)}"
                )
            if any(math.isnan(p) for p in self.parameters):
                raise ValueError(f"term {self.name!r}: parameters contain NaN")
            if not spec.ordered and not spec.variadic:  # (points: _check_points)
                for label, p in zip(spec.parameters, self.parameters, strict=True):
                    # (a Binary's direction may be infinite: fuzzylite's +-inf side)
                    if self.shape == "binary" and label == "direction" and p == p:
                        continue
                    if not math.isfinite(p):
                        raise ValueError(
                            f"term {self.name!r} ({self.shape}): parameter {label} = "
                            f"{p} must be finite"
                        )
            if spec.ordered and not in_order(self.parameters):
                raise ValueError(
                    f"term {self.name!r}: {self.shape} parameters {self.parameters} "
                    "must be non-decreasing"
                )
        elif self.shape in SUGENO_SHAPES:
            if self.shape == "constant" and len(self.parameters) != 1:
                raise ValueError(f"term {self.name!r}: a constant takes 1 parameter")
            if self.shape == "linear" and len(self.parameters) < 1:
                raise ValueError(f"term {self.name!r}: a linear term needs a constant")
            if not all(math.isfinite(p) for p in self.parameters):
                raise ValueError(f"term {self.name!r}: parameters must be finite")
        else:
            known = ", ".join((*SHAPES, *SUGENO_SHAPES, FUNCTION))
            raise ValueError(
                f"term {self.name!r}: unknown shape {self.shape!r} (known: {known})"
            )

    def _check_formula(self) -> None:
        """Parse the formula; its numbers become the parameters (or are replaced by
        given ones), and the formula is written back with them."""
        try:
            e = expression.parse(self.formula)
        except ValueError as err:
            raise ValueError(
                f"term {self.name!r}: formula {self.formula!r}: {err}"
            ) from None
        numbers = self.parameters or e.numbers
        if len(numbers) != len(e.numbers):
            raise ValueError(
                f"term {self.name!r}: formula {self.formula!r} has {len(e.numbers)} "
                f"numbers, got {len(numbers)} parameters"
            )
        if not all(math.isfinite(p) for p in numbers):
            raise ValueError(f"term {self.name!r}: parameters must be finite")
        object.__setattr__(self, "parameters", tuple(numbers))
        object.__setattr__(self, "formula", expression.text(e.tree, numbers))

    @property
    def expression(self) -> expression.Expression:
        """The parsed formula of a function term."""
        return expression.parse(self.formula)

    def _check_points(self, width: int) -> None:
        """A variadic shape (``discrete``): points of ``width`` numbers each, at
        non-decreasing first coordinates."""
        n = len(self.parameters)
        if n == 0 or n % width:
            raise ValueError(
                f"term {self.name!r}: a {self.shape} takes points of {width} numbers "
                f"each, got {n} numbers"
            )
        if not all(math.isfinite(p) for p in self.parameters):
            raise ValueError(f"term {self.name!r}: {self.shape} points must be finite")
        xs = self.parameters[::width]
        if any(b < a for a, b in zip(xs, xs[1:], strict=False)):
            raise ValueError(
                f"term {self.name!r}: {self.shape} points must have non-decreasing "
                f"x, got {xs}"
            )


@dataclass(frozen=True)
class Variable:
    """A linguistic variable with a universe ``(lo, hi)`` and its terms.

    An input may have no terms (its value then reaches only Sugeno ``linear``
    consequents) and a universe of one point (``lo == hi``, as fuzzylite allows);
    ``FuzzySystem`` refuses outputs without terms and Mamdani outputs of one point
    (their grid would have no width).

    Values are not clipped to the universe unless ``lock_range`` is set
    (fuzzylite's ``lock-range: true``): an input is then clipped before anything
    reads it (its terms and Sugeno ``linear`` consequents), an output's value
    (default or kept previous value included) after it is computed. NaN stays NaN.

    ``unit`` (e.g. ``"mm"``) is shown in plot labels; ``.fis`` and ``.fll`` have no
    place for it, so the files do not carry it.
    """

    name: str
    universe: tuple[float, float]
    terms: tuple[Term, ...]
    unit: str = ""
    lock_range: bool = False

    def __post_init__(self):
        if not isinstance(self.name, str):
            raise ValueError(f"variable name {self.name!r} must be a string")
        if not isinstance(self.lock_range, bool):
            raise ValueError(
                f"variable {self.name!r}: lock_range {self.lock_range!r} is not a bool"
            )
        if not isinstance(self.unit, str):
            raise ValueError(
                f"variable {self.name!r}: unit {self.unit!r} is not a string"
            )
        try:
            lo, hi = (float(u) for u in self.universe)
        except (TypeError, ValueError):
            raise ValueError(
                f"variable {self.name!r}: universe must be (lo, hi), two numbers; got "
                f"{self.universe!r}"
            ) from None
        if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
            raise ValueError(
                f"variable {self.name!r}: universe ({lo}, {hi}) needs finite lo <= hi"
            )
        object.__setattr__(self, "universe", (lo, hi))
        if self.terms is None or isinstance(self.terms, (str, Term)):
            raise ValueError(
                f"variable {self.name!r}: terms must be a sequence of Term, got "
                f"{self.terms!r}"
            )
        object.__setattr__(self, "terms", tuple(self.terms))
        for t in self.terms:
            if not isinstance(t, Term):
                raise ValueError(f"variable {self.name!r}: {t!r} is not a Term")
        seen = set()
        for t in self.terms:
            if t.name in seen:
                raise ValueError(
                    f"variable {self.name!r}: duplicate terms [{t.name!r}] (names "
                    "are keys: give such terms distinct names and the same label)"
                )
            seen.add(t.name)

    @property
    def term_names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.terms)

    @property
    def label(self) -> str:
        """The variable's name with its unit, for plot axes: ``"e_d (mm)"``."""
        return f"{self.name} ({self.unit})" if self.unit else self.name

    @cached_property
    def _positions(self) -> dict[str, int]:
        return {t.name: k for k, t in enumerate(self.terms)}

    def term_index(self, name: str) -> int:
        """Position of the term named ``name`` (or, failing that, of the one term
        labelled ``name``), with an error that names the variable and the choices."""
        k = self._positions.get(name)
        if k is not None:
            return k
        names = self.term_names
        labelled = [k for k, t in enumerate(self.terms) if t.label == name]
        if len(labelled) == 1:
            return labelled[0]
        raise ValueError(
            f"variable {self.name!r} has no term {name!r} "
            f"(terms: {', '.join(repr(n) for n in names)})"
        )

    @property
    def midpoint(self) -> float:
        return 0.5 * (self.universe[0] + self.universe[1])


def unique_names(labels) -> tuple[str, ...]:
    """Keys for terms labelled ``labels``: each label itself where it is the first of
    its kind, else ``"label (k)"`` with ``k`` the term's 1-based position (then
    ``"label (k) (k)"`` ... until unused). The readers name duplicated terms so.
    """
    labels = [str(x) for x in labels]
    taken = set()
    first = set()
    out = []
    for k, label in enumerate(labels, start=1):
        key = label
        if label in first or label in taken:
            key = f"{label} ({k})"
            while key in taken or key in labels[k:]:
                key = f"{key} ({k})"
        first.add(label)
        taken.add(key)
        out.append(key)
    return tuple(out)


def locked_in_range(variables, values):
    """``values`` ``(..., len(variables))`` with those of the variables that lock
    their range (``Variable.lock_range``) clipped to it; NaN stays NaN."""
    if not any(v.lock_range for v in variables):
        return values
    lo = np.array([v.universe[0] if v.lock_range else -np.inf for v in variables])
    hi = np.array([v.universe[1] if v.lock_range else np.inf for v in variables])
    return jnp.clip(values, lo.astype(values.dtype), hi.astype(values.dtype))
