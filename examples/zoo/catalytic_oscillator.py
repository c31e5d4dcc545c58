"""Bykov's catalytic oscillator (the MATCONT tutorial's equilibrium example), continued
in q2.

    x' = 2 q1 z^2 - 2 q5 x^2 - q3 x y,
    y' = q2 z - q6 y - q3 x y,
    s' = q4 z - k q4 s,              z = 1 - x - y - s,

q1 = 2.5, q3 = 10, q4 = 0.0675, q5 = 1, q6 = 0.1, k = 0.4 (Bykov, Yablonskii & Kim
1978; Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., Example 8.? / Sect.
10.?; MATCONT's tutorial starts at q2 = 2.4).  Four special points of the equilibria
within 0.012 of each other in q2, and a cycle family near a homoclinic orbit (periods
near 300): a test of step control and of the branch ends.

AUTO-07p (these equations as a user file, NTST 100, EPSL = EPSU = 1e-10, DSMAX 0.02):
on the S-shaped equilibrium curve two folds (LP) at q2 = 1.0420485054 and
q2 = 1.0522002879 and two Hopf points (HB) at q2 = 1.0515574625 and q2 = 1.0409915695,
both subcritical (Newton on the Hopf system, docs/zoo_refs.py: 1.05155746245773 and
1.040991569532616, l1 = 210.9 and 73.28); one family of cycles (NTST 150) joins the
two Hopf points with two folds (LPC) at q2 = 1.0536102808 (T = 293.53) and
q2 = 1.0391629654 (T = 298.61), and nothing else (AUTO then runs back along the same
family and repeats the first fold).
"""

import math

import casadi as ca

import workbench as wb


def model():
    x, y, s = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("s")
    q = {n: ca.SX.sym(n) for n in ("q1", "q2", "q3", "q4", "q5", "q6", "k")}
    z = 1 - x - y - s
    return wb.Model.from_expressions(
        name="zoo-catalytic-oscillator",
        states={"x": x, "y": y, "s": s},
        parameters={"q2": (q["q2"], 0.5), "q1": (q["q1"], 2.5), "q3": (q["q3"], 10.0),
                    "q4": (q["q4"], 0.0675), "q5": (q["q5"], 1.0), "q6": (q["q6"], 0.1),
                    "k": (q["k"], 0.4)},
        rhs=[2 * q["q1"] * z ** 2 - 2 * q["q5"] * x ** 2 - q["q3"] * x * y,
             q["q2"] * z - q["q6"] * y - q["q3"] * x * y,
             q["q4"] * z - q["k"] * q["q4"] * s],
        description="Bykov's catalytic oscillator",
        reference="Bykov, Yablonskii & Kim 1978; MATCONT tutorial")


# q2 = 0.5: Newton (scipy fsolve) from AUTO's point there
CONTINUE = {"param": "q2", "range": (0.5, 2.4),
            "x0": [0.2378625818940419, 0.04153251255178085, 0.5147177896815552]}

_AUTO = "AUTO-07p (user file, EPSL = EPSU = 1e-10)"
REFERENCE = [
    {"kind": "LP", "value": 1.0420485054, "criticality": None, "source": _AUTO},
    {"kind": "LP", "value": 1.0522002879, "criticality": None, "source": _AUTO},
    {"kind": "HB", "value": 1.05155746245773, "criticality": "subcritical",
     "period": 2 * math.pi / 0.0507403448967864,
     "source": "Hopf defining system (Newton, docs/zoo_refs.py), l1 = 210.9; "
               "AUTO-07p 1.0515574625"},
    {"kind": "HB", "value": 1.040991569532616, "criticality": "subcritical",
     "period": 2 * math.pi / 0.0591061479357754,
     "source": "Hopf defining system (Newton, docs/zoo_refs.py), l1 = 73.28; "
               "AUTO-07p 1.0409915695"},
    {"kind": "LPC", "value": 1.0536102808, "criticality": None,
     "source": _AUTO + ", NTST 150 (T = 293.53)"},
    {"kind": "LPC", "value": 1.0391629654, "criticality": None,
     "source": _AUTO + ", NTST 150 (T = 298.61)"},
]
