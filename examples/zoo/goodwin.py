"""The Goodwin oscillator (gene -> enzyme -> repressor, end-product inhibition), Hill
exponent n = 12, degradation rate b = 1/2 in all three steps, continued in the maximal
transcription rate a.

    x' = a / (1 + z^n) - b x,   y' = x - b y,   z' = y - b z

(Goodwin, Adv. Enzyme Regul. 3, 1965; Griffith, J. Theor. Biol. 20, 1968: a Hopf point
needs n > 8).  Closed forms: the equilibrium z = s, y = b s, x = b^2 s with
a = b^3 s (1 + s^n), one per a (no fold, no branch point).  The characteristic
polynomial is (lambda + b)^3 + K with K = a n s^(n-1) / (1 + s^n)^2 = b^3 n s^n /
(1 + s^n) (the loop gain); its roots lambda = -b + K^(1/3) e^(i pi (2k+1) / 3), so the
complex pair crosses the axis at K = 8 b^3 (Griffith's secant condition), i.e.
n s^n / (1 + s^n) = 8, s^n = 8 / (n - 8) = 2: a Hopf point (HB) at
a = 3 b^3 2^(1/12) = 0.3972986603847357 with omega = sqrt(3) b.

l1 = -1.969 (supercritical; docs/zoo_refs.py goodwin, which finds the first cycles on
the side a > a_H, stable).  Shooting follows the stable cycles to a = 2.016 (27 orbits,
period 2 pi / (sqrt(3) b) = 7.255 up to 7.897) with no fold, period doubling, torus or
branch point.
"""

import math

import casadi as ca

import workbench as wb

N, B = 12.0, 0.5


def model():
    x, y, z = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("z")
    a, n, b = ca.SX.sym("a"), ca.SX.sym("n"), ca.SX.sym("b")
    return wb.Model.from_expressions(
        name="zoo-goodwin",
        states={"x": x, "y": y, "z": z},
        parameters={"a": (a, 0.1, {"description": "maximal transcription rate"}),
                    "n": (n, N, {"description": "Hill exponent"}),
                    "b": (b, B, {"description": "degradation rate"})},
        rhs=[a / (1 + z ** n) - b * x, x - b * y, y - b * z],
        description="Goodwin oscillator",
        reference="Goodwin 1965; Griffith 1968")


def _s_of(a: float) -> float:
    """The equilibrium's z at a (bisection on b^3 s (1 + s^n) = a)."""
    lo, hi = 0.0, 10.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if B ** 3 * mid * (1 + mid ** N) < a:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


_S = _s_of(0.1)
CONTINUE = {"param": "a", "range": (0.1, 2.0), "x0": [B * B * _S, B * _S, _S]}

REFERENCE = [
    {"kind": "HB", "value": 3 * B ** 3 * 2 ** (1 / 12), "criticality": "supercritical",
     "period": 2 * math.pi / (math.sqrt(3) * B),
     "source": "closed form s^n = 8/(n - 8), a = b^3 s (1 + s^n), omega = sqrt(3) b "
               "(secant condition); l1 = -1.969 (docs/zoo_refs.py); shooting: no cycle event"},
]
