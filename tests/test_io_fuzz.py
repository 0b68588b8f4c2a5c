"""File fuzzer: mutated and truncated .fis / .fll text, random bytes, every encoding.

Each case either loads (a valid system) or raises a ``FormatError`` that names the
file and a line of it; never another exception, never a hang (each case has a time
limit). The quick setting runs in ``make test``; ``FUZZYJAX_FUZZ_CASES=20000`` (per
format) runs a long one, and ``FUZZYJAX_FUZZ_SEED`` picks another stream.
"""

from __future__ import annotations

import codecs
import os
import signal
import warnings

import numpy as np
import pytest
from io_systems import HAND_WRITTEN_MAMDANI, HAND_WRITTEN_SUGENO
from test_io_names import ODD_NAMES

import fuzzyjax as fj
from fuzzyjax.io import FormatError
from fuzzyjax.io import fis as fisio
from fuzzyjax.io import fll as fllio
from fuzzyjax.io.common import lines, text_of

CASES = int(os.environ.get("FUZZYJAX_FUZZ_CASES", "400"))
SEED = int(os.environ.get("FUZZYJAX_FUZZ_SEED", "0"))
LIMIT_S = 2.0  # per case; loading these files takes milliseconds

FIS_SEEDS = (HAND_WRITTEN_MAMDANI, HAND_WRITTEN_SUGENO, ODD_NAMES)
FLL_SEEDS = tuple(fllio.dumps(*fisio.loads(text)) for text in FIS_SEEDS) + (
    fllio.dumps(*fj.presets.paper_controller()),
)
SIGNIFICANT = list("[]'\"(),:=%#\n\r\t -+.0123456789eE") + [
    "Inf",
    "-inf",
    "nan",
    "1_00",
    "\uff11",
    "1e999",
    "1e-999",
    "\ufeff",
    "\u2028",
    "\x00",
    "é",
    " then ",
    " and ",
    " or ",
    " not ",
    " very ",
    " with ",
    " is ",
    "NumMFs=",
    "MF9=",
    "[Input9]",
    "[Rules]",
    "term: ",
    "rule: ",
    "InputVariable: ",
    "OutputVariable: ",
]
ENCODINGS = (
    lambda t: t.encode("utf-8", "surrogatepass"),
    lambda t: codecs.BOM_UTF8 + t.encode("utf-8", "surrogatepass"),
    lambda t: codecs.BOM_UTF16_LE + t.encode("utf-16-le", "surrogatepass"),
    lambda t: codecs.BOM_UTF16_BE + t.encode("utf-16-be", "surrogatepass"),
    lambda t: t.encode("cp1252", "replace"),
)


def mutate(rng, text: str) -> bytes:
    lines = text.split("\n")
    for _ in range(int(rng.integers(1, 4))):
        op = int(rng.integers(8))
        if op == 0 and lines:  # delete a line
            del lines[int(rng.integers(len(lines)))]
        elif op == 1 and lines:  # repeat a line
            k = int(rng.integers(len(lines)))
            lines.insert(k, lines[k])
        elif op == 2 and len(lines) > 1:  # swap two lines
            i, j = rng.integers(len(lines), size=2)
            lines[i], lines[j] = lines[j], lines[i]
        else:  # edit characters of one line
            k = int(rng.integers(len(lines))) if lines else 0
            line = lines[k] if lines else ""
            at = int(rng.integers(len(line) + 1))
            if op in (3, 4):
                line = line[:at] + str(rng.choice(SIGNIFICANT)) + line[at:]
            elif op == 5:
                line = line[:at] + line[at + int(rng.integers(1, 6)) :]
            elif op == 6:
                line = line[:at] + chr(int(rng.integers(1, 0x3000))) + line[at + 1 :]
            else:
                line = line[:at]
            if lines:
                lines[k] = line
            else:
                lines = [line]
    text = "\n".join(lines)
    if rng.random() < 0.2:
        text = text[: int(rng.integers(len(text) + 1))]  # truncated
    data = ENCODINGS[int(rng.integers(len(ENCODINGS)))](text)
    if rng.random() < 0.1:  # flip bytes after encoding
        data = bytearray(data)
        for _ in range(int(rng.integers(1, 4))):
            if data:
                data[int(rng.integers(len(data)))] = int(rng.integers(256))
        data = bytes(data)
    return data


def random_bytes(rng) -> bytes:
    return bytes(rng.integers(0, 256, int(rng.integers(0, 400))).astype(np.uint8))


class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout


def check(loads, data: bytes, source: str):
    """One case: a system, or a FormatError naming ``source`` and a line."""
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, LIMIT_S)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            system, params = loads(data, source)
    except FormatError as e:
        assert e.source == source, (e, data)
        if e.line is None:  # only a file that cannot be decoded is named whole
            assert "cannot read the bytes" in e.reason, (e, data)
        else:
            n_lines = len(lines(text_of(data, source))) if data else 0
            assert 1 <= e.line <= max(n_lines, 1), (e, data)
        return "refused"
    except _Timeout:
        raise AssertionError(f"{source}: no answer in {LIMIT_S} s: {data!r}") from None
    except Exception as e:  # noqa: BLE001  (the fuzzer's whole point)
        raise AssertionError(f"{source}: {type(e).__name__}: {e}\n{data!r}") from e
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    assert isinstance(system, fj.FuzzySystem)
    system.check_params(params)
    return "loaded"


@pytest.mark.parametrize(
    "fmt, loads, seeds",
    [("fis", fisio.loads, FIS_SEEDS), ("fll", fllio.loads, FLL_SEEDS)],
)
def test_mutated_files_load_or_name_file_and_line(fmt, loads, seeds, record_property):
    rng = np.random.default_rng([SEED, len(fmt)])
    outcomes = {"loaded": 0, "refused": 0}
    for case in range(CASES):
        if case % 10 == 9:
            data = random_bytes(rng)
        else:
            data = mutate(rng, seeds[int(rng.integers(len(seeds)))])
        outcomes[check(loads, data, f"case{case}.{fmt}")] += 1
    record_property("outcomes", outcomes)
    # the mutations are small: some files still load, most are refused
    assert outcomes["loaded"] > 0 and outcomes["refused"] > CASES // 4


def test_the_seeds_themselves_load():
    for text in FIS_SEEDS:
        assert check(fisio.loads, text.encode(), "s.fis") == "loaded"
    for text in FLL_SEEDS:
        assert check(fllio.loads, text.encode(), "s.fll") == "loaded"
