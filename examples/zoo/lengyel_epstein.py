"""The Lengyel-Epstein model of the chlorine dioxide-iodine-malonic acid (CDIMA)
reaction, a = 10, continued in b.

    x' = a - x - 4 x y / (1 + x^2),     y' = b x (1 - y / (1 + x^2))

(Lengyel & Epstein, Science 251, 1991; Strogatz, Nonlinear Dynamics and Chaos, 2nd ed.,
Example 8.3.2.)  The only equilibrium is x* = a/5 = 2, y* = 1 + x*^2 = 5, with Jacobian

    J = [[(3 x*^2 - 5)/(1 + x*^2), -4 x*/(1 + x*^2)],
         [2 b x*^2/(1 + x*^2),     -b x*/(1 + x*^2)]] = [[1.4, -1.6], [1.6 b, -0.4 b]]:

trace 1.4 - 0.4 b, determinant 2 b > 0, so a Hopf point (HB) at b = 3a/5 - 25/a = 3.5
(Strogatz's b_c) with omega^2 = 2 b = 7.  The stable limit cycle exists for b < b_c
(Strogatz, by a trapping region): supercritical (l1 < 0, docs/zoo_refs.py).  A planar
system has no PD, NS or BPC; AUTO-07p (these equations as a user file, NTST 150, EPSL
1e-10) follows the stable family from the HB to b = 2 with no fold (LPC).
"""

import math

import casadi as ca

import workbench as wb

A = 10.0


def model():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    a, b = ca.SX.sym("a"), ca.SX.sym("b")
    return wb.Model.from_expressions(
        name="zoo-lengyel-epstein",
        states={"x": x, "y": y},
        parameters={"b": (b, 2.0, {"description": "ratio of rate constants"}),
                    "a": (a, A)},
        rhs=[a - x - 4 * x * y / (1 + x ** 2), b * x * (1 - y / (1 + x ** 2))],
        description="Lengyel-Epstein CDIMA oscillator",
        reference="Lengyel & Epstein 1991; Strogatz, Example 8.3.2")


CONTINUE = {"param": "b", "range": (2.0, 5.0), "x0": [A / 5, 1 + (A / 5) ** 2]}

REFERENCE = [
    {"kind": "HB", "value": 3 * A / 5 - 25 / A, "criticality": "supercritical",
     "period": 2 * math.pi / math.sqrt(7.0),
     "source": "closed form b = 3a/5 - 25/a (Strogatz Ex. 8.3.2), omega^2 = 2b = 7; "
               "l1 < 0 (docs/zoo_refs.py); AUTO-07p: no LPC to b = 2"},
]
