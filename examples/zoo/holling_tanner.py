"""The Holling-Tanner predator-prey model (May 1972; Murray, Mathematical Biology I,
Sect. 3.4, with u = x, v = y), a = 1, d = 0.1, continued in the predator's growth
rate b.

    x' = x (1 - x) - a x y / (x + d),    y' = b y (1 - y / x)

Closed forms: the coexistence equilibrium y = x with x^2 + (a + d - 1) x - d = 0,
x = (-(a + d - 1) + sqrt((a + d - 1)^2 + 4 d)) / 2 = 0.27015621187164243, the same for
every b (no fold, no branch point on its branch); the Jacobian
[[J11, -a x / (x + d)], [b, -b]] with J11 = 1 - 2 x - a d x / (x + d)^2 has trace
J11 - b and determinant b (a x / (x + d) - J11) > 0, so one Hopf point (HB) at
b = J11 = 0.2625157431979085, omega^2 = J11 (a x / (x + d) - J11).

l1 = -4.9666 (Kuznetsov's convention), supercritical, omega = 0.350258431778797
(docs/zoo_refs.py holling_tanner: Newton on the Hopf system gives b = J11 to the last
digit; the first cycles below the Hopf point, stable); shooting follows the stable
cycles from the Hopf point down to b = 0.05 (233 orbits, period up to 60.85, the
largest non-trivial multiplier falling to 4e-10), no fold, period doubling, torus or
branch point.
"""

import math

import casadi as ca

import workbench as wb

A, D = 1.0, 0.1
X = (-(A + D - 1) + math.sqrt((A + D - 1) ** 2 + 4 * D)) / 2
J11 = 1 - 2 * X - A * D * X / (X + D) ** 2
OMEGA = math.sqrt(J11 * (A * X / (X + D) - J11))


def model():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    a, d, b = ca.SX.sym("a"), ca.SX.sym("d"), ca.SX.sym("b")
    return wb.Model.from_expressions(
        name="zoo-holling-tanner",
        states={"x": x, "y": y},
        parameters={"b": (b, 0.05, {"description": "predator growth rate"}),
                    "a": (a, A), "d": (d, D)},
        rhs=[x * (1 - x) - a * x * y / (x + d), b * y * (1 - y / x)],
        description="Holling-Tanner predator-prey model",
        reference="May 1972; Murray, Mathematical Biology I, Sect. 3.4")


CONTINUE = {"param": "b", "range": (0.05, 1.0), "x0": [X, X]}

REFERENCE = [
    {"kind": "HB", "value": J11, "criticality": "supercritical",
     "period": 2 * math.pi / OMEGA,
     "source": "closed form b = J11 at the coexistence equilibrium, omega^2 = det; "
               "l1 < 0 (docs/zoo_refs.py); shooting: no cycle event"},
]
