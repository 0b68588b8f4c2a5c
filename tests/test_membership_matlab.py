"""Every MATLAB membership function against its MATLAB definition
(``matlab_reference.mf``, MATLAB's own formulas and special cases) at degenerate
parameters: coincident knots, zero and negative widths and slopes, inverted
bells, evaluated at every knot, its float neighbours and random points, in
float64. Where MATLAB's formula gives NaN (``0 / 0``: a zero-width Gaussian or bell
at its centre) fuzzyjax's limit is not compared. ``FUZZYJAX_MF_CASES`` sets the
number of random parameter vectors per function (default 40)."""

from __future__ import annotations

import os
import warnings

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from matlab_reference import mf as matlab_mf

import fuzzyjax as fj
from fuzzyjax.io._fis_format import _MFS

CASES = int(os.environ.get("FUZZYJAX_MF_CASES", "40"))
MATLAB = [
    n for n, m in _MFS.items() if m.matlab and m.shape not in ("constant", "linear")
]
# A few values, so that knots coincide; widths and slopes of either sign and 0.
VALUES = np.array([-2.0, 0.0, 0.0, 1.0, 1.0, 2.5, 3.0, 3.0, 7.0])
SPREADS = np.array([-2.0, -0.5, 0.0, 0.5, 1.0, 3.0])


def _parameters(rng, name):
    """A random MATLAB parameter vector of ``name``, sorted where MATLAB requires
    its knots in order (fuzzyjax refuses them otherwise, at loading)."""
    n = len([i for i in _MFS[name].order if isinstance(i, int)])
    if name in ("trimf", "trapmf", "pimf", "linsmf", "smf"):
        return np.sort(rng.choice(VALUES, n))
    if name in ("linzmf", "zmf"):
        return np.sort(rng.choice(VALUES, n))
    if name == "gaussmf":  # [sigma c]
        return np.array([rng.choice(SPREADS), rng.choice(VALUES)])
    if name == "gauss2mf":  # [sigma1 c1 sigma2 c2]
        c1, c2 = np.sort(rng.choice(VALUES, 2))
        return np.array([rng.choice(SPREADS), c1, rng.choice(SPREADS), c2])
    if name == "gbellmf":  # [a b c]
        b = rng.choice([-2.0, -0.5, 0.0, 0.5, 1.0, 2.0, 3.5])
        return np.array([rng.choice(SPREADS), b, rng.choice(VALUES)])
    if name == "sigmf":  # [a c]
        return np.array([rng.choice(SPREADS), rng.choice(VALUES)])
    # dsigmf, psigmf: [a1 c1 a2 c2]
    return np.array(
        [
            rng.choice(SPREADS),
            rng.choice(VALUES),
            rng.choice(SPREADS),
            rng.choice(VALUES),
        ]
    )


def _ours(name, params, x):
    spec = _MFS[name]
    ours = [params[i] if isinstance(i, int) else i for i in spec.order]
    with jax.enable_x64(True):
        stacked = jnp.asarray(ours, jnp.float64)[:, None]
        got = fj.membership.membership(spec.shape, jnp.asarray(x)[:, None], stacked)
        return np.asarray(got)[:, 0]


@pytest.mark.parametrize("name", MATLAB)
def test_matches_matlabs_definition_at_degenerate_parameters(name):
    rng = np.random.default_rng(abs(hash(name)) % 2**32)
    compared = 0
    for _ in range(CASES):
        params = _parameters(rng, name)
        knots = np.unique(np.concatenate([params, VALUES]))
        # (XLA on CPU reads subnormal numbers as 0: 0's neighbours are 1e-300)
        up = np.where(knots == 0, 1e-300, np.nextafter(knots, np.inf))
        down = np.where(knots == 0, -1e-300, np.nextafter(knots, -np.inf))
        x = np.concatenate(
            [
                knots,
                up,
                down,
                rng.uniform(-4.0, 9.0, 40),
                [-1e6, 1e6],
            ]
        )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            want = matlab_mf(name, x, params)
        got = _ours(name, params, x)
        defined = ~np.isnan(want)
        if name == "linzmf" and params[0] == params[1]:
            # MATLAB's step falls at a, open (x < a); the trapezoid that holds it
            # here, (-inf, -inf, a, a), is closed at a
            defined &= x != params[0]
        compared += int(defined.sum())
        bad = defined & ~(np.abs(got - want) <= 1e-12)
        assert not bad.any(), (
            f"{name} {params.tolist()}: at x = {x[bad][:4].tolist()} fuzzyjax gives "
            f"{got[bad][:4].tolist()}, MATLAB {want[bad][:4].tolist()}"
        )
        assert not np.isnan(got).any()
    assert compared > CASES * 40
