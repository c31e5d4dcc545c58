"""Chua's circuit with a smooth cubic nonlinearity, continued in alpha (beta = 14): the
period-doubling route to the spiral attractor.

    x' = alpha (y - h(x)),   y' = x - y + z,   z' = -beta y,   h(x) = x^3/16 - x/6

(Chua's circuit in dimensionless form, Matsumoto, Chua & Komuro, IEEE Trans. CAS 32,
1985, with the cubic of Khibnik, Roose & Chua, Int. J. Bifurcation Chaos 3, 1993).
Closed forms: the equilibria are the origin and x = +-sqrt(8/3), y = 0, z = -x, for every
alpha (the range follows the one at x > 0; the other is its mirror image under
(x, y, z) -> -(x, y, z), with the same points).  There h'(x) = 1/3 and the linearisation
has the characteristic polynomial

    lambda^3 + (1 + alpha/3) lambda^2 + (beta - 2 alpha/3) lambda + alpha beta / 3,

so by Routh-Hurwitz a Hopf point (HB) where (1 + alpha/3)(beta - 2 alpha/3) =
alpha beta/3, i.e. alpha^2 + 3 alpha - 4.5 beta = 0: alpha = (-3 + sqrt(9 + 18 beta))/2
= (-3 + sqrt 261)/2 = 6.577747210701755, omega^2 = beta - 2 alpha/3 (supercritical,
docs/zoo_refs.py: l1 = -0.01520, omega = 3.10078); the cycles then double their period
(PD) at alpha = 8.19784863745294 (T = 2.30885846803) and the doubled ones (level 2) at
8.39176426836811 (T = 4.66052609671): shooting, docs/zoo_refs.py (CVODES scan, every
event refined with DOP853 at rtol = atol = 1e-12), nothing else on either family up to
alpha = 9.  The start of the chaotic spiral attractor lies beyond the range.
"""

import math

import casadi as ca

import workbench as wb

BETA = 14.0
ALPHA_H = (-3 + math.sqrt(9 + 18 * BETA)) / 2


def model():
    x, y, z = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("z")
    alpha, beta = ca.SX.sym("alpha"), ca.SX.sym("beta")
    return wb.Model.from_expressions(
        name="zoo-chua",
        states={"x": x, "y": y, "z": z},
        parameters={"alpha": (alpha, 6.0, {"description": "capacitance ratio"}),
                    "beta": (beta, BETA)},
        rhs=[alpha * (y - x ** 3 / 16 + x / 6), x - y + z, -beta * y],
        description="Chua's circuit, smooth cubic",
        reference="Matsumoto, Chua & Komuro 1985; Khibnik, Roose & Chua 1993")


_XE = math.sqrt(8 / 3)
CONTINUE = {"param": "alpha", "range": (6.0, 9.0), "x0": [_XE, 0.0, -_XE]}

REFERENCE = [
    {"kind": "HB", "value": ALPHA_H, "criticality": "supercritical",
     "period": 2 * math.pi / math.sqrt(BETA - 2 * ALPHA_H / 3),
     "source": "closed form (Routh-Hurwitz) alpha^2 + 3 alpha - 4.5 beta = 0; l1 = "
               "-0.01520 (docs/zoo_refs.py)"},
    {"kind": "PD", "value": 8.19784863745294, "criticality": None,
     "period": 2.30885846803,
     "source": "shooting (DOP853 rtol 1e-12, Brent on prod(mu + 1); docs/zoo_refs.py)"},
    {"kind": "PD", "value": 8.39176426836811, "criticality": None,
     "period": 4.66052609671,
     "source": "shooting on the doubled family (level 2; docs/zoo_refs.py)"},
]
