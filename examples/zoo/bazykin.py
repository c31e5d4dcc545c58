"""Bazykin's predator-prey system (prey saturation, predator competition), continued
in the predator's saturation alpha with delta = 0.2, epsilon = 0.01, gamma = 1.

    x' = x - x y / (1 + alpha x) - epsilon x^2,
    y' = -gamma y + x y / (1 + alpha x) - delta y^2

(Bazykin, Nonlinear Dynamics of Interacting Populations, 1998; Kuznetsov, Elements of
Applied Bifurcation Theory, 3rd ed., Example 8.3, where its Bogdanov-Takens point and
homoclinic curve are computed).  Closed form of the equilibria with y > 0: the second
equation gives y = (x / (1 + alpha x) - gamma) / delta, and the first then reads

    alpha(x):  1 - y / (1 + alpha x) - epsilon x = 0,

a quadratic in alpha for given x, so the curve is followed in x: folds (LP) where
d alpha / dx = 0, Hopf points (HB) where the trace of the Jacobian vanishes with a
positive determinant (brentq, REFERENCE; omega and l1 from docs/zoo_refs.py).  The
range starts at alpha = 0, x = 6/5.01, y = 5 (x - 1).  The prey-only state (100, 0)
meets the coexistence states where 100 / (1 + 100 alpha) = gamma, alpha = 0.99, outside
the range.

References: LP 0.4308685279220419 (x = 6.24507) and LP 0.3374160152207346
(x = 45.7789), HB 0.23983425454802623 (x = 1.85451, det 0.7915) and HB
0.42698392727015533 (x = 5.02627, det 0.1251), both supercritical (l1 = -0.003418,
-0.03564; docs/zoo_refs.py, whose Newton on the Hopf system gives 0.2398342545480265 and
0.4269839272701554).  Shooting (docs/zoo_refs.py) follows one family of stable cycles
from HB1 to HB2 (283 orbits, amplitude collapsing at alpha = 0.42676, period up to
19.54), with no fold, period doubling or branch point of cycles (its test of prod(mu - 1)
flips once at the first orbit, where the Hopf point's pair is still at 1: not a BPC);
the family does not reach the saddle born at the lower fold (x near 46): no homoclinic
orbit in the range.
"""

import math

import casadi as ca

import workbench as wb

DELTA, EPS, GAMMA = 0.2, 0.01, 1.0


def model():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    alpha, delta, eps, gamma = (ca.SX.sym(n) for n in ("alpha", "delta", "epsilon",
                                                        "gamma"))
    return wb.Model.from_expressions(
        name="zoo-bazykin",
        states={"x": x, "y": y},
        parameters={"alpha": (alpha, 0.0, {"description": "predator saturation"}),
                    "delta": (delta, DELTA), "epsilon": (eps, EPS),
                    "gamma": (gamma, GAMMA)},
        rhs=[x - x * y / (1 + alpha * x) - eps * x ** 2,
             -gamma * y + x * y / (1 + alpha * x) - delta * y ** 2],
        description="Bazykin predator-prey",
        reference="Bazykin 1998; Kuznetsov 2004, Example 8.3")


CONTINUE = {"param": "alpha", "range": (0.0, 0.6),
            "x0": [6 / 5.01, 5 * (6 / 5.01 - 1)]}

_SRC = "closed form: the equilibrium curve alpha(x) (brentq)"
REFERENCE = [
    {"kind": "HB", "value": 0.23983425454802623, "criticality": "supercritical",
     "period": 2 * math.pi / 0.889684038686693,
     "source": _SRC + ", trace = 0, det > 0; l1 = -0.003418 (docs/zoo_refs.py)"},
    {"kind": "HB", "value": 0.42698392727015533, "criticality": "supercritical",
     "period": 2 * math.pi / 0.353763119506147,
     "source": _SRC + ", trace = 0, det > 0; l1 = -0.03564 (docs/zoo_refs.py)"},
    {"kind": "LP", "value": 0.4308685279220419, "criticality": None,
     "source": _SRC + ", d alpha / dx = 0 at x = 6.24507"},
    {"kind": "LP", "value": 0.3374160152207346, "criticality": None,
     "source": _SRC + ", d alpha / dx = 0 at x = 45.7789"},
]
