"""The robot (eq. 2d, 2f, saturation, dead zone, integrators) against closed forms."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import dynamics as dyn
from dynamics import robot as rb

ROBOT = dyn.Robot()
_exact_step = jax.jit(rb.exact_step)
_euler_step = jax.jit(rb.euler_step)


def _arc(pose0, v, omega, t):
    """Closed-form pose after ``t`` s at constant (v, omega != 0)."""
    x, y, phi = pose0
    radius = v / omega
    return np.array(
        [
            x + radius * (math.sin(phi + omega * t) - math.sin(phi)),
            y - radius * (math.cos(phi + omega * t) - math.cos(phi)),
            phi + omega * t,
        ]
    )


def _integrate(wheels, pose0, dt, steps, integrator):
    def body(pose, _):
        return rb.step(ROBOT, pose, wheels, dt, integrator), None

    pose, _ = jax.lax.scan(body, jnp.asarray(pose0), None, length=steps)
    return np.asarray(pose)


def test_table_iii_defaults():
    assert ROBOT.wheel_radius == 0.035
    assert ROBOT.axle_length == 0.12
    assert ROBOT.max_wheel_speed == pytest.approx(4 * math.pi)
    assert ROBOT.dead_zone == 0.0
    assert rb.PAPER_DEAD_ZONE == pytest.approx(math.pi / 2)


def test_exact_integration_follows_the_analytic_arc():
    with jax.enable_x64(True):
        wheels = jnp.array([3.0, 1.0])
        v, omega = (float(a) for a in rb.body_velocity(ROBOT, wheels))
        assert v == pytest.approx(0.035 * 2.0)
        assert omega == pytest.approx(0.035 / 0.12 * 2.0)
        pose0 = (0.1, -0.2, 0.3)
        end = _integrate(wheels, pose0, 0.01, 500, "exact")
        np.testing.assert_allclose(end, _arc(pose0, v, omega, 5.0), atol=1e-12)
        # The arc has radius v / omega around a fixed centre.
        centre = np.array(pose0[:2]) + v / omega * np.array(
            [-math.sin(pose0[2]), math.cos(pose0[2])]
        )
        assert np.linalg.norm(end[:2] - centre) == pytest.approx(v / omega, abs=1e-12)


def test_euler_converges_at_first_order():
    with jax.enable_x64(True):
        wheels = jnp.array([3.0, 1.0])
        v, omega = (float(a) for a in rb.body_velocity(ROBOT, wheels))
        pose0 = (0.0, 0.0, -0.2)
        exact = _arc(pose0, v, omega, 4.0)
        errors = [
            np.linalg.norm(
                _integrate(wheels, pose0, 0.04 / 2**i, 100 * 2**i, "euler") - exact
            )
            for i in range(4)
        ]
        ratios = np.array(errors[:-1]) / np.array(errors[1:])
        np.testing.assert_allclose(ratios, 2.0, rtol=0.05)
        assert errors[0] > 1e-4  # Euler is really inexact here


def test_exact_step_is_smooth_at_zero_yaw_rate():
    pose = jnp.array([0.0, 0.0, 0.5])
    straight = _exact_step(ROBOT, pose, jnp.array([2.0, 2.0]), 0.1)
    np.testing.assert_allclose(
        straight, _euler_step(ROBOT, pose, jnp.array([2.0, 2.0]), 0.1)
    )
    grad = jax.jacobian(lambda w: _exact_step(ROBOT, pose, w, 0.1))(
        jnp.array([2.0, 2.0])
    )
    assert np.all(np.isfinite(grad))
    # Near-zero yaw rate: the series branch equals the closed-form arc.
    with jax.enable_x64(True):
        pose0 = (0.0, 0.0, 0.5)
        for dw in (1e-3, 1e-6):
            wheels = jnp.array([2.0, 2.0 - dw])
            v, omega = (float(a) for a in rb.body_velocity(ROBOT, wheels))
            end = _exact_step(ROBOT, jnp.asarray(pose0), wheels, 0.1)
            np.testing.assert_allclose(end, _arc(pose0, v, omega, 0.1), atol=1e-12)


def test_body_to_wheel_map_inverts_the_kinematics():
    rng = np.random.default_rng(0)
    v = jnp.asarray(rng.uniform(-0.3, 0.3, 50))
    omega = jnp.asarray(rng.uniform(-3, 3, 50))
    wheels = rb.wheel_speeds(ROBOT, v, omega)
    v2, omega2 = rb.body_velocity(ROBOT, wheels)
    np.testing.assert_allclose(v2, v, rtol=1e-5, atol=1e-7)
    np.testing.assert_allclose(omega2, omega, rtol=1e-5, atol=1e-6)
    w = jnp.asarray(rng.uniform(-10, 10, (50, 2)))
    np.testing.assert_allclose(
        rb.wheel_speeds(ROBOT, *rb.body_velocity(ROBOT, w)), w, atol=1e-5
    )
    # (2f) numbers: V = 0.1 m/s, omega = 1 rad/s.
    np.testing.assert_allclose(
        rb.wheel_speeds(ROBOT, 0.1, 1.0), [(0.1 + 0.06) / 0.035, (0.1 - 0.06) / 0.035]
    )


def test_jacobian_matches_the_pose_derivative():
    phi = jnp.array([0.0, 0.7, -2.0])
    wheels = jnp.array([[1.0, 2.0], [3.0, -1.0], [0.5, 0.5]])
    J = rb.jacobian(ROBOT, phi)
    assert J.shape == (3, 3, 2)
    pose = jnp.stack([jnp.zeros(3), jnp.zeros(3), phi], -1)
    np.testing.assert_allclose(
        jnp.einsum("bij,bj->bi", J, wheels),
        rb.pose_derivative(ROBOT, pose, wheels),
        rtol=1e-6,
    )


def test_saturation_and_dead_zone():
    w = jnp.array([[20.0, -20.0], [1.0, -1.0], [2.0, -12.0]])
    np.testing.assert_allclose(
        rb.saturate(ROBOT, w),
        [[4 * math.pi, -4 * math.pi], [1.0, -1.0], [2.0, -12.0]],
        rtol=1e-6,
    )
    dz = ROBOT._replace(dead_zone=rb.PAPER_DEAD_ZONE)
    np.testing.assert_allclose(
        rb.saturate(dz, w),
        [[4 * math.pi, -4 * math.pi], [0.0, 0.0], [2.0, -12.0]],
        rtol=1e-6,
    )


def test_robots_are_pytrees():
    robots = jax.tree.map(
        lambda *a: jnp.stack(a), ROBOT, ROBOT._replace(wheel_radius=0.05)
    )
    v, _ = jax.vmap(rb.body_velocity, in_axes=(0, None))(robots, jnp.array([2.0, 2.0]))
    np.testing.assert_allclose(v, [0.07, 0.1], rtol=1e-6)
    dv = jax.grad(lambda r: rb.body_velocity(r, jnp.array([2.0, 2.0]))[0])(ROBOT)
    assert dv.wheel_radius == pytest.approx(2.0)


@pytest.mark.parametrize(
    "field,value",
    [
        ("max_wheel_speed", -1.0),
        ("dead_zone", -0.1),
        ("wheel_radius", 0.0),
        ("axle_length", -1),
    ],
)
def test_bad_robot_is_refused(field, value):
    with pytest.raises(ValueError, match=field):
        rb.check_robot(ROBOT._replace(**{field: value}))


def test_unknown_integrator():
    with pytest.raises(ValueError, match="rk4"):
        rb.step(ROBOT, jnp.zeros(3), jnp.zeros(2), 0.01, "rk4")
