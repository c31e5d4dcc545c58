"""The Schnakenberg trimolecular oscillator (Schnakenberg 1979; Murray, Mathematical
Biology II, Sect. 2.4), a = 0.1, continued in the feed b.

    x' = a - x + x^2 y,   y' = b - x^2 y

Closed forms: the equilibrium x = a + b, y = b / (a + b)^2, one per b (no fold, no
branch point); the Jacobian [[-1 + 2 x y, x^2], [-2 x y, -x^2]] has determinant
x^2 > 0 and trace (b - a) / (a + b) - (a + b)^2, which vanishes where u = a + b solves
u^3 - u + 2 a = 0: two Hopf points (HB), u = 2/sqrt(3) cos(theta/3 - 2 pi k/3) with
cos theta = -3 sqrt(3) a (the two positive roots of the trigonometric solution of the
cubic), b = u - a, omega = u: b = 0.10914884844131667 and 0.778885066249973.

l1 = -2.198 and -0.2235, both supercritical (docs/zoo_refs.py schnakenberg: the first
cycles on the inner side of each Hopf point, stable).  One family of stable cycles joins
the two Hopf points: shooting from the first runs 189 orbits to the amplitude's collapse
at b = 0.77746 (period up to 33.92), from the second 174 orbits to b = 0.11114, no fold,
period doubling, torus or branch point on either.
"""

import math

import casadi as ca

import workbench as wb

A = 0.1


def _hopf_u():
    th = math.acos(-3 * math.sqrt(3) * A)
    r = 2 / math.sqrt(3)
    us = sorted(r * math.cos(th / 3 - 2 * math.pi * k / 3) for k in range(3))
    return [u for u in us if u > 0]


def model():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    a, b = ca.SX.sym("a"), ca.SX.sym("b")
    return wb.Model.from_expressions(
        name="zoo-schnakenberg",
        states={"x": x, "y": y},
        parameters={"b": (b, 0.05, {"description": "feed of y"}), "a": (a, A)},
        rhs=[a - x + x ** 2 * y, b - x ** 2 * y],
        description="Schnakenberg oscillator",
        reference="Schnakenberg 1979")


CONTINUE = {"param": "b", "range": (0.05, 1.2), "x0": [A + 0.05, 0.05 / (A + 0.05) ** 2]}

REFERENCE = [
    {"kind": "HB", "value": u - A, "criticality": "supercritical",
     "period": 2 * math.pi / u,
     "source": "closed form u^3 - u + 2a = 0, b = u - a, omega = u; l1 = -2.198, "
               "-0.2235 (docs/zoo_refs.py); shooting: no cycle event"} for u in _hopf_u()
]
