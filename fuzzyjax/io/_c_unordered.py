"""fuzzylite's Triangle and Trapezoid with vertices in any order
(``fuzzyjax.unordered``) as C expressions: the same branches, in the same order, each
flank written as the ordered shapes' (``_c_terms``)."""

from __future__ import annotations


def expression(terms, shape: str, p, x: str) -> str:
    """The degree of ``x`` in an ``unordered_triangle`` ``(a, b, c)`` or
    ``unordered_trapezoid`` ``(a, b, c, d)`` with parameters ``p``; ``terms`` is the
    ``_c_terms`` writer."""
    lit = terms.lit
    zero, one = lit(0), lit(1)
    a, b, *top, end = p  # the triangle's fall starts at b, the trapezoid's at c
    fall_from = top[0] if top else b
    # The rise is taken only on [a, b), so where a < b; the fall only on (start, end],
    # so where start < end. Elsewhere the branch is never reached.
    rise = terms.rise(x, a, b) if a < b else zero
    fall = terms.fall(x, fall_from, end) if fall_from < end else zero
    if top:
        inside = f"{x} < {lit(b)} ? {rise} : ({x} <= {lit(top[0])} ? {one} : {fall})"
    else:
        inside = f"{x} == {lit(b)} ? {one} : ({x} < {lit(b)} ? {rise} : {fall})"
    return f"(({x} < {lit(a)} || {x} > {lit(end)}) ? {zero} : ({inside}))"
