"""The Chen system (Chen & Ueta, Int. J. Bifurcation Chaos 9, 1999), a = 35, b = 3,
continued in c.

    x' = a (y - x),   y' = (c - a) x - x z + c y,   z' = x y - b z

Closed forms: the origin has the eigenvalue -b and the block [[-a, a], [c - a, c]] with
trace c - a < 0 and determinant a (a - 2 c): a pitchfork (BP) at c = a/2 = 17.5, from
which the pair C+- : x = y = +-sqrt(b (2 c - a)), z = 2 c - a branches off.  There the
Jacobian [[-a, a, 0], [-c, c, -x], [x, x, -b]] has the characteristic polynomial
lambda^3 + (a + b - c) lambda^2 + b c lambda + 2 a b (2 c - a), and the Hurwitz
condition (a + b - c) b c = 2 a b (2 c - a), i.e. c^2 + (3 a - b) c - 2 a^2 = 0, gives
a Hopf point (HB) on each of C+ and C- at
c = (-(3 a - b) + sqrt((3 a - b)^2 + 8 a^2)) / 2 = 20.070387644925646,
omega^2 = b c = 60.2111629.

l1 = 1.177e-4 > 0: subcritical (docs/zoo_refs.py chen: the first cycles on the side
c > c_H where C+- are stable, so unstable cycles).  The cycles: AUTO-07p (user file of
these equations, NTST 150, EPSL = EPSU = 1e-10, ISP 2, ILP 1) follows each family from
the Hopf point (T = 0.8097) with c decreasing monotonically to the homoclinic orbit of
the origin at c = 19.680160974 (c constant to its 9 printed decimals from T = 8 to 143):
no fold, period doubling, torus or branch point; its one "LP" label, at T = 102, is
the homoclinic end, as on lorenz.  (Single shooting, docs/zoo_refs.py chen, follows the
family monotonically to c = 19.68600, T = 2.496, |mu| = 116, with no event, before it
was stopped.)  The origin's eigenvalues there, 6.875, -3 and -22.2 (real, saddle
quantity 3.875 > 0), allow no fold of the saddle cycles next to the loop.
"""

import math

import casadi as ca

import workbench as wb

A, B = 35.0, 3.0
C_H = (-(3 * A - B) + math.sqrt((3 * A - B) ** 2 + 8 * A * A)) / 2


def model():
    x, y, z = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("z")
    a, b, c = ca.SX.sym("a"), ca.SX.sym("b"), ca.SX.sym("c")
    return wb.Model.from_expressions(
        name="zoo-chen",
        states={"x": x, "y": y, "z": z},
        parameters={"c": (c, 10.0), "a": (a, A), "b": (b, B)},
        rhs=[a * (y - x), (c - a) * x - x * z + c * y, x * y - b * z],
        description="Chen system",
        reference="Chen & Ueta 1999")


CONTINUE = {"param": "c", "range": (10.0, 25.0), "x0": [0.0, 0.0, 0.0]}

REFERENCE = [
    {"kind": "BP", "value": A / 2, "criticality": None,
     "source": "closed form: det of the origin's block a (a - 2c) = 0"},
    {"kind": "HB", "value": C_H, "criticality": "subcritical",
     "period": 2 * math.pi / math.sqrt(B * C_H),
     "source": "closed form c^2 + (3a - b) c - 2a^2 = 0 (Hurwitz), on C+; l1 = 1.177e-4 "
               "(docs/zoo_refs.py); AUTO-07p: no cycle event to the homoclinic end"},
    {"kind": "HB", "value": C_H, "criticality": "subcritical",
     "period": 2 * math.pi / math.sqrt(B * C_H),
     "source": "closed form, on C- (the symmetric image)"},
]
