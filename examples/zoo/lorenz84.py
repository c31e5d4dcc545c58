"""Lorenz-84, a low-order model of the atmosphere's general circulation, continued in
the forcing F (a = 1/4, b = 4, G = 1/2).

    x' = -y^2 - z^2 - a x + a F,
    y' = x y - b x z - y + G,
    z' = b x y + x z - z

(Lorenz, Tellus 36A, 1984; Shil'nikov, Nicolis & Nicolis, Int. J. Bifurcation Chaos 5,
1995; Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., Example 8.? and the
MATCONT tutorial).  Closed form of the equilibria: for given x the last two equations
are linear in (y, z),

    y = -G (x - 1) / ((x - 1)^2 + b^2 x^2),   z = -G b x / ((x - 1)^2 + b^2 x^2),

and then F(x) = x + (y^2 + z^2)/a = x + G^2 / (a ((x - 1)^2 + b^2 x^2)): one curve,
S-shaped in F, with folds (LP) where F'(x) = 0 (brentq, see REFERENCE) and a Hopf point
(HB) where the Hurwitz determinant of its characteristic polynomial vanishes (brentq on
the upper part, x near 1.015; omega and l1 from docs/zoo_refs.py, which refines it by
Newton on the Hopf system).  The range starts on the lower part, F = 0, x = -0.30879.

References (closed form, brentq at xtol 1e-16): LP 1.1345161134068509 (x = 0.0855537),
LP 0.7319383321460995 (x = 0.461768), HB 1.0757563704252384 (x = 1.01510; the only sign
change of the Hurwitz determinant on the curve for x in [-3, 6]), omega = 4.063244351291975,
l1 = -2.3372, supercritical (docs/zoo_refs.py).  Shooting (docs/zoo_refs.py) follows the
stable cycles from the Hopf point to F = 2.63: no fold, period doubling, torus or
branch point of cycles in the range.
"""

import math

import casadi as ca

import workbench as wb

A, B, G = 0.25, 4.0, 0.5


def model():
    x, y, z = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("z")
    F, a, b, g = ca.SX.sym("F"), ca.SX.sym("a"), ca.SX.sym("b"), ca.SX.sym("G")
    return wb.Model.from_expressions(
        name="zoo-lorenz84",
        states={"x": x, "y": y, "z": z},
        parameters={"F": (F, 0.0, {"description": "thermal forcing"}),
                    "a": (a, A), "b": (b, B), "G": (g, G)},
        rhs=[-y ** 2 - z ** 2 - a * x + a * F, x * y - b * x * z - y + g,
             b * x * y + x * z - z],
        description="Lorenz-84 general circulation model",
        reference="Lorenz 1984; Shil'nikov, Nicolis & Nicolis 1995")


CONTINUE = {"param": "F", "range": (0.0, 2.5),
            "x0": [-0.30878544737485353, 0.20206694994267102, -0.19069690502097691]}

REFERENCE = [
    {"kind": "LP", "value": 1.1345161134068509, "criticality": None,
     "source": "closed form: F'(x) = 0 on the equilibrium curve (brentq)"},
    {"kind": "LP", "value": 0.7319383321460995, "criticality": None,
     "source": "closed form: F'(x) = 0 on the equilibrium curve (brentq)"},
    {"kind": "HB", "value": 1.0757563704252384, "criticality": "supercritical",
     "period": 2 * math.pi / 4.063244351291975,
     "source": "closed form: Hurwitz determinant = 0 on the equilibrium curve (brentq); "
               "l1 = -2.337 (docs/zoo_refs.py); shooting: no cycle event to F = 2.5"},
]
