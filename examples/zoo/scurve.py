"""The S-curve (a cubic fold pair): x' = mu + x - x^3, one state.

Equilibria satisfy mu = x^3 - x.  Folds (LP) where d mu / d x = 3 x^2 - 1 = 0:

    x = -+1/sqrt(3),   mu = +-2 / (3 sqrt(3)) = +-0.3849001794597505.

The branch from x0 = -1.3247179572447460 at mu = -1 (the real root of x^3 - x + 1 = 0)
turns at LP mu = +2/(3 sqrt 3), runs back through the unstable middle part, turns again
at mu = -2/(3 sqrt 3) and leaves the range at mu = 1.  One state: no Hopf points, no
cycles.  Strogatz, Nonlinear Dynamics and Chaos, Sect. 3.7 (the imperfect bifurcation /
hysteresis); Seydel, Practical Bifurcation and Stability Analysis, Sect. 2.2.
"""

import math

import casadi as ca

import workbench as wb


def model():
    x, mu = ca.SX.sym("x"), ca.SX.sym("mu")
    return wb.Model.from_expressions(
        name="zoo-scurve",
        states={"x": x},
        parameters={"mu": (mu, -1.0, {"description": "imperfection"})},
        rhs=[mu + x - x ** 3],
        description="cubic S-curve with two folds",
        reference="Strogatz, Nonlinear Dynamics and Chaos, Sect. 3.7")


CONTINUE = {"param": "mu", "range": (-1.0, 1.0), "x0": [-1.3247179572447460]}

REFERENCE = [
    {"kind": "LP", "value": 2 / (3 * math.sqrt(3)), "criticality": None,
     "source": "closed form mu = 2/(3 sqrt 3) at x = -1/sqrt 3"},
    {"kind": "LP", "value": -2 / (3 * math.sqrt(3)), "criticality": None,
     "source": "closed form mu = -2/(3 sqrt 3) at x = 1/sqrt 3"},
]
