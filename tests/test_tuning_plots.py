"""The run-report figures (tuning.plots) draw what they say, titled, with units."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402

from tuning import plots  # noqa: E402

ROWS = [("pso", i, c, c) for i, c in enumerate([0.05, 0.04, 0.04])]
ROWS += [("refine", i, c, c) for i, c in enumerate([0.04, 0.03])]
ROWS += [("ga", i, c, c) for i, c in enumerate([0.035, 0.03, 0.029, 0.028])]


def test_convergence_draws_the_stages_one_after_the_other(tmp_path):
    fig = plots.convergence(ROWS, title="the FLC, run x", cost="best cost (m)")
    (ax,) = fig.axes
    assert ax.get_title() == "the FLC, run x"
    assert ax.get_ylabel() == "best cost (m)"
    assert ax.get_xlabel() == (
        "iteration (PSO), then step (refinement), then generation (GA)"
    )
    lines = {line.get_label(): line for line in ax.lines}
    assert list(lines) == ["PSO", "refinement", "GA"]
    np.testing.assert_array_equal(lines["PSO"].get_xdata(), [0, 1, 2])
    np.testing.assert_array_equal(lines["refinement"].get_xdata(), [3, 4])
    np.testing.assert_array_equal(lines["GA"].get_xdata(), [5, 6, 7, 8])
    np.testing.assert_allclose(lines["GA"].get_ydata(), [0.035, 0.03, 0.029, 0.028])
    plots.save(fig, tmp_path / "c.png")
    assert (tmp_path / "c.png").stat().st_size > 5_000


def test_convergence_of_one_stage_and_the_history_file(tmp_path):
    path = tmp_path / "history.csv"
    path.write_text("stage,step,best_cost,cost\npso,0,0.5,0.7\npso,1,0.25,0.3\n")
    rows = plots.read_history(path)
    assert rows == [("pso", 0, 0.5, 0.7), ("pso", 1, 0.25, 0.3)]
    (ax,) = plots.convergence(rows, title="t").axes
    assert [line.get_label() for line in ax.lines] == ["PSO"]
    assert ax.get_xlabel() == "iteration (PSO)"
    assert plots.read_history(tmp_path / "missing.csv") == []


def test_trajectories_one_panel_per_path():
    t = np.linspace(0, 1, 50)
    reference = np.stack([np.stack([t, t], -1), np.stack([t, -t], -1)])
    poses = np.concatenate([reference, np.zeros((2, 50, 1))], -1)
    fig = plots.trajectories(
        reference,
        {"a": poses, "b": poses + 0.1},
        ("straight", "circular"),
        title="two controllers, run y",
    )
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in axes] == ["straight path", "circular path"]
    assert all(ax.get_xlabel() == "x (m)" and ax.get_ylabel() == "y (m)" for ax in axes)
    assert fig.get_suptitle() == "two controllers, run y"
    long = plots.convergence(ROWS, title="word " * 40).axes[0].get_title()
    assert long.replace("\n", " ") == ("word " * 40).strip() and "\n" in long
    # reference + two controllers per panel, drawing the panel's own path
    assert all(len(ax.lines) == 3 for ax in axes)
    np.testing.assert_allclose(axes[1].lines[2].get_ydata(), -t + 0.1)
    # five paths: two columns, the sixth panel hidden
    many = plots.trajectories(
        np.repeat(reference[:1], 5, 0), {"a": np.repeat(poses[:1], 5, 0)}, "abcde",
        title="t",
    )  # fmt: skip
    assert len(many.axes) == 6 and not many.axes[5].get_visible()
