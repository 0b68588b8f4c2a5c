"""Export a fuzzy system as dependency-free C99 (for a microcontroller or a desktop).

``save_c(system, params, path)`` writes ``NAME.h`` and ``NAME.c``::

    void NAME_evaluate(const float in[NAME_N_INPUTS], float out[NAME_N_OUTPUTS]);
    void NAME_firing_strengths(const float in[NAME_N_INPUTS],
                               float strength[NAME_N_RULES]);

with ``NAME_IN_<input>`` / ``NAME_OUT_<output>`` for the order of ``in`` and ``out``
and the universes (and units, when given) in comments. The code has no dynamic
memory and no writable globals (it is reentrant), calls the C library only for what
the shapes need (``exp`` for Gaussian, bell, sigmoid and spike sets, ``log`` for
bells, ``cos`` for cosines, ``sqrt`` for the ``somewhat`` and ``seldom`` hedges),
compiles cleanly with ``-Wall -Wextra -Werror -std=c99
-pedantic`` and can be included from C++. ``dtype="double"`` writes ``double``
instead of ``float``.

It computes what ``fj.evaluate`` computes, in the same order of operations: the
output sets sampled on fuzzyjax's grid, inputs off the universe evaluated as they
are (infinite ones take each membership function's limit), a set or rule base empty
only where its total is below the type's smallest normal number, the centroid
relative to the grid and clamped to it, overflowing Sugeno consequents at the
largest finite value. A NaN input has degree 0 in every term, and so does its
negation (``not`` gives 0, not 1, and so does any hedge of it): a rule that ANDs it
does not fire, and with OR (every s-norm has 0 as its neutral element) its other
clauses decide, as in ``fj.evaluate``; the header says so too. Mamdani rows whose
every rule fires below the type's range are taken in log space, as
``fuzzyjax.underflow`` takes them (``_c_underflow``). fuzzylite's norms, hedges and
activation methods are written by ``_c_norms``. Names that are not C identifiers are
mangled as ``fuzzyjax.io._c_names`` describes. A system with a feature this module
does not know (a membership shape, operator, defuzzifier or setting) is refused with
a ``ValueError`` naming it, and nothing is written.

Command line: ``python -m fuzzyjax.io.c FILE.fis|FILE.fll --out DIR``.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path
from typing import NamedTuple

import jax
import numpy as np

from ..inference import check_universes
from ..norms import SNORMS, TNORMS
from ..rules import Rule
from ..system import FuzzySystem, Params, check_system
from ..variable import Term, Variable
from . import _c_names
from ._c_emit import Writer
from ._c_outputs import sample_output_sets
from ._c_terms import CType
from .common import write_text

# What this exporter knows; anything else is refused.
KNOWN = {
    "kind": ("mamdani", "sugeno"),
    "and_method": tuple(TNORMS),
    "or_method": tuple(SNORMS),
    "implication": tuple(TNORMS),
    "aggregation": tuple(SNORMS),
    "grid": ("endpoints", "midpoints"),
}
DEFUZZIFIERS = {
    "mamdani": (
        "centroid",
        "bisector",
        "mom",
        "som",
        "lom",
        "leftmost_maximum",
        "rightmost_maximum",
        "middle_of_first_maximum",
    ),
    "sugeno": ("weighted_average", "weighted_sum"),
}
INPUT_SHAPES = (
    "triangle",
    "trapezoid",
    "gaussian",
    "bell",
    "sigmoid",
    "gaussian2",
    "sshape",
    "zshape",
    "pishape",
    "rectangle",
    "sigmoid_difference",
    "sigmoid_product",
    "ramp",
    "cosine",
    "spike",
    "concave",
    "discrete",
    "binary",
    "unordered_triangle",
    "unordered_trapezoid",
)
# The fields of the structure this exporter reads; a field added later must keep its
# default value (its feature unused) for the export to go ahead.
FIELDS = {
    FuzzySystem: {
        "inputs",
        "outputs",
        "rules",
        "kind",
        "and_method",
        "or_method",
        "implication",
        "aggregation",
        "defuzzifier",
        "resolution",
        "grid",
        "defaults",
        "name",
        "activation",
    },
    Variable: {"name", "universe", "terms", "unit", "lock_range"},
    Term: {"name", "shape", "parameters", "label"},
    Rule: {
        "antecedent",
        "consequent",
        "connective",
        "weight",
        "hedges",
        "consequent_hedges",
        "complemented",
    },
}


class CCode(NamedTuple):
    """An exported system: ``name`` (the C prefix and file stem), the header's text
    and the source's text."""

    name: str
    header: str
    source: str


def _refuse(what: str):
    raise ValueError(f"the C export cannot express {what}; nothing was written")


def _check_fields(obj, label: str):
    for f in dataclasses.fields(obj):
        if f.name in FIELDS[type(obj)]:
            continue
        default = f.default
        if (
            default is dataclasses.MISSING
            and f.default_factory is not dataclasses.MISSING
        ):
            default = f.default_factory()
        if default is dataclasses.MISSING or getattr(obj, f.name) != default:
            _refuse(f"{label} {f.name} = {getattr(obj, f.name)!r}")


def check_exportable(system: FuzzySystem) -> None:
    """Raise ``ValueError`` naming the first feature of ``system`` the export lacks."""
    check_system(system, None)  # (type-1 systems only)
    _check_fields(system, "the system's")
    if not system.rules:
        _refuse("a system without rules (every output would be its default)")
    for setting, allowed in KNOWN.items():
        value = getattr(system, setting)
        if system.kind == "sugeno" and setting in ("implication", "aggregation"):
            continue  # fuzzyjax's Sugeno inference does not use them
        if value not in allowed:
            _refuse(f"{setting} {value!r}")
    for o, v in enumerate(system.outputs):
        if system.defuzzifier_of(o) not in DEFUZZIFIERS[system.kind]:
            _refuse(
                f"the {system.kind} defuzzifier {system.defuzzifier_of(o)!r} "
                f"(output {v.name!r})"
            )
    for label, variables in (("input", system.inputs), ("output", system.outputs)):
        for v in variables:
            _check_fields(v, f"{label} {v.name!r}:")
            if not v.terms and label == "output":  # (inputs read by linear ones)
                _refuse(f"output {v.name!r} without terms")
            for t in v.terms:
                _check_fields(t, f"{label} {v.name!r}, term {t.name!r}:")
                if label == "input" and t.shape not in INPUT_SHAPES:
                    _refuse(f"input {v.name!r}, term {t.name!r}: shape {t.shape!r}")
                if system.kind == "sugeno" and label == "output":
                    if t.shape not in ("constant", "linear"):
                        _refuse(
                            f"output {v.name!r}, term {t.name!r}: Sugeno shape "
                            f"{t.shape!r}"
                        )
    for r, rule in enumerate(system.rules):
        _check_fields(rule, f"rule {r + 1}:")
        if rule.connective not in ("and", "or"):
            _refuse(f"rule {r + 1}: connective {rule.connective!r}")
        if system.chained_clauses[r]:
            _refuse(f"rule {r + 1}: a premise on an output (a chained engine)")


def _check_values(system: FuzzySystem, params: Params):
    for label, variables, block in (
        ("input", system.inputs, params.inputs),
        ("output", system.outputs, params.outputs),
    ):
        for v in variables:
            for t in v.terms:
                p = np.asarray(block[v.name][t.name], dtype=np.float64)
                bad = (
                    np.isnan(p)
                    if label == "input" or system.kind == "mamdani"
                    else (~np.isfinite(p))
                )
                if bad.any():
                    raise ValueError(
                        f"params for {label} {v.name!r}, term {t.name!r}: {p} "
                        "cannot be exported (NaN or infinite)"
                    )
    w = np.asarray(params.rule_weights, dtype=np.float64)
    if not np.isfinite(w).all():
        raise ValueError(f"rule_weights {w} cannot be exported (not finite)")


def dumps_c(
    system: FuzzySystem,
    params: Params,
    *,
    name: str | None = None,
    dtype: str = "float",
    units: dict | None = None,
) -> CCode:
    """The C header and source of ``system`` with the values of ``params``.

    Args:
        system: the fuzzy system.
        params: its parameters (``system.init_params()`` or tuned ones); concrete.
        name: the C prefix and file stem; default the system's name, mangled into
            an identifier.
        dtype: ``"float"`` (the default, for a microcontroller) or ``"double"``.
        units: optional ``{variable name: unit}`` for the header's comments;
            default each variable's ``unit``.

    Returns:
        A ``CCode``.

    Raises:
        ValueError: a feature the export does not know, parameters that are NaN, or
            a bad ``dtype``.
    """
    ctype = CType(dtype)
    check_exportable(system)
    system.check_params(params)
    _check_values(system, params)
    check_universes(system, ctype.np)
    prefix = _c_names.identifier(system.name if name is None else name)
    with jax.enable_x64(dtype == "double"):
        sampled = (
            sample_output_sets(system, params, ctype)
            if system.kind == "mamdani"
            else None
        )
    writer = Writer(system, params, prefix, ctype, units, sampled)
    source = writer.source(f"{prefix}.h")
    return CCode(prefix, writer.header(), source)


def save_c(
    system: FuzzySystem,
    params: Params,
    path,
    *,
    name: str | None = None,
    dtype: str = "float",
    units: dict | None = None,
) -> tuple[Path, Path]:
    """Write ``NAME.h`` and ``NAME.c`` for ``system`` with ``params``.

    Args:
        system, params, dtype, units: as for ``dumps_c``.
        path: a directory (created if missing), or a ``.c`` / ``.h`` file path whose
            stem is the name (unless ``name`` is given) and whose folder receives
            both files.
        name: the C prefix and file stem (see ``dumps_c``).

    Returns:
        The paths of the header and the source.
    """
    path = Path(path)
    if path.suffix in (".c", ".h"):
        folder, name = path.parent, name or path.stem
    else:
        folder = path
    code = dumps_c(system, params, name=name, dtype=dtype, units=units)
    if folder.exists() and not folder.is_dir():
        raise NotADirectoryError(f"cannot write into {folder}: it is a file")
    folder.mkdir(parents=True, exist_ok=True)
    header, source = folder / f"{code.name}.h", folder / f"{code.name}.c"
    write_text(header, code.header)
    write_text(source, code.source)
    return header, source


def main(argv=None) -> int:
    """``python -m fuzzyjax.io.c FILE.fis|FILE.fll --out DIR [--name N] [--double]``."""
    from . import load_fis, load_fll

    parser = argparse.ArgumentParser(
        prog="python -m fuzzyjax.io.c",
        description="Export a .fis or .fll fuzzy system as C99 (NAME.h, NAME.c).",
    )
    parser.add_argument("file", type=Path, help="a MATLAB .fis or fuzzylite .fll file")
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--name", help="C prefix and file stem (default: the file's)")
    parser.add_argument(
        "--dtype", choices=("float", "double"), default="float", help="C type"
    )
    args = parser.parse_args(argv)
    loaders = {".fis": load_fis, ".fll": load_fll}
    if args.file.suffix.lower() not in loaders:
        parser.error(f"{args.file}: expected a .fis or .fll file")
    system, params = loaders[args.file.suffix.lower()](args.file)
    name = args.name or _c_names.identifier(args.file.stem)
    try:
        written = save_c(system, params, args.out, name=name, dtype=args.dtype)
    except ValueError as error:
        print(f"{args.file}: {error}", file=sys.stderr)
        return 1
    for p in written:
        print(p)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
