"""C identifiers for the names of a fuzzy system, and text safe in C comments.

Variable, term and system names are free-form labels; C needs identifiers. The mapping
is deterministic and never collides within one group of names:

1. letters and digits of ASCII are kept, as is ``_``; accented letters lose their
   accents (``é`` -> ``e``); any other letter or digit becomes ``u`` and its code
   point in hex (``ß`` -> ``u00df``); everything else (spaces, punctuation) becomes
   ``_``; runs of ``_`` shrink to one and ``_`` at either end is dropped;
2. an empty result becomes ``v``; a leading digit gets a ``v_`` prefix; a C or C++
   keyword gets a ``_`` suffix;
3. a name already taken in the group gets ``_2``, ``_3``, ... (the first free one), in
   the order the names come.
"""

from __future__ import annotations

import re
import unicodedata

# C99 and C++ keywords (the header is usable from C++), and names of the C library
# macros that the generated code uses.
KEYWORDS = frozenset(
    """
    auto break case char const continue default do double else enum extern float for
    goto if inline int long register restrict return short signed sizeof static struct
    switch typedef union unsigned void volatile while _Bool _Complex _Imaginary
    alignas alignof and and_eq asm bitand bitor bool catch char16_t char32_t class
    compl constexpr const_cast decltype delete dynamic_cast explicit export false
    friend mutable namespace new noexcept not not_eq nullptr operator or or_eq private
    protected public reinterpret_cast static_assert static_cast template this
    thread_local throw true try typeid typename using virtual wchar_t xor xor_eq
    INFINITY HUGE_VAL HUGE_VALF NAN
    """.split()
)


def _fold(ch: str) -> str:
    if ch.isascii():
        return ch if (ch.isalnum() or ch == "_") else "_"
    base = "".join(
        c
        for c in unicodedata.normalize("NFKD", ch)
        if not unicodedata.combining(c) and c.isascii() and c.isalnum()
    )
    if base:
        return base
    return f"_u{ord(ch):04x}_" if ch.isalnum() else "_"


def identifier(name: str) -> str:
    """A C identifier for ``name`` (steps 1 and 2 of the module docstring)."""
    text = re.sub(r"_+", "_", "".join(_fold(ch) for ch in str(name))).strip("_")
    if not text:
        text = "v"
    if text[0].isdigit():
        text = "v_" + text
    if text in KEYWORDS:
        text += "_"
    return text


def identifiers(names) -> tuple[str, ...]:
    """C identifiers for a group of names, distinct from each other (step 3)."""
    taken: set[str] = set()
    result = []
    for name in names:
        base = identifier(name)
        candidate, n = base, 1
        while candidate in taken:
            n += 1
            candidate = f"{base}_{n}"
        taken.add(candidate)
        result.append(candidate)
    return tuple(result)


def comment(text) -> str:
    """``text`` on one line of plain ASCII (``<U+00E9>`` for non-ASCII characters,
    no backslash) that can neither end a C comment nor form a trigraph."""
    ascii_ = "".join(
        ch if ch.isascii() else f"<U+{ord(ch):04X}>" for ch in str(text)
    ).replace("\\", "/")
    ascii_ = " ".join(ascii_.split())
    return ascii_.replace("*/", "* /").replace("/*", "/ *").replace("??", "?-?")
