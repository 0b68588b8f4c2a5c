"""Product-AND firing in log space in C, as ``fuzzyjax.log_firing`` computes it.

Where ``log_firing.applies`` holds, each output takes its activations from the sums
of the logs of the clauses' degrees (``NAME_log_strengths``), relative to the largest
of its rules', as ``fj.evaluate`` does (a rule below ``log_firing.FLOOR`` does not
fire). With ``min`` AND (for ``_c_underflow``) a rule's log is the minimum of its
clauses' logs; with ``max`` OR an OR rule's is the largest of its clauses' logs.
"""

from __future__ import annotations

import numpy as np

from .. import firing
from ..log_firing import FLOOR
from ..membership import min_width
from ..side_by_side import LOG_REACH
from . import _c_names as names
from ._c_outputs import values


class LogFiringWriter:
    """Mixin of ``_c_emit.Writer`` (which sets ``s``, ``p``, ``prefix``, ``t``,
    ``terms``, ``lit`` and ``_fuzzify``)."""

    def _log(self, v: str) -> str:
        self.terms.libm.add("LOG")
        return f"{self.t.function('log')}({v})"

    def _exp(self, v: str) -> str:
        self.terms.libm.add("EXP")
        return f"{self.t.function('exp')}({v})"

    def log_function(self) -> str:
        """``NAME_log_strengths``: each rule's log strength and whether it fires."""
        P, T, s, tables = self.prefix, self.t.name, self.s, self.s.tables
        zero, one = self.lit(0), self.lit(1)
        used = [i for i in range(len(s.inputs)) if (tables.antecedent[:, i] >= 0).any()]
        exact = self._gaussian_logs()
        or_max = s.or_method == "max"  # (OR rules in log space, else from strength)
        linear = any(  # a clause whose log is taken from its degree
            k >= 0 and ((i, k) not in exact or tables.negated[r, i])
            for r in np.flatnonzero(~tables.is_or | or_max)
            for i, k in enumerate(tables.antecedent[r])
        )
        lines = [
            f"static void {P}_log_strengths(const {T} in[{P}_N_INPUTS],",
            f"    const {T} strength[{P}_N_RULES], {T} logs[{P}_N_RULES],",
            f"    int fired[{P}_N_RULES])",
            "{",
            *([f"    {T} c;"] if linear else []),
            *self._fuzzify(every_missing=True),
            *(f"    (void)mu{i};\n    (void)missing{i};" for i in used),
            "    (void)strength;",
        ]
        for (i, k), (mean, reach, sigma) in exact.items():
            x = self.locked(s.inputs[i], f"in[{i}]")
            inv = self.t.value(1) / self.t.value(sigma)
            lines += [
                f"    const {T} d{i}_{k} = fj_input({x}) - {self.lit(mean)};",
                f"    const int near{i}_{k} = !missing{i} && "
                f"{self.terms._use('abs')}(d{i}_{k}) < {self.lit(reach)};",
                f"    const {T} t{i}_{k} = near{i}_{k} ? d{i}_{k} * {self.lit(inv)} : "
                f"{zero};",
            ]
        weights = np.clip(np.asarray(self.p.rule_weights, self.t.np), 0, 1)

        def and_(r, log):  # the sum of rule r's clauses' logs, or their minimum
            if s.and_method == "min":
                return f"    logs[{r}] = {log} < logs[{r}] ? {log} : logs[{r}];"
            return f"    logs[{r}] += {log};"

        def or_(r, hit, log):  # the largest log of rule r's clauses with a degree
            return (
                f"    if ({hit} && (!fired[{r}] || {log} > logs[{r}])) {{\n"
                f"        logs[{r}] = {log};\n        fired[{r}] = 1;\n    }}"
            )

        for r, rule in enumerate(s.rules):
            lines.append(f"    /* {r + 1}. {names.comment(rule)} */")
            is_or = bool(tables.is_or[r])
            if is_or and not or_max:
                lines += [
                    f"    fired[{r}] = strength[{r}] > {zero};",
                    f"    logs[{r}] = fired[{r}] ? {self._log(f'strength[{r}]')} : "
                    f"{zero};",
                ]
                continue
            lines += [f"    logs[{r}] = {zero};", f"    fired[{r}] = {int(not is_or)};"]
            for i, k in enumerate(tables.antecedent[r]):
                if k < 0:
                    continue
                if (i, k) in exact and not tables.negated[r, i]:  # the exact log
                    log = f"{self.lit(-0.5)} * (t{i}_{k} * t{i}_{k})"
                    lines += (
                        [or_(r, f"near{i}_{k}", f"({log})")]
                        if is_or
                        else [
                            f"    fired[{r}] = fired[{r}] && near{i}_{k};",
                            and_(r, log),
                        ]
                    )
                    continue
                m = f"mu{i}[{k}]"
                lines.append(
                    f"    c = {f'{one} - {m}' if tables.negated[r, i] else m};"
                )
                if is_or:
                    lines.append(or_(r, f"!missing{i} && c > {zero}", self._log("c")))
                    continue
                lines += [
                    f"    fired[{r}] = fired[{r}] && !missing{i} && c > {zero};",
                    and_(r, f"(c > {zero} ? {self._log('c')} : {zero})"),
                ]
            if weights[r] > 0:
                lines += [
                    f"    logs[{r}] += {self.lit(np.log(weights[r]))};",
                    f"    fired[{r}] = fired[{r}] && logs[{r}] > {self.lit(FLOOR)};",
                ]
            else:
                lines.append(f"    fired[{r}] = 0;")
        lines.append("}")
        return "\n".join(lines)

    def _gaussian_logs(self) -> dict:
        """``{(input, term): (mean, reach, sigma)}`` of the Gaussian terms that AND
        rules test unnegated, wider than ``min_width``: their logs are taken exactly
        (``side_by_side.gaussian_logs``), within ``reach`` (``LOG_REACH`` sigmas)."""
        s, tables = self.s, self.s.tables
        in_logs = ~tables.is_or | (s.or_method == "max")  # (as log_function's rules)
        tested = (tables.antecedent >= 0) & ~tables.negated & in_logs[:, None]
        rules, inputs = np.nonzero(tested)
        pairs = set(zip(inputs, tables.antecedent[rules, inputs], strict=True))
        found = {}
        for i, k in sorted(pairs):
            v = s.inputs[i]
            if v.terms[k].shape != "gaussian":
                continue
            mean, sigma = values(self.p.inputs[v.name], self.t.np)[v.terms[k].name]
            sigma = abs(sigma)
            if sigma > min_width(np.zeros((), self.t.np)):
                reach = self.t.value(LOG_REACH) * sigma
                found[int(i), int(k)] = (mean, reach, sigma)
        return found

    def relative_lines(self, o: int) -> list[str]:
        """Output ``o``'s activations from the log strengths, relative to the
        largest of its rules'."""
        T = self.t.name
        plan = firing.items(self.s, o)
        rules = sorted({r for _, members in plan for r in members})
        listed = ", ".join(str(r) for r in rules)
        lines = [
            f"        {{ static const int rule[{len(rules)}] = {{{listed}}};",
            f"        {T} peak = {self.lit(0)};",
            "        int any = 0, j;",
            f"        for (j = 0; j < {len(rules)}; ++j) {{",
            "            const int r = rule[j];",
            "            if (fired[r] && (!any || logs[r] > peak)) {",
            "                peak = logs[r];",
            "                any = 1;",
            "            }",
            "        }",
            f"        for (j = 0; j < {len(rules)}; ++j) {{",
            "            const int r = rule[j];",
            f"            rel[r] = fired[r] ? {self._exp('logs[r] - peak')} : "
            f"{self.lit(0)};",
            "        } }",
        ]
        body, _ = self._activations(o, "rel")
        return lines + body
