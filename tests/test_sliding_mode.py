"""The Table VI comparators in ``dynamics``: the fuzzy sliding-mode controller
(tracking after the transient, no chattering where the sign() version chatters, the
fuzzy switching term's closed form, tunable parameters) and the type-2 fuzzy
controller (footprint 0 commands what the type-1 controller commands)."""

import math

import jax
import jax.flatten_util
import jax.numpy as jnp
import numpy as np
import pytest

import dynamics as dyn
import fuzzyjax as fj
from dynamics import controllers as ctl
from dynamics import sliding_mode as sm

PATHS = dyn.paths.paper_paths()
STACKED = dyn.paths.stack(PATHS)
NAMES = tuple(PATHS)
DT = 0.01
# The initial transient (the paper's start pose is 14 mm and 0.72 rad off the
# straight path) is over well within this time.
TRANSIENT = 2.0
# Chatter: sign changes of each applied wheel speed's derivative, counted where the
# derivative exceeds this (rad/s^2) so that rounding noise on a constant command does
# not count, after the transient, both wheels together, per second.
DERIVATIVE_FLOOR = 1.0
CHATTER_BOUND = 2.0  # per second


def chatter_rate(wheel_speeds, dt=DT, after=TRANSIENT):
    """Sign changes per second of ``d/dt`` of the wheel speeds ``(N, 2)``."""
    derivative = np.diff(np.asarray(wheel_speeds, float), axis=0)[int(after / dt) :]
    derivative /= dt
    changes = 0
    for wheel in range(2):
        d = derivative[:, wheel]
        signs = np.sign(d[np.abs(d) > DERIVATIVE_FLOOR])
        changes += int(np.sum(signs[1:] != signs[:-1]))
    return changes / (derivative.shape[0] * dt)


def rms_after(errors, after=TRANSIENT, dt=DT):
    e = np.asarray(errors, float)[..., int(after / dt) :]
    return np.sqrt(np.mean(e * e, axis=-1))


@pytest.fixture(scope="module")
def runs():
    out = {}
    for switching in ("fuzzy", "sign"):
        controller, params = sm.fuzzy_sliding_mode(switching)
        out[switching] = jax.jit(
            jax.vmap(lambda path, c=controller, p=params: dyn.rollout(c, p, path))
        )(STACKED)
    return out


def test_tracks_the_straight_and_circular_paths(runs):
    rms = dict(zip(NAMES, rms_after(runs["fuzzy"].position_error), strict=True))
    # Measured: ~1e-5 m (straight) and ~1e-4 m (circular) after 2 s.
    assert rms["straight"] < 0.02 and rms["circular"] < 0.02, rms
    assert rms["straight"] < 1e-3 and rms["circular"] < 1e-3, rms
    # The corners of the triangle and the figure-eight are tracked too.
    assert rms["triangular"] < 0.02 and rms["lissajous"] < 0.02, rms
    whole = np.sqrt(np.mean(np.asarray(runs["fuzzy"].position_error) ** 2, -1))
    assert np.all(whole < 0.01), whole
    assert np.all(np.isfinite(runs["fuzzy"].wheel_speeds))


def test_fuzzy_switching_does_not_chatter_and_sign_does(runs):
    fuzzy = [chatter_rate(runs["fuzzy"].wheel_speeds[k]) for k in range(4)]
    sign = [chatter_rate(runs["sign"].wheel_speeds[k]) for k in range(4)]
    # Measured: 0 / 0 / ~0.3 / ~0.4 per second (fuzzy), ~200 per second (sign: both
    # wheels flip every step).
    assert max(fuzzy[:2]) < CHATTER_BOUND, fuzzy
    assert max(fuzzy) < CHATTER_BOUND, fuzzy
    assert min(sign) > 50 * CHATTER_BOUND, sign
    # Both track: the sign version's error is as small; the difference is the
    # command.
    assert np.all(rms_after(runs["sign"].position_error)[:2] < 0.02)


def test_chatter_count_on_known_signals():
    t = np.arange(0, 10, DT)
    # 2 extrema per 2 pi s per wheel.
    smooth = 10.0 * np.stack([np.sin(t), np.cos(t)], -1)
    assert chatter_rate(smooth) == pytest.approx(2 * 2 / (2 * math.pi), rel=0.3)
    flip = np.where(np.arange(t.size) % 2 == 0, 1.0, -1.0)
    assert chatter_rate(np.stack([flip, flip], -1)) == pytest.approx(200, rel=0.01)
    assert chatter_rate(np.ones((t.size, 2)) + 1e-7 * flip[:, None]) == 0


def test_fuzzy_switch_is_a_saturation_with_default_sets():
    controller, params = sm.fuzzy_sliding_mode()
    s = jnp.linspace(-3.0, 3.0, 61)
    np.testing.assert_allclose(
        controller.switch(params, s), np.clip(s, -1, 1), atol=1e-6
    )
    sign, _ = sm.fuzzy_sliding_mode("sign")
    np.testing.assert_array_equal(sign.switch(params, s), np.sign(s))


def test_on_the_path_the_command_is_the_feed_forward():
    controller, params = sm.fuzzy_sliding_mode()
    path = PATHS["circular"]
    k = 500
    reference = jax.tree.map(lambda a: a[k], path.samples)
    pose = jnp.asarray([*reference.position, reference.heading])
    v, omega = controller.body_velocity(params, pose, reference)
    assert float(v) == pytest.approx(float(reference.speed), abs=1e-6)
    assert float(omega) == pytest.approx(float(reference.heading_rate), abs=1e-5)
    s1, s2 = controller.surfaces(params, pose, reference)
    assert abs(float(s1)) < 1e-6 and abs(float(s2)) < 1e-6


def test_parameters_are_a_finite_pytree_for_pso_and_grad():
    controller, params = ctl.make("sliding_mode")
    assert controller.name == "sliding_mode"
    hash(controller)
    flat, unravel = jax.flatten_util.ravel_pytree(params)
    assert np.all(np.isfinite(flat)) and flat.size == 7 + 9 + 3 + 3
    path = dyn.paths.straight(duration=3.0)
    scale = jnp.asarray([1.0, 2.0, 0.5, 1.5])[:, None]
    population = jnp.stack([flat * s for s in scale[:, 0]])

    def cost(theta):
        return dyn.rollout_cost(controller, unravel(theta), path)

    value_and_grad = jax.jit(jax.vmap(jax.value_and_grad(cost)))
    costs, grads = value_and_grad(population)
    assert np.all(np.isfinite(costs)) and np.all(np.isfinite(grads))
    assert np.all(costs < 0.01)
    assert np.any(grads[:, :7] != 0)


def test_bad_configuration_is_refused():
    with pytest.raises(ValueError, match="switching 'sat'"):
        sm.SlidingModeController("sat")
    with pytest.raises(ValueError, match="unknown gain 'kp'"):
        sm.fuzzy_sliding_mode(kp=1.0)
    two = fj.presets.paper_system()
    with pytest.raises(ValueError, match="one input"):
        sm.SlidingModeController(system=two)
    with pytest.raises(ValueError, match="Type2System"):
        dyn.Type2FuzzyController(two)


# ------------------------------------------------------------------ type-2 FLC


def test_type2_controller_at_zero_footprint_commands_what_type1_does():
    controller, params = ctl.make("fuzzy_type2", footprint=0.0)
    assert controller.name == "fuzzy_type2"
    hash(controller)
    type1, params1 = ctl.paper_fuzzy()
    rng = np.random.default_rng(2)
    poses = jnp.asarray(rng.uniform([-0.1, -0.1, -3], [0.1, 0.1, 3], (64, 3)))
    references = jax.tree.map(lambda a: a[::47][:64], PATHS["lissajous"].samples)

    def both(q, pose, reference):
        wide = q._replace(
            fuzzy=q.fuzzy._replace(
                footprint={k: jnp.asarray(0.3) for k in q.fuzzy.footprint}
            )
        )
        return (
            controller(q, dyn.Robot(), pose, reference),
            controller(wide, dyn.Robot(), pose, reference),
            type1(params1, dyn.Robot(), pose, reference),
        )

    zero, wide, one = jax.jit(jax.vmap(both, (None, 0, 0)))(params, poses, references)
    # The fuzzy outputs on the grid are equal bit for bit (tests/test_type2.py); the
    # type-1 controller takes its sampled centroids in closed form (the grid's sums
    # computed another way: float32 rounding, about 1e-6 of the output's range).
    np.testing.assert_allclose(zero, one, rtol=1e-5, atol=1e-5)
    assert np.all(np.isfinite(wide)) and not np.allclose(wide, one)
