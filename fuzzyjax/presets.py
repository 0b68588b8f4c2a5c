"""The paper's controller (Section 3, Tables I-II), as pinned in the project's setup.

Inputs: the distance error ``e_d`` (mm) and the heading error ``e_theta`` (deg), each a
strong partition of five triangular sets with shoulders. Outputs: the linear speed
``V`` (cm/s) and the yaw rate ``omega`` (deg/s), five evenly spaced triangles each.
25 rules, AND = min, implication = min, aggregation = max, sampled centroid on 201
points.

The PSO decision vector has the paper's nine numbers in the paper's order,
``(a0, a1, a2, a3, a4, b1, b2, b3, b4)``: the e_theta peaks of ZA, PA, VPA, NA, VNA and
the e_d peaks of SD, MD, LD, VLD (ZD stays at 0).
"""

from __future__ import annotations

from dataclasses import replace

import jax.numpy as jnp
import numpy as np

from .partition import partition_term_parameters, strong_partition
from .rules import rules_from_table
from .system import FuzzySystem, Params
from .variable import Term, Variable

# Published PSO optimum (Section 3.1), paper order (a0, a1, a2, a3, a4, b1, b2, b3, b4).
PUBLISHED_VECTOR = (0.0532, 50.0, 151.0, -80.0, -168.0, 9.428, 19.51, 34.58, 54.58)
# Un-optimised default (chosen): evenly spaced peaks.
DEFAULT_VECTOR = (0.0, 90.0, 180.0, -90.0, -180.0, 15.0, 30.0, 45.0, 60.0)
VECTOR_NAMES = ("a0", "a1", "a2", "a3", "a4", "b1", "b2", "b3", "b4")

DISTANCE_TERMS = ("ZD", "SD", "MD", "LD", "VLD")
HEADING_TERMS = ("VNA", "NA", "ZA", "PA", "VPA")  # increasing peaks: a4 a3 a0 a1 a2
SPEED_TERMS = ("ZS", "SS", "MS", "FS", "VFS")
YAW_RATE_TERMS = ("LNAV", "MNAV", "ZAV", "MPAV", "LPAV")

# Table I (V) and Table II (omega): the consequent for each e_theta term, per e_d term.
_OMEGA = {"ZA": "ZAV", "PA": "MPAV", "NA": "MNAV", "VPA": "LPAV", "VNA": "LNAV"}
_SPEED = {"SD": "SS", "MD": "MS", "LD": "FS", "VLD": "VFS"}


def _evenly_spaced(name, universe, names, half_width):
    lo, hi = universe
    centres = np.linspace(lo, hi, len(names))
    return Variable(
        name,
        universe,
        tuple(
            Term(n, "triangle", (c - half_width, c, c + half_width))
            for n, c in zip(names, centres, strict=True)
        ),
    )


def paper_rule_table() -> list[tuple[str, str, str, str]]:
    """The 25 rows ``(e_d, e_theta, V, omega)`` of Tables I and II, in paper order."""
    rows = []
    for d in DISTANCE_TERMS:
        for a in ("ZA", "PA", "NA", "VPA", "VNA"):
            if d == "ZD":
                speed = "SS" if a == "ZA" else "ZS"
            else:
                speed = _SPEED[d]
            rows.append((d, a, speed, _OMEGA[a]))
    return rows


def _peaks(vector):
    v = jnp.asarray(vector)
    a0, a1, a2, a3, a4, b1, b2, b3, b4 = (v[i] for i in range(9))
    heading = jnp.stack([a4, a3, a0, a1, a2])
    distance = jnp.stack([jnp.zeros_like(b1), b1, b2, b3, b4])
    return distance, heading


def vector_to_params(vector, params: Params) -> Params:
    """Put the paper's nine-number decision vector into ``params`` (differentiable).

    Args:
        vector: ``(a0, a1, a2, a3, a4, b1, b2, b3, b4)``, shape ``(9,)``.
        params: parameters of the paper controller whose outputs and weights are kept.
    """
    vector = jnp.asarray(vector)
    if vector.shape != (9,):
        raise ValueError(
            f"the paper's decision vector has 9 numbers, got {vector.shape}"
        )
    distance, heading = _peaks(vector)
    inputs = {
        "e_d": dict(
            zip(DISTANCE_TERMS, partition_term_parameters(distance), strict=True)
        ),
        "e_theta": dict(
            zip(HEADING_TERMS, partition_term_parameters(heading), strict=True)
        ),
    }
    return params._replace(inputs=inputs)


def params_to_vector(params: Params):
    """The nine-number decision vector (paper order) read back from ``params``."""
    d = params.inputs["e_d"]
    h = params.inputs["e_theta"]
    return jnp.stack(
        [
            h["ZA"][1],
            h["PA"][1],
            h["VPA"][1],
            h["NA"][1],
            h["VNA"][2],
            d["SD"][1],
            d["MD"][1],
            d["LD"][1],
            d["VLD"][1],
        ]
    )


def paper_system() -> FuzzySystem:
    """The static structure of the paper's controller (evenly spaced initial peaks)."""
    a0, a1, a2, a3, a4, b1, b2, b3, b4 = DEFAULT_VECTOR  # plain numbers: jit-safe
    distance, heading = (0.0, b1, b2, b3, b4), (a4, a3, a0, a1, a2)
    inputs = (
        replace(
            strong_partition("e_d", (0.0, 100.0), DISTANCE_TERMS, distance), unit="mm"
        ),
        replace(
            strong_partition("e_theta", (-180.0, 180.0), HEADING_TERMS, heading),
            unit="deg",
        ),
    )
    outputs = (
        replace(_evenly_spaced("V", (0.0, 20.0), SPEED_TERMS, 5.0), unit="cm/s"),
        replace(
            _evenly_spaced("omega", (-180.0, 180.0), YAW_RATE_TERMS, 90.0),
            unit="deg/s",
        ),
    )
    rules = rules_from_table(
        ("e_d", "e_theta"), ("V", "omega"), paper_rule_table(), connective="and"
    )
    return FuzzySystem(inputs, outputs, rules, name="paper_flc")


def paper_controller(optimised: bool = True, dtype=None):
    """The paper's 2-input, 2-output, 25-rule controller.

    Args:
        optimised: ``True`` for the published PSO optimum, ``False`` for the evenly
            spaced default peaks.
        dtype: parameter dtype (default: JAX's default float).

    Returns:
        ``(system, params)``; the system is the same object structure either way, so
        switching parameters never recompiles.
    """
    system = paper_system()
    params = system.init_params(dtype)
    vector = PUBLISHED_VECTOR if optimised else DEFAULT_VECTOR
    params = vector_to_params(jnp.asarray(vector, params.rule_weights.dtype), params)
    return system, params
