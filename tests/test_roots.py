"""vsaopt.core.roots.brentq against scipy.optimize.brentq: the same root to the last bit
(the same algorithm in the same operations), on smooth, flat, steep and kinked functions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vsaopt.core.roots import RootNotConverged, brentq

scipy_optimize = pytest.importorskip("scipy.optimize")

FUNCTIONS = {
    "cubic": (lambda x: x**3 - 2 * x - 5, 2.0, 3.0),
    "cos": (lambda x: math.cos(x) - x, 0.0, 1.0),
    "steep": (lambda x: math.exp(20 * x) - 3.0, -1.0, 1.0),
    "flat": (lambda x: (x - 0.3) ** 5, 0.0, 1.0),
    "kink": (lambda x: abs(x - 0.7) - 0.1 if x > 0.5 else -1.0, 0.0, 1.0),
    "step": (lambda x: 1.0 if x > 1 / 3 else -1.0, 0.0, 1.0),
    "root_at_end": (lambda x: x - 1.0, 0.0, 1.0),
}


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
@pytest.mark.parametrize(
    ("xtol", "rtol"), [(2e-12, 8.881784197001252e-16), (1e-9, 1e-14), (1e-3, 1e-6)]
)
def test_same_root_as_scipy_to_the_last_bit(name, xtol, rtol):
    f, a, b = FUNCTIONS[name]
    try:
        theirs = scipy_optimize.brentq(f, a, b, xtol=xtol, rtol=rtol)
    except RuntimeError:  # no convergence in 100 iterations (the flat fifth power)
        with pytest.raises(RootNotConverged):
            brentq(f, a, b, xtol=xtol, rtol=rtol)
        return
    assert brentq(f, a, b, xtol=xtol, rtol=rtol) == theirs


def test_same_root_on_random_cubics():
    rng = np.random.default_rng(20261218)
    for _ in range(200):
        c = rng.normal(size=4)
        f = np.polynomial.Polynomial(c)
        xs = np.linspace(-3, 3, 61)
        ys = f(xs)
        i = int(np.argmax(ys[:-1] * ys[1:] < 0)) if np.any(ys[:-1] * ys[1:] < 0) else None
        if i is None:
            continue

        def g(x, f=f):
            return float(f(x))

        assert brentq(g, xs[i], xs[i + 1], xtol=1e-12, rtol=1e-14) == scipy_optimize.brentq(
            g, xs[i], xs[i + 1], xtol=1e-12, rtol=1e-14
        )


def test_refusals():
    with pytest.raises(ValueError, match="different signs"):
        brentq(lambda x: x * x + 1, -1.0, 1.0)
    with pytest.raises(ValueError, match="NaN"):
        brentq(lambda x: math.nan, -1.0, 1.0)
    with pytest.raises(ValueError, match="xtol"):
        brentq(lambda x: x, -1.0, 1.0, xtol=0.0)
    with pytest.raises(RootNotConverged):
        brentq(FUNCTIONS["steep"][0], -1.0, 1.0, maxiter=3)
