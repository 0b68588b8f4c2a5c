"""Loading time of large .fis files (part of ``benchmarks/fis.py``).

Two generated files: one input with many membership functions, and many inputs with
one each. Reading the text and building the system is timed apart from creating the
parameters (one device array per term, as ``fuzzyjax.Params`` holds them).

    python benchmarks/loading.py [--mfs 40000] [--inputs 10000]
"""

from __future__ import annotations

import argparse
import time

from fuzzyjax.io import fis as fisio
from fuzzyjax.io._fis_read import _Reader
from fuzzyjax.io.common import text_of


def fis_text(n_inputs: int, n_mfs: int) -> str:
    lines = ["[System]", "Name='large'", "Type='mamdani'"]
    lines += [f"NumInputs={n_inputs}", "NumOutputs=1", "NumRules=1"]
    for i in range(1, n_inputs + 1):
        lines += ["", f"[Input{i}]", f"Name='x{i}'", "Range=[0 1]", f"NumMFs={n_mfs}"]
        lines += [f"MF{k}='m{k}':'trimf',[0 0.5 1]" for k in range(1, n_mfs + 1)]
    lines += ["", "[Output1]", "Name='y'", "Range=[0 1]", "NumMFs=1"]
    lines += ["MF1='a':'trimf',[0 0.5 1]", "", "[Rules]"]
    lines.append(" ".join(["1"] + ["0"] * (n_inputs - 1)) + ", 1 (1) : 1")
    return "\n".join(lines) + "\n"


def bench(n_mfs: int = 40_000, n_inputs: int = 10_000) -> dict:
    """Seconds to load each file: ``total``, of which ``system`` (text to
    ``FuzzySystem``) and ``params`` (the parameter arrays)."""
    out = {}
    for label, shape in (("mfs", (1, n_mfs)), ("inputs", (n_inputs, 1))):
        text = fis_text(*shape)
        t0 = time.perf_counter()
        system, _ = _Reader(text_of(text, "<large>"), "<large>").system(None, None)
        t1 = time.perf_counter()
        system.init_params()
        t2 = time.perf_counter()
        fisio.loads(text)  # the public path, end to end
        t3 = time.perf_counter()
        out[f"{label}={shape[0] * shape[1]}"] = {
            "system_s": t1 - t0,
            "params_s": t2 - t1,
            "total_s": t3 - t2,
        }
    for name, r in out.items():
        print(
            f"load_fis, {name:>12}: {r['total_s']:6.2f} s "
            f"(system {r['system_s']:.2f} s, parameters {r['params_s']:.2f} s)"
        )
    return out


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mfs", type=int, default=40_000)
    parser.add_argument("--inputs", type=int, default=10_000)
    args = parser.parse_args()
    bench(args.mfs, args.inputs)
