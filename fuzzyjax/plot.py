"""Plots (matplotlib) of fuzzy systems: membership functions, control surfaces.

Axis labels carry the variables' units (``Variable.label``); the figures take a
title (which controller, which run). A tuning run's convergence and trajectory
figures are ``tuning.plots``'.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np

from .inference import evaluate
from .membership import compiled_membership
from .system import FuzzySystem, Params


def plot_variable(variable, term_params: dict, ax=None, samples: int = 721):
    """Plot the terms of one variable on its universe.

    Args:
        variable: a ``fuzzyjax.Variable``.
        term_params: ``{term: parameter vector}``, e.g. ``params.inputs["e_d"]``.
        ax: an axes to draw on (a new figure when omitted).
        samples: number of sample points.

    Returns:
        The axes.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 2.6))
    z = np.linspace(*variable.universe, samples)
    for t in variable.terms:
        if t.shape not in ("constant", "linear"):
            mu = np.asarray(
                compiled_membership(t.shape, z, np.asarray(term_params[t.name]))
            )
            (line,) = ax.plot(z, mu, label=t.label)
            peak = z[np.argmax(mu)]
            ax.annotate(t.label, (peak, 1.02), ha="center", color=line.get_color())
    ax.set_xlim(*variable.universe)
    ax.set_ylim(-0.02, 1.12)
    ax.set_xlabel(variable.label)
    ax.set_ylabel("membership")
    return ax


def plot_memberships(
    system: FuzzySystem,
    params: Params | Mapping[str, Params],
    title: str | None = None,
    variables: Sequence[str] | None = None,
):
    """The membership functions of ``system``'s variables; returns the figure.

    Args:
        system: the fuzzy system.
        params: its parameters, or ``{label: parameters}`` for one row of panels
            per label (e.g. before and after tuning).
        title: the figure's title (say which controller and which run).
        variables: the names of the variables to draw, inputs and (Mamdani)
            outputs; default all of them.

    Returns:
        The figure: one panel per variable (two columns) for one parameter set;
        one row per label, one column per variable, for several.
    """
    shown = [(v, True) for v in system.inputs]
    if system.kind == "mamdani":
        shown += [(v, False) for v in system.outputs]
    if variables is not None:
        unknown = set(variables) - {v.name for v, _ in shown}
        if unknown:
            raise ValueError(f"no variable {sorted(unknown)[0]!r} to plot")
        shown = [(v, i) for v, i in shown if v.name in variables]
    if isinstance(params, Params):
        panels = [(v, is_input, None, params) for v, is_input in shown]
        cols = 2 if len(panels) > 1 else 1
    else:
        panels = [(v, i, label, p) for label, p in params.items() for v, i in shown]
        cols = len(shown)
    rows = -(-len(panels) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6 * cols, 2.8 * rows), squeeze=False)
    for ax, (v, is_input, label, p) in zip(axes.flat, panels, strict=False):
        sets = p.inputs if is_input else p.outputs
        plot_variable(v, sets[v.name], ax=ax)
        if label is not None:
            ax.set_title(f"{label}: {v.label}", fontsize=10)
    for ax in list(axes.flat)[len(panels) :]:
        ax.set_visible(False)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_surface(
    system: FuzzySystem,
    params: Params,
    output: str | int = 0,
    inputs: tuple[int, int] = (0, 1),
    fixed=None,
    samples: int = 61,
    ax=None,
):
    """The control surface of one output over two inputs (others held at ``fixed``).

    Args:
        output: the output's name or index.
        inputs: indices of the two inputs on the axes.
        fixed: values of all inputs (those on the axes are overwritten); default the
            universes' midpoints.
        samples: grid points per axis.
        ax: a 3-D axes to draw on (a new figure when omitted).

    Returns:
        The axes.
    """
    o = system.output_names.index(output) if isinstance(output, str) else output
    i, j = inputs
    vi, vj = system.inputs[i], system.inputs[j]
    gi = np.linspace(*vi.universe, samples)
    gj = np.linspace(*vj.universe, samples)
    base = np.array(
        [v.midpoint for v in system.inputs] if fixed is None else fixed, dtype=float
    )
    X = np.broadcast_to(base, (samples, samples, len(base))).copy()
    X[..., i], X[..., j] = np.meshgrid(gi, gj, indexing="ij")
    Y = np.asarray(evaluate(system, params, X))[..., o]
    if ax is None:
        fig = plt.figure(figsize=(6, 4.5))
        ax = fig.add_subplot(projection="3d")
    A, B = np.meshgrid(gi, gj, indexing="ij")
    ax.plot_surface(A, B, Y, cmap="viridis", linewidth=0, antialiased=True)
    ax.set_xlabel(vi.label)
    ax.set_ylabel(vj.label)
    ax.set_zlabel(system.outputs[o].label)
    return ax


def plot_surfaces(
    system: FuzzySystem, params: Params, title: str | None = None, **kwargs
):
    """Control surfaces of each output over the first two inputs; returns the figure.

    Args:
        title: the figure's title (say which controller and which run); each
            panel is titled with its output.
        **kwargs: as for ``plot_surface``.
    """
    n = len(system.outputs)
    fig = plt.figure(figsize=(6 * n, 4.8))
    for o in range(n):
        ax = fig.add_subplot(1, n, o + 1, projection="3d")
        plot_surface(system, params, output=o, ax=ax, **kwargs)
        ax.set_title(f"{system.outputs[o].label}", fontsize=10)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
