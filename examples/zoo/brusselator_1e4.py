"""The Brusselator in badly scaled units: concentrations of order S = 10^4 (molecules
per cell rather than dimensionless), a = 1.5, continued in b.

    X' = a S - (b + 1) X + X^2 Y / S^2,   Y' = b X - X^2 Y / S^2

X = S x, Y = S y turn it into the Brusselator x' = a - (b + 1) x + x^2 y,
y' = b x - x^2 y (Prigogine & Lefever 1968; Strogatz Sect. 7.3): the equilibrium
X = a S, Y = b S / a, the Hopf point (HB) at b = 1 + a^2 = 3.25 with omega = a,
supercritical (l1 of the unscaled model -0.25758, docs/zoo_refs.py brusselator; the
scaling multiplies l1 by 1/S and keeps its sign), no other point to b = 4.5 (shooting
of the unscaled model: 47 orbits, no event).  The cycles' amplitude is of order 10^4.
"""

import math

import casadi as ca

import workbench as wb

A, S = 1.5, 1.0e4


def model():
    x, y = ca.SX.sym("X"), ca.SX.sym("Y")
    a, b = ca.SX.sym("a"), ca.SX.sym("b")
    return wb.Model.from_expressions(
        name="zoo-brusselator-1e4",
        states={"X": x, "Y": y},
        parameters={"b": (b, 1.5), "a": (a, A)},
        rhs=[a * S - (b + 1) * x + x ** 2 * y / S ** 2, b * x - x ** 2 * y / S ** 2],
        description="Brusselator, concentrations of order 1e4",
        reference="Prigogine & Lefever 1968")


CONTINUE = {"param": "b", "range": (1.5, 4.5), "x0": [A * S, 1.5 * S / A]}

REFERENCE = [
    {"kind": "HB", "value": 1 + A ** 2, "criticality": "supercritical",
     "period": 2 * math.pi / A,
     "source": "closed form b = 1 + a^2, omega = a (the scaling X = S x); l1 < 0 "
               "(docs/zoo_refs.py brusselator, unscaled)"},
]
