"""Sel'kov's glycolysis model, a = 0.08, continued in b.

    x' = -x + a y + x^2 y,     y' = b - a y - x^2 y          (Strogatz, Sect. 7.3)

The only equilibrium is (b, b / (a + b^2)); its determinant a + b^2 > 0 and its trace
-(b^4 + (2a - 1) b^2 + a + a^2) / (a + b^2) vanishes (Hopf points, HB) at

    b^2 = (1 - 2a -+ sqrt(1 - 8a)) / 2 = 0.12 and 0.72     (a = 0.08: sqrt(1 - 8a) = 0.6),

b = sqrt(0.12) = 0.3464101615137755 and sqrt(0.72) = 0.8485281374238570, omega^2 =
a + b^2.  The family of cycles joins the two Hopf points; criticalities and any folds of
cycles from docs/zoo_refs.py (l1 and shooting).
"""

import math

import casadi as ca

import workbench as wb

A = 0.08


def model():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    a, b = ca.SX.sym("a"), ca.SX.sym("b")
    return wb.Model.from_expressions(
        name="zoo-selkov",
        states={"x": x, "y": y},
        parameters={"b": (b, 0.2), "a": (a, A)},
        rhs=[-x + a * y + x ** 2 * y, b - a * y - x ** 2 * y],
        description="Sel'kov glycolysis oscillator",
        reference="Sel'kov 1968; Strogatz, Nonlinear Dynamics and Chaos, Sect. 7.3")


CONTINUE = {"param": "b", "range": (0.2, 1.2), "x0": [0.2, 0.2 / (A + 0.04)]}

REFERENCE = [
    {"kind": "HB", "value": math.sqrt((1 - 2 * A - math.sqrt(1 - 8 * A)) / 2),
     "criticality": "supercritical", "period": 2 * math.pi / math.sqrt(A + 0.12),
     "source": "closed form b^2 = (1 - 2a - sqrt(1 - 8a))/2, omega^2 = a + b^2; "
               "l1 = -1.054 (docs/zoo_refs.py)"},
    {"kind": "HB", "value": math.sqrt((1 - 2 * A + math.sqrt(1 - 8 * A)) / 2),
     "criticality": "supercritical", "period": 2 * math.pi / math.sqrt(A + 0.72),
     "source": "closed form b^2 = (1 - 2a + sqrt(1 - 8a))/2, omega^2 = a + b^2; "
               "l1 = -0.2838 (docs/zoo_refs.py)"},
]
