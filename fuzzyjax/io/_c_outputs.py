"""The outputs of an exported system in C: implication, aggregation and
defuzzification (Mamdani), weighted average or sum (Sugeno), as ``fj.evaluate``
computes them.

The output sets of a Mamdani system depend on the parameters only, so they are
sampled here, by ``fuzzyjax`` itself, on the grid ``fj.aggregated_output`` reports,
and written as constant tables; the C code implies, aggregates and defuzzifies on
them.
"""

from __future__ import annotations

import jax
import numpy as np

from .. import defuzzify as dz
from .. import firing, log_firing
from ..inference import output_grid
from ..membership import bounded_ratio, compiled_membership
from ..rule_tables import concluded_set
from . import _c_names as names
from ._c_terms import CType


def values(block, dtype):
    """A parameter block ``{term: vector}`` as numpy arrays of ``dtype``."""
    return {k: np.asarray(v, dtype) for k, v in block.items()}


def _table(ctype: CType, values, indent="    ", per_line=6) -> str:
    lits = [ctype.literal(v) for v in np.ravel(values)]
    rows = [", ".join(lits[i : i + per_line]) for i in range(0, len(lits), per_line)]
    return ",\n".join(indent + r for r in rows)


def _set_label(variable, k: int) -> str:
    """The label of set index ``k`` (``firing.items``) of an output."""
    term, complemented = concluded_set(variable, k)
    label = variable.terms[term].label
    return f"complement of {label}" if complemented else label


class OutputWriter:
    """The output part of ``_c_emit.Writer`` (which sets ``s``, ``p``, ``prefix``,
    ``t``, ``sampled`` and ``lit``)."""

    def _activations(self, o: int, source="strength", declare=True):
        """``(lines, plan)``: the lines computing ``act[p]``, each item's activation,
        from the rules' values in the array ``source``."""
        plan = firing.items(self.s, o)
        lines = [f"        {self.t.name} act[{len(plan)}];"] if declare else []
        concluded = firing.clause_keys(self.s)[1][o]  # the consequents' hedges

        def value(r):
            v = f"{source}[{r}]"
            return self.hedged(concluded[r], v) if r in concluded else v

        for p, (_, rules) in enumerate(plan):
            lines.append(f"        act[{p}] = {value(rules[0])};")
            for r in rules[1:]:
                b = value(r)
                expr = (
                    f"act[{p}] > {b} ? act[{p}] : {b}"
                    if self.s.aggregation == "max"
                    else f"act[{p}] + {b}"
                )
                lines.append(f"        act[{p}] = {expr};")
        return lines, plan

    def tables(self) -> str:
        """The sampled grids and output sets (Mamdani), as constant tables."""
        if self.s.kind != "mamdani":
            return ""
        P, T, parts = self.prefix, self.t.name, []
        for o, (z, sets, relative) in enumerate(self.sampled):
            if not sets:  # no rule concludes on it: it is its default
                continue
            v = self.s.outputs[o]
            about = (
                f"the {len(z)} samples of [{v.universe[0]:g}, {v.universe[1]:g}] "
                f"({self.s.grid})"
            )
            if self.s.defuzzifier_of(o) in ("centroid", "mom"):  # relative to the grid
                about, name, table = f"{about}, relative: in [-1, 1]", "unit", relative
            else:
                name, table = "grid", z
            parts.append(
                f"/* {names.comment(v.name)}: {about} */\n"
                f"static const {T} {P}_{name}{o}[{len(z)}] = {{\n"
                f"{_table(self.t, table)}\n}};"
            )
            rows = ",\n".join(
                f"    {{ /* {names.comment(_set_label(v, k))} */\n"
                f"{_table(self.t, mu, indent='        ')}\n    }}"
                for k, mu in sets.items()
            )
            parts.append(
                f"/* {names.comment(v.name)}: the output sets on the grid */\n"
                f"static const {T} {P}_sets{o}[{len(sets)}][{len(z)}] = {{\n"
                f"{rows}\n}};"
            )
        return "\n\n".join(parts)

    def _mamdani_output(self, o: int) -> list[str]:
        P, T, s = self.prefix, self.t.name, self.s
        z, sets, _ = self.sampled[o]
        G = len(z)
        if log_firing.applies(s):
            lines, plan = self.relative_lines(o), firing.items(s, o)
        else:
            lines, plan = self._activations(o)
        row = {k: n for n, k in enumerate(sets)}
        support = {}
        for k, mu in sets.items():
            inside = np.flatnonzero(mu != 0)
            support[k] = (int(inside[0]), int(inside[-1])) if len(inside) else (0, -1)
        lines += [
            f"        static const int set[{len(plan)}] = "
            f"{{{', '.join(str(row[k]) for k, _ in plan)}}};",
            "        /* each set's support: outside it every item adds exactly 0 */",
            f"        static const int first[{len(plan)}] = "
            f"{{{', '.join(str(support[k][0]) for k, _ in plan)}}};",
            f"        static const int last[{len(plan)}] = "
            f"{{{', '.join(str(support[k][1]) for k, _ in plan)}}};",
            f"        {T} agg[{G}];",
            "        int g, k;",
            f"        for (g = 0; g < {G}; ++g) {{",
            f"            agg[g] = {self.lit(0)};",
            "        }",
            f"        for (k = 0; k < {len(plan)}; ++k) {{",
            f"            const {T} a = act[k];",
            f"            const {T} *mu = {P}_sets{o}[set[k]];",
            f"            if (a == {self.lit(0)}) {{",
            "                continue; /* adds exactly nothing */",
            "            }",
            "            for (g = first[k]; g <= last[k]; ++g) {",
        ]
        implied = {
            "min": "a < mu[g] ? a : mu[g]",
            "product": "fj_flush(a * mu[g])",
        }.get(s.implication) or self.norm("t", s.implication, "a", "mu[g]")
        lines.append(f"                const {T} v = {implied};")
        # (every s-norm has 0 as its neutral element: starting from 0 and skipping
        # what adds 0 gives what fuzzyjax's aggregation from the first set gives)
        combine = {
            "max": "agg[g] > v ? agg[g] : v",
            "sum": "agg[g] + v",
            "probor": "fj_flush(agg[g] + v - fj_flush(agg[g] * v))",
        }.get(s.aggregation) or self.norm("s", s.aggregation, "agg[g]", "v")
        lines += [f"                agg[g] = {combine};", "            }", "        }"]
        if self.underflows(o):  # (rows whose rules fire below the type's range)
            lines += self.underflow_lines(o, G)
        lines += self._defuzzify(o, G)
        return lines

    def _tiny(self) -> str:
        """The smallest normal number: a total below it counts as no firing."""
        return self.lit(np.finfo(self.t.np).tiny)

    def _span(self, o: int) -> tuple[str, str]:
        """``defuzzify._span`` of output ``o``'s grid: ``(mid, half)`` literals."""
        z = self.sampled[o][0]
        half = self.t.value(0.5)
        return self.lit(half * z[0] + half * z[-1]), self.lit(
            half * z[-1] - half * z[0]
        )

    def _clamped(self, o: int, value: str) -> str:
        """``value`` clamped to the grid's range, as the defuzzifiers clamp it."""
        z = self.sampled[o][0]
        lo, hi = self.lit(z[0]), self.lit(z[-1])
        return f"{value} < {lo} ? {lo} : ({value} > {hi} ? {hi} : {value})"

    def _defuzzify(self, o: int, G: int) -> list[str]:
        P, T = self.prefix, self.t.name
        zt, ut = f"{P}_grid{o}", f"{P}_unit{o}"
        default = self.lit(self.s.default_values()[o])
        zero, one, tiny = self.lit(0), self.lit(1), self._tiny()
        mid, half = self._span(o)
        method = self.s.defuzzifier_of(o)
        # The total decides emptiness; the weights are rescaled to a peak of 1.
        lines = [
            f"        {{ {T} peak = {zero}, total = {zero}, inv, ratio;",
            f"        for (g = 0; g < {G}; ++g) {{",
            "            total += agg[g];",
            "            peak = agg[g] > peak ? agg[g] : peak;",
            "        }",
            f"        inv = peak >= {tiny} ? {one} / peak : {one};",
            f"        if (!(total >= {tiny})) {{",
            f"            out[{o}] = {default};",
            "        } else {",
        ]
        end = ["        } }"]
        if method == "centroid":
            lines += [
                f"            {T} num = {zero}, den = {zero}, w, value;",
                f"            for (g = 0; g < {G}; ++g) {{",
                "                w = agg[g] * inv;",
                f"                num += w * {ut}[g];",
                "                den += w;",
                "            }",
                "            ratio = num / den;",
                f"            ratio = ratio < -{one} ? -{one} : "
                f"(ratio > {one} ? {one} : ratio);",
                f"            value = {mid} + {half} * ratio;",
                f"            out[{o}] = {self._clamped(o, 'value')};",
            ]
            return lines + end
        if method == "bisector":
            lines += [
                f"            {T} area = {zero}, sum = {zero}, middle;",
                "            (void)ratio;",
                f"            for (g = 0; g < {G}; ++g) {{",
                "                sum += agg[g] * inv;",
                "            }",
                f"            middle = {self.lit(0.5)} * sum;",
                f"            for (g = 0; g < {G} - 1; ++g) {{",
                "                area += agg[g] * inv;",
                "                if (area >= middle) {",
                "                    break;",
                "                }",
                "            }",
                f"            out[{o}] = {zt}[g];",
            ]
            return lines + end
        # Samples at the maximum, as fuzzyjax.defuzzify._maxima takes them.
        slack = 0.0 if method in dz.MATLAB_MAXIMA else dz.FUZZYLITE_MACHEPS
        lines += [
            "            (void)inv;",
            f"            const {T} cut = peak - {self.lit(slack)};",
        ]
        if method == "mom":
            lines += [
                f"            {T} sum = {zero}, value; int count = 0;",
                f"            for (g = 0; g < {G}; ++g) {{",
                "                if (agg[g] >= cut) {",
                f"                    sum += {ut}[g];",
                "                    ++count;",
                "                }",
                "            }",
                f"            ratio = sum / ({T})(count > 0 ? count : 1);",
                f"            ratio = ratio < -{one} ? -{one} : "
                f"(ratio > {one} ? {one} : ratio);",
                f"            value = {mid} + {half} * ratio;",
                f"            out[{o}] = {self._clamped(o, 'value')};",
            ]
        elif method == "leftmost_maximum":
            lines += [
                "            (void)ratio;",
                f"            for (g = 0; g < {G} - 1 && !(agg[g] >= cut); ++g) {{",
                "            }",
                f"            out[{o}] = {zt}[g];",
            ]
        elif method == "middle_of_first_maximum":
            lines += [
                "            { int first, end;",
                "            (void)ratio;",
                f"            for (g = 0; g < {G} - 1 && !(agg[g] >= cut); ++g) {{",
                "            }",
                "            first = g;",
                f"            for (end = g; end + 1 < {G} && agg[end + 1] >= cut; "
                "++end) {",
                "            }",
                f"            out[{o}] = {self.lit(0.5)} * {zt}[first] + "
                f"{self.lit(0.5)} * {zt}[end]; }}",
            ]
        elif method == "rightmost_maximum":
            lines += [
                "            (void)ratio;",
                f"            for (g = {G} - 1; g > 0 && !(agg[g] >= cut); --g) {{",
                "            }",
                f"            out[{o}] = {zt}[g];",
            ]
        else:  # som, lom: the maximum point of smallest / largest |z|, ties lower
            better = "<" if method == "som" else ">"
            lines += [
                f"            int best = -1; {T} size = {zero}, best_size = {zero};",
                "            (void)ratio;",
                f"            for (g = 0; g < {G}; ++g) {{",
                "                if (agg[g] >= cut) {",
                f"                    size = {zt}[g] < {zero} ? -{zt}[g] : {zt}[g];",
                f"                    if (best < 0 || size {better} best_size) {{",
                "                        best = g;",
                "                        best_size = size;",
                "                    }",
                "                }",
                "            }",
                f"            out[{o}] = best < 0 ? {default} : {zt}[best];",
            ]
        return lines + end

    def _sugeno_output(self, o: int) -> list[str]:
        T, s = self.t.name, self.s
        v = s.outputs[o]
        block = values(self.p.outputs[v.name], self.t.np)
        if log_firing.applies(s):
            lines, plan = self.relative_lines(o), firing.items(s, o)
        else:
            lines, plan = self._activations(o)
        n = len(plan)
        zero, one, tiny = self.lit(0), self.lit(1), self._tiny()
        big = self.lit(np.finfo(self.t.np).max)
        # Each consequent: an overflow takes the largest finite value of its sign,
        # an undefined one (inf - inf) counts as 0.
        lines.append(f"        {T} value[{n}];")
        for p, (k, _) in enumerate(plan):
            t = v.terms[k]
            c = block[t.name]
            if t.shape == "constant":
                expr = self.lit(c[0])
            else:
                terms = [f"{self.lit(c[i])} * xs[{i}]" for i in range(len(s.inputs))]
                expr = f"({' + '.join(terms)}) + {self.lit(c[-1])}"
            lines.append(f"        value[{p}] = {expr}; /* {names.comment(t.label)} */")
        lines += [
            f"        {T} peak = {zero}, total = {zero}, scale = {zero}, inv, size;",
            f"        {T} num = {zero}, den = {zero};",
            "        int p;",
            f"        for (p = 0; p < {n}; ++p) {{",
            f"            value[p] = value[p] != value[p] ? {zero} : (value[p] > {big} "
            f"? {big} : (value[p] < -{big} ? -{big} : value[p]));",
            f"            size = value[p] < {zero} ? -value[p] : value[p];",
            "            scale = size > scale ? size : scale;",
            "            total += act[p];",
            "            peak = act[p] > peak ? act[p] : peak;",
            "        }",
            f"        scale = scale >= {tiny} ? scale : {one};",
            f"        inv = peak >= {tiny} ? {one} / peak : {one};",
        ]
        default = self.lit(s.default_values()[o])
        if s.defuzzifier_of(o) == "weighted_average":
            lines += [
                f"        for (p = 0; p < {n}; ++p) {{",
                "            num += (act[p] * inv) * (value[p] / scale);",
                "            den += act[p] * inv;",
                "        }",
                f"        if (!(total >= {tiny})) {{",
                f"            out[{o}] = {default};",
                "        } else {",
                f"            {T} ratio = num / den;",
                f"            ratio = ratio < -{one} ? -{one} : "
                f"(ratio > {one} ? {one} : ratio);",
                f"            out[{o}] = scale * ratio;",
                "        }",
            ]
        else:
            lines += [
                "        (void)inv;",
                "        (void)den;",
                f"        for (p = 0; p < {n}; ++p) {{",
                "            num += act[p] * (value[p] / scale);",
                "        }",
                "        num = scale * num;",
                f"        out[{o}] = !(total >= {tiny}) ? {default} : (num > {big} ? "
                f"{big} : (num < -{big} ? -{big} : num));",
            ]
        return lines


def _sample(shape, z, params):
    """Membership on a grid padded to a multiple of 256, so that one compiled
    program per shape serves many sizes (the samples are the same elementwise
    operations as in ``fj.evaluate``; the padding is cut off)."""
    size = -(-len(z) // 256) * 256
    padded = np.concatenate([z, np.full(size - len(z), z[-1], z.dtype)])
    return np.asarray(compiled_membership(shape, padded, params))[: len(z)]


def sample_output_sets(system, params, ctype: CType):
    """Per Mamdani output: its grid, the sets its rules conclude, sampled by fuzzyjax
    in the export's precision, and the samples relative to the grid's range (as the
    centroid and the mean of maximum take them)."""
    # The grids as fj.evaluate computes them inside its compiled program (which may
    # round differently from an eager ``fuzzyjax.defuzzify.grid``).
    result = []
    for o, v in enumerate(system.outputs):
        z = np.asarray(output_grid(system, o, ctype.np), ctype.np)
        used = sorted({k for k, _ in firing.items(system, o)})
        block = params.outputs[v.name]
        sets = {}
        for k in used:  # (a set index; J + k: the complement of term k)
            term, complemented = concluded_set(v, k)
            t = v.terms[term]
            mu = _sample(t.shape, z, np.asarray(block[t.name], ctype.np))
            mu = mu.astype(ctype.np)
            sets[k] = ctype.np(1) - mu if complemented else mu
        result.append((z, sets, np.asarray(_relative(z), ctype.np)))
    return result


@jax.jit
def _relative(z):
    mid, half = dz._span(z)
    return bounded_ratio(z - mid, half)
