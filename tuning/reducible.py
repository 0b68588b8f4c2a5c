"""Which rule bases the GA's candidate system reproduces exactly (``unreducible``).

A chromosome becomes 0/1 weights of the candidate rules (``tuning.rulebase``); a
rule of weight 0 must then add nothing, and a merge of consequents needs their
centres.
"""

from __future__ import annotations

import fuzzyjax as fj

# Activations under which a rule of weight 0 adds nothing: the others pick rules by
# rank, where such a rule would take a place, or divide by the sum of every rule's
# strength, which counts a rule of two outputs twice in the candidate system.
ACTIVATIONS = ("general", "threshold")


def unreducible(system: fj.FuzzySystem) -> str | None:
    """Why the candidate system cannot reproduce ``system``'s reduced rule bases
    exactly, or ``None`` where it can.

    A candidate rule of weight 0 fires with strength 0, and adds nothing: every
    implication (a t-norm) of 0 is 0 and every aggregation (an s-norm) has 0 as its
    identity; in a Takagi-Sugeno system its strength is 0 in both sums of the
    weighted average. A Takagi-Sugeno output's consequents must be constants, whose
    values are their centres for the merge rule.
    """
    method = system.activation.method
    if method not in ACTIVATIONS:
        why = (
            "divides by the sum of the strengths, which the candidate rules (one "
            "per output) change"
            if method == "proportional"
            else "picks rules by rank, where a rule of weight 0 would take a place"
        )
        return f"activation {method!r} {why} (supported: {', '.join(ACTIVATIONS)})"
    if system.kind == "sugeno":
        for v in system.outputs:
            odd = [repr(t.label) for t in v.terms if t.shape != "constant"]
            if odd:
                named = ", ".join(odd[:3]) + (
                    f" and {len(odd) - 3} more" if len(odd) > 3 else ""
                )
                return (
                    f"output {v.label!r} has consequents that are not constants "
                    f"({named}): merging consequents takes their centres, and only "
                    "a constant has one"
                )
    return None
