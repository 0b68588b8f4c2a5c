"""fuzzylite's example engines: which load, and how far fj.evaluate is from the
outputs fuzzylite computed (each engine's .fld table), in float64.

The engines are test data beside the project (``../shared/oracles/fuzzylite-
examples``, see ``tests/test_io_examples.py``). For each engine: whether the .fll
and the .fis load (or the reason they are refused), and the largest difference from
the table over its rows as a fraction of each output's range, as loaded and with
fuzzylite's activation tolerance (its General activation skips rules firing at or
below 1e-6: ``FUZZYLITE_GENERAL``, a threshold activation) (rows where no rule
fired, ``nan`` in the table, are left out; an output whose range is one point is
measured absolutely).

    python benchmarks/fuzzylite_examples.py [ROOT] [--only NAME ...]
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import jax
import numpy as np

import fuzzyjax as fj
from fuzzyjax.activation import Activation
from fuzzyjax.io import FormatError, load_fis, load_fll

DEFAULT_ROOT = Path(__file__).parents[2] / "shared/oracles/fuzzylite-examples"
FUZZYLITE_GENERAL = Activation("threshold", threshold=1e-6, comparison=">")


def read_fld(path: Path):
    rows = [line.split() for line in path.read_text().splitlines() if line.strip()]
    return rows[0], np.array(rows[1:], dtype=float)


def measure(root: Path, name: str) -> dict:
    """``{"fll": reason or None, "fis": reason or None, "error": max error,
    "tolerant": max error with fuzzylite's activation tolerance}``."""
    out = {"error": None, "tolerant": None}
    for ext, loader in (("fis", load_fis), ("fll", load_fll)):
        try:
            system, _ = loader(root / f"{name}.{ext}")
            out[ext] = None
        except FormatError as e:
            out[ext] = e.reason
    if out["fll"] is None:
        system, _ = load_fll(root / f"{name}.fll")
        _, table = read_fld(root / f"{name}.fld")
        n = len(system.inputs)
        x, expected = table[:, :n], table[:, n:]
        span = np.array([v.universe[1] - v.universe[0] for v in system.outputs])
        span = np.where(span > 0, span, 1.0)  # a one-point range: absolute error
        fired = ~np.isnan(expected)
        for key, s in (
            ("error", system),
            ("tolerant", replace(system, activation=FUZZYLITE_GENERAL)),
        ):
            if key == "tolerant" and system.activation.method != "general":
                s = system
            run = fj.evaluate_sequence if s.is_stateful else fj.evaluate
            with jax.enable_x64(True):
                params = s.init_params(np.float64)
                ours = np.asarray(run(s, params, x))  # (stateful: rows in order)
            out[key] = float(
                (np.where(fired, np.abs(ours - expected), 0.0) / span).max()
            )
    return out


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", nargs="?", type=Path, default=DEFAULT_ROOT)
    parser.add_argument("--only", nargs="*", default=None)
    args = parser.parse_args(argv)
    names = sorted(
        str(p.relative_to(args.root).with_suffix("")) for p in args.root.rglob("*.fld")
    )
    if args.only:
        names = [n for n in names if any(o in n for o in args.only)]
    results = {}
    for name in names:
        r = results[name] = measure(args.root, name)
        if r["error"] is not None:
            status = (
                f"loads, max error {r['error']:.2g} of range "
                f"({r['tolerant']:.2g} with fuzzylite's tolerance)"
            )
        else:
            status = f"refused: {r['fll']}"
        fis = "fis loads" if r["fis"] is None else f"fis refused: {r['fis']}"
        print(f"{name:44s} {status} | {fis}", flush=True)
    loaded = [r for r in results.values() if r["error"] is not None]
    for key, label in (
        ("error", "as loaded"),
        ("tolerant", "with fuzzylite's tolerance"),
    ):
        errors = [r[key] for r in loaded]
        print(
            f"{len(loaded)} of {len(results)} load; {label}: "
            f"{sum(e <= 1e-6 for e in errors)} within 1e-6 of range, all within "
            f"{max(errors, default=0):.2g}"
        )
    return results


if __name__ == "__main__":
    main()
