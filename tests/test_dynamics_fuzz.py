"""A fuzzer of malformed rollouts: random bad paths, initial states, step lengths
and controllers, on the robot and on the other plants. Each must be refused with a
ValueError naming the offender, in Python before anything is traced; never another
exception, never a trajectory.

Quick by default (``DYNAMICS_FUZZ_CASES`` cases, 60); set the variable for a longer
run, e.g. ``DYNAMICS_FUZZ_CASES=5000 pytest tests/test_dynamics_fuzz.py``.
"""

import os

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import dynamics as dyn
from dynamics import controllers as ctl

CASES = int(os.environ.get("DYNAMICS_FUZZ_CASES", "60"))
PATH = dyn.paths.lissajous(duration=0.5)
CLIK, CLIK_PARAMS = ctl.make("clik")
FIELDS = ("time", "position", "velocity", "heading", "heading_rate", "speed")


def _mutate_array(rng, a):
    """A wrong shape or a non-finite value; returns (array, what the message names)."""
    a = np.asarray(a)
    kind = rng.integers(8)
    if kind == 0:
        return a[: max(0, a.shape[0] - 1 - rng.integers(3))], "shape"
    if kind == 1:
        return a[..., None], "shape"
    if kind == 2:
        return (a[..., :1] if a.ndim == 2 else a[:, None].repeat(2, 1)), "shape"
    if kind == 3:
        return np.concatenate([a, a[:1]]), "shape"
    if kind == 4:
        return a.T if a.ndim == 2 else np.stack([a, a]), "shape|batch"
    bad = (np.nan, np.inf, -np.inf)[kind - 5]
    a = a.astype(np.float32).copy()
    a.reshape(-1)[rng.integers(a.size)] = bad
    return a, "finite"


def _bad_path(rng):
    field = FIELDS[rng.integers(len(FIELDS))]
    value, what = _mutate_array(rng, getattr(PATH.samples, field))
    path = PATH._replace(samples=PATH.samples._replace(**{field: jnp.asarray(value)}))
    return path, f"({field}|path|batch).*({what})|({what}).*{field}"


def _bad_dt(rng):
    dt = [0.0, -0.01, np.nan, np.inf, np.zeros(2), np.ones((1,)) * 0.01]
    return PATH._replace(dt=jnp.asarray(dt[rng.integers(len(dt))])), "dt"


class _Returns:
    """A controller returning ``value`` (of any shape) whatever it sees."""

    def __init__(self, make):
        self.make = make
        self.name = "bad"

    def __call__(self, params, robot, pose, reference):
        return self.make(pose)

    def __hash__(self):
        return id(self)

    def __eq__(self, other):
        return self is other


jax.tree_util.register_static(_Returns)

BAD_COMMANDS = (
    lambda p: jnp.zeros(0),
    lambda p: jnp.zeros(1) + p[0],
    lambda p: jnp.zeros(3) + p[0],
    lambda p: jnp.zeros((2, 1)) + p[0],
    lambda p: jnp.zeros((1, 2)) + p[0],
    lambda p: p[0],
    lambda p: (p[0], p[1]),
    lambda p: {"wR": p[0], "wL": p[1]},
    lambda p: p[7],  # out of range: an IndexError inside the controller
    lambda p: p.no_such_attribute,
)


def test_fuzzed_robot_rollouts_are_refused_before_tracing():
    rng = np.random.default_rng(2026)
    counts = {"path": 0, "dt": 0, "pose": 0, "controller": 0}
    for _ in range(CASES):
        controller, pose0 = CLIK, dyn.INITIAL_POSE
        path, message = PATH, None
        kind = ("path", "dt", "pose", "controller")[rng.integers(4)]
        counts[kind] += 1
        if kind == "path":
            path, message = _bad_path(rng)
        elif kind == "dt":
            path, message = _bad_dt(rng)
        elif kind == "pose":
            pose0, what = _mutate_array(rng, np.asarray(dyn.INITIAL_POSE))
            message = f"initial pose.*({what.split('|')[0]})"
        else:
            controller = _Returns(BAD_COMMANDS[rng.integers(len(BAD_COMMANDS))])
            message = "controller 'bad'"
        run = (dyn.rollout, dyn.rollout_cost)[rng.integers(2)]
        with pytest.raises(ValueError, match=message):
            run(controller, CLIK_PARAMS, path, pose0)
    assert min(counts.values()) > 0, counts


def test_fuzzed_closed_loops_of_every_plant_are_refused():
    rng = np.random.default_rng(11)
    for name in dyn.plants.PLANTS:
        plant = dyn.plants.make(name, ["duration=0.5"])
        state = np.asarray(plant.initial_state())
        reference = plant.reference()
        for _ in range(max(3, CASES // 10)):
            kind = rng.integers(3)
            kwargs = {}
            if kind == 0:
                bad, what = _mutate_array(rng, state)
                kwargs["state0"] = jnp.asarray(bad)
                message = f"initial state of plant '{name}'.*({what.split('|')[0]})"
            elif kind == 1:
                leaves, treedef = jax.tree.flatten(reference)
                i = rng.integers(len(leaves))
                leaves[i] = leaves[i][: max(0, leaves[i].shape[0] - 1 - i)]
                if len(leaves) == 1:
                    leaves[0] = leaves[0][:0]
                kwargs["reference"] = jax.tree.unflatten(treedef, leaves)
                message = "reference|steps"
            else:
                width = plant.command_shape[0] + 1 + rng.integers(3)
                kwargs["params"] = None
                controller = _Returns(lambda p, w=width: jnp.zeros(w) + p[0])
                message = f"controller 'bad' returns a command of shape \\({width},\\)"
            controller_ = (
                controller
                if kind == 2
                else _Returns(lambda p, s=plant.command_shape: jnp.zeros(s) + p[0])
            )
            params = kwargs.pop("params", None)
            with pytest.raises(ValueError, match=message):
                dyn.closed_loop_cost(plant, controller_, params, **kwargs)


def test_fuzzed_valid_paths_give_finite_costs_and_gradients():
    """Random finite paths (far, near, still, spinning) and starting poses: the
    paper's controller gives a finite cost and finite gradients on every one."""
    rng = np.random.default_rng(7)
    controller, params = ctl.paper_fuzzy()
    n = PATH.num_steps + 1

    @jax.jit
    def cost_and_grad(path, pose0):
        return jax.value_and_grad(
            lambda p: dyn.rollout_cost(controller, p, path, pose0)
        )(params)

    for _ in range(max(3, CASES // 20)):
        scale = 10.0 ** rng.integers(-4, 4)
        position = scale * rng.standard_normal((n, 2))
        velocity = scale * rng.standard_normal((n, 2)) * rng.integers(2)
        heading = rng.uniform(-10, 10, n) if rng.integers(2) else None
        path = dyn.paths.from_samples(position, velocity, 0.01, heading=heading)
        pose0 = jnp.asarray(rng.standard_normal(3) * scale, jnp.float32)
        value, grads = cost_and_grad(path, pose0)
        assert np.isfinite(float(value))
        assert all(np.all(np.isfinite(g)) for g in jax.tree.leaves(grads))
