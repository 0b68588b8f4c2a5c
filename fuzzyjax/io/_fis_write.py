"""Writing a ``FuzzySystem`` with its parameters as .fis text (see
``fuzzyjax.io.fis`` for what is refused)."""

from __future__ import annotations

import math

from ..rule_tables import concluded_set
from ..system import FuzzySystem, Params
from ..unordered import UNORDERED
from ._fis_format import (
    _AGG,
    _AND,
    _DEFUZZ,
    _HEDGE_CODES,
    _IMP,
    _MATLAB_NORMS,
    _MFS,
    _OR,
    _SHAPE_TO_MF,
)
from .common import (
    bake,
    maximum_as,
    number,
    write_text,
    written_hedges,
)


def _refuse(reason: str):
    raise ValueError(f"cannot write .fis: {reason}")


def _quoted(text: str, what: str) -> str:
    """``text`` in single quotes, a quote inside doubled (as MATLAB reads it)."""
    bad = [c for c in ("\n", "\r") if c in text]
    if bad:
        _refuse(
            f"{what} {text!r} contains {bad[0]!r}: .fis quotes names in single quotes "
            "on one line"
        )
    return "'" + text.replace("'", "''") + "'"


def _mf_line(k, var, term, label, fuzzylite_mfs) -> str:
    where = f"{label} {var.name!r}, term {term.name!r}"
    mf_name = _SHAPE_TO_MF.get(term.shape)
    if mf_name is None:
        why = (
            " (MATLAB's trimf and trapmf take their vertices in order)"
            if term.shape in UNORDERED.values()
            else ""
        )
        _refuse(f"{where}: shape {term.shape!r} has no .fis membership function{why}")
    mf = _MFS[mf_name]
    if not mf.matlab and not fuzzylite_mfs:
        _refuse(
            f"{where}: {term.shape} would be {mf_name!r}, which MATLAB cannot read "
            "(pass fuzzylite_mfs=True to write fuzzylite's extension)"
        )
    p = term.parameters
    if term.shape in ("triangle", "trapezoid") and not all(map(math.isfinite, p)):
        # An infinite foot makes its flank 1 up to the peak or shoulder: an open
        # shoulder, which MATLAB's trapmf writes with Inf (its trimf with an Inf
        # foot is NaN on that flank).
        a, b, c, d = (p[0], p[1], p[1], p[2]) if len(p) == 3 else p
        if math.isinf(a):
            a = b = -math.inf
        if math.isinf(d):
            c = d = math.inf
        p, mf_name, mf = (a, b, c, d), "trapmf", _MFS["trapmf"]
    elif not all(math.isfinite(x) for x in p) and not (
        term.shape == "binary" and math.isfinite(p[0])  # (a side: +-Inf)
    ):
        _refuse(
            f"{where}: infinite parameters {p}; .fis writes only trapezoid open "
            "shoulders and a binary's direction as Inf"
        )
    values = p if mf.order is None else [None] * len(p)
    if mf.order is not None:
        for ours, theirs in enumerate(mf.order):
            values[theirs] = p[ours]
    text = " ".join(number(x, inf="Inf") for x in values)
    return f"MF{k}={_quoted(term.label, 'term name')}:'{mf_name}',[{text}]"


def _inverse(table: dict, value: str, what: str) -> str:
    for k, v in table.items():
        if v == value:
            return k
    _refuse(f"{what} {value!r} has no .fis name")


def _norm(table: dict, value: str, what: str, fuzzylite: bool) -> str:
    """A norm's .fis name; fuzzylite's names only with ``fuzzylite_mfs=True``."""
    name = _inverse(table, value, what)
    if name not in _MATLAB_NORMS and not fuzzylite:
        _refuse(
            f"{what} {value!r} would be {name!r}, which MATLAB cannot read (pass "
            "fuzzylite_mfs=True to write fuzzylite's extension)"
        )
    return name


def _matlab_method(s: FuzzySystem) -> str:
    """The defuzzifier by MATLAB's name: fuzzylite's leftmost / rightmost maximum
    become som / lom where every output range has one sign."""
    given = {s.defuzzifier_of(o) for o in range(len(s.outputs))}
    if len(given) != 1:
        _refuse(
            f"defuzzifiers {s.defuzzifier} (one per output): .fis has one "
            "defuzzifier for the whole system"
        )
    methods = {maximum_as(s.defuzzifier, v.universe, "absolute") for v in s.outputs}
    if len(methods) != 1 or None in methods:
        _refuse(
            f"defuzzifier {s.defuzzifier!r} (fuzzylite's, by position) differs from "
            "MATLAB's som / lom (by absolute value) on outputs whose ranges hold both "
            "signs or differ in sign"
        )
    return methods.pop()


def dumps(system: FuzzySystem, params: Params, *, fuzzylite_mfs: bool = False) -> str:
    """The .fis text of ``system`` with the values in ``params`` (see ``save_fis``)."""
    return text(system, params, fuzzylite_mfs)


def text(
    system: FuzzySystem,
    params: Params,
    fuzzylite_mfs: bool = False,
    *,
    version: str = "2.0",
    system_lines=(),
    mf_suffix=None,
) -> str:
    """``dumps``, with the [System] lines after DefuzzMethod and each MF line's
    ending (``mf_suffix(label, variable name, MF index)``) of a type-2 file."""
    s = bake(system, params, ".fis")
    for v, d, value in zip(
        s.outputs,
        s.defaults or (None,) * len(s.outputs),
        s.default_values(),
        strict=True,
    ):
        if d is not None and value != v.midpoint:
            _refuse(
                f"output {v.name!r} has default {value:g} where no rule fires; .fis "
                f"has no default (MATLAB returns the range midpoint {v.midpoint:g})"
            )
    locked = [v.name for v in (*s.inputs, *s.outputs) if v.lock_range]
    if locked:
        _refuse(
            f"variable {locked[0]!r} locks its range (lock_range: its values are "
            "clipped to it); .fis has no such setting, and MATLAB does not clip"
        )
    if s.is_stateful:
        _refuse(
            "lock_previous (an output keeping its previous value where no rule "
            "fires): .fis systems have no state"
        )
    chained = [r for r, c in enumerate(s.chained_clauses) if c]
    if chained:
        _refuse(
            f"rule {chained[0] + 1} reads an output in its premise (a chained engine); "
            ".fis rules read inputs only"
        )
    if s.activation.method != "general":
        _refuse(
            f"activation {s.activation.method!r}: .fis has no activation methods "
            "(every rule fires)"
        )
    if s.kind == "mamdani" and isinstance(s.resolution, tuple):
        _refuse(
            f"resolutions {s.resolution} (one per output): .fis has one output "
            "grid for the whole system"
        )
    lines = []
    if s.kind == "mamdani":
        lines.append(f"% fuzzyjax: resolution={s.resolution} grid={s.grid}")
    lines += [
        "[System]",
        f"Name={_quoted(s.name, 'system name')}",
        f"Type='{s.kind}'",
        f"Version={version}",
        f"NumInputs={len(s.inputs)}",
        f"NumOutputs={len(s.outputs)}",
        f"NumRules={len(s.rules)}",
        f"AndMethod='{_norm(_AND, s.and_method, 'and_method', fuzzylite_mfs)}'",
        f"OrMethod='{_norm(_OR, s.or_method, 'or_method', fuzzylite_mfs)}'",
        f"ImpMethod='{_norm(_IMP, s.implication, 'implication', fuzzylite_mfs)}'",
        f"AggMethod='{_norm(_AGG, s.aggregation, 'aggregation', fuzzylite_mfs)}'",
        f"DefuzzMethod='{_inverse(_DEFUZZ[s.kind], _matlab_method(s), 'defuzzifier')}'",
        *system_lines,
    ]
    for label, variables in (("Input", s.inputs), ("Output", s.outputs)):
        for i, v in enumerate(variables, start=1):
            lo, hi = v.universe
            lines += [
                "",
                f"[{label}{i}]",
                f"Name={_quoted(v.name, 'variable name')}",
                f"Range=[{number(lo)} {number(hi)}]",
                f"NumMFs={len(v.terms)}",
            ]
            lines += [
                _mf_line(k, v, t, label.lower(), fuzzylite_mfs)
                + (mf_suffix(label, v.name, k) if mf_suffix else "")
                for k, t in enumerate(v.terms, start=1)
            ]
    lines += ["", "[Rules]"]
    tables = s.tables
    inputs = {v.name: i for i, v in enumerate(s.inputs)}
    outputs = {v.name: o for o, v in enumerate(s.outputs)}
    for r, rule in enumerate(s.rules):
        ins = [
            0 if k < 0 else (-(k + 1) if neg else k + 1)
            for k, neg in zip(tables.antecedent[r], tables.negated[r], strict=True)
        ]
        outs = [  # (a complemented set: MATLAB's negative index)
            0 if k < 0 else (-1 if c else 1) * (j + 1)
            for v, k in zip(s.outputs, tables.consequent[r], strict=True)
            for j, c in [concluded_set(v, k)]
        ]
        ins, outs = [str(k) for k in ins], [str(k) for k in outs]
        for k, (v, _, _) in enumerate(rule.antecedent):
            if rule.clause_hedges(k):
                i = inputs[v]
                ins[i] = _hedged_index(
                    rule, ins[i], rule.clause_hedges(k), fuzzylite_mfs
                )
        by_output = sorted(
            range(len(rule.consequent)), key=lambda k: outputs[rule.consequent[k][0]]
        )
        try:  # (the reader carries hedges in the order of the outputs)
            carried = written_hedges(rule, by_output)
        except ValueError as e:
            _refuse(str(e))
        for k, h in carried:
            if h:
                o = outputs[rule.consequent[k][0]]
                outs[o] = _hedged_index(rule, outs[o], h, fuzzylite_mfs)
        lines.append(
            f"{' '.join(ins)}, {' '.join(outs)} "
            f"({number(rule.weight)}) : {2 if rule.connective == 'or' else 1}"
        )
    return "\n".join(lines) + "\n"


def _hedged_index(rule, index: str, hedges, fuzzylite: bool) -> str:
    """``index`` with fuzzylite's code of ``hedges`` as its fraction (``-2.3``)."""
    if not fuzzylite:
        _refuse(
            f"rule {rule}: hedges are fuzzylite's extension, which MATLAB cannot read "
            "(pass fuzzylite_mfs=True to write it)"
        )
    codes = {h: c for c, h in _HEDGE_CODES.items()}
    if tuple(hedges) not in codes:
        _refuse(
            f"rule {rule}: hedges {' '.join(hedges)!r} have no .fis code (fuzzylite "
            f"codes {', '.join(' '.join(h) for h in codes)})"
        )
    k = int(index)
    return f"{'-' if k < 0 else ''}{abs(k) + codes[tuple(hedges)]:.2f}"


def save_fis(
    system: FuzzySystem, params: Params, path, *, fuzzylite_mfs: bool = False
) -> None:
    """Write ``system`` with the parameter values in ``params`` as a MATLAB ``.fis``.

    The terms and rule weights written are those of ``params`` (tuned values), not the
    system's initial ones; weights are clipped to [0, 1] as ``evaluate`` clips them.

    Args:
        system: the structure.
        params: its parameters.
        path: the file to write (replaced whole, never half-written).
        fuzzylite_mfs: also write what only fuzzylite reads in a .fis: shapes
            (rectangle, ramp, cosine, spike, concave, discrete), norms and hedges
            (see ``fuzzyjax.io.fis``); MATLAB cannot read such a file.

    Raises:
        ValueError: naming what the .fis format cannot express (see the module
            docstring); nothing is written then.
    """
    write_text(path, dumps(system, params, fuzzylite_mfs=fuzzylite_mfs))
