"""Spellings of one .fis file that MATLAB's ``readfis`` reads as the same system load
as the same system: every corpus file that loads and the hand-written ones, each
rewritten at random with edits that change no value. Spaces and tabs around ``=``,
``:``, ``,`` and inside brackets, commas between numbers, numbers written another way
(``5`` as ``5.0``, ``+5``, ``5.00000000000000000e+00``), blank lines and ``%``
comments between lines, ``%`` comments after values and headers, trailing spaces,
rules with their punctuation spaced, dropped (``1 1 1 1 2``) or kept, CRLF or CR
line ends and a UTF-8 byte-order mark. ``FUZZYJAX_VARIANTS`` sets the rewrites per
file (default 3) and ``FUZZYJAX_VARIANTS_SEED`` the stream."""

from __future__ import annotations

import codecs
import csv
import os
import re
import warnings
from pathlib import Path

import jax
import numpy as np
import pytest
from io_systems import HAND_WRITTEN_MAMDANI, HAND_WRITTEN_SUGENO

from fuzzyjax.io import fis as fisio
from fuzzyjax.io.common import text_of

VARIANTS = int(os.environ.get("FUZZYJAX_VARIANTS", "3"))
SEED = int(os.environ.get("FUZZYJAX_VARIANTS_SEED", "0"))
CORPUS = Path(__file__).parent / "corpus"
with open(CORPUS / "MANIFEST.csv", newline="", encoding="utf-8") as f:
    LOADS = [r["file"] for r in csv.DictReader(f) if r["class"] == "loads"]

_KEY = re.compile(r"^(\s*[A-Za-z][A-Za-z0-9_]*)\s*=\s*(.*?)\s*$")
_MF = re.compile(r"^'(.*)'\s*:\s*'([^']*)'\s*,\s*\[(.*)\]$")
_RULE = re.compile(r"^([^,]*),([^(]*)\(([^)]*)\)\s*:\s*(\S+)$")
_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


def _space(rng) -> str:
    return str(rng.choice(["", "", " ", "  ", "\t"]))


def _number(rng, word: str) -> str:
    """``word`` written another way that reads as the same double."""
    if not _NUMBER.match(word):
        return word  # (Inf, -Inf, NaN stay as they are)
    x = float(word)
    forms = [word, repr(x), f"{x:.17e}"]
    if float(f"{x:.17g}") == x:
        forms.append(f"{x:.17g}")
    if x >= 0 and not word.startswith(("+", "-")):
        forms.append("+" + word)
    if x == int(x) and abs(x) < 1e15 and "e" not in word.lower():
        forms.append(word + ".0" if "." not in word else word + "0")
    return str(rng.choice(forms))


def _numbers(rng, inside: str) -> str:
    words = inside.replace(",", " ").split()
    sep = str(rng.choice([" ", "  ", ",", ", ", " , ", "\t"]))
    return _space(rng) + sep.join(_number(rng, w) for w in words) + _space(rng)


def _value(rng, key: str, value: str) -> str:
    if key.strip().lower().startswith("mf"):
        m = _MF.match(value)
        if m:
            s = [_space(rng) for _ in range(4)]
            return (
                f"'{m.group(1)}'{s[0]}:{s[1]}'{m.group(2)}'{s[2]},{s[3]}"
                f"[{_numbers(rng, m.group(3))}]"
            )
        return value
    if value.startswith("[") and value.endswith("]"):
        return f"[{_numbers(rng, value[1:-1])}]"
    if _NUMBER.match(value):
        return _number(rng, value)
    return value


def _rule(rng, line: str) -> str:
    m = _RULE.match(line)
    if not m:
        return line
    ins, outs, weight, conn = (g.split() for g in m.groups())
    form = int(rng.integers(3))
    w = " ".join(_number(rng, x) for x in weight)
    if form == 0:  # readfis blanks the punctuation: the numbers in order
        return " ".join([*ins, *outs, w, *conn])
    if form == 1:
        return f"{' '.join(ins)} {' '.join(outs)} ({w}) : {conn[0]}"
    s = [_space(rng) for _ in range(5)]
    return (
        f"{' '.join(ins)}{s[0]},{s[1]}{' '.join(outs)}{s[2]}({w}){s[3]}:{s[4]}{conn[0]}"
    )


def variant(rng, text: str) -> bytes:
    """``text`` rewritten with edits that change no value (see the docstring)."""
    out, section = [], None
    for line in re.split(r"\r\n|\r|\n", text):
        stripped = line.strip()
        if stripped.startswith("["):
            section = stripped.lower()
        elif stripped and not stripped.startswith(("%", "#")) and "%" not in line:
            if section == "[rules]":
                line = _rule(rng, stripped)
            else:
                m = _KEY.match(line)
                if m:
                    key, value = m.groups()
                    line = f"{key}{_space(rng)}={_space(rng)}{_value(rng, key, value)}"
            if section != "[rules]" and rng.random() < 0.15:
                line += f"{_space(rng)}% a comment: 'quoted', [1 2], x=3"
        elif stripped.startswith("[") and rng.random() < 0.15:
            line += " % a comment"
        if rng.random() < 0.1:
            line += str(rng.choice([" ", "\t", "  "]))
        out.append(line)
        if rng.random() < 0.1:
            out.append(str(rng.choice(["", "%", "% [Input9] NumMFs=4 a comment"])))
    end = str(rng.choice(["\n", "\r\n", "\r"]))
    data = end.join(out).encode("utf-8")
    return codecs.BOM_UTF8 + data if rng.random() < 0.2 else data


def _load(data: bytes):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        system, params = fisio.loads(text_of(data, "variant.fis"), "variant.fis")
    return system, params, sorted(str(w.message).split(": ", 1)[-1] for w in caught)


SOURCES = [("hand_mamdani", HAND_WRITTEN_MAMDANI), ("hand_sugeno", HAND_WRITTEN_SUGENO)]
SOURCES += [
    (name, text_of((CORPUS / "fis" / name).read_bytes(), name)) for name in LOADS
]


@pytest.mark.parametrize("name, text", SOURCES, ids=[n for n, _ in SOURCES])
def test_spellings_readfis_reads_alike_load_alike(name, text):
    system, params, said = _load(text.encode("utf-8"))
    rng = np.random.default_rng([SEED, sum(name.encode())])
    for _ in range(VARIANTS):
        data = variant(rng, text)
        got, got_params, got_said = _load(data)
        assert got == system, data.decode("utf-8", "replace")[:2000]
        same = jax.tree.map(
            lambda a, b: bool(np.array_equal(a, b, equal_nan=True)),
            got_params,
            params,
        )
        assert all(jax.tree.leaves(same))
        assert len(got_said) == len(said)


def test_the_rewrites_change_the_text():
    """A rewrite that left every file as it was would test nothing."""
    rng = np.random.default_rng(0)
    changed = sum(variant(rng, t) != t.encode("utf-8") for _, t in SOURCES[:20])
    assert changed >= 18
    rule = _rule(np.random.default_rng(1), "1 1, 1 (1) : 2")
    assert re.fullmatch(r"1 1\s*,?\s*1\s*\(?1\)?\s*:?\s*2", rule)
