"""The Roessler system, b = 2, c = 4, continued in a.

    x' = -y - z,    y' = x + a y,    z' = b + z (x - c)

Equilibria (x, y, z) = (-a y, y, -y) with a y^2 + c y + b = 0; the inner one,
y = (-c + sqrt(c^2 - 4ab)) / (2a), loses stability at a Hopf point (HB) where the
Routh-Hurwitz determinant of its characteristic polynomial vanishes (a scalar root,
refined on the Hopf defining system in docs/zoo_refs.py).  The cycles born there
(supercritical, l1 = -0.005412) double their period (PD) at a = 0.334856622569909
(T = 6.17993398121) and the doubled cycles (level 2) again at a = 0.374757964825346
(T = 12.4126749517); values from tight shooting (docs/zoo_refs.py: DOP853 at
rtol = atol = 1e-12, the non-trivial multiplier -1 to 3e-14).  Nothing else on either
family up to a = 0.4; the equilibria's fold a = c^2 / (4b) = 2 is outside the range.  Roessler 1976;
Kuznetsov 2004, Sect. 10.?
"""

import casadi as ca

import workbench as wb

B, C = 2.0, 4.0


def model():
    x, y, z = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("z")
    a, b, c = ca.SX.sym("a"), ca.SX.sym("b"), ca.SX.sym("c")
    return wb.Model.from_expressions(
        name="zoo-rossler",
        states={"x": x, "y": y, "z": z},
        parameters={"a": (a, 0.05), "b": (b, B), "c": (c, C)},
        rhs=[-y - z, x + a * y, b + z * (x - c)],
        description="Roessler system",
        reference="Roessler 1976")


def _x0(a):
    y = (-C + (C * C - 4 * a * B) ** 0.5) / (2 * a)
    return [-a * y, y, -y]


CONTINUE = {"param": "a", "range": (0.05, 0.4), "x0": _x0(0.05)}

REFERENCE = [
    {"kind": "HB", "value": 0.1249674823399597, "criticality": "supercritical",
     "period": 2 * 3.141592653589793 / 1.00803218987215,
     "source": "Hopf defining system (Newton, docs/zoo_refs.py); l1 = -0.005412"},
    {"kind": "PD", "value": 0.3348566225699088, "criticality": None,
     "period": 6.1799339812091025,
     "source": "shooting (DOP853 rtol 1e-12, Brent on prod(mu + 1); docs/zoo_refs.py)"},
    {"kind": "PD", "value": 0.3747579648253457, "criticality": None,
     "period": 12.412674951746595,
     "source": "shooting on the doubled family (level 2; docs/zoo_refs.py)"},
]
