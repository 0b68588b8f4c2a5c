"""The C text of an exported system: fuzzification, rule firing, implication,
aggregation and defuzzification, in the order of operations of ``fj.evaluate``.

The inputs are fuzzified in C (``_c_terms``); the outputs are implied, aggregated
and defuzzified on constant tables (``_c_outputs``).
"""

from __future__ import annotations

import numpy as np

from .. import firing, log_firing
from ..sugeno import linear_input_bound
from . import _c_names as names
from ._c_log_firing import LogFiringWriter
from ._c_norms import activation_lines
from ._c_outputs import OutputWriter, values
from ._c_terms import CType, TermWriter, helper_code
from ._c_underflow import UnderflowWriter


class Writer(OutputWriter, LogFiringWriter, UnderflowWriter):
    """Builds the header and the source of one system."""

    def __init__(self, system, params, prefix, ctype: CType, units, sampled_sets):
        self.s, self.p, self.prefix, self.t = system, params, prefix, ctype
        self.units = units or {}
        self.sampled = sampled_sets  # per output: (grid, {term: samples}, relative)
        self.terms = TermWriter(ctype)
        self.in_ids = names.identifiers(v.name for v in system.inputs)
        self.out_ids = names.identifiers(v.name for v in system.outputs)

    def lit(self, v) -> str:
        return self.t.literal(v)

    def locked(self, v, value: str) -> str:
        """``value`` clipped to ``v``'s range where ``v`` locks it
        (``Variable.lock_range``); NaN stays NaN."""
        if not v.lock_range:
            return value
        lo, hi = (self.lit(u) for u in v.universe)
        return f"({value} < {lo} ? {lo} : ({value} > {hi} ? {hi} : {value}))"

    # ------------------------------------------------------------ header
    def _describe(self, v, index) -> str:
        unit = self.units.get(v.name, v.unit)
        lo, hi = v.universe
        text = f"{names.comment(v.name)} on [{lo:g}, {hi:g}]"
        if unit:
            text += f" {names.comment(unit)}"
        if not v.terms:  # (an input that only linear consequents read)
            return f"{text}; no terms"
        labels = ", ".join(t.label for t in v.terms)
        return f"{text}; terms {names.comment(labels)}"

    def header(self) -> str:
        s, P, T = self.s, self.prefix, self.t.name
        guard = f"FUZZYJAX_{P}_H"
        lines = [
            f"/* {P}: the fuzzy system {names.comment(s.name)}, exported by fuzzyjax.",
            f" * {s.kind}, {len(s.inputs)} inputs, {len(s.outputs)} outputs, "
            f"{s.n_rules} rules.",
            " * Reentrant, no dynamic memory, no writable globals. An input outside",
            " * its universe is evaluated as it is (as in fuzzyjax); a NaN input",
            " * matches no term, not even a negated one, so the rules that test it do",
            " * not fire (with OR their other clauses still can); where no rule fires",
            " * an output takes its default. The outputs are never NaN. */",
            f"#ifndef {guard}",
            f"#define {guard}",
            "",
            "#ifdef __cplusplus",
            'extern "C" {',
            "#endif",
            "",
            f"#define {P}_N_INPUTS {len(s.inputs)}",
            f"#define {P}_N_OUTPUTS {len(s.outputs)}",
            f"#define {P}_N_RULES {s.n_rules}",
            "",
            "/* Inputs: the order of in[]. */",
        ]
        for i, (v, ident) in enumerate(zip(s.inputs, self.in_ids, strict=True)):
            lines.append(f"#define {P}_IN_{ident} {i} /* {self._describe(v, i)} */")
        lines.append("/* Outputs: the order of out[]. */")
        for o, (v, ident) in enumerate(zip(s.outputs, self.out_ids, strict=True)):
            default = s.default_values()[o]
            lines.append(
                f"#define {P}_OUT_{ident} {o} /* {self._describe(v, o)}; "
                f"default {default:g} */"
            )
        lines += [
            "",
            "/* The crisp outputs at the crisp inputs. */",
            f"void {P}_evaluate(const {T} in[{P}_N_INPUTS], {T} out[{P}_N_OUTPUTS]);",
            "",
            "/* Each rule's weighted firing strength, in rule order. */",
            f"void {P}_firing_strengths(const {T} in[{P}_N_INPUTS],",
            f"    {T} strength[{P}_N_RULES]);",
            "",
            "#ifdef __cplusplus",
            "}",
            "#endif",
            "",
            f"#endif /* {guard} */",
            "",
        ]
        return "\n".join(lines)

    # ------------------------------------------------------------ firing
    def _fuzzify(self, every_missing: bool = False) -> list[str]:
        """Declare and compute ``mu<i>[k]``, the degree of input ``i`` in each term
        the rules use, and ``missing<i>`` (whether it is NaN) where a negated clause
        needs it (or ``every_missing``)."""
        s, tables, T = self.s, self.s.tables, self.t.name
        lines = []
        used_terms = [
            sorted({int(k) for k in col if k >= 0}) for col in tables.antecedent.T
        ]
        for i, v in enumerate(s.inputs):
            if not used_terms[i]:
                continue
            block = values(self.p.inputs[v.name], self.t.np)
            lines += [
                f"    /* {names.comment(v.name)} */",
                f"    {T} mu{i}[{len(v.terms)}];",
            ]
            hedged_here = any(j == i for _, j in firing.clause_keys(s)[0])
            if every_missing or tables.negated[:, i].any() or hedged_here:
                lines.append(f"    const int missing{i} = in[{i}] != in[{i}];")
            lines += [
                "    {",
                f"        const {T} x = fj_input({self.locked(v, f'in[{i}]')});",
                "        if (x != x) {",
            ]
            lines += [f"            mu{i}[{k}] = {self.lit(0)};" for k in used_terms[i]]
            lines.append("        } else {")
            for k in used_terms[i]:
                t = v.terms[k]
                expr = self.terms.expression(t.shape, block[t.name], "x")
                lines.append(
                    f"            mu{i}[{k}] = {expr}; /* {names.comment(t.label)} */"
                )
            lines += ["        }", "    }"]
        return lines

    def _firing_body(self) -> list[str]:
        s, tables = self.s, self.s.tables
        lines = self._fuzzify()
        weights = np.clip(np.asarray(self.p.rule_weights, self.t.np), 0, 1)
        hedged = firing.clause_keys(s)[0]
        for r, rule in enumerate(s.rules):
            lines.append(f"    /* {r + 1}. {names.comment(rule)} */")
            clauses = []
            for i, k in enumerate(tables.antecedent[r]):
                if k < 0:
                    continue
                m = f"mu{i}[{k}]"
                if (r, i) in hedged:  # a NaN input matches nothing, hedged or not
                    m = self.hedged(hedged[r, i][1], m)
                    m = f"(missing{i} ? {self.lit(0)} : {m})"
                if tables.negated[r, i]:
                    m = f"(missing{i} ? {self.lit(0)} : {self.lit(1)} - {m})"
                clauses.append(m)
            lines.append(f"    s = {clauses[0]};")
            for m in clauses[1:]:
                lines.append(f"    m = {m};")
                lines.append(f"    s = {self._connect(bool(tables.is_or[r]))};")
            lines.append(f"    strength[{r}] = fj_flush(s * {self.lit(weights[r])});")
        return lines

    def _connect(self, is_or: bool) -> str:
        if is_or:
            if self.s.or_method == "max":
                return "s > m ? s : m"
            if self.s.or_method == "probor":
                return "fj_flush(s + m - fj_flush(s * m))"
            return self.norm("s", self.s.or_method, "s", "m")
        if self.s.and_method == "min":
            return "s < m ? s : m"
        if self.s.and_method == "product":
            return "fj_flush(s * m)"
        return self.norm("t", self.s.and_method, "s", "m")

    def norm(self, kind: str, name: str, a: str, b: str) -> str:
        """The call of t-norm (``kind`` "t") or s-norm ("s") ``name`` on ``a, b``."""
        return f"{self.terms.use(f'{kind}_{name}')}({a}, {b})"

    def hedged(self, hedges, degree: str) -> str:
        """``degree`` qualified by ``hedges`` (outermost first), as
        ``fuzzyjax.hedges.apply``."""
        for h in reversed(hedges):
            degree = f"{self.terms.use(f'h_{h}')}({degree})"
        return degree

    def firing_function(self) -> str:
        P, T = self.prefix, self.t.name
        body = self._firing_body()
        needs_m = any(line.startswith("    m = ") for line in body)
        decl = [f"    {T} s;"] + ([f"    {T} m;"] if needs_m else [])
        return "\n".join(
            [
                f"void {P}_firing_strengths(const {T} in[{P}_N_INPUTS],",
                f"    {T} strength[{P}_N_RULES])",
                "{",
                *decl,
                *body,
                "}",
            ]
        )

    # ------------------------------------------------------------ outputs
    def evaluate_function(self) -> str:
        P, T, s = self.prefix, self.t.name, self.s
        lines = [
            f"void {P}_evaluate(const {T} in[{P}_N_INPUTS], {T} out[{P}_N_OUTPUTS])",
            "{",
            f"    {T} strength[{P}_N_RULES];",
        ]
        if log_firing.applies(s):
            lines += [
                f"    {T} logs[{P}_N_RULES], rel[{P}_N_RULES];",
                f"    int fired[{P}_N_RULES];",
            ]
        linear = s.kind == "sugeno" and any(
            v.terms[k].shape == "linear"
            for o, v in enumerate(s.outputs)
            for k, _ in firing.items(s, o)
        )
        if linear:
            n = len(s.inputs)
            big = self.lit(linear_input_bound(self.t.np))
            lines += [
                f"    {T} xs[{n}]; /* the inputs, NaN as 0, saturated at {big} */",
                "    int i;",
            ]
            lines += [
                f"    for (i = 0; i < {n}; ++i) {{",
                f"        xs[i] = in[i] != in[i] ? {self.lit(0)} : fj_input("
                f"in[i] > {big} ? {big} : (in[i] < -{big} ? -{big} : in[i]));",
                "    }",
            ]
            lines += [  # (inside the range: no saturation)
                f"    xs[{i}] = in[{i}] != in[{i}] ? {self.lit(0)} : "
                f"{self.locked(v, f'in[{i}]')};"
                for i, v in enumerate(s.inputs)
                if v.lock_range
            ]
        lines.append(f"    {P}_firing_strengths(in, strength);")
        lines += activation_lines(s.activation, s.n_rules, self.t)
        if log_firing.applies(s):
            lines.append(f"    {P}_log_strengths(in, strength, logs, fired);")
        for o, v in enumerate(s.outputs):
            lines.append(f"    {{ /* {names.comment(v.name)} */")
            if not firing.items(s, o):  # no rule concludes on it
                default = self.lit(s.default_values()[o])
                lines.append(f"        out[{o}] = {default};")
            elif s.kind == "mamdani":
                lines += self._mamdani_output(o)
            else:
                lines += self._sugeno_output(o)
            if v.lock_range:
                lines.append(f"        out[{o}] = {self.locked(v, f'out[{o}]')};")
            lines.append("    }")
        lines.append("}")
        return "\n".join(lines)

    def source(self, header_name: str) -> str:
        firing_fn = self.firing_function()
        evaluate_fn = self.evaluate_function()
        if log_firing.applies(self.s) or self.any_underflows():
            evaluate_fn = self.log_function() + "\n\n" + evaluate_fn
        helpers = self.terms.helpers | {"input"}
        if "fj_flush(" in firing_fn + evaluate_fn:
            helpers.add("flush")
        includes = [f'#include "{header_name}"', "#include <float.h>"]
        if self.terms.libm or "HUGE_VAL" in firing_fn + evaluate_fn:
            includes.append("#include <math.h>")
        s = self.s
        defuzzifiers = [
            f"{s.defuzzifier_of(o)} on {s.resolution_of(o)} points"
            if s.kind == "mamdani"
            else s.defuzzifier_of(o)
            for o in range(len(s.outputs))
        ]
        if s.uniform_outputs:
            defuzzifiers = defuzzifiers[:1]
        about = (
            f"/* {self.prefix}: {s.kind}, AND {s.and_method}, OR {s.or_method}, "
            + (
                f"implication {s.implication}, aggregation {s.aggregation}, "
                f"{'; '.join(defuzzifiers)} ({s.grid})."
                if s.kind == "mamdani"
                else f"{'; '.join(defuzzifiers)}."
            )
            + " */"
        )
        parts = [about, "\n".join(includes)]
        if helpers:
            parts.append(helper_code(self.t, helpers))
        tables = "\n\n".join(t for t in (self.tables(), self.underflow_tables()) if t)
        if tables:
            parts.append(tables)
        parts += [firing_fn, evaluate_fn]
        return "\n\n".join(parts) + "\n"
