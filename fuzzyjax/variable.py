"""Linguistic variables: a name, a universe of discourse and named terms (Section 3.1).

These objects are static structure: frozen, hashable and compared by value, so that a
system built from them can be a static argument of ``jax.jit``. The numbers a term is
built with are its *initial* parameters; what an optimiser changes lives in the
parameter pytree (see ``fuzzyjax.system``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .membership import SHAPES, SUGENO_SHAPES


@dataclass(frozen=True)
class Term:
    """A linguistic term: ``Term("ZD", "triangle", (-10.0, 0.0, 10.0))``."""

    name: str
    shape: str
    parameters: tuple[float, ...]

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ValueError(f"term name {self.name!r} must be an identifier")
        object.__setattr__(self, "parameters", tuple(float(p) for p in self.parameters))
        if self.shape in SHAPES:
            spec = SHAPES[self.shape]
            expected = len(spec.parameters)
            if len(self.parameters) != expected:
                raise ValueError(
                    f"term {self.name!r}: a {self.shape} takes {expected} parameters "
                    f"{spec.parameters}, got {len(self.parameters)}"
                )
            if any(math.isnan(p) for p in self.parameters):
                raise ValueError(f"term {self.name!r}: parameters contain NaN")
            if spec.ordered and any(
                q < p
                for p, q in zip(self.parameters, self.parameters[1:], strict=False)
            ):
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
            known = ", ".join((*SHAPES, *SUGENO_SHAPES))
            raise ValueError(
                f"term {self.name!r}: unknown shape {self.shape!r} (known: {known})"
            )


@dataclass(frozen=True)
class Variable:
    """A linguistic variable with a universe ``(lo, hi)`` and its terms."""

    name: str
    universe: tuple[float, float]
    terms: tuple[Term, ...]

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ValueError(f"variable name {self.name!r} must be an identifier")
        if len(self.universe) != 2:
            raise ValueError(f"variable {self.name!r}: universe must be (lo, hi)")
        lo, hi = (float(u) for u in self.universe)
        if not (math.isfinite(lo) and math.isfinite(hi)) or lo >= hi:
            raise ValueError(
                f"variable {self.name!r}: universe ({lo}, {hi}) needs finite lo < hi"
            )
        object.__setattr__(self, "universe", (lo, hi))
        object.__setattr__(self, "terms", tuple(self.terms))
        if not self.terms:
            raise ValueError(f"variable {self.name!r} has no terms")
        names = [t.name for t in self.terms]
        duplicated = sorted({n for n in names if names.count(n) > 1})
        if duplicated:
            raise ValueError(f"variable {self.name!r}: duplicate terms {duplicated}")

    @property
    def term_names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.terms)

    def term_index(self, name: str) -> int:
        """Position of a term, with an error that names the variable and the choices."""
        try:
            return self.term_names.index(name)
        except ValueError:
            raise ValueError(
                f"variable {self.name!r} has no term {name!r} "
                f"(terms: {', '.join(self.term_names)})"
            ) from None

    @property
    def midpoint(self) -> float:
        return 0.5 * (self.universe[0] + self.universe[1])
