"""Controllers: closed forms against their matrix definitions, and the fuzzy wrapper."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import dynamics as dyn
import fuzzyjax as fj
from dynamics import controllers as ctl
from dynamics import robot as rb

ROBOT = dyn.Robot()
RNG = np.random.default_rng(1)
POSES = RNG.uniform([-1, -1, -math.pi], [1, 1, math.pi], (20, 3))
REFS = dyn.Reference(
    time=jnp.zeros(20),
    position=jnp.asarray(RNG.uniform(-1, 1, (20, 2))),
    velocity=jnp.asarray(RNG.uniform(-0.2, 0.2, (20, 2))),
    heading=jnp.asarray(RNG.uniform(-math.pi, math.pi, 20)),
    heading_rate=jnp.asarray(RNG.uniform(-1, 1, 20)),
    speed=jnp.asarray(RNG.uniform(0.05, 0.2, 20)),
)


def _row(i):
    return jax.tree.map(lambda a: np.asarray(a[i], dtype=float), REFS)


def _wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def _jacobian(phi):
    r, b = ROBOT.wheel_radius, ROBOT.axle_length
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[r / 2 * c, r / 2 * c], [r / 2 * s, r / 2 * s], [r / b, -r / b]])


def _apply(name):
    controller, params = ctl.make(name)
    fn = jax.jit(jax.vmap(controller, in_axes=(None, None, 0, 0)))
    return np.asarray(fn(params, ROBOT, jnp.asarray(POSES), REFS), dtype=float)


def test_mns_is_the_pseudo_inverse_feed_forward():
    out = _apply("mns")
    for i, pose in enumerate(POSES):
        ref = _row(i)
        target = np.array([*ref.velocity, ref.heading_rate])
        np.testing.assert_allclose(
            out[i], np.linalg.pinv(_jacobian(pose[2])) @ target, rtol=1e-4, atol=1e-4
        )


def test_clik_is_the_pseudo_inverse_with_feedback():
    out = _apply("clik")
    for i, pose in enumerate(POSES):
        ref = _row(i)
        e = np.array([*(ref.position - pose[:2]), _wrap(ref.heading - pose[2])])
        target = np.array([*ref.velocity, ref.heading_rate]) + 5.0 * e
        np.testing.assert_allclose(
            out[i], np.linalg.pinv(_jacobian(pose[2])) @ target, rtol=1e-4, atol=1e-3
        )


def test_jacobian_transpose():
    out = _apply("jacobian_transpose")
    K = np.diag([1400.0, 1400.0, 200.0])
    for i, pose in enumerate(POSES):
        ref = _row(i)
        e = np.array([*(ref.position - pose[:2]), _wrap(ref.heading - pose[2])])
        np.testing.assert_allclose(
            out[i], _jacobian(pose[2]).T @ K @ e, rtol=1e-4, atol=1e-3
        )


def test_kanayama_law():
    out = _apply("kanayama")
    kx, ky, kth = 10.0, 400.0, 40.0
    for i, (x, y, phi) in enumerate(POSES):
        ref = _row(i)
        dx, dy = ref.position - [x, y]
        e1 = math.cos(phi) * dx + math.sin(phi) * dy
        e2 = -math.sin(phi) * dx + math.cos(phi) * dy
        e3 = _wrap(ref.heading - phi)
        v = ref.speed * math.cos(e3) + kx * e1
        w = ref.heading_rate + ref.speed * (ky * e2 + kth * math.sin(e3))
        expected = np.array([v + 0.06 * w, v - 0.06 * w]) / 0.035
        np.testing.assert_allclose(out[i], expected, rtol=1e-4, atol=1e-3)


_fuzzy_inputs = jax.jit(ctl.fuzzy_inputs)


def _ref(x, y):
    return dyn.Reference(0.0, jnp.array([x, y]), jnp.zeros(2), 0.0, 0.0, 0.0)


def test_fuzzy_inputs_are_in_mm_and_degrees():
    x = _fuzzy_inputs(1000.0, jnp.array([0.0, 0.0, 0.0]), _ref(0.03, 0.04))
    np.testing.assert_allclose(x, [50.0, math.degrees(math.atan2(4, 3))], rtol=1e-6)
    # Wrapped to (-180, 180]: target behind-left of a robot heading -170 deg.
    pose = jnp.array([0.0, 0.0, math.radians(-170)])
    x = _fuzzy_inputs(100.0, pose, _ref(-1.0, 0.1))
    expected = _wrap(math.atan2(0.1, -1.0) + math.radians(170))
    np.testing.assert_allclose(
        x, [100.0 * math.hypot(1, 0.1), math.degrees(expected)], rtol=1e-5
    )


def test_fuzzy_inputs_on_the_target_are_zero_with_finite_gradients():
    ref = _ref(0.03, 0.04)
    pose = jnp.array([0.03, 0.04, 1.0])
    np.testing.assert_allclose(_fuzzy_inputs(1000.0, pose, ref), [0.0, 0.0])
    jac = jax.jit(jax.jacobian(ctl.fuzzy_inputs, argnums=1))(1000.0, pose, ref)
    assert np.all(np.isfinite(jac))


def test_fuzzy_controller_converts_units():
    controller, params = ctl.paper_fuzzy()
    system, fuzzy = fj.presets.paper_controller()
    both = jax.jit(
        jax.vmap(
            lambda p, q, r: (
                controller(p, ROBOT, q, r),
                controller.body_velocity(p, q, r),
            ),
            in_axes=(None, 0, 0),
        )
    )
    wheels, _ = both(params, jnp.asarray(POSES), REFS)
    x = ctl.fuzzy_inputs(1000.0, jnp.asarray(POSES), REFS)
    y = np.asarray(fj.evaluate(system, fuzzy, x), dtype=float)
    v, w = y[:, 0] / 100.0, np.radians(y[:, 1])
    np.testing.assert_allclose(
        wheels, np.stack([v + 0.06 * w, v - 0.06 * w], -1) / 0.035, rtol=1e-4, atol=1e-4
    )
    # Row 0 far ahead, row 1 close ahead, of a robot at the origin heading +x.
    targets = np.zeros((20, 2))
    targets[0], targets[1] = (1.0, 0.0), (0.03, 0.0)
    special = (jnp.zeros((20, 3)), REFS._replace(position=jnp.asarray(targets)))
    _, (v, omega) = both(params, *special)
    # Far ahead: V is the sampled centroid (201 points on [0, 20] cm/s) of VFS,
    # (15, 20, 25) cut at the universe's end; omega ~ 0.
    z = np.linspace(0.0, 20.0, 201)
    mu = np.clip((z - 15.0) / 5.0, 0.0, 1.0)
    assert float(v[0]) == pytest.approx(np.sum(z * mu) / np.sum(mu) / 100.0, abs=1e-5)
    assert abs(float(omega[0])) < 0.01
    # The cm reading sees a 10x smaller e_d, hence a slower command.
    _, cm = ctl.paper_fuzzy(distance_scale=ctl.CM)
    _, (v_cm, _) = both(cm, *special)
    assert float(v[1]) > float(v_cm[1]) + 0.02


def test_make_and_bad_names():
    for name in ctl.CONTROLLER_NAMES:
        controller, params = ctl.make(name)
        assert controller.name == name
        hash(controller)
    with pytest.raises(ValueError, match="unknown controller 'pid'"):
        ctl.make("pid")
    _, params = ctl.make("clik", gain=(1.0, 2.0, 3.0))
    np.testing.assert_allclose(params.gain, [1.0, 2.0, 3.0])
    np.testing.assert_allclose(ctl.make("kanayama")[1], [10.0, 400.0, 40.0])
    # Controllers with equal structure are equal, so jit does not recompile.
    assert ctl.FuzzyController(fj.presets.paper_system()) == ctl.paper_fuzzy()[0]


def test_fuzzy_controller_refuses_a_system_of_the_wrong_arity():
    system = fj.presets.paper_system()
    one_output = fj.FuzzySystem(
        system.inputs, system.outputs[:1], ["if e_d is ZD then V is ZS"]
    )
    with pytest.raises(ValueError, match="2 inputs"):
        ctl.FuzzyController(one_output)
    with pytest.raises(ValueError, match="FuzzySystem"):
        ctl.FuzzyController("paper")


def test_params_from_vector():
    controller, params = ctl.paper_fuzzy(optimised=False)
    published = ctl.params_from_vector(jnp.asarray(fj.presets.PUBLISHED_VECTOR), params)
    np.testing.assert_allclose(
        fj.presets.params_to_vector(published.fuzzy),
        fj.presets.PUBLISHED_VECTOR,
        rtol=1e-6,
    )
    assert rb.saturate is not None
