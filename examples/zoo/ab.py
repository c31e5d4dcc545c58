"""AUTO-07p demo 'ab': the first-order exothermic reaction A -> B in a CSTR, B = 18,
beta = 3, continued in the Damkoehler number D.

    u1' = -u1 + D (1 - u1) exp(u2),
    u2' = -u2 + D B (1 - u1) exp(u2) - beta u2          (AUTO's ab.f90, PAR = D, B, beta)

Closed forms (k = (1 + beta) / B = 2/9): on the equilibrium curve u1 = k u2 and
D(u2) = k u2 exp(-u2) / (1 - k u2).

* folds (LP), d ln D / d u2 = 0  <=>  k u2^2 - u2 + 1 = 0: u2 = (1 +- sqrt(1 - 4k)) / (2k)
  = 3/2 and 3, so D = exp(-3/2) / 2 = 0.11156508007421492 and D = 2 exp(-3)
  = 0.09957413673572789;
* Hopf points (HB), trace -2 - beta - k u2 / (1 - k u2) + (1 + beta) u2 = 0  <=>
  8 u2^2 - 44 u2 + 45 = 0: u2 = (11 -+ sqrt 31) / 4, D = 0.1111534841898642 and
  D = 0.1838346079859872 (omega^2 = det J = 0.2967 and 33.70).

The lower Hopf point's (subcritical) unstable cycles end at a homoclinic orbit to the
middle (saddle) equilibrium near D = 0.110829 (AUTO: period 200 there); the upper one's
(supercritical) stable cycles run down to a homoclinic orbit at D = 0.11011357816 (AUTO,
NTST 150, EPSL 1e-10: D constant to 1e-10 from period 20 to 200).  There the saddle
quantity (trace at the saddle, u2 = 1.8103) is +1.568 > 0, so the loop repels from inside
and the cycles next to it are unstable (Andronov-Leontovich): the stable family must
fold (LPC) before it reaches the loop, at a D equal to the homoclinic value to the
precision of any method (AUTO on the demo's constants reports this LP at D = 0.110114,
period 17.5).  On the lower family the saddle quantity is +1.240 > 0 and its cycles are
unstable from birth: no fold.  Single shooting (docs/zoo_refs.py) follows the lower
family to D = 0.1108420 (period 21.6, multiplier 1.1e5) and the upper one to
D = 0.1531 (period 2.7) with no event.

AUTO-07p's own run of this demo (NTST 50, EPSL 1e-7) gives LP 0.11156507078,
0.099574120140 and HB 0.11115349697, 0.18383291854 (up to 9e-6 relative from the closed
forms).
"""

import math

import casadi as ca

import workbench as wb

B, BETA = 18.0, 3.0
K = (1 + BETA) / B


def d_of(u2):
    """D on the equilibrium curve, parametrised by u2."""
    return K * u2 * math.exp(-u2) / (1 - K * u2)


def model():
    u1, u2 = ca.SX.sym("u1"), ca.SX.sym("u2")
    d, b, beta = ca.SX.sym("D"), ca.SX.sym("B"), ca.SX.sym("beta")
    e = ca.exp(u2)
    return wb.Model.from_expressions(
        name="zoo-ab",
        states={"u1": u1, "u2": u2},
        parameters={"D": (d, 0.0, {"description": "Damkoehler number"}),
                    "B": (b, B), "beta": (beta, BETA)},
        rhs=[-u1 + d * (1 - u1) * e, -u2 + d * b * (1 - u1) * e - beta * u2],
        description="A -> B reaction in a CSTR (AUTO-07p demo ab)",
        reference="AUTO-07p demos/ab/ab.f90; Uppal, Ray & Poore 1974")


CONTINUE = {"param": "D", "range": (0.0, 0.25), "x0": [0.0, 0.0]}

REFERENCE = [
    {"kind": "HB", "value": d_of((11 - math.sqrt(31)) / 4), "criticality": "subcritical",
     "source": "closed form u2 = (11 - sqrt 31)/4; l1 = 13.45 (docs/zoo_refs.py)"},
    {"kind": "LP", "value": math.exp(-1.5) / 2, "criticality": None,
     "source": "closed form u2 = 3/2, D = exp(-3/2)/2"},
    {"kind": "LP", "value": 2 * math.exp(-3), "criticality": None,
     "source": "closed form u2 = 3, D = 2 exp(-3)"},
    {"kind": "HB", "value": d_of((11 + math.sqrt(31)) / 4), "criticality": "supercritical",
     "source": "closed form u2 = (11 + sqrt 31)/4; l1 = -0.4135 (docs/zoo_refs.py)"},
    {"kind": "LPC", "value": 0.11011357816, "criticality": None,
     "source": "AUTO-07p (NTST 150, EPSL 1e-10): the upper family's homoclinic value, which "
               "its fold equals to 1e-10; the fold is required by the saddle quantity "
               "+1.568 > 0 (docstring)"},
]
