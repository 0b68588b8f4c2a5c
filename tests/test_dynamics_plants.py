"""The tank and the cart-pole behind the plant protocol: against independent
integrations (scipy's solve_ivp, a numpy loop of the same Runge-Kutta step) and a
closed form, MATLAB's tank.fis on the tank, the preset balancing controller,
finite gradients through the rollouts and the edges (an empty tank, a fallen pole)."""

from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import dynamics as dyn
import fuzzyjax as fj

TANK_FIS = (
    Path(__file__).parents[2] / "shared/oracles/fuzzylite-examples/mamdani/matlab"
) / "tank.fis"
needs_tank_fis = pytest.mark.skipif(
    not TANK_FIS.is_file(), reason="MATLAB's tank.fis (shared test data) is absent"
)


class Constant:
    """A controller that commands ``value`` whatever it sees."""

    name = "constant"

    def __call__(self, params, plant_params, observation, reference):
        return jnp.reshape(params, (1,)) + 0.0 * observation[0]


jax.tree_util.register_static(Constant)
CONSTANT = Constant()


def _finite(tree):
    return all(np.all(np.isfinite(np.asarray(x))) for x in jax.tree.leaves(tree))


# --- tank --------------------------------------------------------------------------

TANK = dyn.plants.make("tank")


@pytest.fixture(scope="module")
def tank_fis():
    return fj.io.load_fis(TANK_FIS)


def test_tank_open_loop_matches_solve_ivp():
    plant = dyn.plants.make("tank", ["duration=20", "levels=1", "valve_rate=0.1"])
    u, h0 = 0.2, 1.0
    run = dyn.closed_loop(plant, CONSTANT, jnp.float32(u))
    v0 = 2.0 * np.sqrt(h0) / 5.0
    np.testing.assert_allclose(run.state[:, 1], v0 + 0.1 * u * run.time, rtol=1e-5)

    def rhs(t, h):
        return [(5.0 * (v0 + 0.1 * u * t) - 2.0 * np.sqrt(h[0])) / 20.0]

    t = np.arange(plant.num_steps + 1) * plant.dt
    exact = solve_ivp(rhs, (0, t[-1]), [h0], t_eval=t, rtol=1e-11, atol=1e-12).y[0]
    levels = np.append(np.asarray(run.state[:, 0]), float(run.final_state[0]))
    np.testing.assert_allclose(levels, exact, rtol=1e-5)  # float32 round-off
    assert abs(exact[-1] - h0) > 0.05  # the level moved
    # The observation is (r - h, h').
    np.testing.assert_allclose(run.observation[:, 0], 1.0 - run.state[:, 0], atol=1e-6)
    rate = (5.0 * run.state[:, 1] - 2.0 * np.sqrt(run.state[:, 0])) / 20.0
    np.testing.assert_allclose(run.observation[:, 1], rate, atol=1e-6)


def _numpy_tank_step(h, v, u, dt, vr=1.0, area=20.0, b=5.0, a=2.0):
    u = min(max(u, -1.0), 1.0)
    v1 = min(max(v + dt * vr * u, 0.0), 1.0)

    def f(t, h):
        return (b * (v + (v1 - v) * t / dt) - a * np.sqrt(max(h, 0.0))) / area

    k1 = f(0, h)
    k2 = f(dt / 2, h + dt / 2 * k1)
    k3 = f(dt / 2, h + dt / 2 * k2)
    k4 = f(dt, h + dt * k3)
    return max(h + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), 0.0), v1


@needs_tank_fis
def test_tank_fis_on_the_tank_matches_a_python_loop(tank_fis):
    system, fparams = tank_fis
    plant = dyn.plants.make("tank", ["duration=30", "levels=1.5"])
    controller, params = plant.fuzzy_controller(system, fparams)
    run = dyn.closed_loop(plant, controller, params)
    evaluate = jax.jit(lambda x: fj.evaluate(system, fparams, x))
    h, v = 1.0, 0.4
    levels, commands = [], []
    for _ in range(plant.num_steps):
        rate = (5.0 * v - 2.0 * np.sqrt(h)) / 20.0
        u = float(evaluate(jnp.array([1.5 - h, rate], jnp.float32))[0])
        levels.append(h)
        commands.append(u)
        h, v = _numpy_tank_step(h, v, u, plant.dt)
    np.testing.assert_allclose(run.state[:, 0], levels, atol=2e-4)
    np.testing.assert_allclose(run.command[:, 0], commands, atol=2e-3)
    assert levels[-1] > 1.4  # it filled towards the reference


@needs_tank_fis
def test_tank_fis_tracks_the_stepped_reference(tank_fis):
    controller, params = TANK.fuzzy_controller(*tank_fis)
    assert controller.system.name == "tank"
    run = dyn.closed_loop(TANK, controller, params)
    reference = np.asarray(TANK.reference())
    ends = np.asarray([399, 799, 1199])
    np.testing.assert_allclose(run.state[ends, 0], reference[ends], atol=0.05)
    cost = float(dyn.closed_loop_cost(TANK, controller, params))
    idle = float(dyn.closed_loop_cost(TANK, CONSTANT, jnp.float32(0.0)))
    assert cost < 0.7 * idle
    assert np.isclose(cost, np.sqrt(np.mean(np.square(run.error))), rtol=1e-5)
    grads = jax.grad(lambda p: dyn.closed_loop_cost(TANK, controller, p))(params)
    assert _finite(grads)
    assert np.abs(np.asarray(grads.input_gain)).max() > 0
    plant_grad = jax.grad(
        lambda q: dyn.closed_loop_cost(TANK, controller, params, plant_params=q)
    )(TANK.init_params())
    assert _finite(plant_grad) and float(plant_grad.area) != 0


def test_an_empty_tank_stays_at_zero_with_finite_gradients():
    state0 = jnp.array([0.02, 0.0])

    def cost(u):
        return dyn.closed_loop_cost(TANK, CONSTANT, u, state0=state0)

    run = dyn.closed_loop(TANK, CONSTANT, jnp.float32(-1.0), state0=state0)
    levels = np.asarray(run.state[:, 0])
    assert levels.min() == 0.0 and (levels >= 0).all() and levels[-1] == 0.0
    assert np.all(np.asarray(run.state[:, 1]) == 0.0)  # the valve stays shut
    for u in (-1.0, 0.0, 0.5):
        assert np.isfinite(float(jax.grad(cost)(jnp.float32(u))))
    # Fully open: the level settles at (b / a)^2 = 6.25 m, no overflow.
    long = dyn.plants.make("tank", ["duration=2000", "dt=1"])
    full = dyn.closed_loop(long, CONSTANT, jnp.float32(1.0)).final_state
    np.testing.assert_allclose(full, [6.25, 1.0], rtol=1e-3)


def test_tank_noise_and_options():
    noisy = dyn.closed_loop(
        TANK,
        CONSTANT,
        jnp.float32(0.0),
        noise=dyn.noise.uniform(0.01),
        key=jax.random.key(0),
    )
    offset = np.asarray(noisy.measured[:, 0] - noisy.state[:, 0])
    assert 0 < np.abs(offset).max() <= 0.01 and _finite(noisy)
    plant = dyn.plants.make("tank", ["levels=1, 2,0.5,1", "duration=40"])
    np.testing.assert_array_equal(
        np.unique(np.asarray(plant.reference())), [0.5, 1.0, 2.0]
    )
    assert np.asarray(plant.reference())[:100].tolist() == [1.0] * 100
    with pytest.raises(ValueError, match="option 'levels' of plant 'tank'"):
        dyn.plants.make("tank", ["levels=1,x"])
    with pytest.raises(ValueError, match="area must be positive"):
        dyn.plants.make("tank", ["area=0"])
    with pytest.raises(ValueError, match="levels must be >= 0"):
        dyn.plants.make("tank", ["levels=-1"])
    with pytest.raises(ValueError, match="2 inputs .* 1 output .* has 2 and 2"):
        TANK.fuzzy_controller(fj.presets.paper_system())


# --- pendulum ----------------------------------------------------------------------

PENDULUM = dyn.plants.make("pendulum")
M_C, M_P, L, G = 1.0, 0.1, 0.5, 9.8


def _cart_pole_rhs(t, s, force):
    x, xd, th, thd = s
    total = M_C + M_P
    push = (force + M_P * L * thd**2 * np.sin(th)) / total
    thdd = (G * np.sin(th) - np.cos(th) * push) / (
        L * (4 / 3 - M_P * np.cos(th) ** 2 / total)
    )
    xdd = push - M_P * L * thdd * np.cos(th) / total
    return [xd, xdd, thd, thdd]


def test_pendulum_open_loop_matches_solve_ivp_and_the_small_angle_closed_form():
    for force in (0.0, 2.0):
        run = dyn.closed_loop(PENDULUM, CONSTANT, jnp.float32(force))
        t = np.asarray(run.time)[:60]
        exact = solve_ivp(
            _cart_pole_rhs,
            (0, t[-1]),
            [0, 0, 0.2, 0],
            t_eval=t,
            args=(force,),
            rtol=1e-11,
            atol=1e-12,
        ).y.T
        np.testing.assert_allclose(run.state[:60], exact, atol=2e-5)
    # Small angle, no force: theta = theta0 cosh(lambda t),
    # lambda^2 = g / (l (4/3 - m_p / M)).
    theta0 = 1e-3
    run = dyn.closed_loop(
        PENDULUM, CONSTANT, jnp.float32(0.0), state0=jnp.array([0, 0, theta0, 0.0])
    )
    lam = np.sqrt(G / (L * (4 / 3 - M_P / (M_C + M_P))))
    t = np.asarray(run.time)[:50]
    np.testing.assert_allclose(run.state[:50, 2], theta0 * np.cosh(lam * t), rtol=1e-3)


def test_the_preset_controller_balances_the_pendulum():
    controller, params = dyn.plants.balancing_controller(PENDULUM)
    run = dyn.closed_loop(PENDULUM, controller, params)
    theta = np.asarray(run.state[:, 2])
    assert theta[0] == pytest.approx(0.2)
    assert np.abs(theta[250:]).max() < 1e-3  # upright after 5 s
    assert np.abs(np.asarray(run.applied)).max() <= 10.0
    # Inside the universes the preset is the bilinear PD law of its docstring.
    obs = np.asarray(run.observation[5])
    expected = 5 * np.clip(obs[0] / 0.3, -1, 1) + 5 * np.clip(obs[1] / 1.5, -1, 1)
    assert float(run.command[5, 0]) == pytest.approx(expected, rel=1e-4)
    uncontrolled = dyn.closed_loop_cost(PENDULUM, CONSTANT, jnp.float32(0.0))
    cost = dyn.closed_loop_cost(PENDULUM, controller, params)
    assert float(cost) < 0.1 * float(uncontrolled)
    grads = jax.grad(lambda p: dyn.closed_loop_cost(PENDULUM, controller, p))(params)
    assert _finite(grads) and np.abs(np.asarray(grads.output_gain)).max() > 0


def test_a_fallen_pendulum_swings_without_nan():
    controller, params = dyn.plants.balancing_controller(PENDULUM)

    def cost(params, angle):
        state0 = jnp.array([0.0, 0.0, angle, 0.0])
        return dyn.closed_loop_cost(PENDULUM, controller, params, state0=state0)

    for angle in (1.0, 3.0, np.pi):
        run = dyn.closed_loop(
            PENDULUM, controller, params, state0=jnp.array([0, 0, angle, 0.0])
        )
        assert _finite(run)
        assert np.asarray(run.error).max() <= np.pi + 1e-6
        assert _finite(jax.grad(cost)(params, jnp.float32(angle)))
    full = dyn.plants.make("pendulum", ["observation=full"])
    assert dyn.closed_loop(full, CONSTANT, jnp.float32(0.0)).observation.shape == (
        500,
        4,
    )
    with pytest.raises(ValueError, match="4 inputs and 1 output"):
        full.fuzzy_controller(dyn.plants.balancing_system())
    with pytest.raises(ValueError, match="unknown observation 'camera'"):
        dyn.plants.make("pendulum", ["observation=camera"])


def test_every_plant_runs_its_fuzzy_controller():
    systems = {"robot": fj.presets.paper_system(), "pendulum": None}
    for name in dyn.plants.PLANTS:
        plant = dyn.plants.make(name, ["duration=1"])
        if name == "tank":
            if not TANK_FIS.is_file():
                continue
            system = fj.io.load_fis(TANK_FIS)[0]
        else:
            system = systems[name] or dyn.plants.balancing_system()
        controller, params = plant.fuzzy_controller(system)
        run = dyn.closed_loop(plant, controller, params)
        assert run.command.shape == (plant.num_steps, *plant.command_shape)
        assert _finite(run)
