"""The Bautin (generalised Hopf) normal form in polar form, beta = 1.

    r' = r (mu + beta r^2 - r^4),   phi' = 1   (x = r cos phi, y = r sin phi).

* one equilibrium, the origin, eigenvalues mu +- i: HB at mu = 0, omega = 1; subcritical,
  l1 = 2 beta > 0 (Kuznetsov's convention, |q| = 1; see examples/bautin.py);
* cycles r^2 = (beta +- sqrt(beta^2 + 4 mu)) / 2, period 2 pi: the small unstable family
  born at mu = 0 runs to lower mu and turns at the fold of cycles LPC at
  mu = -beta^2/4 = -0.25 (r^2 = beta/2), then the large stable family runs to mu = 0.5;
* non-trivial multiplier exp(2 pi (mu + 3 beta r^2 - 5 r^4)) is positive, equal to 1
  only at the LPC: no PD, NS or BPC.

Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., Sect. 8.3, (8.19).
"""

import math

import casadi as ca

import workbench as wb

BETA = 1.0


def model():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    mu, beta = ca.SX.sym("mu"), ca.SX.sym("beta")
    r2 = x ** 2 + y ** 2
    g = mu + beta * r2 - r2 ** 2
    return wb.Model.from_expressions(
        name="zoo-bautin",
        states={"x": x, "y": y},
        parameters={"mu": (mu, -0.5), "beta": (beta, BETA)},
        rhs=[g * x - y, x + g * y],
        description="Bautin normal form",
        reference="Kuznetsov 2004, Sect. 8.3, (8.19)")


CONTINUE = {"param": "mu", "range": (-0.5, 0.5), "x0": [0.0, 0.0]}

REFERENCE = [
    {"kind": "HB", "value": 0.0, "criticality": "subcritical", "period": 2 * math.pi,
     "source": "closed form: eigenvalues mu +- i; l1 = 2 beta > 0"},
    {"kind": "LPC", "value": -BETA ** 2 / 4, "criticality": None, "period": 2 * math.pi,
     "source": "closed form mu = -beta^2/4 (double root of r^4 - beta r^2 - mu)"},
]
