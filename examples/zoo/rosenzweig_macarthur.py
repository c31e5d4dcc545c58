"""The Rosenzweig-MacArthur predator-prey model (Holling type II), continued in the
carrying capacity K (the paradox of enrichment), d = 1/2.

    x' = x (1 - x/K) - x y / (1 + x),     y' = y (x / (1 + x) - d)

(Rosenzweig 1971; Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., Sect.
3.? on predator-prey Hopf points; Strogatz, Exercise 8.2.?).  Closed forms:

* prey only (K, 0): Jacobian [[-1, -K/(1+K)], [0, K/(1+K) - d]]; the predator invades
  where K/(1+K) = d: a transcritical branch point (BP) at K = d/(1-d) = 1 with the
  coexistence branch;
* coexistence x* = d/(1-d) = 1, y* = (1 - x*/K)(1 + x*) = 2 (1 - 1/K), Jacobian
  J11 = 1 - 2 x*/K - y*/(1 + x*)^2 = (K - 3)/(2K), J12 = -x*/(1 + x*) = -1/2,
  J21 = y*/(1 + x*)^2 = y*/4, J22 = 0: determinant y*/8 > 0 for K > 1 and trace 0 at
  K = (1 + d)/(1 - d) = 3, a Hopf point (HB) with y* = 4/3, omega^2 = 1/6,
  supercritical (l1 < 0, docs/zoo_refs.py; stable cycles for K > 3);
* the limit cycle is unique for every K > 3 (Kuang & Freedman, Math. Biosci. 88, 1988):
  no LPC; a planar system has no PD, NS or BPC.

The range K in [0.5, 6] starts on the prey-only branch (x = K, y = 0).  Depth: prey
branch (0) -> BP -> coexistence (1) -> HB -> cycles (2).
"""

import math

import casadi as ca

import workbench as wb

D = 0.5


def model():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    K, d = ca.SX.sym("K"), ca.SX.sym("d")
    return wb.Model.from_expressions(
        name="zoo-rosenzweig-macarthur",
        states={"x": x, "y": y},
        parameters={"K": (K, 0.5, {"description": "carrying capacity"}), "d": (d, D)},
        rhs=[x * (1 - x / K) - x * y / (1 + x), y * (x / (1 + x) - d)],
        description="Rosenzweig-MacArthur predator-prey",
        reference="Rosenzweig 1971; Kuang & Freedman 1988")


CONTINUE = {"param": "K", "range": (0.5, 6.0), "x0": [0.5, 0.0]}

REFERENCE = [
    {"kind": "BP", "value": D / (1 - D), "criticality": None,
     "source": "closed form K = d/(1 - d) (predator invades the prey-only state)"},
    {"kind": "HB", "value": (1 + D) / (1 - D), "criticality": "supercritical",
     "period": 2 * math.pi * math.sqrt(6.0),
     "source": "closed form K = (1 + d)/(1 - d), omega^2 = 1/6; l1 < 0 "
               "(docs/zoo_refs.py); unique cycle (Kuang & Freedman 1988): no LPC"},
]
