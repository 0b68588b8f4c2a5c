"""The experiment's runner (``tuning.paper.experiment.run_all``): controllers run two
at a time give each controller's results as one at a time does, in the same order,
and the entries of one controller come out of one stacked call as they do alone."""

import jax
import numpy as np
import pytest

import dynamics as dyn
from tuning.paper import experiment as ex

# Five controllers rolled out together and one by one: make test-slow.
pytestmark = pytest.mark.slow


def short_paths():
    return dyn.paths.stack(dyn.paths.paper_paths(duration=1.5))


def leaves(result):
    return [np.asarray(x) for x in jax.tree.leaves(result)]


def test_two_at_a_time_is_one_at_a_time():
    entries = ex.baseline_entries()
    entries = [*entries, entries[0]._replace(key="mns_again")]  # a second member
    paths, key = short_paths(), jax.random.key(3)
    got = ex.run_all(entries, paths, key, seeds=5)
    keys = jax.random.split(key, 5)
    want = {}
    for e in entries:  # each entry alone, one after the other
        host = ex._run_group(e.controller, [e], paths, keys, dyn.INITIAL_POSE)
        t, mt, n = jax.tree.map(lambda x: x[0], host)
        want[e.key] = ex.Result(
            jax.tree.map(lambda x: x[0], t), jax.tree.map(lambda x: x[0], mt),
            jax.tree.map(lambda x: x[1], t), n,
        )  # fmt: skip
    assert list(got) == ["mns", "mns_again", "clik", "jacobian_transpose", "kanayama"]
    for k, result in want.items():
        for a, b in zip(leaves(got[k]), leaves(result), strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-6, atol=1e-9, err_msg=k)
    for a, b in zip(leaves(got["mns"]), leaves(got["mns_again"]), strict=True):
        np.testing.assert_array_equal(a, b)
    assert got["mns"].noise.rms.shape[:2] == (5, 4)  # seeds x paths
    # the noisy example differs from the noise-free trace; the noise draws by seed
    assert not np.array_equal(got["clik"].example.pose, got["clik"].trajectory.pose)
