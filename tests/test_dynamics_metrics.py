"""Metrics (Tables IV-V) against a direct numpy computation on the same traces."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import dynamics as dyn
from dynamics import controllers as ctl


def _numpy_metrics(e, w, dt, threshold=0.02):
    e = np.asarray(e, dtype=np.float64)
    w = np.abs(np.asarray(w, dtype=np.float64))
    above = np.flatnonzero(e >= threshold)
    if e[-1] >= threshold:
        settle = math.inf
    elif above.size == 0:
        settle = 0.0
    else:
        settle = (above[-1] + 1) * dt
    return {
        "rms": math.sqrt(np.mean(e**2)),
        "max": e.max(),
        "std": e.std(),
        "max_right": w[:, 0].max(),
        "max_left": w[:, 1].max(),
        "effort": np.sum(w[:, 0] + w[:, 1]) * dt,
        "settling_time": settle,
    }


@pytest.fixture(scope="module")
def batch():
    paths = dyn.paths.stack(dyn.paths.paper_paths(duration=10.0))
    controller, params = ctl.make("clik")
    gains = jnp.array([[5.0, 5.0, 5.0], [1.0, 1.0, 1.0], [0.2, 0.2, 0.2]])

    def run(gain, path):
        return dyn.rollout(controller, params._replace(gain=gain), path)

    return jax.jit(jax.vmap(jax.vmap(run, (None, 0)), (0, None)))(gains, paths)


def test_metrics_equal_numpy_on_the_same_traces(batch):
    m = dyn.metrics(batch)
    assert m.rms.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            expected = _numpy_metrics(
                batch.position_error[i, j], batch.wheel_speeds[i, j], 0.01
            )
            for field, value in expected.items():
                np.testing.assert_allclose(
                    getattr(m, field)[i, j], value, rtol=1e-5, err_msg=field
                )
    # The three gains give all three kinds of settling: 0 never, inf, finite.
    settle = np.asarray(m.settling_time)
    assert np.isfinite(settle).any() and np.isinf(settle).any()


def test_settling_time_cases():
    e = jnp.array(
        [
            [0.01, 0.01, 0.01, 0.01],  # never above: 0
            [0.05, 0.03, 0.01, 0.01],  # last above at k = 1: t_2
            [0.01, 0.01, 0.01, 0.03],  # above at the end: inf
            [0.05, 0.01, 0.02, 0.01],  # at the threshold counts as above: t_3
        ]
    )
    np.testing.assert_allclose(
        dyn.settling_time(e, 0.5), [0.0, 1.0, math.inf, 1.5], rtol=1e-6
    )
    np.testing.assert_allclose(
        dyn.settling_time(e, 0.5, threshold=0.04), [0.0, 0.5, 0.0, 0.5], rtol=1e-6
    )


def test_metrics_of_a_hand_made_trajectory():
    n = 5
    e = jnp.array([0.0, 0.03, 0.04, 0.01, 0.0])
    w = jnp.array([[1.0, -2.0], [3.0, 0.0], [-4.0, 1.0], [0.0, 0.0], [2.0, 2.0]])
    traj = dyn.Trajectory(
        time=jnp.arange(n) * 0.1,
        pose=jnp.zeros((n, 3)),
        measured_pose=jnp.zeros((n, 3)),
        command=w,
        wheel_speeds=w,
        reference=jnp.zeros((n, 2)),
        position_error=e,
        final_pose=jnp.zeros(3),
        dt=jnp.asarray(0.1),
    )
    m = dyn.metrics(traj)
    assert float(m.rms) == pytest.approx(math.sqrt((0.03**2 + 0.04**2 + 0.01**2) / 5))
    assert float(m.max) == pytest.approx(0.04)
    assert float(m.std) == pytest.approx(float(np.std(np.asarray(e))), rel=1e-6)
    assert float(m.max_right) == 4.0 and float(m.max_left) == 2.0
    assert float(m.effort) == pytest.approx((3 + 3 + 5 + 0 + 4) * 0.1)
    assert float(m.settling_time) == pytest.approx(0.3)
