"""Figures of the reproduction (the paper's Figures 8-13 and 15-20, and ours).

``write_all`` writes them all: trajectories and the convergence through
``tuning.plots``, memberships and control surfaces through ``fuzzyjax.plot``, and
the reproduction's own error, wheel-speed and noise figures below (each takes
host results and a path to write a PNG to). Every title names the controllers
and the run.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import plots  # noqa: E402

PATHS = ("straight", "circular", "triangular", "lissajous")


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def errors(path, time, runs: dict, labels: dict, title: str):
    """Position error e_xy and orientation error over time (Figures 13, 19).

    Args:
        runs: ``{label: (e_xy (N,), orientation error (N,))}`` on one path.
    """
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for k, (key, (e_xy, e_phi)) in enumerate(runs.items()):
        style = plots.line_style(k)
        a.plot(time, e_xy, lw=1, label=labels[key], **style)
        b.plot(time, np.degrees(e_phi), lw=1, label=labels[key], **style)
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


def noise_histogram(path, rms: dict, labels: dict, seeds: int, run: str):
    """Histogram of the Monte Carlo RMS errors per path; ``rms[key]`` is (S, 4)."""
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.6))
    for p, ax in enumerate(axes):
        values = [np.asarray(r)[:, p] for r in rms.values()]
        lo = min(v.min() for v in values)
        hi = max(v.max() for v in values)
        bins = np.linspace(lo, hi if hi > lo else lo + 1e-6, 30)
        for k, (key, v) in enumerate(zip(rms, values, strict=True)):
            style = plots.line_style(k)
            if k >= 10:  # (the colours again, as outlines)
                style.update(histtype="step", lw=1.5)
            else:
                style = {"color": style["color"], "alpha": 0.55}
            ax.hist(v, bins=bins, label=labels[key], **style)
        ax.set_title(PATHS[p])
        ax.set_xlabel("RMS $e_{xy}$ (m)")
    axes[0].set_ylabel(f"seeds (of {seeds})")
    axes[0].legend(fontsize=8)
    fig.suptitle(
        f"{', '.join(labels[k] for k in rms)} under localisation noise "
        f"U(-0.01, 0.01) m: RMS error over {seeds} seeds; {run}"
    )
    _save(fig, path)


def orientation_error(trajectory, headings):
    """``wrap(phi_d - phi)`` per step, ``(n_paths, N)``."""
    e = np.asarray(headings) - np.asarray(trajectory.pose)[..., 2]
    return (e + np.pi) % (2 * np.pi) - np.pi


def write_all(out, results, labels, paths, system, fuzzy_params, history_csv, run):
    """Every figure of the reproduction into the folder ``out``.

    Args:
        run: the run's name in the titles (e.g. ``"make reproduce, seed 0"``).
        results: ``{key: tuning.experiment.Result}`` (host arrays).
        labels: ``{key: label}``.
        paths: the stacked paths.
        system: the paper's fuzzy system; ``fuzzy_params``: its ``default``,
            ``published`` and ``tuned`` parameters.
        history_csv: the tuning script's ``history.csv`` (absent with ``--tuned``).
    """
    from dynamics.robot import MAX_WHEEL_SPEED
    from fuzzyjax import plot as fplot

    labels_plot = {k: v.split(" (")[0] for k, v in labels.items()}
    shown = [k for k in labels if k != "mns"]
    reference = np.asarray(paths.samples.position)
    for name, field, what in (
        ("trajectories.png", "trajectory", "without noise"),
        ("trajectories_noise.png", "example", "with localisation noise (one seed)"),
    ):
        fig = plots.trajectories(
            reference,
            {labels_plot[k]: getattr(results[k], field).pose for k in shown},
            PATHS,
            title=f"Every controller but MNS (it drifts off, as in the paper), {what}; "
            f"{run}",
            columns=2,
        )
        plots.save(fig, out / name)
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
            "Every FLC of the tables: position and orientation errors on "
            "the Lissajous path"
            + (" with noise (one seed)" if suffix else "")
            + f"; {run}",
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
            "FLC published and tuned: wheel speeds on the Lissajous path"
            + (" with noise (one seed)" if suffix else "")
            + f"; {run}",
        )
    noise_histogram(
        out / "noise_histogram.png",
        {k: results[k].noise.rms for k in ("flc_published", "flc_tuned", "clik")},
        labels_plot,
        results["clik"].noise.rms.shape[0],
        run,
    )
    fig = fplot.plot_memberships(
        system,
        {k: fuzzy_params[k] for k in ("default", "published", "tuned")},
        title=f"The FLC's input sets: default, published and tuned peaks; {run}",
        variables=[v.name for v in system.inputs],
    )
    plots.save(fig, out / "memberships.png")
    fig = fplot.plot_surfaces(
        system,
        fuzzy_params["tuned"],
        title=f"Control surfaces of the FLC tuned here; {run}",
        samples=41,
    )
    plots.save(fig, out / "surfaces.png")
    rows = plots.read_history(history_csv)
    if rows:  # absent with --tuned
        fig = plots.convergence(
            rows,
            title=f"Tuning the FLC: best cost of PSO, refinement and GA; {run}",
            cost="best cost, mean RMS $e_{xy}$ (m)",
        )
        plots.save(fig, out / "convergence.png")
