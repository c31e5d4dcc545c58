"""FitzHugh-Nagumo, a = 0.7, b = 0.8, eps = 0.08, continued in the current I.

    v' = v - v^3/3 - w + I,     w' = eps (v + a - b w)

For b < 1 the equilibrium is unique (dI/dv = v^2 - 1 + 1/b > 0 along the curve
I = v^3/3 - v + (v + a)/b).  Jacobian [[1 - v^2, -1], [eps, -eps b]]: determinant
eps (1 - b (1 - v^2)), trace 1 - v^2 - eps b, so two Hopf points (HB) at

    v = -+sqrt(1 - eps b),   I = v^3/3 - v + (v + a)/b,   omega^2 = eps (1 - eps^2 b^2)
                                                                   ... = det at trace 0,

I = 0.33128133745474575 and 1.4187186625452541.  The system is symmetric under
(v, w, I) -> (-v, 2a/b - w, 2a/b - I), so the two sum to 2a/b = 1.75.  Both are
subcritical (l1 = 0.972, docs/zoo_refs.py): the small cycles are unstable, and one
family joins the two Hopf points through a canard explosion on each side that ends at a
fold of cycles (LPC) where it turns into the stable relaxation oscillation:

    LPC at I = 0.32417852250 and I = 1.4258214775 (sum 1.75000000000),

from AUTO-07p (these equations as a user file, NTST 150, NCOL 4, adaptive mesh,
EPSL = EPSU = 1e-10; docs/zoo.md).  Shooting (docs/zoo_refs.py) follows the unstable
cycles from the first Hopf point monotonically down to I = 0.3241785343 (T = 54, no
event) before single shooting fails in the canard; the fold lies just beyond (AUTO: T
about 69).  The periods at the folds are not references: along a canard explosion the
period changes by O(1) while I changes by 1e-10.  FitzHugh 1961; Nagumo et al. 1962.
"""

import math

import casadi as ca

import workbench as wb

A, B, EPS = 0.7, 0.8, 0.08


def i_hopf(v):
    return v ** 3 / 3 - v + (v + A) / B


V_H = math.sqrt(1 - EPS * B)


def model():
    v, w = ca.SX.sym("v"), ca.SX.sym("w")
    i, a, b, eps = (ca.SX.sym(n) for n in ("I", "a", "b", "eps"))
    return wb.Model.from_expressions(
        name="zoo-fitzhugh-nagumo",
        states={"v": v, "w": w},
        parameters={"I": (i, 0.0, {"description": "applied current"}),
                    "a": (a, A), "b": (b, B), "eps": (eps, EPS)},
        rhs=[v - v ** 3 / 3 - w + i, eps * (v + a - b * w)],
        description="FitzHugh-Nagumo neuron",
        reference="FitzHugh 1961; Nagumo, Arimoto & Yoshizawa 1962")


CONTINUE = {"param": "I", "range": (0.0, 2.0), "x0": [-1.199408035244035, -0.6242600440550439]}

REFERENCE = [
    {"kind": "HB", "value": i_hopf(-V_H), "criticality": "subcritical",
     "period": 2 * math.pi / math.sqrt(EPS * (1 - EPS * B * B)),
     "source": "closed form v = -sqrt(1 - eps b), I = v^3/3 - v + (v + a)/b; "
               "l1 = 0.972 (docs/zoo_refs.py)"},
    {"kind": "HB", "value": i_hopf(V_H), "criticality": "subcritical",
     "period": 2 * math.pi / math.sqrt(EPS * (1 - EPS * B * B)),
     "source": "closed form v = +sqrt(1 - eps b); l1 = 0.972 (docs/zoo_refs.py)"},
    {"kind": "LPC", "value": 0.32417852250, "criticality": None,
     "source": "AUTO-07p, NTST 150, EPSL 1e-10 (docs/zoo.md); symmetric partner of the "
               "other LPC to 1e-11"},
    {"kind": "LPC", "value": 1.4258214775, "criticality": None,
     "source": "AUTO-07p, NTST 150, EPSL 1e-10 (docs/zoo.md)"},
]
