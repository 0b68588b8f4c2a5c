"""Plots (matplotlib): membership functions of every variable, control surfaces."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .inference import evaluate
from .membership import membership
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
            mu = np.asarray(membership(t.shape, z, np.asarray(term_params[t.name])))
            (line,) = ax.plot(z, mu, label=t.label)
            peak = z[np.argmax(mu)]
            ax.annotate(t.label, (peak, 1.02), ha="center", color=line.get_color())
    ax.set_xlim(*variable.universe)
    ax.set_ylim(-0.02, 1.12)
    ax.set_xlabel(variable.label)
    ax.set_ylabel("membership")
    return ax


def plot_memberships(system: FuzzySystem, params: Params, title: str | None = None):
    """One panel per variable (inputs, then Mamdani outputs). Returns the figure."""
    panels = [(v, params.inputs[v.name]) for v in system.inputs]
    if system.kind == "mamdani":
        panels += [(v, params.outputs[v.name]) for v in system.outputs]
    cols = 2 if len(panels) > 1 else 1
    rows = -(-len(panels) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6 * cols, 2.8 * rows), squeeze=False)
    for ax, (v, p) in zip(axes.flat, panels, strict=False):
        plot_variable(v, p, ax=ax)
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


def plot_surfaces(system: FuzzySystem, params: Params, **kwargs):
    """Control surfaces of each output over the first two inputs; returns the figure."""
    n = len(system.outputs)
    fig = plt.figure(figsize=(6 * n, 4.5))
    for o in range(n):
        ax = fig.add_subplot(1, n, o + 1, projection="3d")
        plot_surface(system, params, output=o, ax=ax, **kwargs)
    fig.tight_layout()
    return fig
