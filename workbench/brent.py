"""Brent's root finder, without importing :mod:`scipy.optimize`.

``scipy.optimize`` takes about 0.5 s to import (its package imports linear programming,
FFT and special functions), which the command line would pay for every special point
it locates.  :func:`brentq` is the algorithm of scipy's ``brentq`` (Brent 1973, Ch. 4;
scipy/optimize/Zeros/brentq.c by Charles Harris) transcribed step for step, so it takes
the same iterates and returns the same floating-point root (tests/test_brent.py
compares them bit for bit), with the same errors: ``ValueError`` when f(a) and f(b)
have the same sign or f is NaN, ``RuntimeError`` when ``maxiter`` iterations do not
converge.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

#: scipy's smallest accepted relative tolerance
RTOL_MIN = 4 * np.finfo(float).eps


def brentq(f: Callable[[float], float], a: float, b: float, xtol: float = 2e-12,
           rtol: float = RTOL_MIN, maxiter: int = 100) -> float:
    """Return a root of ``f`` in the bracket [a, b] (f(a) and f(b) of opposite signs).

    Parameters
    ----------
    f : callable
        A scalar function; a NaN value raises ``ValueError``.
    a, b : float
        The bracket.
    xtol, rtol : float
        The root is within ``xtol + rtol |x|`` (xtol > 0, rtol >= 4 eps).
    maxiter : int
        Iteration limit; ``RuntimeError`` beyond it.

    Returns
    -------
    float
        The root, identical to ``scipy.optimize.brentq(f, a, b, xtol, rtol, maxiter)``.
    """
    if xtol <= 0:
        raise ValueError(f"xtol too small ({xtol:g} <= 0)")
    if rtol < RTOL_MIN:
        raise ValueError(f"rtol too small ({rtol:g} < {RTOL_MIN:g})")

    def fx(x: float) -> float:
        v = float(f(x))
        if math.isnan(v):
            raise ValueError(f"The function value at x={x} is NaN; solver cannot "
                             "continue.")
        return v

    xpre, xcur = float(a), float(b)
    xblk = fblk = spre = scur = 0.0
    fpre = fx(xpre)
    fcur = fx(xcur)
    if fpre == 0:
        return xpre
    if fcur == 0:
        return xcur
    if math.copysign(1.0, fpre) == math.copysign(1.0, fcur):
        raise ValueError("f(a) and f(b) must have different signs")
    for _ in range(maxiter):
        if fpre != 0 and fcur != 0 and math.copysign(1.0, fpre) != math.copysign(1.0, fcur):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)          # interpolate
            else:                                                      # extrapolate
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):
                spre, scur = scur, stry                                # good short step
            else:
                spre = scur = sbis                                     # bisect
        else:
            spre = scur = sbis                                         # bisect
        xpre, fpre = xcur, fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta
        fcur = fx(xcur)
    raise RuntimeError(f"Failed to converge after {maxiter} iterations, value is {xcur}")
