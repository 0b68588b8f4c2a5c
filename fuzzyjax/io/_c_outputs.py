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
from .. import firing
from ..inference import aggregated_output
from ..membership import membership
from . import _c_names as names
from ._c_terms import CType

PEAK_SLACK = 1.0 - 1e-6  # as fuzzyjax.defuzzify._maxima: samples at the maximum


def values(block, dtype):
    """A parameter block ``{term: vector}`` as numpy arrays of ``dtype``."""
    return {k: np.asarray(v, dtype) for k, v in block.items()}


def _table(ctype: CType, values, indent="    ", per_line=6) -> str:
    lits = [ctype.literal(v) for v in np.ravel(values)]
    rows = [", ".join(lits[i : i + per_line]) for i in range(0, len(lits), per_line)]
    return ",\n".join(indent + r for r in rows)


class OutputWriter:
    """The output part of ``_c_emit.Writer`` (which sets ``s``, ``p``, ``prefix``,
    ``t``, ``sampled`` and ``lit``)."""

    def _activations(self, o: int) -> tuple[list[str], list]:
        plan = firing.items(self.s, o)
        lines = [f"        {self.t.name} act[{len(plan)}];"]
        for p, (_, rules) in enumerate(plan):
            a = f"strength[{rules[0]}]"
            lines.append(f"        act[{p}] = {a};")
            for r in rules[1:]:
                b = f"strength[{r}]"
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
        for o, (z, sets) in enumerate(self.sampled):
            v = self.s.outputs[o]
            parts.append(
                f"/* {names.comment(v.name)}: the {len(z)} samples of "
                f"[{v.universe[0]:g}, {v.universe[1]:g}] ({self.s.grid}) */\n"
                f"static const {T} {P}_grid{o}[{len(z)}] = {{\n"
                f"{_table(self.t, z)}\n}};"
            )
            rows = ",\n".join(
                f"    {{ /* {names.comment(v.terms[k].label)} */\n"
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
        z, sets = self.sampled[o]
        G = len(z)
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
        implied = "a < mu[g] ? a : mu[g]" if s.implication == "min" else "a * mu[g]"
        lines.append(f"                const {T} v = {implied};")
        combine = {
            "max": "agg[g] > v ? agg[g] : v",
            "sum": "agg[g] + v",
            "probor": "agg[g] + v - agg[g] * v",
        }[s.aggregation]
        lines += [f"                agg[g] = {combine};", "            }", "        }"]
        lines += self._defuzzify(o, G)
        return lines

    def _defuzzify(self, o: int, G: int) -> list[str]:
        P, T = self.prefix, self.t.name
        zt = f"{P}_grid{o}"
        default = self.lit(self.s.default_values()[o])
        empty = self.lit(dz.EMPTY)
        method = self.s.defuzzifier
        if method == "centroid":
            return [
                f"        {{ {T} num = {self.lit(0)}, den = {self.lit(0)};",
                f"        for (g = 0; g < {G}; ++g) {{",
                f"            num += agg[g] * {zt}[g];",
                "            den += agg[g];",
                "        }",
                f"        out[{o}] = den <= {empty} ? {default} : num / den; }}",
            ]
        if method == "bisector":
            return [
                f"        {{ {T} total = {self.lit(0)}, area = {self.lit(0)}, half;",
                f"        for (g = 0; g < {G}; ++g) {{",
                "            total += agg[g];",
                "        }",
                f"        half = {self.lit(0.5)} * total;",
                f"        for (g = 0; g < {G} - 1; ++g) {{",
                "            area += agg[g];",
                "            if (area >= half) {",
                "                break;",
                "            }",
                "        }",
                f"        out[{o}] = total <= {empty} ? {default} : {zt}[g]; }}",
            ]
        lines = [
            f"        {{ {T} peak = {self.lit(0)}, cut;",
            f"        for (g = 0; g < {G}; ++g) {{",
            "            peak = agg[g] > peak ? agg[g] : peak;",
            "        }",
            f"        cut = peak * {self.lit(PEAK_SLACK)};",
        ]
        if method == "mom":
            lines += [
                f"        {{ {T} sum = {self.lit(0)}; int count = 0;",
                f"        for (g = 0; g < {G}; ++g) {{",
                "            if (agg[g] >= cut) {",
                f"                sum += {zt}[g];",
                "                ++count;",
                "            }",
                "        }",
                f"        out[{o}] = peak <= {empty} ? {default} : "
                f"sum / ({T})(count > 0 ? count : 1); }} }}",
            ]
        elif method == "leftmost_maximum":
            lines += [
                f"        for (g = 0; g < {G} - 1 && !(agg[g] >= cut); ++g) {{",
                "        }",
                f"        out[{o}] = peak <= {empty} ? {default} : {zt}[g]; }}",
            ]
        elif method == "rightmost_maximum":
            lines += [
                f"        for (g = {G} - 1; g > 0 && !(agg[g] >= cut); --g) {{",
                "        }",
                f"        out[{o}] = peak <= {empty} ? {default} : {zt}[g]; }}",
            ]
        else:  # som, lom: the maximum point of smallest / largest |z|, ties lower
            better = "<" if method == "som" else ">"
            lines += [
                "        { int best = -1; T size = 0, best_size = 0;".replace("T", T),
                f"        for (g = 0; g < {G}; ++g) {{",
                "            if (agg[g] >= cut) {",
                f"                size = {zt}[g] < 0 ? -{zt}[g] : {zt}[g];",
                f"                if (best < 0 || size {better} best_size) {{",
                "                    best = g;",
                "                    best_size = size;",
                "                }",
                "            }",
                "        }",
                f"        out[{o}] = peak <= {empty} || best < 0 ? {default} : "
                f"{zt}[best]; }} }}",
            ]
        return lines

    def _sugeno_output(self, o: int) -> list[str]:
        T, s = self.t.name, self.s
        v = s.outputs[o]
        block = values(self.p.outputs[v.name], self.t.np)
        lines, plan = self._activations(o)
        lines.append(f"        {T} num = {self.lit(0)}, den = {self.lit(0)};")
        for p, (k, _) in enumerate(plan):
            t = v.terms[k]
            c = block[t.name]
            if t.shape == "constant":
                value = self.lit(c[0])
            else:
                terms = [f"{self.lit(c[i])} * xs[{i}]" for i in range(len(s.inputs))]
                value = f"({' + '.join(terms)}) + {self.lit(c[-1])}"
            lines += [
                f"        num += act[{p}] * ({value}); /* {names.comment(t.label)} */",
                f"        den += act[{p}];",
            ]
        default, empty = self.lit(s.default_values()[o]), self.lit(dz.EMPTY)
        if s.defuzzifier == "weighted_average":
            lines.append(f"        out[{o}] = den <= {empty} ? {default} : num / den;")
        else:
            lines.append(f"        out[{o}] = den <= {empty} ? {default} : num;")
        return lines


# Membership on a padded grid, compiled once per shape and size (the samples are the
# same elementwise operations as in ``fj.evaluate``; the padding is cut off).
_membership = jax.jit(membership, static_argnums=0)


def _sample(shape, z, params):
    size = -(-len(z) // 256) * 256
    padded = np.concatenate([z, np.full(size - len(z), z[-1], z.dtype)])
    return np.asarray(_membership(shape, padded, params))[: len(z)]


def sample_output_sets(system, params, ctype: CType):
    """Per Mamdani output: its grid and the sets its rules conclude, sampled by
    fuzzyjax in the export's precision."""
    # The grids as fj.evaluate computes them inside its compiled program (which may
    # round differently from an eager ``fuzzyjax.defuzzify.grid``).
    x = np.zeros((1, len(system.inputs)), ctype.np)
    grids = np.asarray(aggregated_output(system, params, x).grid, ctype.np)
    result = []
    for o, v in enumerate(system.outputs):
        z = grids[o]
        used = sorted({k for k, _ in firing.items(system, o)})
        block = params.outputs[v.name]
        sets = {
            k: _sample(
                v.terms[k].shape, z, np.asarray(block[v.terms[k].name], ctype.np)
            ).astype(ctype.np)
            for k in used
        }
        result.append((z, sets))
    return result
