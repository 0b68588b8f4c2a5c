"""Figures of the reproduction (the paper's Figures 8-13 and 15-20, and ours).

Every function takes host (numpy) results and a path to write a PNG to.
"""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PATHS = ("straight", "circular", "triangular", "lissajous")


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def trajectories(path, reference, runs: dict, labels: dict, title: str):
    """Each path with every controller's trajectory (Figures 8-11, 15-18).

    Args:
        reference: ``(n_paths, N, 2)`` reference positions.
        runs: ``{key: (n_paths, N, 3) poses}``.
    """
    fig, axes = plt.subplots(2, 2, figsize=(11, 10))
    for p, ax in enumerate(axes.flat):
        ax.plot(*reference[p].T, "k--", lw=2, label="reference $P_d$")
        for key, poses in runs.items():
            ax.plot(poses[p, :, 0], poses[p, :, 1], lw=1.2, label=labels[key])
        ax.set_title(f"{PATHS[p]} path")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    axes.flat[0].legend(fontsize=8, loc="best")
    fig.suptitle(title)
    _save(fig, path)


def errors(path, time, runs: dict, labels: dict, title: str):
    """Position error e_xy and orientation error over time (Figures 13, 19).

    Args:
        runs: ``{label: (e_xy (N,), orientation error (N,))}`` on one path.
    """
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for key, (e_xy, e_phi) in runs.items():
        a.plot(time, e_xy, lw=1, label=labels[key])
        b.plot(time, np.degrees(e_phi), lw=1, label=labels[key])
    a.set_ylabel("$e_{xy}$ (m)")
    b.set_ylabel(r"$e_\phi$ (deg)")
    b.set_xlabel("t (s)")
    for ax in (a, b):
        ax.grid(alpha=0.3)
    a.legend(fontsize=8)
    fig.suptitle(title)
    _save(fig, path)


def wheel_speeds(path, time, wheels: dict, labels: dict, limit: float, title: str):
    """Wheel speeds over time (Figures 12, 20); ``wheels[key]`` is ``(N, 2)``."""
    fig, axes = plt.subplots(
        len(wheels), 1, figsize=(9, 2.6 * len(wheels)), sharex=True
    )
    axes = np.atleast_1d(axes)
    for ax, (key, w) in zip(axes, wheels.items(), strict=True):
        ax.plot(time, w[:, 0], lw=1, label=r"$\omega_R$")
        ax.plot(time, w[:, 1], lw=1, label=r"$\omega_L$")
        ax.axhline(limit, color="grey", ls=":", lw=1)
        ax.axhline(-limit, color="grey", ls=":", lw=1)
        ax.set_ylabel("rad/s")
        ax.set_title(labels[key], fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(title)
    _save(fig, path)


def noise_histogram(path, rms: dict, labels: dict, seeds: int):
    """Histogram of the Monte Carlo RMS errors per path; ``rms[key]`` is (S, 4)."""
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.6))
    for p, ax in enumerate(axes):
        values = [np.asarray(r)[:, p] for r in rms.values()]
        lo = min(v.min() for v in values)
        hi = max(v.max() for v in values)
        bins = np.linspace(lo, hi if hi > lo else lo + 1e-6, 30)
        for key, v in zip(rms, values, strict=True):
            ax.hist(v, bins=bins, alpha=0.55, label=labels[key])
        ax.set_title(PATHS[p])
        ax.set_xlabel("RMS $e_{xy}$ (m)")
    axes[0].set_ylabel(f"seeds (of {seeds})")
    axes[0].legend(fontsize=8)
    fig.suptitle("Localisation noise U(-0.01, 0.01) m: RMS error over seeds")
    _save(fig, path)


def memberships(path, system, params_by_label: dict):
    """Input membership functions, one row per parameter set (before / after)."""
    from fuzzyjax.plot import plot_variable

    rows = len(params_by_label)
    fig, axes = plt.subplots(rows, len(system.inputs), figsize=(12, 2.8 * rows))
    axes = np.atleast_2d(axes)
    for r, (label, params) in enumerate(params_by_label.items()):
        for i, var in enumerate(system.inputs):
            plot_variable(var, params.inputs[var.name], ax=axes[r, i])
            axes[r, i].set_title(f"{label}: {var.name}", fontsize=10)
    _save(fig, path)


def surfaces(path, system, params):
    from fuzzyjax.plot import plot_surfaces

    fig = plot_surfaces(system, params, samples=41)
    _save(fig, path)


def convergence(path, history: dict):
    """PSO best cost over iterations; ``history`` maps a label to (iterations, cost)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for label, (it, cost) in history.items():
        ax.plot(it, cost, lw=1.5, label=label)
    ax.set_xlabel("PSO iteration")
    ax.set_ylabel("best cost, mean RMS $e_{xy}$ (m)")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    _save(fig, path)


def orientation_error(trajectory, headings):
    """``wrap(phi_d - phi)`` per step, ``(n_paths, N)``."""
    e = np.asarray(headings) - np.asarray(trajectory.pose)[..., 2]
    return (e + np.pi) % (2 * np.pi) - np.pi


def _history(path) -> dict:
    """The PSO best cost per iteration from the tuning script's ``history.csv``."""
    path = Path(path)
    if not path.is_file():
        return {}

    by_stage: dict = {}
    with open(path, encoding="utf-8") as f:
        for row in csv.DictReader(f):
            if row["stage"] == "pso":
                by_stage.setdefault("PSO best", ([], []))
                by_stage["PSO best"][0].append(int(row["step"]))
                by_stage["PSO best"][1].append(float(row["best_cost"]))
    return by_stage


def write_all(out, results, labels, paths, system, fuzzy_params, history_csv):
    """Every figure of the reproduction into the folder ``out``.

    Args:
        results: ``{key: tuning.experiment.Result}`` (host arrays).
        labels: ``{key: label}``.
        paths: the stacked paths.
        system: the paper's fuzzy system; ``fuzzy_params``: its ``default``,
            ``published`` and ``tuned`` parameters.
        history_csv: the tuning script's ``history.csv`` (absent with ``--tuned``).
    """
    from dynamics.robot import MAX_WHEEL_SPEED

    labels_plot = {k: v.split(" (")[0] for k, v in labels.items()}
    shown = [k for k in labels if k != "mns"]
    reference = np.asarray(paths.samples.position)
    trajectories(
        out / "trajectories.png",
        reference,
        {k: results[k].trajectory.pose for k in shown},
        labels_plot,
        "Trajectories without noise (MNS drifts off and is not drawn, as in the paper)",
    )
    trajectories(
        out / "trajectories_noise.png",
        reference,
        {k: results[k].example.pose for k in shown},
        labels_plot,
        "Trajectories with localisation noise (one seed)",
    )
    time_axis = np.asarray(paths.samples.time[0])
    headings = np.asarray(paths.samples.heading)
    lissajous = PATHS.index("lissajous")
    flc = [k for k in labels if k.startswith("flc")]
    for suffix, field in (("", "trajectory"), ("_noise", "example")):
        runs = {}
        for k in flc:
            traj = getattr(results[k], field)
            runs[k] = (
                np.asarray(traj.position_error)[lissajous],
                orientation_error(traj, headings)[lissajous],
            )
        errors(
            out / f"errors{suffix}.png",
            time_axis,
            runs,
            labels_plot,
            "Lissajous path: position and orientation errors"
            + (" with noise (one seed)" if suffix else ""),
        )
        wheel_speeds(
            out / f"wheels{suffix}.png",
            time_axis,
            {
                k: np.asarray(getattr(results[k], field).wheel_speeds)[lissajous]
                for k in ("flc_published", "flc_tuned")
            },
            labels_plot,
            float(MAX_WHEEL_SPEED),
            "Lissajous path: wheel speeds"
            + (" with noise (one seed)" if suffix else ""),
        )
    noise_histogram(
        out / "noise_histogram.png",
        {k: results[k].noise.rms for k in ("flc_published", "flc_tuned", "clik")},
        labels_plot,
        results["clik"].noise.rms.shape[0],
    )
    memberships(
        out / "memberships.png",
        system,
        {
            "default": fuzzy_params["default"],
            "published": fuzzy_params["published"],
            "tuned": fuzzy_params["tuned"],
        },
    )
    surfaces(out / "surfaces.png", system, fuzzy_params["tuned"])
    history = _history(history_csv)
    if history:  # absent with --tuned
        convergence(out / "convergence.png", history)
