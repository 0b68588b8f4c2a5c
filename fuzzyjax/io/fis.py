"""MATLAB Fuzzy Logic Toolbox ``.fis`` files: ``load_fis`` and ``save_fis``.

The format, as MATLAB's ``writefis`` writes it::

    [System]
    Name='tipper'
    Type='mamdani'
    Version=2.0
    NumInputs=2
    NumOutputs=1
    NumRules=3
    AndMethod='min'
    OrMethod='max'
    ImpMethod='min'
    AggMethod='max'
    DefuzzMethod='centroid'

    [Input1]
    Name='service'
    Range=[0 10]
    NumMFs=3
    MF1='poor':'gaussmf',[1.5 0]
    ...

    [Output1]
    ...

    [Rules]
    1 1, 1 (1) : 2

Names are any text in single quotes (spaces, punctuation, accents); two MFs of one
variable may share a name (the later one's key gets its index, see
``fuzzyjax.variable.unique_names``; the name stays its label), and an input may share
its name with an output. A ``%`` comment may follow a value or a section header.
Files are read as UTF-8 (with or without a byte-order mark), UTF-16 with a byte-order
mark, else cp1252. ``NumRules`` that disagrees with the rules present gives a
``FisWarning`` and the rules present are used, as MATLAB's ``readfis`` does. Variable
units are not written (the format has no place for them).

A rule line has one membership-function index per input (``0`` = don't care, a
negative index = NOT), a comma, one index per output (``0`` = no consequent), the weight
in parentheses and the connective (``: 1`` AND, ``: 2`` OR). Lines starting with ``%``
or ``#`` are comments; blank lines and spaces around ``=``, ``:`` and ``,`` are free.

Membership functions and their parameters (MATLAB's order -> ours, see
``fuzzyjax.membership``): ``trimf [a b c]`` and ``trapmf [a b c d]`` as they are,
``gaussmf [sigma c]`` -> gaussian ``(c, sigma)``, ``gauss2mf [s1 c1 s2 c2]`` ->
gaussian2 ``(c1, s1, c2, s2)``, ``gbellmf [a b c]`` -> bell, ``sigmf [a c]`` -> sigmoid,
``dsigmf`` / ``psigmf [a1 c1 a2 c2]`` -> sigmoid_difference / sigmoid_product,
``smf`` / ``zmf [a b]``, ``pimf [a b c d]``; Sugeno outputs ``constant [c]`` and
``linear [k1 ... kn c]``. fuzzylite's own additions to the format (``rectmf``,
``rampmf``, ``cosinemf``, ``spikemf``, ``concavemf``) are read too; ``save_fis`` writes
them only with ``fuzzylite_mfs=True``, since MATLAB cannot read them.

Open shoulders: our trapezoids with ``a = b = -inf`` or ``c = d = inf`` are written as
``trapmf [-Inf -Inf c d]`` / ``[a b Inf Inf]``. MATLAB's ``trapmf`` evaluates these as
flat at 1 beyond the shoulder (``x >= b`` gives 1 before any division). ``Inf``,
``-Inf``, ``inf`` and ``-inf`` are all read.

The output grid (``resolution``, ``grid``) is not part of a ``.fis``: MATLAB's
``evalfis`` samples each output range at 101 end-point-inclusive points unless told
otherwise. ``save_fis`` records the system's grid in a ``% fuzzyjax:`` comment before
``[System]`` (MATLAB's reader skips lines before ``[System]``), ``load_fis`` reads it
back; without it, or with explicit arguments, ``load_fis`` uses ``resolution`` and
``grid`` as given (default 101 end points, MATLAB's default).

Refused when loading (with the file, line and feature named): a negated consequent
(negative output index), MF types we lack (``discretemf``, custom functions), custom
operators, ``Type`` other than mamdani/sugeno. Refused when saving: a default output
value other than the range's midpoint (MATLAB has no default; it returns the
midpoint), shapes MATLAB lacks (unless ``fuzzylite_mfs``), infinite parameters other
than trapezoid open shoulders, names containing a quote or a line break.
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass, field

from ..membership import SHAPES
from ..rules import Rule
from ..system import FuzzySystem, Params
from ..variable import Term, Variable, unique_names
from .common import (
    FormatError,
    bake,
    lines,
    maximum_as,
    number,
    parse_number,
    read_source,
    strip_comment,
    text_of,
    write_text,
)

__all__ = ["load_fis", "save_fis", "loads", "dumps"]


@dataclass(frozen=True)
class _MF:
    """A .fis membership-function type: our shape and the parameter permutation.

    ``order[i]`` is the .fis position of our parameter ``i`` (``None``: any count, as
    for ``linear``).
    """

    shape: str
    order: tuple[int, ...] | None
    matlab: bool = True


_MFS: dict[str, _MF] = {
    "trimf": _MF("triangle", (0, 1, 2)),
    "trapmf": _MF("trapezoid", (0, 1, 2, 3)),
    "gaussmf": _MF("gaussian", (1, 0)),
    "gauss2mf": _MF("gaussian2", (1, 0, 3, 2)),
    "gbellmf": _MF("bell", (0, 1, 2)),
    "sigmf": _MF("sigmoid", (0, 1)),
    "dsigmf": _MF("sigmoid_difference", (0, 1, 2, 3)),
    "psigmf": _MF("sigmoid_product", (0, 1, 2, 3)),
    "smf": _MF("sshape", (0, 1)),
    "zmf": _MF("zshape", (0, 1)),
    "pimf": _MF("pishape", (0, 1, 2, 3)),
    "constant": _MF("constant", (0,)),
    "linear": _MF("linear", None),
    "rectmf": _MF("rectangle", (0, 1), matlab=False),
    "rampmf": _MF("ramp", (0, 1), matlab=False),
    "cosinemf": _MF("cosine", (0, 1), matlab=False),
    "spikemf": _MF("spike", (0, 1), matlab=False),
    "concavemf": _MF("concave", (0, 1), matlab=False),
}
_SHAPE_TO_MF = {mf.shape: name for name, mf in _MFS.items()}

_AND = {"min": "min", "prod": "product"}
_OR = {"max": "max", "probor": "probor"}
_IMP = {"min": "min", "prod": "product"}
_AGG = {"max": "max", "sum": "sum", "probor": "probor"}
_DEFUZZ = {
    "mamdani": {m: m for m in ("centroid", "bisector", "mom", "som", "lom")},
    "sugeno": {"wtaver": "weighted_average", "wtsum": "weighted_sum"},
}
# MATLAB's defaults for a new system of each type (used when a key is absent).
_DEFAULTS = {
    "mamdani": {
        "andmethod": "min",
        "ormethod": "max",
        "impmethod": "min",
        "aggmethod": "max",
        "defuzzmethod": "centroid",
    },
    "sugeno": {
        "andmethod": "prod",
        "ormethod": "probor",
        "impmethod": "prod",
        "aggmethod": "sum",
        "defuzzmethod": "wtaver",
    },
}
_SYSTEM_KEYS = (
    "name",
    "type",
    "version",
    "numinputs",
    "numoutputs",
    "numrules",
    "andmethod",
    "ormethod",
    "impmethod",
    "aggmethod",
    "defuzzmethod",
)
_VARIABLE_KEYS = ("name", "range", "nummfs")

# MATLAB evalfis's default number of output samples.
MATLAB_RESOLUTION = 101

_SECTION = re.compile(r"^\[\s*([A-Za-z]+)\s*(\d*)\s*\]$")
_KEY = re.compile(r"^([A-Za-z][A-Za-z0-9_]*)\s*=\s*(.*)$")
_MF_VALUE = re.compile(r"^'(.*)'\s*:\s*'([^']*)'\s*,\s*\[(.*)\]$")
_RULE = re.compile(r"^([^,]*),([^(]*)\(([^)]*)\)\s*:\s*(\S+)$")
_GRID_COMMENT = re.compile(r"^%\s*fuzzyjax:\s*(.*)$")
_SPACE = " \t\f\v"  # stripped around lines and values (not inside quotes)


class FisWarning(UserWarning):
    """A .fis file read the way MATLAB's ``readfis`` reads it, with a guess made."""


@dataclass
class _Section:
    name: str  # "system", "input", "output", "rules"
    index: int  # 1-based for inputs and outputs, 0 otherwise
    line: int
    keys: dict = field(default_factory=dict)  # lower key -> (value, line)
    rows: list = field(default_factory=list)  # (line, text) for [Rules]
    last_line: int = 0


class _Reader:
    """Parses one .fis text; every error names ``source`` and a line."""

    def __init__(self, text: str, source: str):
        self.source = source
        self.lines = lines(text)
        self.end = len(self.lines)
        self.sections: list[_Section] = []
        self.grid_options: dict[str, str] = {}

    def fail(self, line, reason):
        raise FormatError(self.source, line, reason)

    def warn(self, line, reason):
        warnings.warn(f"{self.source}, line {line}: {reason}", FisWarning, stacklevel=5)

    def fail_end(self, reason):
        raise FormatError(
            self.source, max(self.end, 1), f"{reason}, but the file ends here"
        )

    # ------------------------------------------------------------------ lexing
    def split(self) -> None:
        current = None
        for n, raw in enumerate(self.lines, start=1):
            line = raw.strip(_SPACE)
            if not line:
                continue
            if line[0] in "%#":
                m = _GRID_COMMENT.match(line)
                if m and current is None:
                    for word in m.group(1).split():
                        key, _, value = word.partition("=")
                        self.grid_options[key.strip().lower()] = value.strip()
                continue
            line = strip_comment(line, "%").strip(_SPACE)  # a trailing comment
            if not line:
                continue
            m = _SECTION.match(line)
            if m:
                name, index = m.group(1).lower(), m.group(2)
                if name not in ("system", "input", "output", "rules"):
                    self.fail(
                        n,
                        f"unknown section [{m.group(1)}{index}] (expected [System], "
                        "[InputN], [OutputN] or [Rules])",
                    )
                if (name in ("input", "output")) != bool(index):
                    self.fail(n, f"cannot read section header {line!r}")
                current = _Section(name, int(index or 0), n, last_line=n)
                for s in self.sections:
                    if (s.name, s.index) == (current.name, current.index):
                        self.fail(n, f"section {line} repeats line {s.line}")
                self.sections.append(current)
                continue
            if current is None:
                self.fail(n, f"expected [System] before {line!r}")
            current.last_line = n
            if current.name == "rules":
                current.rows.append((n, line))
                continue
            m = _KEY.match(line)
            if not m:
                self.fail(n, f"expected 'Key=value', got {line!r}")
            key = m.group(1).lower()
            if key in current.keys:
                self.fail(
                    n,
                    f"{m.group(1)} repeats line {current.keys[key][1]} in its section",
                )
            current.keys[key] = (m.group(2).strip(_SPACE), n)

    def section(self, name, index=0) -> _Section | None:
        for s in self.sections:
            if (s.name, s.index) == (name, index):
                return s
        return None

    # ----------------------------------------------------------------- values
    def required(self, s: _Section, key: str, label: str):
        if key not in s.keys:
            where = f"[{label}] (line {s.line})"
            if s is self.sections[-1]:
                self.fail_end(f"{where} needs {key_name(key)}")
            self.fail(s.line, f"{where} has no {key_name(key)}")
        return s.keys[key]

    def string(self, value: str, line: int) -> str:
        if len(value) >= 2 and value[0] == value[-1] == "'":
            return value[1:-1]
        if "'" in value:
            self.fail(line, f"cannot read the quoted text {value!r}")
        return value

    def integer(self, value: str, line: int, what: str) -> int:
        try:
            x = parse_number(value)
        except ValueError:
            x = math.nan
        if not (math.isfinite(x) and x.is_integer()):
            self.fail(line, f"{what} must be a whole number, got {value!r}")
        return int(x)

    def numbers(self, text: str, line: int, what: str) -> list[float]:
        out = []
        for word in text.replace(",", " ").split():
            try:
                out.append(parse_number(word))
            except ValueError:
                self.fail(line, f"{what}: {word!r} is not a number")
        return out

    def array(self, value: str, line: int, what: str) -> list[float]:
        v = value.strip()
        if not (v.startswith("[") and v.endswith("]")):
            self.fail(line, f"{what} must be written [numbers ...], got {value!r}")
        return self.numbers(v[1:-1], line, what)

    # ------------------------------------------------------------------ parts
    def method(self, system: _Section, key: str, table: dict, kind: str) -> str:
        if key not in system.keys:
            return table[_DEFAULTS[kind][key]]
        value, line = system.keys[key]
        name = self.string(value, line)
        if name.lower() not in table:
            self.fail(
                line,
                f"{key_name(key)} {name!r} is not supported (expected one of "
                f"{', '.join(repr(k) for k in table)})",
            )
        return table[name.lower()]

    def variable(self, label, index, kind, n_inputs, count) -> Variable:
        s = self.section(label.lower(), index)
        if s is None:
            n, n_line = count
            reason = f"Num{label}s={n} (line {n_line}) needs [{label}{index}]"
            later = [x for x in self.sections if x.name == label.lower()]
            if not any(x.index > index for x in later):
                self.fail_end(reason)
            self.fail(n_line, reason)
        header = f"{label}{index}"
        v_name, v_line = self.required(s, "name", header)
        name = self.string(v_name, v_line)
        r_value, r_line = self.required(s, "range", header)
        universe = self.array(r_value, r_line, f"Range of {name!r}")
        if len(universe) != 2:
            self.fail(r_line, f"Range of {name!r} needs 2 numbers [lo hi]")
        if not (all(math.isfinite(u) for u in universe) and universe[0] < universe[1]):
            self.fail(r_line, f"Range of {name!r} needs finite lo < hi, got {universe}")
        n_value, n_line = self.required(s, "nummfs", header)
        n_mfs = self.integer(n_value, n_line, "NumMFs")
        mf_keys = {}
        for key, (value, line) in s.keys.items():
            if key in _VARIABLE_KEYS:
                continue
            m = re.fullmatch(r"mf(\d+)", key)
            if not m:
                self.fail(
                    line,
                    f"unknown key {key!r} in [{header}] (expected Name, Range, "
                    "NumMFs, MF1, MF2, ...)",
                )
            mf_keys[int(m.group(1))] = (value, line)
        for k in sorted(mf_keys):
            if not 1 <= k <= n_mfs:
                self.fail(
                    mf_keys[k][1],
                    f"MF{k} beyond NumMFs={n_mfs} (line {n_line}) of {name!r}",
                )
        terms = []
        for k in range(1, n_mfs + 1):
            if k not in mf_keys:
                reason = f"{name!r} has NumMFs={n_mfs} (line {n_line}) but no MF{k}"
                if s is self.sections[-1]:
                    self.fail_end(reason)
                self.fail(s.last_line, reason)
            terms.append(self.term(*mf_keys[k], k, name, label, kind, n_inputs))
        if not terms:
            self.fail(n_line, f"{name!r} needs at least one membership function")
        # MATLAB allows two MFs with one name (rules use indices): the label stays,
        # the key of the later one gets its index (variable.unique_names).
        keys = unique_names(t.label for t in terms)
        terms = [
            Term(k, t.shape, t.parameters, t.label)
            for k, t in zip(keys, terms, strict=True)
        ]
        return Variable(name, tuple(universe), tuple(terms))

    def term(self, value, line, k, var, label, kind, n_inputs) -> Term:
        m = _MF_VALUE.match(value)
        if not m:
            self.fail(line, f"MF{k} of {var!r}: expected 'name':'type',[parameters]")
        name, mf_type, text = m.group(1), m.group(2).strip(), m.group(3)
        mf = _MFS.get(mf_type.lower())
        if mf is None:
            self.fail(
                line,
                f"MF{k} {name!r} of {var!r}: membership function {mf_type!r} is not "
                f"supported (supported: {', '.join(_MFS)})",
            )
        sugeno_mf = mf.shape in ("constant", "linear")
        if label == "Output" and kind == "sugeno" and not sugeno_mf:
            self.fail(
                line, f"a Sugeno output needs 'constant' or 'linear', not {mf_type!r}"
            )
        if (label == "Input" or kind == "mamdani") and sugeno_mf:
            self.fail(
                line,
                f"{mf_type!r} is a Sugeno output function; a {kind} {label.lower()} "
                "needs a membership function",
            )
        params = self.numbers(text, line, f"MF{k} {name!r}")
        expected = n_inputs + 1 if mf.order is None else len(mf.order)
        if len(params) != expected:
            spec = (
                "one coefficient per input, then a constant"
                if mf.order is None
                else " ".join(SHAPES[mf.shape].parameters)
                if mf.shape in SHAPES
                else "c"
            )
            self.fail(
                line,
                f"MF{k} {name!r} of {var!r}: {mf_type} takes {expected} parameters "
                f"({spec}), got {len(params)}",
            )
        ours = params if mf.order is None else [params[i] for i in mf.order]
        try:
            return Term(name, mf.shape, tuple(ours))
        except ValueError as e:
            self.fail(line, f"MF{k} of {var!r}: {e}")

    def rule(self, line, text, inputs, outputs) -> Rule:
        n_in, n_out = len(inputs), len(outputs)
        m = _RULE.match(text)
        if m:
            ins = self.numbers(m.group(1), line, "rule")
            outs = self.numbers(m.group(2), line, "rule")
            weight = self.numbers(m.group(3), line, "rule weight")
            conn = self.numbers(m.group(4), line, "rule connective")
            if len(weight) != 1 or len(conn) != 1:
                self.fail(line, "expected one weight in (...) and one connective")
        else:  # the old form without punctuation: inputs outputs weight connective
            values = self.numbers(text.replace(":", " "), line, "rule")
            if len(values) != n_in + n_out + 2:
                self.fail(
                    line,
                    f"expected a rule 'i1 ... i{n_in}, o1 ... o{n_out} (weight) : "
                    f"1|2', got {text!r}",
                )
            ins, outs = values[:n_in], values[n_in : n_in + n_out]
            weight, conn = values[-2:-1], values[-1:]
        if len(ins) != n_in or len(outs) != n_out:
            self.fail(
                line,
                f"a rule needs {n_in} input and {n_out} output indices, got "
                f"{len(ins)} and {len(outs)}",
            )
        antecedent, consequent = [], []
        for v, x in zip(inputs, ins, strict=True):
            k = self.index(x, line, v)
            if k:
                antecedent.append((v.name, v.terms[abs(k) - 1].name, k < 0))
        for v, x in zip(outputs, outs, strict=True):
            k = self.index(x, line, v)
            if k < 0:
                self.fail(
                    line,
                    f"negated consequent (index {k} for output {v.name!r}) is not "
                    "supported",
                )
            if k:
                consequent.append((v.name, v.terms[k - 1].name))
        if not antecedent:
            self.fail(line, "a rule needs at least one input index other than 0")
        if not consequent:
            self.fail(line, "a rule needs at least one output index other than 0")
        if conn[0] not in (1.0, 2.0):
            self.fail(line, f"connective must be 1 (AND) or 2 (OR), got {conn[0]:g}")
        w = weight[0]
        if not (math.isfinite(w) and 0.0 <= w <= 1.0):
            self.fail(line, f"rule weight must be in [0, 1], got {w:g}")
        return Rule(
            tuple(antecedent), tuple(consequent), "and" if conn[0] == 1 else "or", w
        )

    def index(self, x: float, line: int, v: Variable) -> int:
        if not (math.isfinite(x) and x.is_integer()):
            self.fail(line, f"index {x:g} for {v.name!r} is not a whole number")
        k = int(x)
        if abs(k) > len(v.terms):
            self.fail(
                line,
                f"index {k} names a membership function {v.name!r} does not have "
                f"(it has {len(v.terms)}: {', '.join(v.term_names)})",
            )
        return k

    # ------------------------------------------------------------------ whole
    def system(self, resolution, grid) -> FuzzySystem:
        self.split()
        system = self.section("system")
        if system is None:
            if not self.sections:
                self.fail_end("expected a [System] section")
            self.fail(self.sections[0].line, "expected [System] first")
        for key, (_, line) in system.keys.items():
            if key not in _SYSTEM_KEYS:
                self.fail(
                    line,
                    f"unknown key {key!r} in [System] (expected "
                    f"{', '.join(key_name(k) for k in _SYSTEM_KEYS)})",
                )
        kind_value, kind_line = self.required(system, "type", "System")
        kind = self.string(kind_value, kind_line).lower()
        if kind not in ("mamdani", "sugeno"):
            self.fail(
                kind_line, f"Type {kind!r} is not supported ('mamdani' or 'sugeno')"
            )
        counts = {}
        for key, label in (("numinputs", "Input"), ("numoutputs", "Output")):
            value, line = self.required(system, key, "System")
            counts[label] = (self.integer(value, line, key_name(key)), line)
            n, n_line = counts[label]
            if n < 1:
                self.fail(n_line, f"{key_name(key)} must be at least 1")
            for s in self.sections:
                if s.name == label.lower() and not 1 <= s.index <= n:
                    self.fail(
                        s.line,
                        f"[{label}{s.index}] beyond {key_name(key)}={n} "
                        f"(line {n_line})",
                    )
        name = "fuzzy"
        if "name" in system.keys:
            name = self.string(*system.keys["name"])
        methods = dict(
            and_method=self.method(system, "andmethod", _AND, kind),
            or_method=self.method(system, "ormethod", _OR, kind),
            implication=self.method(system, "impmethod", _IMP, kind),
            aggregation=self.method(system, "aggmethod", _AGG, kind),
            defuzzifier=self.method(system, "defuzzmethod", _DEFUZZ[kind], kind),
        )
        n_in = counts["Input"][0]
        inputs = tuple(
            self.variable("Input", i, kind, n_in, counts["Input"])
            for i in range(1, n_in + 1)
        )
        outputs = tuple(
            self.variable("Output", i, kind, n_in, counts["Output"])
            for i in range(1, counts["Output"][0] + 1)
        )
        for label, variables in (("Input", inputs), ("Output", outputs)):
            names = [v.name for v in variables]
            for k, v in enumerate(names):
                if names.index(v) != k:
                    first = self.section(label.lower(), names.index(v) + 1)
                    self.fail(
                        self.section(label.lower(), k + 1).keys["name"][1],
                        f"[{label}{k + 1}] has the name {v!r} of [{label}"
                        f"{first.index}] (line {first.line}); an input and an output "
                        "may share a name, two inputs or two outputs may not",
                    )
        rules_section = self.section("rules")
        rows = rules_section.rows if rules_section else []
        rules = [self.rule(n, text, inputs, outputs) for n, text in rows]
        if "numrules" in system.keys:
            value, line = system.keys["numrules"]
            n_rules = self.integer(value, line, "NumRules")
            if n_rules != len(rules) and rules:
                # MATLAB's readfis reads the rules present, whatever NumRules says.
                self.warn(
                    line,
                    f"NumRules={n_rules} but [Rules] (line {rules_section.line}) has "
                    f"{len(rules)} rules; the {len(rules)} rules are used",
                )
        if not rules:
            self.fail_end("expected at least one rule in [Rules]")
        resolution, grid = self.grid(resolution, grid, kind)
        try:
            return FuzzySystem(
                inputs,
                outputs,
                tuple(rules),
                kind=kind,
                resolution=resolution,
                grid=grid,
                name=name,
                **methods,
            )
        except ValueError as e:
            self.fail(None, str(e))

    def grid(self, resolution, grid, kind):
        if kind == "sugeno":  # no output grid: keep the system's defaults
            return resolution or 201, grid or "endpoints"
        options = self.grid_options
        if resolution is None:
            text = options.get("resolution")
            if text is not None:
                try:
                    resolution = int(text)
                except ValueError:
                    resolution = None
            if resolution is None:
                resolution = MATLAB_RESOLUTION
        if grid is None:
            grid = options.get("grid", "endpoints")
            if grid not in ("endpoints", "midpoints"):
                grid = "endpoints"
        return resolution, grid


def key_name(key: str) -> str:
    """MATLAB's spelling of a lower-cased .fis key."""
    names = {
        "numinputs": "NumInputs",
        "numoutputs": "NumOutputs",
        "numrules": "NumRules",
        "nummfs": "NumMFs",
        "andmethod": "AndMethod",
        "ormethod": "OrMethod",
        "impmethod": "ImpMethod",
        "aggmethod": "AggMethod",
        "defuzzmethod": "DefuzzMethod",
    }
    return names.get(key, key.capitalize())


def loads(
    text: str, source: str = "<string>", *, resolution=None, grid=None
) -> tuple[FuzzySystem, Params]:
    """A system and its parameters from the text of a .fis file (see ``load_fis``).

    ``text`` is a ``str`` or the file's bytes (decoded as ``load_fis`` decodes them).
    """
    system = _Reader(text_of(text, source), source).system(resolution, grid)
    return system, system.init_params()


def load_fis(
    path, *, resolution: int | None = None, grid: str | None = None
) -> tuple[FuzzySystem, Params]:
    """Read a MATLAB ``.fis`` file.

    Args:
        path: the file.
        resolution: output samples for a Mamdani system; default: the file's
            ``% fuzzyjax:`` comment if it has one, else 101 (MATLAB's evalfis).
        grid: ``"endpoints"`` or ``"midpoints"``; default as for ``resolution``,
            else ``"endpoints"`` (MATLAB).

    Returns:
        ``(system, params)``, as ``fuzzyjax.presets.paper_controller`` returns them.

    Raises:
        FormatError: naming the file, the line and what was expected; nothing is
            returned from a file with any error.
    """
    text, source = read_source(path)
    return loads(text, source, resolution=resolution, grid=grid)


# ---------------------------------------------------------------------- writing
def _refuse(reason: str):
    raise ValueError(f"cannot write .fis: {reason}")


def _quoted(text: str, what: str) -> str:
    bad = [c for c in ("'", "\n", "\r") if c in text]
    if bad:
        _refuse(
            f"{what} {text!r} contains {bad[0]!r}: .fis quotes names in single quotes "
            "on one line, with no escape"
        )
    return f"'{text}'"


def _mf_line(k, var, term, label, fuzzylite_mfs) -> str:
    where = f"{label} {var.name!r}, term {term.name!r}"
    mf_name = _SHAPE_TO_MF.get(term.shape)
    if mf_name is None:
        _refuse(f"{where}: shape {term.shape!r} has no .fis membership function")
    mf = _MFS[mf_name]
    if not mf.matlab and not fuzzylite_mfs:
        _refuse(
            f"{where}: {term.shape} would be {mf_name!r}, which MATLAB cannot read "
            "(pass fuzzylite_mfs=True to write fuzzylite's extension)"
        )
    p = term.parameters
    if term.shape == "trapezoid":
        a, b, c, d = p
        if (math.isinf(a) and a != b) or (math.isinf(d) and c != d):
            _refuse(
                f"{where}: an infinite foot needs an infinite shoulder too "
                f"(a = b = -inf or c = d = inf), got {p}"
            )
    elif not all(math.isfinite(x) for x in p):
        _refuse(
            f"{where}: infinite parameters {p}; .fis writes only trapezoid open "
            "shoulders as Inf"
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


def _matlab_method(s: FuzzySystem) -> str:
    """The defuzzifier by MATLAB's name: fuzzylite's leftmost / rightmost maximum
    become som / lom where every output range has one sign."""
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
    lines = []
    if s.kind == "mamdani":
        lines.append(f"% fuzzyjax: resolution={s.resolution} grid={s.grid}")
    lines += [
        "[System]",
        f"Name={_quoted(s.name, 'system name')}",
        f"Type='{s.kind}'",
        "Version=2.0",
        f"NumInputs={len(s.inputs)}",
        f"NumOutputs={len(s.outputs)}",
        f"NumRules={len(s.rules)}",
        f"AndMethod='{_inverse(_AND, s.and_method, 'and_method')}'",
        f"OrMethod='{_inverse(_OR, s.or_method, 'or_method')}'",
        f"ImpMethod='{_inverse(_IMP, s.implication, 'implication')}'",
        f"AggMethod='{_inverse(_AGG, s.aggregation, 'aggregation')}'",
        f"DefuzzMethod='{_inverse(_DEFUZZ[s.kind], _matlab_method(s), 'defuzzifier')}'",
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
                for k, t in enumerate(v.terms, start=1)
            ]
    lines += ["", "[Rules]"]
    tables = s.tables
    for r, rule in enumerate(s.rules):
        ins = [
            0 if k < 0 else (-(k + 1) if neg else k + 1)
            for k, neg in zip(tables.antecedent[r], tables.negated[r], strict=True)
        ]
        outs = [0 if k < 0 else k + 1 for k in tables.consequent[r]]
        lines.append(
            f"{' '.join(map(str, ins))}, {' '.join(map(str, outs))} "
            f"({number(rule.weight)}) : {2 if rule.connective == 'or' else 1}"
        )
    return "\n".join(lines) + "\n"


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
        fuzzylite_mfs: also write shapes only fuzzylite reads in a .fis (rectangle,
            ramp, cosine, spike, concave); MATLAB cannot read such a file.

    Raises:
        ValueError: naming what the .fis format cannot express (see the module
            docstring); nothing is written then.
    """
    write_text(path, dumps(system, params, fuzzylite_mfs=fuzzylite_mfs))
