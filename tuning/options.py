"""Option checking for the tuning commands: every bad value is one line, exit 2.

One layer for every command line of ``tuning``: ``Parser`` (an ``argparse`` parser
whose errors are one line on stderr and exit status 2), option types that refuse
what the run could not use (``integer``, ``real``, ``SEED``, ``folder``: ranges
are part of the type and shown in ``--help``), ``prepare_folder`` (an output folder
that can be written, checked before any work) and ``guarded`` (the entry point:
``UsageError``, a refused checkpoint or file, or an ``OSError`` while writing
become one line and exit status 2, never a traceback).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

# Every real option is used in float32 at least: it must be finite there.
FLOAT32_MAX = float(np.finfo(np.float32).max)
SEED_MAX = 2**32 - 1


class UsageError(Exception):
    """A bad option, reported as one line without a traceback."""


class Parser(argparse.ArgumentParser):
    """``argparse.ArgumentParser`` with one-line errors and ranges in the help.

    An option whose ``type`` has a ``domain`` (the types of this module) shows it
    in its help text.
    """

    def add_argument(self, *names, **kwargs):
        domain = getattr(kwargs.get("type"), "domain", None)
        if domain and "help" in kwargs:
            kwargs["help"] = f"{kwargs['help']} [{domain}]"
        return super().add_argument(*names, **kwargs)

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {_one_line(message)}\n")


class _Type:
    """An argparse ``type``: ``check(text) -> value`` with a ``domain`` text."""

    def __init__(self, name: str, domain: str, check: Callable):
        self.__name__ = name
        self.domain = domain
        self._check = check

    def __call__(self, text):
        return self._check(text)

    def __repr__(self):
        return self.__name__


def integer(lo: int, hi: int) -> _Type:
    """An integer option in ``[lo, hi]`` (decimal digits, optional sign)."""

    def check(text):
        value = str(text).strip()
        digits = value[1:] if value[:1] in "+-" else value
        if not (digits.isascii() and digits.isdigit()):
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}")
        if len(digits) > 30:  # far outside any range here; int() of it is slow
            raise argparse.ArgumentTypeError(f"must be {lo} to {hi}, got {text!r}")
        number = int(value)
        if not lo <= number <= hi:
            raise argparse.ArgumentTypeError(f"must be {lo} to {hi}, got {number}")
        return number

    return _Type("integer", f"{lo} to {hi}", check)


def real(
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
) -> _Type:
    """A finite real option (finite in float32) in the interval given.

    Args:
        lo, hi: the bounds (``None``: none but finiteness).
        lo_open, hi_open: whether the bound itself is refused.
    """
    left = "" if lo is None else f"{'>' if lo_open else '>='} {lo:g}"
    right = "" if hi is None else f"{'<' if hi_open else '<='} {hi:g}"
    domain = ", ".join(s for s in (left, right, "finite") if s)

    def check(text):
        try:
            value = float(str(text).strip())
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected a number, got {text!r}"
            ) from None
        if not (math.isfinite(value) and abs(value) <= FLOAT32_MAX):
            raise argparse.ArgumentTypeError(
                f"must be finite (in float32), got {text!r}"
            )
        below = lo is not None and (value <= lo if lo_open else value < lo)
        above = hi is not None and (value >= hi if hi_open else value > hi)
        if below or above:
            raise argparse.ArgumentTypeError(f"must be {domain}, got {value:g}")
        return value

    return _Type("real", domain, check)


SEED = integer(0, SEED_MAX)


def _folder(text):
    value = str(text)
    if not value.strip():
        raise argparse.ArgumentTypeError(
            "the output folder must be named (an empty name would write into the "
            "current folder)"
        )
    if "\x00" in value:
        raise argparse.ArgumentTypeError(f"not a valid folder name: {value!r}")
    return value


folder = _Type("folder", "", _folder)


def prepare_folder(path, flag: str = "--out") -> Path:
    """Create the output folder ``path`` and check that files can be written in it.

    Raises:
        UsageError: when a part of ``path`` is a file, the folder cannot be
            created, or a file cannot be written in it (the reason named).
    """
    out = Path(path)
    try:
        for part in (out, *out.parents):
            if part.exists() or part.is_symlink():
                if not part.is_dir():
                    what = "is" if part == out else f"is under {part}, which is"
                    raise UsageError(f"{flag} {out} {what} not a folder")
                break
        out.mkdir(parents=True, exist_ok=True)
        handle, probe = tempfile.mkstemp(prefix=".write-test-", dir=out)
        os.close(handle)
        os.unlink(probe)
    except OSError as e:
        raise UsageError(f"{flag} {out}: cannot write there ({_reason(e)})") from None
    return out


def _reason(error: OSError) -> str:
    return error.strerror or str(error)


def _one_line(message) -> str:
    return " ".join(str(message).split())


def guarded(prog: str, run: Callable[[], int], refused=()) -> int:
    """Call ``run()``; a ``UsageError``, an exception of ``refused`` or an
    ``OSError`` becomes one line on stderr and exit status 2 (the parser's own
    exits, ``--help`` and its one-line errors, return their status). A warning
    is one line on stderr too (``PROG: warning: ...``).

    Args:
        prog: the command's name, first on the line.
        run: the command; returns its exit status.
        refused: further exception types that mean bad input (a corrupt
            checkpoint, a file the loader refuses).

    The run keeps its compiled programs for the next one
    (``tuning.compile_cache``).
    """
    from .compile_cache import enable

    def show(message, category, filename, lineno, file=None, line=None):
        print(f"{prog}: warning: {_one_line(message)}", file=sys.stderr)

    enable()
    with warnings.catch_warnings():
        warnings.showwarning = show  # a warning is one line too (restored on exit)
        try:
            return run()
        except SystemExit as e:  # argparse: --help (0), or its one-line error (2)
            return e.code
        except (UsageError, *refused) as e:
            message = _one_line(e)
        except OSError as e:
            where = f" {e.filename}" if e.filename else ""
            message = f"cannot read or write{where}: {_reason(e)}"
    print(f"{prog}: error: {message}", file=sys.stderr)
    return 2
