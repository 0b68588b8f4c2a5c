"""The plant protocol and the generic closed loop: the robot as a plant, plant
options by name, and the checks made before tracing (malformed paths, a controller
with the wrong number of commands)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import dynamics as dyn
import fuzzyjax as fj
from dynamics import controllers as ctl

PATH = dyn.paths.circular(duration=2.0)
CLIK, CLIK_PARAMS = ctl.make("clik")


def test_the_robot_plant_through_closed_loop_is_the_rollout():
    plant = dyn.plants.make("robot", ["duration=2", "path=circular"])
    assert isinstance(plant, dyn.Plant)
    run = dyn.closed_loop(plant, CLIK, CLIK_PARAMS)
    traj = dyn.rollout(CLIK, CLIK_PARAMS, PATH)
    np.testing.assert_array_equal(run.state, traj.pose)
    np.testing.assert_array_equal(run.applied, traj.wheel_speeds)
    np.testing.assert_array_equal(run.error, traj.position_error)
    np.testing.assert_array_equal(run.final_state, traj.final_pose)
    np.testing.assert_allclose(run.time, traj.time, atol=1e-6)
    cost = dyn.closed_loop_cost(plant, CLIK, CLIK_PARAMS)
    assert float(cost) == float(dyn.rollout_cost(CLIK, CLIK_PARAMS, PATH))
    np.testing.assert_allclose(
        cost, np.sqrt(np.mean(np.square(np.asarray(run.error)))), rtol=1e-6
    )
    # The plant's options reach the run: the dead zone stops the slow wheels.
    dead = dyn.plants.make("robot", {"duration": "2", "dead_zone": "1.5"})
    w = np.abs(np.asarray(dyn.closed_loop(dead, CLIK, CLIK_PARAMS).applied))
    assert ((w == 0) | (w >= 1.5)).all() and (w == 0).any()


def test_an_unknown_keyword_of_the_closed_loop_is_named():
    plant = dyn.plants.make("robot", ["duration=2"])
    for run in (dyn.closed_loop, dyn.closed_loop_cost):
        with pytest.raises(TypeError, match=rf"{run.__name__} got .*\['nosie'\]"):
            run(plant, CLIK, CLIK_PARAMS, nosie=None)


def test_plant_options_by_name():
    assert set(dyn.plants.PLANTS) >= {"robot"}
    plant = dyn.plants.make("robot", ["dt=0.02", "integrator=exact", "phi0=-1e-1"])
    assert (plant.dt, plant.integrator, plant.phi0) == (0.02, "exact", -0.1)
    assert dyn.plants.options("robot")["path"] == "circular"
    with pytest.raises(ValueError, match="unknown plant 'boat'.*robot"):
        dyn.plants.make("boat")
    with pytest.raises(ValueError, match="unknown option 'speed'.*duration"):
        dyn.plants.make("robot", ["speed=3"])
    with pytest.raises(ValueError, match="name=value"):
        dyn.plants.make("robot", ["duration"])
    for bad in ("dt=fast", "dt=nan", "dt=1_0", "dt=inf", "dt=\uff11"):
        with pytest.raises(ValueError, match="option 'dt' of plant 'robot'"):
            dyn.plants.make("robot", [bad])
    with pytest.raises(ValueError, match="given twice"):
        dyn.plants.make("robot", ["dt=0.1", "dt=0.2"])
    with pytest.raises(ValueError, match="unknown path 'spiral'"):
        dyn.plants.make("robot", ["path=spiral"])
    with pytest.raises(ValueError, match="integrator"):
        dyn.plants.make("robot", ["integrator=rk9"])
    with pytest.raises(ValueError, match="dt"):
        dyn.plants.make("robot", ["dt=-0.1"])
    with pytest.raises(ValueError, match="max_wheel_speed"):
        dyn.plants.make("robot", ["max_wheel_speed=-1"])


def _with(path, **fields):
    return path._replace(samples=path.samples._replace(**fields))


def test_malformed_paths_are_refused_before_tracing():
    s = PATH.samples
    n = PATH.num_steps
    bad = {
        "position": (_with(PATH, position=s.position[:, :1]), r"position .*\(N, 2\)"),
        "velocity": (_with(PATH, velocity=s.velocity[:-1]), "velocity"),
        "heading": (_with(PATH, heading=s.heading[:-1]), r"heading .*\(N\)"),
        "heading_rate": (_with(PATH, heading_rate=s.heading_rate[:, None]), "rate"),
        "nan": (_with(PATH, heading=s.heading.at[5].set(jnp.nan)), "heading.*finite"),
        "dt": (PATH._replace(dt=jnp.zeros(2)), "dt must be one number"),
    }
    for name, (path, message) in bad.items():
        for run in (dyn.rollout, dyn.rollout_cost):
            with pytest.raises(ValueError, match=message):
                run(CLIK, CLIK_PARAMS, path)
        del name
    position = np.asarray(s.position, dtype=float)
    velocity = np.asarray(s.velocity, dtype=float)
    heading = np.asarray(s.heading, dtype=float)
    heading = np.concatenate([heading, heading[-1:]])
    extra = (np.concatenate([position, position[-1:]]),)
    extra += (np.concatenate([velocity, velocity[-1:]]),)
    with pytest.raises(ValueError, match="heading.*finite"):
        dyn.paths.from_samples(*extra, 0.01, heading=np.where(heading > 0, np.nan, 0))
    with pytest.raises(ValueError, match=rf"heading must have shape \({n + 1},\)"):
        dyn.paths.from_samples(*extra, 0.01, heading=heading[:-3])
    path = dyn.paths.from_samples(*extra, 0.01, heading=heading)
    np.testing.assert_allclose(path.samples.heading, s.heading, atol=1e-6)


class _ThreeWheels:
    """A controller that returns three commands: refused."""

    name = "three_wheels"

    def __call__(self, params, robot, pose, reference):
        return jnp.zeros(3) + pose[0]


class _NoArray:
    name = "nothing"

    def __call__(self, params, robot, pose, reference):
        return (pose[0], pose[1])


jax.tree_util.register_static(_ThreeWheels)
jax.tree_util.register_static(_NoArray)


def test_a_controller_with_the_wrong_number_of_commands_is_refused():
    for controller in (_ThreeWheels(), _NoArray()):
        with pytest.raises(ValueError, match=f"controller '{controller.name}'.*takes"):
            dyn.rollout(controller, None, PATH)
        with pytest.raises(ValueError, match=f"controller '{controller.name}'"):
            dyn.rollout_cost(controller, None, PATH)
    # Also under a caller's vmap (shapes are known there).
    with pytest.raises(ValueError, match="returns a command of shape \\(3,\\)"):
        jax.vmap(lambda p: dyn.rollout_cost(_ThreeWheels(), None, p))(
            dyn.paths.stack([PATH, PATH])
        )
    # Parameters of the wrong structure: a clear error, not a traceback from the scan.
    with pytest.raises(ValueError, match="controller 'kanayama' cannot run"):
        dyn.rollout(ctl.make("kanayama")[0], CLIK_PARAMS, PATH)


def test_scaled_fuzzy_controller_is_the_system_between_its_scalings():
    system, fuzzy = dyn.plants.balancing_system(), None
    controller = ctl.ScaledFuzzyController(system)
    params = controller.init_params(
        input_gain=(2.0, 0.5), input_offset=0.01, output_gain=-3.0, output_offset=1.5
    )
    fuzzy = params.fuzzy
    obs = jnp.array([0.05, -0.4])
    expected = -3.0 * fj.evaluate(system, fuzzy, obs * jnp.array([2.0, 0.5]) + 0.01)
    np.testing.assert_allclose(controller(params, None, obs, None), expected + 1.5)
    with pytest.raises(ValueError, match="input_gain must be one number or 2"):
        controller.init_params(input_gain=(1.0, 2.0, 3.0))
    with pytest.raises(ValueError, match="output_offset must be finite"):
        controller.init_params(output_offset=float("nan"))
    with pytest.raises(ValueError, match="FuzzySystem or Type2System"):
        ctl.ScaledFuzzyController("tank.fis")
    with pytest.raises(ValueError, match="'cart_pole' has 2 inputs"):
        controller(params, None, jnp.zeros(3), None)
    # A type-2 system with footprint 0 commands what its base commands.
    paper = fj.presets.paper_system()
    type2 = ctl.ScaledFuzzyController(fj.Type2System(paper))
    params2 = type2.init_params(input_gain=(1000.0, 1.0))
    x = jnp.array([0.012, 30.0])
    np.testing.assert_allclose(
        type2(params2, None, x, None),
        fj.evaluate(paper, paper.init_params(), x * jnp.array([1000.0, 1.0])),
        atol=1e-4,
    )


def test_every_list_of_controller_names_is_the_registry():
    from tuning.paper import controllers as tunable

    assert ctl.CONTROLLER_NAMES == tuple(ctl.REGISTRY)
    assert set(tunable.CONTROLLERS) <= set(ctl.REGISTRY)
    order = [ctl.CONTROLLER_NAMES.index(n) for n in tunable.CONTROLLERS]
    assert order == sorted(order)
    for name, entry in ctl.REGISTRY.items():
        controller, _ = entry.factory()
        assert controller.name == name and entry.label


class _Unhashable:
    name = "unhashable"
    __hash__ = None

    def __call__(self, params, robot, pose, reference):
        return jnp.zeros(2)


def test_an_unhashable_controller_is_refused_clearly():
    with pytest.raises(ValueError, match="controller 'unhashable' must be hashable"):
        dyn.rollout(_Unhashable(), None, PATH)


def test_typed_option_values_are_checked_and_a_path_is_a_reference():
    tank = dyn.plants.make("tank", {"levels": 1.5, "dt": 0.2, "area": 30})
    assert (tank.levels, tank.dt, tank.area) == ((1.5,), 0.2, 30.0)
    for bad in ({"dt": True}, {"dt": [0.1]}, {"levels": ["a"]}, {"levels": []}):
        with pytest.raises(ValueError, match="option '(dt|levels)' of plant 'tank'"):
            dyn.plants.make("tank", bad)
    with pytest.raises(ValueError, match="option 'path' of plant 'robot'"):
        dyn.plants.make("robot", {"path": 3})
    plant = dyn.plants.make("robot", ["duration=2"])
    run = dyn.closed_loop(plant, CLIK, CLIK_PARAMS, reference=PATH)
    np.testing.assert_array_equal(run.state, dyn.rollout(CLIK, CLIK_PARAMS, PATH).pose)
    with pytest.raises(ValueError, match="path position must have shape"):
        dyn.closed_loop(
            plant,
            CLIK,
            CLIK_PARAMS,
            reference=_with(PATH, position=PATH.samples.position[:, :1]),
        )
