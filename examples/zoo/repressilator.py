"""The repressilator (three genes, each repressing the next; protein-only reduction),
Hill exponent n = 10, continued in the maximal expression rate alpha.

    x1' = alpha / (1 + x3^n) - x1,   x2' = alpha / (1 + x1^n) - x2,
    x3' = alpha / (1 + x2^n) - x3

(Elowitz & Leibler, Nature 403, 2000, reduced to the proteins as in Mueller et al.,
J. Math. Biol. 53, 2006; a cyclic negative-feedback system with the rotation symmetry
x1 -> x2 -> x3 -> x1).  Closed forms: the equilibrium is symmetric, x1 = x2 = x3 = x
with alpha = x (1 + x^n), unique for every alpha (no fold, no branch point).  The
Jacobian is circulant, -I + g P with g = -alpha n x^(n-1) / (1 + x^n)^2 = -n x^n /
(1 + x^n) and P the cyclic shift, so its eigenvalues are -1 + g e^(2 pi i k / 3),
k = 0, 1, 2: the real one -1 + g < 0 always, and the complex pair crosses the axis where
-1 - g/2 = 0, i.e. g = -2, x^n = 2 / (n - 2): a Hopf point (HB) at
alpha = x (1 + x^n) = 1.0881882041201552 with x = 0.25^(1/10), omega = 2 sin(2 pi / 3)
= sqrt 3.  Supercritical, the cycle a rotating wave.

l1 = -5.756 (docs/zoo_refs.py).  The cycles (stable, the rotating wave) continue to
alpha = 5 with no fold, period doubling, torus or branch point (shooting,
docs/zoo_refs.py: 41 orbits to alpha = 5.18, the period from 2 pi / sqrt 3 = 3.628 down to 3.39
and up to 4.947, the largest nontrivial multiplier below 0.32 after the first steps).
"""

import math

import casadi as ca

import workbench as wb

N = 10.0


def model():
    x1, x2, x3 = ca.SX.sym("x1"), ca.SX.sym("x2"), ca.SX.sym("x3")
    alpha, n = ca.SX.sym("alpha"), ca.SX.sym("n")
    return wb.Model.from_expressions(
        name="zoo-repressilator",
        states={"x1": x1, "x2": x2, "x3": x3},
        parameters={"alpha": (alpha, 0.5, {"description": "maximal expression rate"}),
                    "n": (n, N, {"description": "Hill exponent"})},
        rhs=[alpha / (1 + x3 ** n) - x1, alpha / (1 + x1 ** n) - x2,
             alpha / (1 + x2 ** n) - x3],
        description="repressilator (protein-only)",
        reference="Elowitz & Leibler 2000")


# alpha = 0.5: brentq on x (1 + x^10) = 0.5
_X0 = 0.4995168834783624
CONTINUE = {"param": "alpha", "range": (0.5, 5.0), "x0": [_X0, _X0, _X0]}

REFERENCE = [
    {"kind": "HB", "value": 0.25 ** 0.1 * 1.25, "criticality": "supercritical",
     "period": 2 * math.pi / math.sqrt(3.0),
     "source": "closed form x^n = 2/(n - 2), alpha = x (1 + x^n), omega = sqrt 3 "
               "(circulant Jacobian); l1 = -5.756 (docs/zoo_refs.py); shooting: no cycle event"},
]
