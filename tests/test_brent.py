"""workbench.brent.brentq against scipy.optimize.brentq: the same iterates (every
evaluation point, bit for bit), the same root and the same errors; and roots of closed
form."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq as scipy_brentq

from workbench.brent import brentq

CASES = [
    (lambda x: x ** 3 - 2 * x - 5, 2.0, 3.0),              # Wallis' cubic
    (lambda x: math.cos(x) - x, 0.0, 1.0),
    (lambda x: math.exp(x) - 1e3, -5.0, 20.0),
    (lambda x: (x - 0.3) ** 5, -1.0, 1.0),                 # flat root: bisections
    (lambda x: math.tanh(50 * (x - 0.123)), -2.0, 3.0),     # steep root
    (lambda x: 1e-300 * (x - 0.5), 0.0, 1.0),              # tiny values
    (lambda x: math.atan(x) - 1.0, 3.0, -1.0),             # reversed bracket
]


def _trace(fn):
    seen = []

    def f(x):
        seen.append(x)
        return fn(x)

    return f, seen


@pytest.mark.parametrize("k", range(len(CASES)))
@pytest.mark.parametrize("xtol,maxiter", [(2e-12, 100), (1e-15, 60), (1e-3, 100)])
def test_same_iterates_as_scipy(k, xtol, maxiter):
    fn, a, b = CASES[k]
    out = []
    for solver in (brentq, scipy_brentq):
        f, seen = _trace(fn)
        try:
            r = solver(f, a, b, xtol=xtol, rtol=4 * np.finfo(float).eps, maxiter=maxiter)
        except RuntimeError:                      # no convergence: both, same iterates
            r = "RuntimeError"
        out.append((r, seen))
    assert out[0] == out[1]


def test_random_polynomials_same_as_scipy():
    rng = np.random.default_rng(7)
    for _ in range(200):
        c = rng.normal(size=rng.integers(2, 7))
        p = np.poly1d(c)
        a, b = sorted(rng.uniform(-3, 3, 2))
        if np.sign(p(a)) == np.sign(p(b)) or p(a) == 0 or p(b) == 0:
            continue
        f1, s1 = _trace(lambda x: float(p(x)))
        f2, s2 = _trace(lambda x: float(p(x)))
        assert brentq(f1, a, b, xtol=1e-14) == scipy_brentq(f2, a, b, xtol=1e-14)
        assert s1 == s2


def test_closed_form_roots():
    assert abs(brentq(lambda x: x * x - 2, 0, 2, xtol=1e-15) - math.sqrt(2)) < 1e-15
    assert abs(brentq(lambda x: math.sin(x), 3, 4, xtol=1e-15) - math.pi) < 1e-15
    assert brentq(lambda x: x - 1.0, 1.0, 2.0) == 1.0          # a root at an end


def test_errors_as_scipy():
    with pytest.raises(ValueError, match="different signs"):
        brentq(lambda x: x * x + 1, -1, 1)
    with pytest.raises(ValueError, match="NaN"):
        brentq(lambda x: float("nan") if x > 0 else -1.0, -1, 1)
    with pytest.raises(RuntimeError, match="Failed to converge after 3 iterations"):
        brentq(lambda x: (x - 0.3) ** 5, -1, 1, xtol=1e-15, maxiter=3)
    with pytest.raises(RuntimeError):
        scipy_brentq(lambda x: (x - 0.3) ** 5, -1, 1, xtol=1e-15, maxiter=3)
    with pytest.raises(ValueError, match="xtol too small"):
        brentq(lambda x: x, -1, 1, xtol=0.0)
    with pytest.raises(ValueError, match="rtol too small"):
        brentq(lambda x: x, -1, 1, rtol=1e-17)
