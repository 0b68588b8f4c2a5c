"""Mapping a .fll file to a ``FuzzySystem``: operators and the whole system, the
rules through ``_fll_rules`` (see ``fuzzyjax.io.fll`` for what is read and
refused)."""

from __future__ import annotations

from dataclasses import replace

from ..activation import GENERAL, Activation
from ..rules import Rule
from ..system import FuzzySystem, Params
from ._fll_format import _ACTIVATIONS, _AGGREGATIONS, _SNORMS, _TNORMS
from ._fll_rules import _Rules, _split_refused
from .common import (
    first_repeat,
    line_naming,
    parse_number,
    read_source,
    text_of,
)


class _Reader(_Rules):
    """Builds the system from the parsed blocks."""

    # ------------------------------------------------------------------ whole
    def system(self) -> tuple[FuzzySystem, Params]:
        self.split()
        engines = [b for b in self.blocks if b.kind == "Engine"]
        if len(engines) > 1:
            self.fail(
                engines[1].line, f"second Engine (first on line {engines[0].line})"
            )
        name = engines[0].name if engines and engines[0].name else "fuzzy"
        in_blocks = [b for b in self.blocks if b.kind == "InputVariable"]
        out_blocks = [b for b in self.blocks if b.kind == "OutputVariable"]
        rule_blocks = [b for b in self.blocks if b.kind == "RuleBlock"]
        if not in_blocks:
            self.fail_end("expected an InputVariable")
        if not out_blocks:
            self.fail_end("expected an OutputVariable")
        if not rule_blocks:
            self.fail_end("expected a RuleBlock")
        # lock-previous: the output keeps its last value where no rule fires (a
        # stateful system: fuzzyjax.evaluate_sequence)
        locks = tuple(self.boolean(b, "lock-previous", False) for b in out_blocks)
        defuzz = [self.defuzzifier(b) for b in out_blocks]
        first = defuzz[0]
        for b, d in zip(out_blocks, defuzz, strict=True):
            if d[0] != first[0]:
                self.fail(
                    d[3],
                    f"output {b.name!r} has defuzzifier {b.keys['defuzzifier'][0]!r} "
                    f"({d[0]}), output {out_blocks[0].name!r} has "
                    f"{out_blocks[0].keys['defuzzifier'][0]!r} ({first[0]}, line "
                    f"{first[3]}): Mamdani and Takagi-Sugeno outputs in one engine are "
                    "not supported",
                )
        kind = first[0]
        defuzzifier = tuple(d[1] for d in defuzz)
        resolutions = tuple(d[2] for d in defuzz)
        aggregation = "max"
        if kind == "mamdani":
            found = []
            for b in out_blocks:
                a = self.norm(
                    b, ("aggregation", "accumulation"), _AGGREGATIONS, "aggregation"
                )
                if a is None:
                    self.fail(b.line, f"Mamdani output {b.name!r} needs an aggregation")
                found.append(a)
            for b, a in zip(out_blocks, found, strict=True):
                if a[0] != found[0][0]:
                    self.fail(
                        a[1],
                        f"output {b.name!r} aggregates with a different operator from "
                        f"{out_blocks[0].name!r} (line {found[0][1]}): one aggregation "
                        "for all outputs is supported",
                    )
            aggregation = found[0][0]
        n_in = len(in_blocks)
        inputs = tuple(self.variable(b, "input", kind, n_in) for b in in_blocks)
        outputs = [self.variable(b, "output", kind, n_in) for b in out_blocks]
        blocks = in_blocks + out_blocks
        repeat = first_repeat(v.name for v in (*inputs, *outputs))
        if repeat:
            k, j = repeat
            self.fail(
                blocks[k].line,
                f"variable name {blocks[k].name!r} is used twice (first on line "
                f"{blocks[j].line})",
            )
        defaults = []
        grid = "midpoints"
        restored = []
        for b, v, resolution in zip(out_blocks, outputs, resolutions, strict=True):
            restored.append(self.restore_grid(b, v, kind, resolution))
        if kind == "mamdani" and all(r is not None for r in restored):
            grid = "endpoints"
            outputs = [
                replace(v, universe=r) for v, r in zip(outputs, restored, strict=True)
            ]
        for b, v in zip(out_blocks, outputs, strict=True):
            defaults.append(self.default(b, v))
        self.function_names(in_blocks, inputs, out_blocks, outputs, kind)
        methods = self.operators(rule_blocks, kind)
        self.and_method = methods.get("and_method", "min")
        self.split_refused = _split_refused(kind, aggregation, methods)
        rules = []
        for rb in rule_blocks:
            for line, text in rb.rules:
                rules.extend(self.rule(line, text, inputs, outputs))
        inputs, outputs, rules = self.restore_names(
            in_blocks, inputs, out_blocks, outputs, rules
        )
        if engines and "name" in engines[0].options:
            name = engines[0].options["name"]
        try:
            built = FuzzySystem(
                inputs,
                tuple(outputs),
                tuple(rules),
                kind=kind,
                aggregation=aggregation,
                defuzzifier=defuzzifier,
                **(
                    {"resolution": resolutions, "grid": grid}
                    if kind == "mamdani"
                    else {}
                ),
                defaults=None if all(d is None for d in defaults) else tuple(defaults),
                lock_previous=locks,
                name=name,
                **methods,
            )
            # (a parameter that does not fit the dtype: the line of its variable)
            return built, built.init_params()
        except ValueError as e:
            lines = [b.line for b in (*in_blocks, *out_blocks)]
            first = (engines or self.blocks)[0].line
            self.fail(line_naming(str(e), (*inputs, *outputs), lines, first), str(e))

    def restore_names(self, in_blocks, inputs, out_blocks, outputs, rules):
        """Variables, terms and rules under the names ``save_fll`` kept in comments
        (fuzzylite reads identifiers only; see ``fll_identifier``)."""
        maps = []
        for blocks, variables in ((in_blocks, inputs), (out_blocks, outputs)):
            restored = [
                self.originals(b, v) for b, v in zip(blocks, variables, strict=True)
            ]
            maps.append({v.name: r for v, r in zip(variables, restored, strict=True)})
        ins, outs = maps
        rules = [
            Rule(
                tuple(
                    ((ins.get(v) or outs[v])[0].name, (ins.get(v) or outs[v])[1][t], n)
                    for v, t, n in rule.antecedent
                ),
                tuple((outs[v][0].name, outs[v][1][t]) for v, t in rule.consequent),
                rule.connective,
                rule.weight,
                rule.hedges,
                rule.consequent_hedges,
            )
            for rule in rules
        ]
        return (
            tuple(ins[v.name][0] for v in inputs),
            tuple(outs[v.name][0] for v in outputs),
            rules,
        )

    def activation(self, value: str, line: int) -> Activation:
        """fuzzylite's ``activation: Name [parameters]``."""
        words = value.split()
        name, rest = (words[0], words[1:]) if words else ("", [])
        if name not in _ACTIVATIONS:
            self.fail(
                line,
                f"activation {value!r} is not supported (supported: "
                f"{', '.join(_ACTIVATIONS)})",
            )
        method = _ACTIVATIONS[name]
        fields = {
            "threshold": ("comparison", "threshold"),
            "first": ("rules", "threshold"),
            "last": ("rules", "threshold"),
            "highest": ("rules",),
            "lowest": ("rules",),
        }.get(method, ())
        if len(rest) > len(fields):
            self.fail(line, f"activation {name} takes {len(fields)} parameters")
        settings = {}
        for field, word in zip(fields, rest, strict=False):
            try:
                if field == "rules":
                    settings[field] = int(word)
                elif field == "threshold":
                    settings[field] = parse_number(word)
                else:
                    settings[field] = word
            except ValueError:
                self.fail(line, f"activation {name}: {field} {word!r} is not valid")
        try:
            return Activation(method, **settings)
        except ValueError as e:
            self.fail(line, str(e))

    def operators(self, rule_blocks, kind) -> dict:
        settings = []
        activations = []
        for rb in rule_blocks:
            if not self.boolean(rb, "enabled", True):
                self.fail(
                    rb.keys["enabled"][1], "a disabled RuleBlock is not supported"
                )
            implication_keys = ("implication",)
            if "activation" in rb.keys:
                value, line = rb.keys["activation"]
                if value in _TNORMS and "implication" not in rb.keys:
                    implication_keys = ("activation",)  # fuzzylite 5
                else:
                    activations.append((self.activation(value, line), line))
            conj = self.norm(rb, ("conjunction",), _TNORMS, "conjunction")
            disj = self.norm(rb, ("disjunction",), _SNORMS, "disjunction")
            imp = self.norm(rb, implication_keys, _TNORMS, "implication")
            if kind == "mamdani" and imp is None:
                self.fail(rb.line, "a Mamdani RuleBlock needs an implication")
            settings.append(
                tuple(None if x is None else x[0] for x in (conj, disj, imp))
            )
        used = {}
        for rb, s in zip(rule_blocks, settings, strict=True):
            for key, value in zip(
                ("and_method", "or_method", "implication"), s, strict=True
            ):
                if kind == "sugeno" and key == "implication":
                    continue
                if value is None:
                    continue
                if used.setdefault(key, (value, rb.line))[0] != value:
                    self.fail(
                        rb.line,
                        f"RuleBlocks with different operators ({key}: {value!r} here, "
                        f"{used[key][0]!r} on line {used[key][1]}) are not supported",
                    )
        methods = {key: value for key, (value, _) in used.items()}
        chosen = {a for a, _ in activations}
        if chosen - {GENERAL} and (len(chosen) > 1 or len(rule_blocks) > 1):
            self.fail(
                activations[-1][1],
                "an activation other than General over several RuleBlocks (fuzzylite "
                "activates each block apart) is not supported",
            )
        if chosen:
            methods["activation"] = chosen.pop()
        return methods


def loads(text: str, source: str = "<string>") -> tuple[FuzzySystem, Params]:
    """A system and its parameters from the text of a .fll file (see ``load_fll``)."""
    return _Reader(text_of(text, source), source).system()


def load_fll(path) -> tuple[FuzzySystem, Params]:
    """Read a fuzzylite ``.fll`` file.

    Returns:
        ``(system, params)``, as ``fuzzyjax.presets.paper_controller`` returns them.
        A Mamdani system gets ``grid="midpoints"`` and the defuzzifier's resolution
        (fuzzylite's sampling), unless the file was written by ``save_fll`` from an
        end-point grid.

    Raises:
        FormatError: naming the file, the line and what was expected; nothing is
            returned from a file with any error.
    """
    text, source = read_source(path)
    return loads(text, source)
