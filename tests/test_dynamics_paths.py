"""Reference paths: the pinned shapes, derivatives, stacking and bad input."""

import math

import jax.numpy as jnp
import numpy as np
import pytest

import dynamics as dyn
from dynamics import paths

PAPER = paths.paper_paths()


def _np(path):
    return {k: np.asarray(v, dtype=float) for k, v in path.samples._asdict().items()}


def test_paper_paths_are_pinned():
    assert tuple(PAPER) == ("straight", "circular", "triangular", "lissajous")
    for path in PAPER.values():
        s = _np(path)
        assert path.num_steps == 3000
        assert float(path.dt) == pytest.approx(0.01)
        np.testing.assert_allclose(s["time"], np.arange(3000) * 0.01, atol=1e-5)
        np.testing.assert_allclose(s["position"][0], [0.0, 0.0], atol=1e-7)
        assert s["position"].shape == (3000, 2)
        np.testing.assert_allclose(
            s["speed"], np.linalg.norm(s["velocity"], axis=1), rtol=1e-5
        )
        bearing = np.arctan2(s["velocity"][:, 1], s["velocity"][:, 0])
        gap = np.angle(np.exp(1j * (s["heading"] - bearing)))
        np.testing.assert_allclose(gap, 0.0, atol=1e-5)
        assert np.all((s["heading"] > -math.pi) & (s["heading"] <= math.pi + 1e-6))


def test_velocity_is_the_derivative_of_position():
    for name, path in PAPER.items():
        s = _np(path)
        forward = np.diff(s["position"], axis=0) / 0.01
        mean_velocity = 0.5 * (s["velocity"][1:] + s["velocity"][:-1])
        # The triangle's velocity jumps at its corners (2 steps of 3000).
        bad = np.linalg.norm(forward - mean_velocity, axis=1) > 1e-3
        assert bad.sum() <= (2 if name == "triangular" else 0), name


def test_straight_and_circular_geometry():
    s = _np(PAPER["straight"])
    np.testing.assert_allclose(s["speed"], 0.1, rtol=1e-6)
    np.testing.assert_allclose(s["heading"], math.radians(30), rtol=1e-6)
    np.testing.assert_allclose(
        s["position"][-1],
        0.1 * 29.99 * np.array([math.cos(math.pi / 6), 0.5]),
        rtol=1e-5,
    )
    c = _np(PAPER["circular"])
    np.testing.assert_allclose(
        np.linalg.norm(c["position"] - [0.0, 0.4], axis=1), 0.4, atol=1e-6
    )
    np.testing.assert_allclose(c["heading_rate"], 0.1 / 0.4, rtol=1e-4)
    # Counter-clockwise from the origin: it first moves along +x.
    np.testing.assert_allclose(c["velocity"][0], [0.1, 0.0], atol=1e-7)


def test_triangle_corners_are_one_step_impulses():
    t = _np(PAPER["triangular"])
    np.testing.assert_allclose(t["speed"], 0.1, rtol=1e-6)
    rate = t["heading_rate"]
    corners = np.flatnonzero(np.abs(rate) > 1e-6)
    # The last step's rate looks one sample past the run, at the 30 s corner.
    np.testing.assert_array_equal(corners, [999, 1999, 2999])
    np.testing.assert_allclose(rate[corners] * 0.01, 2 * math.pi / 3, rtol=1e-5)
    # Vertices of the equilateral triangle, side 1 m.
    np.testing.assert_allclose(t["position"][1000], [1.0, 0.0], atol=1e-5)
    np.testing.assert_allclose(t["position"][2000], [0.5, math.sqrt(3) / 2], atol=1e-5)


def test_lissajous_is_a_figure_eight():
    s = _np(PAPER["lissajous"])
    w = 2 * math.pi / 30
    t = s["time"]
    np.testing.assert_allclose(
        s["position"], 0.4 * np.stack([np.sin(w * t), np.sin(2 * w * t)], -1), atol=1e-6
    )
    np.testing.assert_allclose(s["velocity"][0], [0.4 * w, 0.8 * w], rtol=1e-6)


def test_from_function_matches_the_analytic_circle():
    def circle(t):
        theta = -0.5 * jnp.pi + 0.25 * t
        return jnp.stack([0.4 * jnp.cos(theta), 0.4 + 0.4 * jnp.sin(theta)])

    built = _np(paths.from_function(circle, duration=30.0, dt=0.01))
    ref = _np(PAPER["circular"])
    for key in ("position", "velocity", "heading", "speed"):
        np.testing.assert_allclose(built[key], ref[key], atol=2e-5, err_msg=key)
    np.testing.assert_allclose(built["heading_rate"], ref["heading_rate"], atol=5e-3)


def test_from_waypoints():
    p = _np(paths.from_waypoints([(0, 0), (0, 0), (1, 0), (1, 1)], speed=0.5, dt=0.1))
    assert len(p["time"]) == 40  # 2 m at 0.5 m/s
    np.testing.assert_allclose(p["position"][10], [0.5, 0.0], atol=1e-6)
    np.testing.assert_allclose(p["velocity"][25], [0.0, 0.5], atol=1e-6)
    rest = _np(paths.from_waypoints([(0, 0), (1, 0)], speed=1.0, dt=0.1, duration=2.0))
    np.testing.assert_allclose(rest["position"][-1], [1.0, 0.0], atol=1e-6)
    np.testing.assert_allclose(rest["speed"][-5:], 0.0)
    np.testing.assert_allclose(rest["heading"], 0.0)


def test_paths_stack():
    stacked = paths.stack(PAPER)
    assert stacked.samples.position.shape == (4, 3000, 2)
    assert stacked.dt.shape == (4,)
    np.testing.assert_array_equal(
        stacked.samples.position[2], PAPER["triangular"].samples.position
    )


def test_bad_input():
    with pytest.raises(ValueError, match="unknown path 'spiral'"):
        paths.path("spiral")
    for dt in (0.0, -0.01, float("nan")):
        with pytest.raises(ValueError, match="dt"):
            paths.circular(dt=dt)
    with pytest.raises(ValueError, match="duration"):
        paths.straight(duration=0.0)
    with pytest.raises(ValueError, match="duration"):
        paths.paper_paths(duration=-1.0)
    with pytest.raises(ValueError, match="unequal length"):
        paths.stack([PAPER["straight"], paths.straight(duration=10.0)])
    with pytest.raises(ValueError, match="two distinct"):
        paths.from_waypoints([(0, 0), (0, 0)])
    with pytest.raises(ValueError, match="2 numbers"):
        paths.from_function(lambda t: jnp.stack([t, t, t]), duration=1.0)
    assert paths.path("circular", radius=1.0).num_steps == 3000
    assert isinstance(PAPER["circular"], dyn.Path)
