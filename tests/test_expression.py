"""fuzzylite's Function expressions (fuzzyjax.expression, fuzzyjax.expression_ops):
closed-form values and guards, and a fuzzer: random valid trees written, parsed back
and evaluated in JAX against a Python evaluation of the same tree, and random token
strings that parse or are refused with a ValueError, never another exception.

``FUZZYJAX_EXPRESSION_CASES`` (default 150) sets how many random trees and token
strings the fuzzer tries; e.g. ``FUZZYJAX_EXPRESSION_CASES=20000`` for a long run.
"""

from __future__ import annotations

import ast
import math
import os
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from expression_reference import evaluate_python

from fuzzyjax import expression as ex
from fuzzyjax.expression_ops import evaluate

CASES = int(os.environ.get("FUZZYJAX_EXPRESSION_CASES", "150"))
NAMES = ("x", "inputX", "b_2")
TINY = float(np.finfo(np.float64).tiny)


@pytest.fixture(scope="module", autouse=True)
def x64():
    with jax.enable_x64(True):
        yield


def value(text, **values):
    e = ex.parse(text)
    numbers = jnp.asarray(e.numbers or (0.0,), jnp.float64)
    got = float(evaluate(e.tree, numbers, values, jnp.zeros((), jnp.float64)))
    # (to a few units in the last place: math's log10 and XLA's differ by one on
    # some platforms)
    want = evaluate_python(e.tree, e.numbers, values)
    assert got == pytest.approx(want, rel=1e-15, abs=1e-15)
    return got


@pytest.mark.parametrize(
    "text, values, expected",
    [
        ("sin(inputX)/inputX", {"inputX": 0.5}, math.sin(0.5) / 0.5),
        ("fabs(a-b)", {"a": 0.84, "b": 0.99998}, abs(0.84 - 0.99998)),
        ("1 + 2 * 3 - 4 / 8", {}, 6.5),
        ("-2^2", {}, -4.0),
        ("2^-1", {}, 0.5),
        ("2^3^2", {}, 512.0),
        ("2**3", {}, 8.0),
        ("(1 + 2) * 3", {}, 9.0),
        ("-x * 3", {"x": 2.0}, -6.0),
        ("x - -2", {"x": 1.0}, 3.0),
        ("7 % 3", {}, 1.0),
        ("-7 % 3", {}, -1.0),  # C's fmod: the sign of the dividend
        ("fmod(7.5, 2)", {}, 1.5),
        ("pow(2, 10)", {}, 1024.0),
        ("min(3, 1) + max(3, 1)", {}, 4.0),
        ("round(2.5) + round(-2.5)", {}, 0.0),  # halves away from zero
        ("round(0.4)", {}, 0.0),
        ("floor(-1.5) + ceil(-1.5)", {}, -3.0),
        ("exp(1) * log(1) + log10(1000)", {}, 3.0),
        ("sqrt(16) + abs(-3)", {}, 7.0),
        ("atan2(1, 1) * 4 - pi", {}, 0.0),
        ("pi() - pi", {}, 0.0),
        ("gt(2, 1) + ge(1, 1) + eq(1, 2) + neq(1, 2) + lt(2, 1) + le(1, 1)", {}, 4.0),
        ("cosh(0) + sinh(0) + tanh(0) + asinh(0) + acosh(1) + atanh(0)", {}, 1.0),
        (
            "asin(1) + acos(1) + atan(0) + cos(0) + tan(0) + log1p(0)",
            {},
            1 + math.pi / 2,
        ),
        (".5e1 + 1.", {}, 6.0),
        # the guards
        ("1 / 0", {}, 0.0),
        ("x / (x - x)", {"x": 3.0}, 0.0),
        ("5 % 0 + fmod(5, 0)", {}, 0.0),
        ("sqrt(-4)", {}, 0.0),
        ("log(0)", {}, math.log(np.finfo(np.float64).tiny)),
        (
            "log(-1) - log10(-1) / log10(10)",
            {},
            math.log(TINY) - math.log10(TINY),
        ),
        ("asin(2) + acos(-3)", {}, math.pi / 2 + math.pi),
        ("(-8) ^ (1 / 3)", {}, 0.0),
        ("(-2) ^ 3", {}, -8.0),
        ("0 ^ -1", {}, 0.0),
        ("exp(1000)", {}, np.finfo(np.float64).max),
        ("-exp(1000) * 2", {}, -np.finfo(np.float64).max),
        ("x + 1", {"x": math.nan}, 1.0),
        ("x", {"x": math.inf}, np.finfo(np.float64).max),
    ],
)
def test_values(text, values, expected):
    assert value(text, **values) == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_log_guards_are_the_logarithm_of_the_smallest_normal():
    tiny = float(np.finfo(np.float64).tiny)
    assert value("log10(-1)") == pytest.approx(math.log10(tiny))
    assert value("log1p(-1)") == pytest.approx(math.log(tiny))


@pytest.mark.parametrize(
    "text, message",
    [
        ("", "empty"),
        ("1 +", "found the end"),
        ("sin x", "'(' after the function 'sin'"),
        ("foo(1)", "unknown function 'foo'"),
        ("(1", "expected ')'"),
        ("1)", "found ')' at character 2"),
        ("max(1)", "expected ','"),
        ("max(1, 2, 3)", "'max' takes 2"),
        ("1 2", "found '2' at character 3"),
        ("2 @ 3", "unexpected '@' at character 3"),
        ("1e400", "not finite"),
        ("(" * 80 + "1" + ")" * 80, "deeper than"),
        ("+".join(["x"] * 80), "deeper than"),
        ("x and y", "found 'and'"),
    ],
)
def test_errors_say_what_and_where(text, message):
    with pytest.raises(ValueError) as e:
        ex.parse(text)
    assert message in str(e.value)


def test_names_and_numbers_in_order():
    e = ex.parse("2 * x + inputX / 0.5 - x")
    assert e.names == ("x", "inputX") and e.numbers == (2.0, 0.5)


def test_the_parser_never_evaluates_text():
    for module in ("expression.py", "expression_ops.py"):
        tree = ast.parse((Path(ex.__file__).parent / module).read_text())
        called = {
            node.func.id
            for node in ast.walk(tree)
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
        }
        assert not called & {"eval", "exec", "compile", "__import__"}, module


# ----------------------------------------------------------------------- the fuzzer
UNARY = [f for f, n in ex.FUNCTIONS.items() if n == 1] + ["neg"]
BINARY = [f for f, n in ex.FUNCTIONS.items() if n == 2] + list(ex.BINARY.values())
# Functions that jump take arguments built from operations that round alike in JAX
# and in Python (a jump would turn one ulp of a transcendental function into a unit).
# atan2 jumps across a signed zero: its arguments too (min and max may choose
# between 0 and -0 differently).
STEPS = {"floor", "ceil", "round", "eq", "neq", "gt", "ge", "lt", "le", "fmod"}
STEPS |= {"atan2"}
# and functions that amplify one ulp without bound near an end of their domain
STEPS |= {"atanh", "asin", "acos", "acosh", "tan", "log", "log10", "log1p"}
EXACT = {"add", "sub", "mul", "neg", "abs", "fabs"}


def random_tree(rng, numbers, depth, exact=False):
    if depth == 0 or rng.random() < 0.25:
        if rng.random() < 0.5:
            numbers.append(float(rng.choice([-1, 1]) * rng.uniform(0.1, 4.0)))
            return ex.Number(len(numbers) - 1)
        return ex.Name(str(rng.choice(NAMES)))
    arity = 1 if rng.random() < 0.35 else 2
    pool = [f for f in (UNARY if arity == 1 else BINARY) if not exact or f in EXACT]
    f = str(rng.choice(pool))
    below = exact or f in STEPS
    return ex.Call(
        f, tuple(random_tree(rng, numbers, depth - 1, below) for _ in range(arity))
    )


def _jax_values(tree, numbers, rows):
    values = {n: jnp.asarray(rows[:, k]) for k, n in enumerate(NAMES)}
    numbers = jnp.asarray(numbers or (0.0,), jnp.float64)
    return np.asarray(evaluate(tree, numbers, values, jnp.zeros(len(rows))))


def test_random_trees_round_trip_and_agree_with_python():
    rng = np.random.default_rng(0)
    rows = rng.uniform(-3.0, 3.0, (4, len(NAMES)))
    rows[0, 0] = 0.0  # guards: divisions by 0, log(0), ...
    checked = 0
    for _ in range(CASES):
        numbers: list[float] = []
        tree = random_tree(rng, numbers, depth=int(rng.integers(1, 6)))
        written = ex.text(tree, numbers)
        parsed = ex.parse(written)
        assert parsed.tree == tree and parsed.numbers == tuple(numbers), written
        ours = _jax_values(tree, numbers, rows)
        assert np.isfinite(ours).all(), written
        for r, row in enumerate(rows):
            theirs = evaluate_python(tree, numbers, dict(zip(NAMES, row, strict=True)))
            scale = max(1.0, abs(theirs))
            assert abs(ours[r] - theirs) <= 1e-6 * scale, (
                written,
                row,
                ours[r],
                theirs,
            )
            checked += 1
    assert checked == 4 * CASES


def test_random_trees_have_finite_gradients_in_float32_and_float64():
    rng = np.random.default_rng(1)
    for dtype in (jnp.float32, jnp.float64):
        for _ in range(max(10, CASES // 10)):
            numbers: list[float] = []
            tree = random_tree(rng, numbers, depth=int(rng.integers(1, 5)))
            rows = jnp.asarray(
                [[0.0, 1e30, -1e-30], [np.nan, np.inf, -np.inf], [1.5, -2.0, 0.25]],
                dtype,
            )

            def total(numbers, rows, tree=tree):
                values = {n: rows[:, k] for k, n in enumerate(NAMES)}
                y = evaluate(tree, numbers, values, rows[:, 0])
                return jnp.sum(jnp.arctan(y))  # (a sum of clamped values overflows)

            p = jnp.asarray(numbers or (0.0,), dtype)
            values = {n: rows[:, k] for k, n in enumerate(NAMES)}
            y = evaluate(tree, p, values, rows[:, 0])
            g_numbers, g_rows = jax.grad(total, argnums=(0, 1))(p, rows)
            assert np.isfinite(np.asarray(y)).all(), ex.text(tree, numbers)
            assert np.isfinite(np.asarray(g_numbers)).all(), ex.text(tree, numbers)
            assert np.isfinite(np.asarray(g_rows)).all(), ex.text(tree, numbers)


TOKENS = [
    "x", "inputX", "sin", "max", "pi", "foo", "(", ")", ",", "+", "-", "*", "/", "%",
    "^", "**", "1", "2.5", ".5", "1e3", "1e999", "@", " ", "and", "-1", "e",
]  # fmt: skip


def test_random_token_strings_parse_or_are_refused_with_a_value_error():
    rng = np.random.default_rng(2)
    parsed = 0
    for _ in range(CASES * 4):
        text = "".join(rng.choice(TOKENS, size=int(rng.integers(0, 14))))
        try:
            e = ex.parse(text)
        except ValueError:
            continue
        parsed += 1
        values = {n: 0.5 for n in e.names}
        y = evaluate(e.tree, jnp.asarray(e.numbers or (0.0,)), values, jnp.zeros(()))
        assert np.isfinite(float(y)), text
        assert ex.parse(ex.text(e.tree, e.numbers)).tree == e.tree, text
    assert parsed > CASES // 10  # the fuzzer reaches valid expressions too
