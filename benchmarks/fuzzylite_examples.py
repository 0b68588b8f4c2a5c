"""fuzzylite's example engines: which load, and how far fj.evaluate is from the
outputs fuzzylite computed (each engine's .fld table), in float64.

The engines are test data beside the project (``../shared/oracles/fuzzylite-
examples``, see ``tests/test_io_examples.py``). For each engine: whether the .fll
and the .fis load (or the reason they are refused), and the largest difference from
the table over its rows as a fraction of each output's range (rows where no rule
fired, ``nan`` in the table, are left out; an output whose range is one point is
measured absolutely).

    python benchmarks/fuzzylite_examples.py [ROOT] [--only NAME ...]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import jax
import numpy as np

import fuzzyjax as fj
from fuzzyjax.io import FormatError, load_fis, load_fll

DEFAULT_ROOT = Path(__file__).parents[2] / "shared/oracles/fuzzylite-examples"


def read_fld(path: Path):
    rows = [line.split() for line in path.read_text().splitlines() if line.strip()]
    return rows[0], np.array(rows[1:], dtype=float)


def measure(root: Path, name: str) -> dict:
    """``{"fll": reason or None, "fis": reason or None, "error": max error}``."""
    out = {"error": None}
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
        with jax.enable_x64(True):
            params = system.init_params(np.float64)
            ours = np.asarray(fj.evaluate(system, params, x))
        span = np.array([v.universe[1] - v.universe[0] for v in system.outputs])
        span = np.where(span > 0, span, 1.0)  # a one-point range: absolute error
        fired = ~np.isnan(expected)
        out["error"] = float(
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
            status = f"loads, max error {r['error']:.2g} of range"
        else:
            status = f"refused: {r['fll']}"
        fis = "fis loads" if r["fis"] is None else f"fis refused: {r['fis']}"
        print(f"{name:44s} {status} | {fis}", flush=True)
    loaded = [r["error"] for r in results.values() if r["error"] is not None]
    within = sum(e <= 1e-6 for e in loaded)
    print(
        f"{len(loaded)} of {len(results)} load; {within} within 1e-6 of range, "
        f"all within {max(loaded, default=0):.2g}"
    )
    return results


if __name__ == "__main__":
    main()
