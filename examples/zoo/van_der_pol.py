"""The Bonhoeffer-van der Pol relaxation oscillator, eps = 0.05, continued in a.

    x' = x - x^3/3 - y,     y' = eps (x + a)

The only equilibrium is (-a, -a + a^3/3); Jacobian [[1 - a^2, -1], [eps, 0]]:
determinant eps > 0, trace 1 - a^2, so Hopf points (HB) at a = -1 and a = +1 with
omega = sqrt(eps) (closed form).  For |a| < 1 the cycles are relaxation oscillations
(slow drift on the cubic's outer branches, fast jumps; period about (3 - 2 ln 2)/eps), and
just inside each Hopf point the family grows explosively through canards: a sharp
profile that needs mesh adaptation.  Criticalities and the absence of folds of cycles
from docs/zoo_refs.py.  Van der Pol 1926; Bonhoeffer 1948; Kuznetsov 2004, Sect. 6.?
"""

import math

import casadi as ca

import workbench as wb

EPS = 0.05


def model():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    a, eps = ca.SX.sym("a"), ca.SX.sym("eps")
    return wb.Model.from_expressions(
        name="zoo-van-der-pol",
        states={"x": x, "y": y},
        parameters={"a": (a, -1.5, {"description": "bias"}), "eps": (eps, EPS)},
        rhs=[x - x ** 3 / 3 - y, eps * (x + a)],
        description="Bonhoeffer-van der Pol relaxation oscillator",
        reference="van der Pol 1926; FitzHugh 1961 (BvP form)")


CONTINUE = {"param": "a", "range": (-1.5, 1.5), "x0": [1.5, 1.5 - 1.5 ** 3 / 3]}

REFERENCE = [
    {"kind": "HB", "value": -1.0, "criticality": "supercritical",
     "period": 2 * math.pi / math.sqrt(EPS),
     "source": "closed form: trace 1 - a^2 = 0, omega = sqrt(eps); l1 = -2.130 "
               "(docs/zoo_refs.py)"},
    {"kind": "HB", "value": 1.0, "criticality": "supercritical",
     "period": 2 * math.pi / math.sqrt(EPS),
     "source": "closed form: trace 1 - a^2 = 0, omega = sqrt(eps); l1 = -2.130 "
               "(docs/zoo_refs.py)"},
]
