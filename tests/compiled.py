"""Compiled programs that test modules share: one program where a test would
otherwise compile the same computation twice."""

import jax

import fuzzyjax as fj


@jax.jit
def evaluate_and_gradient(system, params, x):
    """``fj.evaluate(system, params, x)`` and the gradient of its sum with respect
    to ``params``, from one compiled program (the gradient's forward pass gives the
    outputs; compiling ``fj.evaluate`` beside it would compile that pass twice)."""

    def total(p):
        y = fj.evaluate(system, p, x)
        return y.sum(), y

    (_, y), g = jax.value_and_grad(total, has_aux=True)(params)
    return y, g
