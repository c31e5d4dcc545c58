"""The Bogdanov-Takens normal form, beta2 = -1, continued in beta1.

    x' = y,    y' = beta1 + beta2 x + x^2 - x y         (Kuznetsov 2004, (8.51), s = -1)

Equilibria (x, 0) with x^2 + beta2 x + beta1 = 0, i.e. x = (1 +- sqrt(1 - 4 beta1)) / 2
for beta2 = -1: one curve through a fold (LP) at beta1 = beta2^2 / 4 = 0.25 (x = 1/2).
Jacobian [[0, 1], [beta2 + 2 x, -x]]: trace -x, so a Hopf point (HB) at x = 0, i.e.
beta1 = 0, omega = sqrt(-beta2) = 1, supercritical (s = -1: l1 < 0, stable cycles for
beta1 < 0; docs/zoo_refs.py).  The cycles run to lower beta1 and end at the homoclinic
orbit near beta1 = -(6/25) beta2^2 = -0.24 (Kuznetsov's asymptotics; shooting gives the
value of docs/zoo.md); shooting finds no LPC on them.
"""

import casadi as ca

import workbench as wb

BETA2 = -1.0


def model():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    b1, b2 = ca.SX.sym("beta1"), ca.SX.sym("beta2")
    return wb.Model.from_expressions(
        name="zoo-bogdanov-takens",
        states={"x": x, "y": y},
        parameters={"beta1": (b1, -0.5), "beta2": (b2, BETA2)},
        rhs=[y, b1 + b2 * x + x ** 2 - x * y],
        description="Bogdanov-Takens normal form (s = -1)",
        reference="Kuznetsov 2004, Sect. 8.4, (8.51)")


CONTINUE = {"param": "beta1", "range": (-0.5, 0.5), "x0": [(1 - 3 ** 0.5) / 2, 0.0]}

REFERENCE = [
    {"kind": "HB", "value": 0.0, "criticality": "supercritical", "period": 2 * 3.141592653589793,
     "source": "closed form: trace -x = 0 at x = 0, beta1 = 0, omega = sqrt(-beta2)"},
    {"kind": "LP", "value": BETA2 ** 2 / 4, "criticality": None,
     "source": "closed form beta1 = beta2^2/4 (double root x = -beta2/2)"},
]
