"""The exact continuous centroid against scikit-fuzzy's centroid (the integral of the
piecewise-linear interpolation of a sampled set) on a fine grid, and its fallback."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import skfuzzy

import fuzzyjax as fj
from fuzzyjax import presets


def skfuzzy_centroids(system, params, x):
    sets = fj.aggregated_output(system, params, x)
    z, mu = np.asarray(sets.grid), np.asarray(sets.membership)
    return np.array(
        [
            [skfuzzy.defuzz(z[o], mu[b, o], "centroid") for o in range(z.shape[0])]
            for b in range(mu.shape[0])
        ]
    )


def test_paper_controller_against_scikit_fuzzy_on_a_fine_grid():
    with jax.enable_x64(True):
        system, params = presets.paper_controller(dtype=jnp.float64)
        x = np.random.default_rng(0).uniform([0, -180], [100, 180], (40, 2))
        x[:5, 1] = presets.PUBLISHED_VECTOR[:5]  # on the peaks
        exact = np.asarray(fj.continuous_centroid(system, params, jnp.asarray(x)))
        fine = fj.FuzzySystem(
            system.inputs, system.outputs, system.rules, resolution=20001
        )
        reference = skfuzzy_centroids(fine, params, jnp.asarray(x))
        spans = np.array([20.0, 360.0])
        assert (np.abs(exact - reference) <= 1e-7 * spans).all()
        sampled = np.asarray(fj.evaluate(system, params, jnp.asarray(x)))
        assert np.abs(exact - sampled).max() > 1e-3  # not the sampled centroid


def test_out_of_order_parameters_take_the_interpolated_grid():
    system, params = presets.paper_controller()
    wide = dict(params.outputs["omega"])
    wide["ZAV"] = jnp.array([-170.0, 0.0, 170.0])
    crowded = params._replace(outputs={**params.outputs, "omega": wide})
    x = jnp.asarray(np.random.default_rng(1).uniform([0, -180], [100, 180], (20, 2)))
    np.testing.assert_allclose(
        fj.continuous_centroid(system, crowded, x),
        skfuzzy_centroids(system, crowded, x),
        rtol=1e-5,
        atol=1e-4,
    )


def test_systems_outside_the_reach_are_refused():
    system, _ = presets.paper_controller()
    bisector = fj.FuzzySystem(
        system.inputs, system.outputs, system.rules, defuzzifier="bisector"
    )
    with pytest.raises(ValueError, match="output 'V'"):
        fj.continuous_centroid(bisector, bisector.init_params(), jnp.zeros((1, 2)))
