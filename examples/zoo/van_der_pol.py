"""The Bonhoeffer-van der Pol relaxation oscillator, eps = 0.2, continued in a.

    x' = x - x^3/3 - y,     y' = eps (x + a)

The only equilibrium is (-a, -a + a^3/3); Jacobian [[1 - a^2, -1], [eps, 0]]:
determinant eps > 0, trace 1 - a^2, so Hopf points (HB) at a = -1 and a = +1 with
omega = sqrt(eps) (closed form), both supercritical (l1 = -0.9317, docs/zoo_refs.py).

For |a| < 1 the cycles are relaxation oscillations (slow drift on the cubic's outer
branches, fast jumps), and just inside each Hopf point the family grows quickly through
canards: a profile that needs mesh adaptation.  One family joins the two Hopf points;
AUTO-07p (these equations as a user file, NTST 150, EPSL 1e-10) and shooting
(docs/zoo_refs.py) find no fold, period doubling or torus bifurcation on it.

eps = 0.2 and not smaller: at eps = 0.05 the canard explosion is flat to 1e-10 in a,
and AUTO reports a pair of folds 3e-10 apart there that no second method confirms, so
that diagram is not fully known.  Van der Pol 1926; FitzHugh 1961 (BvP form).
"""

import math

import casadi as ca

import workbench as wb

EPS = 0.2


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
     "source": "closed form: trace 1 - a^2 = 0, omega = sqrt(eps); l1 = -0.9317 "
               "(docs/zoo_refs.py)"},
    {"kind": "HB", "value": 1.0, "criticality": "supercritical",
     "period": 2 * math.pi / math.sqrt(EPS),
     "source": "closed form: trace 1 - a^2 = 0, omega = sqrt(eps); l1 = -0.9317 "
               "(docs/zoo_refs.py)"},
]
