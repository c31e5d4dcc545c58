"""AUTO-07p demo 'pp2': a predator-prey model with harvesting of the prey.

    u1' = p2 u1 (1 - u1) - u1 u2 - p1 (1 - exp(-p3 u1)),
    u2' = -u2 + p4 u1 u2,             p2 = 3, p3 = 5, p4 = 3, continued in p1.

Same equations as AUTO's pp2.f90.  Three equilibrium branches, all in closed form:

* trivial u = 0: Jacobian diag(p2 - p1 p3, -1), transcritical branch point (BP) at
  p1 = p2 / p3 = 0.6;
* predator-free u2 = 0, p1 = p2 u1 (1 - u1) / (1 - exp(-p3 u1)) (through the BP, both
  senses: u1 > 0 and the unphysical u1 < 0): a fold (LP) where d p1 / d u1 = 0,
  u1 = 0.41116156075107246, p1 = 0.8329293222341567 (root of the derivative, brentq to
  1e-16), and a branch point (BP) with the coexistence branch at u1 = 1/p4,
  p1 = p2 (1 - 1/p4) / (p4 (1 - exp(-p3/p4))) ... = (2/3) / (1 - exp(-5/3));
* coexistence u1 = 1/p4 = 1/3, u2 = p2 (1 - u1) - p1 (1 - exp(-p3 u1)) / u1: trace
  -1 + p1 (3 - 8 exp(-5/3)), determinant u1 p4 u2 = u2: a Hopf point (HB) at
  p1 = 1 / (3 - 8 exp(-5/3)) = 0.6715938474788317, omega = sqrt(u2) = 0.60478,
  supercritical (docs/zoo_refs.py).

Depth: trivial (0) -> BP -> predator-free (1) -> BP -> coexistence (2): the HB on the
level-2 branch is reported but starts nothing.  The range starts at p1 = 0.1 because the
u1 < 0 half of the predator-free branch tends to p1 = 0 only as u1 -> -infinity.
"""

import math

import casadi as ca

import workbench as wb

E = math.exp(-5.0 / 3.0)


def model():
    u1, u2 = ca.SX.sym("u1"), ca.SX.sym("u2")
    p1, p2, p3, p4 = (ca.SX.sym(n) for n in ("p1", "p2", "p3", "p4"))
    return wb.Model.from_expressions(
        name="zoo-pp2",
        states={"u1": u1, "u2": u2},
        parameters={"p1": (p1, 0.1, {"description": "harvesting quota"}),
                    "p2": (p2, 3.0), "p3": (p3, 5.0), "p4": (p4, 3.0)},
        rhs=[p2 * u1 * (1 - u1) - u1 * u2 - p1 * (1 - ca.exp(-p3 * u1)),
             -u2 + p4 * u1 * u2],
        description="predator-prey with prey harvesting (AUTO-07p demo pp2)",
        reference="AUTO-07p demos/pp2/pp2.f90")


CONTINUE = {"param": "p1", "range": (0.1, 1.0), "x0": [0.0, 0.0]}

REFERENCE = [
    {"kind": "BP", "value": 0.6, "criticality": None,
     "source": "closed form p1 = p2/p3 (trivial branch meets predator-free branch)"},
    {"kind": "BP", "value": (2.0 / 3.0) / (1 - E), "criticality": None,
     "source": "closed form p1 = (2/3)/(1 - exp(-5/3)) (predator-free meets coexistence)"},
    {"kind": "LP", "value": 0.8329293222341567, "criticality": None,
     "source": "closed form: root u1 = 0.41116156075107246 of d/du1 [3 u1 (1-u1) / "
               "(1 - exp(-5 u1))] = 0 (brentq, xtol 1e-16)"},
    {"kind": "HB", "value": 1.0 / (3 - 8 * E), "criticality": "supercritical",
     "source": "closed form p1 = 1/(3 - 8 exp(-5/3)); criticality from l1 "
               "(docs/zoo_refs.py)"},
]
