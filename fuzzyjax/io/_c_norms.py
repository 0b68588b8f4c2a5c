"""fuzzylite's norms, hedges and activation methods in C, as ``fuzzyjax.norms``,
``fuzzyjax.hedges`` and ``fuzzyjax.activation`` compute them.

Every t-norm, s-norm and hedge is a small static function of the generated code
(``fj_t_<name>``, ``fj_s_<name>``, ``fj_h_<name>``), written with the operations of
its JAX definition in the same order; a quotient whose denominator is below the
square root of the smallest normal number takes the same fallback as
``fuzzyjax.norms._safe_ratio``. Products and quotients flush a subnormal result to
0, as XLA on the CPU does. The activation methods become a few lines that rewrite
the rules' strengths in place before the outputs read them.
"""

from __future__ import annotations

from ..activation import Activation

# The helpers' templates (see ``_c_terms.HELPERS`` for the template language);
# ``RTINY`` is the square root of the type's smallest normal number.
HELPERS = {
    "ratio": """static T fj_ratio(T num, T den, T fallback)
{
    return (den < L(0) ? -den : den) >= RTINY ? fj_flush(num / den) : fallback;
}""",
    "t_min": """static T fj_t_min(T a, T b)
{
    return a < b ? a : b;
}""",
    "t_product": """static T fj_t_product(T a, T b)
{
    return fj_flush(a * b);
}""",
    "t_bounded_difference": """static T fj_t_bounded_difference(T a, T b)
{
    const T v = fj_flush((a + b) - L(1));
    return v > L(0) ? v : L(0);
}""",
    "t_drastic_product": """static T fj_t_drastic_product(T a, T b)
{
    return (a > b ? a : b) == L(1) ? (a < b ? a : b) : L(0);
}""",
    "t_einstein_product": """static T fj_t_einstein_product(T a, T b)
{
    const T ab = fj_flush(a * b);
    return fj_ratio(ab, L(2) - fj_flush((a + b) - ab), L(0));
}""",
    "t_hamacher_product": """static T fj_t_hamacher_product(T a, T b)
{
    const T ab = fj_flush(a * b);
    return fj_ratio(ab, fj_flush((a + b) - ab), L(0));
}""",
    "t_nilpotent_minimum": """static T fj_t_nilpotent_minimum(T a, T b)
{
    return a + b > L(1) ? (a < b ? a : b) : L(0);
}""",
    "s_max": """static T fj_s_max(T a, T b)
{
    return a > b ? a : b;
}""",
    "s_probor": """static T fj_s_probor(T a, T b)
{
    return fj_flush(a + b - fj_flush(a * b));
}""",
    "s_bounded_sum": """static T fj_s_bounded_sum(T a, T b)
{
    const T v = a + b;
    return v < L(1) ? v : L(1);
}""",
    "s_drastic_sum": """static T fj_s_drastic_sum(T a, T b)
{
    return (a < b ? a : b) == L(0) ? (a > b ? a : b) : L(1);
}""",
    "s_einstein_sum": """static T fj_s_einstein_sum(T a, T b)
{
    return fj_ratio(a + b, L(1) + fj_flush(a * b), L(1));
}""",
    "s_hamacher_sum": """static T fj_s_hamacher_sum(T a, T b)
{
    const T p = L(1) - a, q = L(1) - b, pq = fj_flush(p * q);
    return L(1) - fj_ratio(pq, fj_flush((p + q) - pq), L(0));
}""",
    "s_nilpotent_maximum": """static T fj_s_nilpotent_maximum(T a, T b)
{
    return a + b < L(1) ? (a > b ? a : b) : L(1);
}""",
    "s_normalized_sum": """static T fj_s_normalized_sum(T a, T b)
{
    const T v = a + b;
    return fj_flush(v / (v > L(1) ? v : L(1)));
}""",
    "s_sum": """static T fj_s_sum(T a, T b)
{
    return a + b;
}""",
    "sqrt0": """static T fj_sqrt0(T d)
{
    return d > L(0) ? SQRT(d) : L(0);
}""",
    "h_very": """static T fj_h_very(T d)
{
    return fj_flush(d * d);
}""",
    "h_somewhat": """static T fj_h_somewhat(T d)
{
    return fj_sqrt0(d);
}""",
    "h_extremely": """static T fj_h_extremely(T d)
{
    return d <= L(0.5) ? fj_flush((L(2) * d) * d)
                       : L(1) - fj_flush((L(2) * (L(1) - d)) * (L(1) - d));
}""",
    "h_seldom": """static T fj_h_seldom(T d)
{
    return d <= L(0.5) ? fj_sqrt0(fj_flush(L(0.5) * d))
                       : L(1) - fj_sqrt0(L(0.5) * (L(1) - d));
}""",
    "h_not": """static T fj_h_not(T d)
{
    return L(1) - d;
}""",
    "h_any": """static T fj_h_any(T d)
{
    (void)d;
    return L(1);
}""",
}
# Helpers that call other helpers (fj_flush, defined in ``_c_terms``, for all).
NEEDS = {name: ("flush",) for name in HELPERS}
for name in ("t_einstein_product", "t_hamacher_product"):
    NEEDS[name] += ("ratio",)
for name in ("s_einstein_sum", "s_hamacher_sum"):
    NEEDS[name] += ("ratio",)
for name in ("h_somewhat", "h_seldom"):
    NEEDS[name] += ("sqrt0",)
LIBM = {"sqrt0": "SQRT"}


def activation_lines(activation: Activation, n_rules: int, ctype) -> list[str]:
    """The lines (inside ``NAME_evaluate``) that rewrite ``strength[]`` as
    ``fuzzyjax.activation.activate`` does, in the type ``ctype`` (a ``CType``)."""
    a, R, T, lit = activation, n_rules, ctype.name, ctype.literal
    zero = lit(0)
    if a.method == "general":
        return []
    about = f"    /* activation: {a.method} */"
    if a.method == "proportional":
        return [
            about,
            f"    {{ {T} total = {zero}; int r;",
            f"    for (r = 0; r < {R}; ++r) {{",
            "        total += strength[r];",
            "    }",
            f"    for (r = 0; r < {R}; ++r) {{",
            f"        strength[r] = total > {zero} ? strength[r] / total : {zero};",
            "    } }",
        ]
    if a.method == "threshold":
        return [
            about,
            "    { int r;",
            f"    for (r = 0; r < {R}; ++r) {{",
            f"        if (!(strength[r] {a.comparison} {lit(a.threshold)})) {{",
            f"            strength[r] = {zero};",
            "        }",
            "    } }",
        ]
    if a.method in ("first", "last"):
        loop = (
            f"for (r = 0; r < {R}; ++r)"
            if a.method == "first"
            else f"for (r = {R} - 1; r >= 0; --r)"
        )
        return [
            about,
            "    { int r, count = 0;",
            f"    {loop} {{",
            f"        if (strength[r] > {zero} && "
            f"strength[r] >= {lit(a.threshold)}) {{",
            f"            if (++count > {a.rules}) {{",
            f"                strength[r] = {zero};",
            "            }",
            "        } else {",
            f"            strength[r] = {zero};",
            "        }",
            "    } }",
        ]
    ahead = ">" if a.method == "highest" else "<"  # ranks before, ties: earlier rule
    return [
        about,
        f"    {{ {T} key[{R}]; int r, q, rank;",
        f"    for (r = 0; r < {R}; ++r) {{",
        "        key[r] = strength[r];",
        "    }",
        f"    for (r = 0; r < {R}; ++r) {{",
        f"        if (!(key[r] > {zero})) {{",
        f"            strength[r] = {zero};",
        "            continue;",
        "        }",
        "        rank = 0;",
        f"        for (q = 0; q < {R}; ++q) {{",
        f"            rank += key[q] > {zero} && (key[q] {ahead} key[r] || "
        "(key[q] == key[r] && q < r));",
        "        }",
        f"        if (rank >= {a.rules}) {{",
        f"            strength[r] = {zero};",
        "        }",
        "    } }",
    ]
