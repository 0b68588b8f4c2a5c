"""Compiling exported systems for the tests: one driver binary for many systems.

``build(cases, dtype, compiler)`` exports every ``(system, params)`` with its own
prefix, writes a driver that dispatches on a system index, compiles everything in one
call with ``-Wall -Wextra -Werror -pedantic`` (as C99, or as C++ with ``g++`` /
``clang++``), and returns a function that runs rows of inputs through system ``i``.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np

import fuzzyjax as fj

C_FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"]
CXX_FLAGS = ["-x", "c++", "-std=c++11", "-Wall", "-Wextra", "-Werror", "-pedantic"]
CXX_FLAGS += ["-O2"]


def compilers() -> list[str]:
    """The C and C++ compilers found on this machine (gcc, g++, clang, clang++)."""
    return [c for c in ("gcc", "g++", "clang", "clang++") if shutil.which(c)]


def c_compilers() -> list[str]:
    return [c for c in ("gcc", "clang") if shutil.which(c)]


def flags(compiler: str) -> list[str]:
    return CXX_FLAGS if compiler.endswith("++") else C_FLAGS


DRIVER = """\
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
INCLUDES
typedef TYPE T;
typedef void (*function)(const T *, T *);
static const struct {
    function evaluate, firing;
    int n_in, n_out, n_rules;
} systems[] = {
ENTRIES
};

/* driver INDEX ROWS [firing] < inputs > outputs (raw T values, row-major) */
int main(int argc, char **argv)
{
    int i, rows, r, firing;
    T *in, *out;
    if (argc < 3) {
        return 2;
    }
    i = atoi(argv[1]);
    rows = atoi(argv[2]);
    firing = argc > 3 && strcmp(argv[3], "firing") == 0;
    {
        const int width = firing ? systems[i].n_rules : systems[i].n_out;
        in = (T *)malloc(sizeof(T) * (size_t)(rows * systems[i].n_in));
        out = (T *)malloc(sizeof(T) * (size_t)(rows * width));
        if (fread(in, sizeof(T), (size_t)(rows * systems[i].n_in), stdin)
            != (size_t)(rows * systems[i].n_in)) {
            return 3;
        }
        for (r = 0; r < rows; ++r) {
            (firing ? systems[i].firing : systems[i].evaluate)(
                in + r * systems[i].n_in, out + r * width);
        }
        fwrite(out, sizeof(T), (size_t)(rows * width), stdout);
    }
    free(in);
    free(out);
    return 0;
}
"""


class Driver:
    """A compiled driver for a list of systems."""

    def __init__(self, binary: Path, dtype: str, cases):
        self.binary, self.np = binary, np.float32 if dtype == "float" else np.float64
        self.cases = cases

    def run(self, index: int, x, firing: bool = False):
        system = self.cases[index][0]
        x = np.ascontiguousarray(x, self.np)
        args = [str(self.binary), str(index), str(len(x))] + (["firing"] * firing)
        done = subprocess.run(args, input=x.tobytes(), capture_output=True, check=True)
        width = system.n_rules if firing else len(system.outputs)
        return np.frombuffer(done.stdout, self.np).reshape(len(x), width)


def build(cases, dtype: str, compiler: str, folder: Path) -> Driver:
    """Export ``cases`` (a list of ``(system, params)``) and compile one driver."""
    folder.mkdir(parents=True, exist_ok=True)
    sources, includes, entries = [], [], []
    for i, (system, params) in enumerate(cases):
        header, source = fj.io.save_c(system, params, folder, name=f"s{i}", dtype=dtype)
        sources.append(str(source))
        includes.append(f'#include "{header.name}"')
        entries.append(
            f"    {{s{i}_evaluate, s{i}_firing_strengths, s{i}_N_INPUTS, "
            f"s{i}_N_OUTPUTS, s{i}_N_RULES}},"
        )
    driver = folder / "driver.c"
    driver.write_text(
        DRIVER.replace("INCLUDES", "\n".join(includes))
        .replace("ENTRIES", "\n".join(entries))
        .replace("TYPE", dtype)
    )
    binary = folder / "driver"
    command = [compiler, *flags(compiler), "-I", str(folder), str(driver), *sources]
    done = subprocess.run(
        [*command, "-o", str(binary), "-lm"], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr[-4000:]
    return Driver(binary, dtype, cases)
