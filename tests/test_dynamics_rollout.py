"""Closed-loop rollouts: behaviour, saturation, batching, noise and gradients."""

import hashlib
import json
import math
from functools import partial
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import dynamics as dyn
import fuzzyjax as fj
from dynamics import controllers as ctl

PATHS = dyn.paths.paper_paths()
STACKED = dyn.paths.stack(PATHS)
NAMES = tuple(PATHS)
ROBOT = dyn.Robot()
LIMIT = ROBOT.max_wheel_speed

# For orientation (the project's setup): RMS e_xy of an independent implementation.
FLC_PUBLISHED = (0.020, 0.020, 0.12, 0.038)
FLC_DEFAULT = (0.030, 0.030, 0.047, 0.047)


FUZZY = ctl.FuzzyController(fj.presets.paper_system())


@jax.jit
def _fuzzy_runs(params):
    return jax.vmap(lambda path: dyn.rollout(FUZZY, params, path))(STACKED)


@pytest.fixture(scope="module")
def runs():
    """Full 3000-step trajectories of every controller on the four paths."""
    out = {}
    for label, optimised in (("fuzzy", True), ("fuzzy_default", False)):
        _, params = ctl.paper_fuzzy(optimised=optimised)
        out[label] = _fuzzy_runs(params)
    for name in BASELINES:
        controller, params = ctl.make(name)
        out[name] = jax.jit(
            jax.vmap(lambda path, c=controller, p=params: dyn.rollout(c, p, path))
        )(STACKED)
    return out


BASELINES = ("mns", "clik", "kanayama", "jacobian_transpose")


def _digest(tree):
    h = hashlib.sha256()
    for leaf in jax.tree.leaves(tree):
        a = np.asarray(leaf)
        h.update(str(a.dtype).encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


@partial(jax.jit, static_argnames=("controller", "integrator", "truncate"))
def _scan_before_the_plant_protocol(
    controller,
    params,
    path,
    pose0,
    robot=ROBOT,
    noise=None,
    key=None,
    integrator="euler",
    truncate=None,
):
    """The robot's rollout as it was written before the plant protocol (commit
    127c073), kept here as the reference of the bit-for-bit comparison."""
    dtype = path.samples.position.dtype
    pose0 = jnp.asarray(pose0, dtype)

    def body(carry, xs):
        pose, sum_sq = carry
        k, reference = xs
        if truncate is not None:
            cut = (k > 0) & (k % truncate == 0)
            pose = jnp.where(cut, jax.lax.stop_gradient(pose), pose)
        error = dyn._math.safe_norm(reference.position - pose[:2])
        measured = pose
        if noise is not None:
            measured = pose + dyn.noise.sample(noise, dyn.noise.step_key(key, k), dtype)
        command = controller(params, robot, measured, reference)
        wheels = dyn.robot.saturate(robot, command)
        new_pose = dyn.robot.step(robot, pose, wheels, path.dt, integrator)
        return (new_pose, sum_sq + error * error), (
            pose,
            measured,
            command,
            wheels,
            error,
        )

    init = (pose0, jnp.zeros((), dtype))
    steps = jnp.arange(path.num_steps)
    (final_pose, sum_sq), trace = jax.lax.scan(body, init, (steps, path.samples))
    pose, measured, command, wheels, error = trace
    return dyn.Trajectory(
        time=path.samples.time,
        pose=pose,
        measured_pose=measured,
        command=command,
        wheel_speeds=wheels,
        reference=path.samples.position,
        position_error=error,
        final_pose=final_pose,
        dt=path.dt,
    ), jnp.sqrt(sum_sq / path.num_steps)


def _assert_same_bits(traj, before, label):
    for field, a, b in zip(dyn.Trajectory._fields, traj, before, strict=True):
        a, b = np.asarray(a), np.asarray(b)
        assert a.dtype == b.dtype and a.shape == b.shape, (label, field)
        assert a.tobytes() == b.tobytes(), (label, field)


@pytest.mark.slow  # (seven controllers, two rollout programs each)
def test_rollouts_are_bit_identical_to_the_rollout_before_the_plant_protocol(runs):
    """The robot through the generic closed loop gives, bit for bit, the numbers of
    the rollout before it: the baselines against digests saved then (commit
    127c073); the fuzzy controllers (whose inference may change) against that
    rollout's loop, kept above."""
    saved = json.loads(
        (Path(__file__).parent / "robot_rollouts_127c073.json").read_text()
    )
    # The digests hold the bits of the XLA they were computed with; another jax
    # version may round an operation differently (jax 0.8.0 does, on `mns`), and
    # the comparison with the loop below holds on every version.
    if jax.__version__ == saved["_jax"]:
        for name in ("mns", "clik", "kanayama", "jacobian_transpose"):
            traj = runs[name]
            metrics = [
                [float(x).hex() for x in np.asarray(m)] for m in dyn.metrics(traj)
            ]
            assert metrics == saved[name]["metrics"], name
            assert _digest(traj) == saved[name]["trajectory"], name
    pose0 = dyn.INITIAL_POSE  # a tuple, as the rollout before took it
    every = {name: ctl.make(name) for name in BASELINES}
    every.update(
        fuzzy=ctl.paper_fuzzy(),
        fuzzy_default=ctl.paper_fuzzy(optimised=False),
        sliding_mode=ctl.make("sliding_mode"),
    )
    for name, (controller, params) in every.items():
        # The same jit / vmap structure on both sides (parameters traced).
        def now(q, c=controller):
            return jax.vmap(lambda p: dyn.rollout(c, q, p))(STACKED)

        def before(q, c=controller):
            return jax.vmap(
                lambda p: _scan_before_the_plant_protocol(c, q, p, pose0, ROBOT)[0]
            )(STACKED)

        _assert_same_bits(jax.jit(now)(params), jax.jit(before)(params), name)
    controller, params = every["fuzzy"]
    noise, key = dyn.noise.paper_noise(), jax.random.key(3)
    path = PATHS["circular"]
    noisy = dyn.rollout(controller, params, path, noise=noise, key=key)
    before = _scan_before_the_plant_protocol(
        controller, params, path, pose0, ROBOT, noise=noise, key=key
    )
    _assert_same_bits(noisy, before[0], "noise")
    path = PATHS["lissajous"]
    exact = dyn.rollout(controller, params, path, integrator="exact", truncate=100)
    before = _scan_before_the_plant_protocol(
        controller, params, path, pose0, ROBOT, integrator="exact", truncate=100
    )
    _assert_same_bits(exact, before[0], "exact")
    cost = dyn.rollout_cost(controller, params, path, integrator="exact")
    assert np.asarray(cost).tobytes() == np.asarray(before[1]).tobytes()


def _rms(traj):
    return np.asarray(dyn.metrics(traj).rms, dtype=float)


def test_traces_are_consistent(runs):
    traj = runs["clik"]
    assert traj.pose.shape == (4, 3000, 3)
    assert traj.wheel_speeds.shape == (4, 3000, 2)
    np.testing.assert_allclose(
        traj.pose[:, 0], np.tile(dyn.INITIAL_POSE, (4, 1)), rtol=1e-6
    )
    np.testing.assert_allclose(
        traj.position_error[:, 0], math.hypot(0.01, 0.01), rtol=1e-5
    )
    e = np.linalg.norm(
        np.asarray(traj.reference) - np.asarray(traj.pose[..., :2]), axis=-1
    )
    np.testing.assert_allclose(traj.position_error, e, atol=1e-6)
    # Euler by hand, one step.
    r, b, dt = 0.035, 0.12, 0.01
    wr, wl = np.asarray(traj.wheel_speeds[0, 5], dtype=float)
    x, y, phi = np.asarray(traj.pose[0, 5], dtype=float)
    v = r / 2 * (wr + wl)
    expected = [
        x + dt * v * math.cos(phi),
        y + dt * v * math.sin(phi),
        phi + dt * r / b * (wr - wl),
    ]
    np.testing.assert_allclose(traj.pose[0, 6], expected, atol=1e-6)


def test_saturation_is_never_exceeded(runs):
    for label, traj in runs.items():
        w = np.abs(np.asarray(traj.wheel_speeds))
        assert w.max() <= LIMIT * (1 + 1e-6), label
        np.testing.assert_array_equal(
            traj.wheel_speeds, np.clip(traj.command, -LIMIT, LIMIT), err_msg=label
        )


def test_fuzzy_lands_near_the_orientation_figures(runs):
    np.testing.assert_allclose(_rms(runs["fuzzy"]), FLC_PUBLISHED, rtol=0.15)
    np.testing.assert_allclose(_rms(runs["fuzzy_default"]), FLC_DEFAULT, rtol=0.15)
    # The mm reading: wheel speeds of a few rad/s, as in Table IV.
    assert np.asarray(dyn.metrics(runs["fuzzy"]).max_right)[:2].max() < 8.0


def test_clik_and_kanayama_converge_on_straight_and_circular(runs):
    for name in ("clik", "kanayama"):
        m = dyn.metrics(runs[name])
        e = np.asarray(runs[name].position_error)
        for i in (0, 1):  # straight, circular
            assert e[i, 1000:].max() < 0.02, (name, NAMES[i])
            assert np.isfinite(m.settling_time[i]), (name, NAMES[i])
    np.testing.assert_allclose(
        _rms(runs["clik"]), (0.006, 0.004, 0.021, 0.020), rtol=0.25
    )
    assert _rms(runs["kanayama"]).max() < 0.01
    assert (_rms(runs["kanayama"]) < _rms(runs["clik"])).all()


def test_jacobian_transpose_saturates_and_lags(runs):
    traj = runs["jacobian_transpose"]
    m = dyn.metrics(traj)
    peak = np.asarray(np.maximum(m.max_right, m.max_left))
    # At the limit on the straight, triangular and lissajous paths; 94% of it on
    # the circle.
    np.testing.assert_allclose(peak[[0, 2, 3]], LIMIT, rtol=1e-6)
    assert peak[1] > 0.9 * LIMIT
    assert (np.abs(np.asarray(traj.command)[[0, 2, 3]]) > LIMIT).any(axis=(1, 2)).all()
    # Straight path: a steady lag of about 2 v / (r^2 k) = 0.117 m.
    lag = np.asarray(traj.position_error[0, 2000:])
    np.testing.assert_allclose(lag.mean(), 2 * 0.1 / (0.035**2 * 1400), rtol=0.1)


def test_mns_drifts_from_the_paper_pose_and_follows_from_zero_error(runs):
    e = np.asarray(runs["mns"].position_error)
    # Never corrects: the error grows to many times the initial offset and ends
    # above it.
    assert (e.max(axis=1) > 5 * e[:, 0]).all()
    assert (e[:, -1] > e[:, 0]).all()
    assert (_rms(runs["mns"]) > 0.1).all()
    controller, params = ctl.make("mns")
    start = STACKED.samples
    pose0 = jnp.stack(
        [start.position[:, 0, 0], start.position[:, 0, 1], start.heading[:, 0]], -1
    )
    traj = jax.jit(jax.vmap(lambda p, q: dyn.rollout(controller, params, p, q)))(
        STACKED, pose0
    )
    e0 = np.asarray(traj.position_error)
    for i in (0, 1, 3):  # the smooth paths
        assert e0[i].max() < 5e-3, NAMES[i]


def test_batched_rollout_equals_a_loop_of_single_ones():
    short = dyn.paths.paper_paths(duration=1.0)
    stacked = dyn.paths.stack(short)
    controller, base = ctl.paper_fuzzy()
    vectors = jnp.asarray(fj.presets.PUBLISHED_VECTOR) + jax.random.normal(
        jax.random.key(0), (64, 9)
    )

    def cost(vector, path):
        return dyn.rollout_cost(controller, ctl.params_from_vector(vector, base), path)

    batched = jax.jit(jax.vmap(jax.vmap(cost, (None, 0)), (0, None)))(vectors, stacked)
    single = jax.jit(cost)
    loop = np.array([[single(v, p) for p in short.values()] for v in vectors])
    assert batched.shape == (64, 4)
    np.testing.assert_allclose(batched, loop, rtol=1e-5, atol=1e-7)
    assert np.unique(np.round(loop, 6)).size > 64  # the vectors really differ


def test_vmap_over_parameters_paths_poses_keys_and_robots_at_once():
    paths = dyn.paths.stack(dyn.paths.paper_paths(duration=0.5))
    controller, params = ctl.make("clik")
    gains = jnp.array([[5.0, 5.0, 5.0], [2.0, 3.0, 4.0]])
    poses = jnp.array([dyn.INITIAL_POSE, [0.0, -0.02, 0.3]])
    keys = jax.random.split(jax.random.key(3), 3)
    robots = jax.tree.map(
        lambda *a: jnp.stack(a), dyn.Robot(), dyn.Robot(wheel_radius=0.03)
    )
    noise = dyn.noise.paper_noise()

    def one(gain, path, pose, key, robot):
        return dyn.rollout_cost(
            controller,
            params._replace(gain=gain),
            path,
            pose,
            robot=robot,
            noise=noise,
            key=key,
        )

    batched = one
    axes = [
        (None, None, None, None, 0),
        (None, None, None, 0, None),
        (None, None, 0, None, None),
        (None, 0, None, None, None),
        (0, None, None, None, None),
    ]
    for in_axes in axes:
        batched = jax.vmap(batched, in_axes)
    costs = jax.jit(batched)(gains, paths, poses, keys, robots)
    assert costs.shape == (2, 4, 2, 3, 2)
    i, j, k, m, n = 1, 2, 0, 2, 1
    path = jax.tree.map(lambda a: a[j], paths)
    robot = jax.tree.map(lambda a: a[n], robots)
    single = one(gains[i], path, poses[k], keys[m], robot)
    np.testing.assert_allclose(costs[i, j, k, m, n], single, rtol=1e-5)
    assert np.unique(np.round(np.asarray(costs), 7)).size > 40
    # Differentiable with respect to the robot too.
    grad = jax.grad(lambda r: one(gains[0], path, poses[0], keys[0], r))(robot)
    assert np.isfinite(grad.wheel_radius) and grad.wheel_radius != 0


def test_light_form_is_the_rms_of_the_full_form(runs):
    controller, params = ctl.make("clik")
    cost = jax.jit(jax.vmap(lambda p: dyn.rollout_cost(controller, params, p)))(STACKED)
    np.testing.assert_allclose(cost, dyn.metrics(runs["clik"]).rms, rtol=1e-5)


def test_noise_monte_carlo_is_one_vmapped_call():
    path = dyn.paths.circular(duration=1.0)
    controller, params = ctl.paper_fuzzy()
    noise = dyn.noise.paper_noise()
    keys = jax.random.split(jax.random.key(42), 1000)
    monte_carlo = jax.jit(
        jax.vmap(lambda k: dyn.rollout(controller, params, path, noise=noise, key=k))
    )
    traj = monte_carlo(keys)
    n = np.asarray(traj.measured_pose - traj.pose)
    assert n.shape == (1000, 100, 3)
    assert np.abs(n[..., :2]).max() <= 0.01 + 1e-7
    np.testing.assert_array_equal(n[..., 2], 0.0)
    np.testing.assert_allclose(n[..., :2].std(), 0.01 / math.sqrt(3), rtol=0.02)
    assert abs(n[..., :2].mean()) < 2e-4
    assert abs(np.corrcoef(n[:, :, 0].ravel(), n[:, :, 1].ravel())[0, 1]) < 0.02
    # Seeds differ from each other; a key gives the same run wherever it sits.
    assert np.unique(np.asarray(traj.position_error[:, -1])).size > 900
    again = monte_carlo(keys[::-1])
    np.testing.assert_allclose(again.pose[::-1], traj.pose, rtol=1e-6, atol=1e-7)
    # The controller sees the noise, the true pose integrates the applied speeds.
    clean = dyn.rollout(*ctl.make("clik"), path)
    noisy = dyn.rollout(
        *ctl.make("clik"), path, noise=dyn.noise.gaussian(0.02), key=keys[0]
    )
    g = np.asarray(noisy.measured_pose - noisy.pose)[:, :2]
    assert 0.015 < g.std() < 0.025 and np.abs(g).max() > 0.02
    assert not np.allclose(noisy.wheel_speeds, clean.wheel_speeds, atol=1e-3)
    np.testing.assert_allclose(noisy.pose[0], clean.pose[0])


def test_gradient_of_the_four_path_cost_matches_a_finite_difference():
    """Published parameters, full 3000-step loop on all four paths, no truncation."""
    with jax.enable_x64(True):
        paths = list(dyn.paths.paper_paths(dtype=jnp.float64).values())
        controller, base = ctl.paper_fuzzy(dtype=jnp.float64)
        vector = jnp.asarray(fj.presets.PUBLISHED_VECTOR, jnp.float64)
        pose = jnp.asarray(dyn.INITIAL_POSE, jnp.float64)

        # A single-path function, summed over the paths in Python (compiles faster
        # than its vmap over the paths).
        @jax.jit
        def path_cost(v, path, pose):
            params = ctl.params_from_vector(v, base)
            return dyn.rollout_cost(controller, params, path, pose)

        path_grad = jax.jit(jax.grad(path_cost))
        grad = sum(path_grad(vector, p, pose) for p in paths) / 4
        assert np.all(np.isfinite(grad)) and np.abs(grad).max() > 1e-6

        def cost(v):
            return sum(float(path_cost(v, p, pose)) for p in paths) / 4

        assert cost(vector) == pytest.approx(np.mean(FLC_PUBLISHED), rel=0.15)
        # Directional central difference along a random direction (paper units).
        direction = jax.random.normal(jax.random.key(1), (9,), jnp.float64)
        h = 1e-4
        fd = (cost(vector + h * direction) - cost(vector - h * direction)) / (2 * h)
        np.testing.assert_allclose(float(grad @ direction), fd, rtol=1e-4)
        # Starting on the path (e_d = 0 at the first step): still no NaN.
        s = paths[0].samples
        on_path = jnp.stack([s.position[0, 0], s.position[0, 1], s.heading[0]])
        assert np.all(np.isfinite(path_grad(vector, paths[0], on_path)))


def test_truncated_backpropagation():
    path = dyn.paths.circular(duration=2.0)
    controller, params = ctl.make("clik")

    def cost(gain, truncate):
        return dyn.rollout_cost(
            controller, params._replace(gain=gain), path, truncate=truncate
        )

    @jax.jit
    def gradients(gain):
        value, full = jax.value_and_grad(cost)(gain, None)
        window_value, window = jax.value_and_grad(cost)(gain, 20)
        return value, full, jax.grad(cost)(gain, 200), window_value, window

    value, full, longer, window_value, window = gradients(params.gain)
    assert np.all(np.isfinite(full)) and np.abs(full).max() > 0
    # A window longer than the run changes nothing.
    np.testing.assert_allclose(longer, full, rtol=1e-5)
    assert np.all(np.isfinite(window))
    assert not np.allclose(window, full, rtol=1e-3)
    # The forward value does not change.
    assert float(window_value) == pytest.approx(float(value), rel=1e-6)


def test_no_recompile_for_new_parameters():
    path = dyn.paths.straight(duration=1.0)
    controller, params = ctl.make("kanayama")
    dyn.rollout_cost(controller, params, path)
    size = dyn._rollout._scan._cache_size()
    dyn.rollout_cost(controller, params._replace(kx=0.5 * params.kx), path)
    dyn.rollout_cost(ctl.make("kanayama")[0], params, path)
    assert dyn._rollout._scan._cache_size() == size


def test_exact_integration_and_dead_zone():
    path = dyn.paths.circular(duration=5.0)
    controller, params = ctl.make("clik")
    euler = dyn.rollout(controller, params, path)
    exact = dyn.rollout(controller, params, path, integrator="exact")
    np.testing.assert_allclose(exact.pose, euler.pose, atol=2e-3)
    assert not np.allclose(exact.pose, euler.pose, atol=1e-7)
    robot = dyn.Robot(dead_zone=dyn.robot.PAPER_DEAD_ZONE)
    dz = dyn.rollout(controller, params, path, robot=robot)
    w = np.abs(np.asarray(dz.wheel_speeds))
    assert ((w == 0) | (w >= math.pi / 2)).all() and (w == 0).any()


def test_bad_input_is_refused_before_tracing():
    path = PATHS["straight"]
    controller, params = ctl.make("clik")
    with pytest.raises(ValueError, match="shape"):
        dyn.rollout(controller, params, path, jnp.zeros(2))
    with pytest.raises(ValueError, match="shape"):
        dyn.rollout_cost(controller, params, path, jnp.zeros((4, 3)))
    with pytest.raises(ValueError, match="finite"):
        dyn.rollout(controller, params, path, jnp.array([0.0, float("nan"), 0.0]))
    with pytest.raises(ValueError, match="max_wheel_speed"):
        dyn.rollout(controller, params, path, robot=dyn.Robot(max_wheel_speed=-1.0))
    with pytest.raises(ValueError, match="key"):
        dyn.rollout(controller, params, path, noise=dyn.noise.paper_noise())
    with pytest.raises(ValueError, match="truncate"):
        dyn.rollout_cost(controller, params, path, truncate=0)
    with pytest.raises(ValueError, match="integrator"):
        dyn.rollout(controller, params, path, integrator="rk4")
    with pytest.raises(ValueError, match="vmap"):
        dyn.rollout(controller, params, STACKED)
    with pytest.raises(ValueError, match="dt"):
        dyn.rollout(controller, params, path._replace(dt=jnp.asarray(-0.01)))
    with pytest.raises(ValueError, match="noise kind"):
        dyn.noise.Noise("laplace")
    with pytest.raises(ValueError, match="controller"):
        dyn.rollout("clik", params, path)
