"""Plots draw what they say: every term of every variable, a surface per output."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402

import fuzzyjax as fj  # noqa: E402
from fuzzyjax import plot  # noqa: E402


def test_membership_plot_has_a_curve_per_term(tmp_path):
    system, params = fj.presets.paper_controller()
    fig = plot.plot_memberships(system, params, title="published")
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_xlabel() for ax in axes] == [
        "e_d (mm)",
        "e_theta (deg)",
        "V (cm/s)",
        "omega (deg/s)",
    ]
    assert all(len(ax.lines) == 5 for ax in axes)
    sd = axes[0].lines[1]  # the SD triangle peaks at b1 = 9.428 mm
    assert abs(sd.get_xdata()[np.argmax(sd.get_ydata())] - 9.428) < 0.2
    fig.savefig(tmp_path / "m.png")
    assert (tmp_path / "m.png").stat().st_size > 10_000


def test_plot_module_is_reachable_from_the_package():
    assert fj.plot is plot
    try:
        fj.no_such_thing  # noqa: B018
    except AttributeError as e:
        assert "no_such_thing" in str(e)
    else:
        raise AssertionError("an unknown attribute must raise AttributeError")


def test_control_surfaces_one_panel_per_output():
    system, params = fj.presets.paper_controller()
    fig = plot.plot_surfaces(system, params, samples=11)
    assert len(fig.axes) == 2
    ax = plot.plot_surface(system, params, output="omega", samples=5)
    assert ax.get_zlabel() == "omega (deg/s)"


def test_memberships_before_and_after_one_row_each():
    system, published = fj.presets.paper_controller()
    _, default = fj.presets.paper_controller(optimised=False)
    fig = plot.plot_memberships(
        system,
        {"default": default, "published": published},
        title="the paper's FLC, run z",
        variables=["e_d", "e_theta"],
    )
    assert fig.get_suptitle() == "the paper's FLC, run z"
    titles = [ax.get_title() for ax in fig.axes]
    assert titles == [
        "default: e_d (mm)",
        "default: e_theta (deg)",
        "published: e_d (mm)",
        "published: e_theta (deg)",
    ]
    # the SD peak of each row is that row's b1: 15 mm evenly spaced, 9.428 published
    for ax, b1 in ((fig.axes[0], 15.0), (fig.axes[2], 9.428)):
        sd = ax.lines[1]
        assert abs(sd.get_xdata()[np.argmax(sd.get_ydata())] - b1) < 0.2


def test_surfaces_are_titled():
    system, params = fj.presets.paper_controller()
    fig = plot.plot_surfaces(system, params, title="published FLC", samples=5)
    assert fig.get_suptitle() == "published FLC"
    assert [ax.get_title() for ax in fig.axes] == ["V (cm/s)", "omega (deg/s)"]
