"""Reading a ``best.json`` of ``python -m tuning`` (``--tuned`` of the
reproduction), every field checked before any work.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..options import FLOAT32_MAX, UsageError


def _number(record, key, where):
    value = record[key]
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise UsageError(f"{where}: {key!r} must be a number, got {value!r}")
    if not (abs(value) <= FLOAT32_MAX):  # refuses NaN, inf and huge integers
        raise UsageError(f"{where}: {key!r} must be finite, got {value!r}")
    return float(value)


def tuned_record(path) -> dict:
    """Read and check a ``best.json`` of ``python -m tuning`` (the paper's FLC).

    Checked: a JSON object whose ``vector`` is the paper's nine numbers, finite,
    inside the bounds and in the partitions' order; ``cost`` and ``pso_cost``
    numbers where present; a ``ga`` record, where present, whose chromosome
    is a list of 0/1 of the candidates' length keeping at least one rule.

    Raises:
        UsageError: naming the file and the offending field.
    """
    from .. import rulebase
    from . import objectives

    where = f"--tuned {path}"
    try:
        record = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise UsageError(f"{where}: no such file") from None
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as e:
        raise UsageError(f"{where}: not a readable JSON file ({e})") from None
    if not isinstance(record, dict) or not isinstance(record.get("vector"), list):
        raise UsageError(f"{where}: not a best.json with a 'vector' list")
    vector = record["vector"]
    if len(vector) != 9:
        raise UsageError(f"{where}: 'vector' needs 9 numbers, got {len(vector)}")
    values = np.array([_number({"vector": v}, "vector", where) for v in vector])
    lower, upper = np.array(objectives.PAPER_LOWER), np.array(objectives.PAPER_UPPER)
    if np.any(values < lower) or np.any(values > upper):
        raise UsageError(
            f"{where}: 'vector' outside the bounds (e_theta peaks in [-180, 180] "
            "deg, e_d peaks in [0, 100] mm)"
        )
    heading, distance = values[[4, 3, 0, 1, 2]], values[5:]
    if np.any(np.diff(heading) < 0) or np.any(np.diff(distance) < 0):
        raise UsageError(
            f"{where}: 'vector' peaks out of order (a4 <= a3 <= a0 <= a1 <= a2, "
            "b1 <= b2 <= b3 <= b4)"
        )
    record = {**record, "vector": values.tolist()}
    for key in ("cost", "pso_cost"):
        if key in record:
            record[key] = _number(record, key, where)
    ga = record.get("ga")
    if ga:
        if not isinstance(ga, dict) or not isinstance(ga.get("chromosome"), list):
            raise UsageError(f"{where}: 'ga' must hold a 'chromosome' list")
        import fuzzyjax as fj

        cands = rulebase.candidates(fj.presets.paper_system())
        bits = ga["chromosome"]
        if len(bits) != cands.num_genes or any(
            isinstance(b, bool) or b not in (0, 1) for b in bits
        ):
            raise UsageError(
                f"{where}: 'ga' chromosome must be {cands.num_genes} bits (0 or 1)"
            )
        if not cands.num_active(np.asarray(bits, bool)):
            raise UsageError(f"{where}: 'ga' chromosome removes every rule")
        for key in ("rules_before", "rules_after", "cost_before", "cost_after"):
            if key not in ga:
                raise UsageError(f"{where}: 'ga' has no {key!r}")
            _number(ga, key, f"{where} 'ga'")
    return record
