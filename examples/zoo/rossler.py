"""The Roessler system, b = 2, c = 4, continued in a.

    x' = -y - z,    y' = x + a y,    z' = b + z (x - c)

Equilibria (x, y, z) = (-a y, y, -y) with a y^2 + c y + b = 0; the inner one,
y = (-c + sqrt(c^2 - 4ab)) / (2a), loses stability at a Hopf point (HB) where the
Routh-Hurwitz determinant of its characteristic polynomial vanishes (a scalar root,
refined on the Hopf defining system in docs/zoo_refs.py).  The cycles born there
(supercritical) undergo a period doubling (PD) and the doubled cycles another one
inside the range; values from tight shooting (docs/zoo_refs.py).  Roessler 1976;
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

REFERENCE = []
