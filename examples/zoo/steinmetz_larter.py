"""The Steinmetz-Larter model of the peroxidase-oxidase reaction, continued in k7
(the O2 inflow rate).

    A' = -k1 A B X - k3 A B Y + k7 - k_7 A,
    B' = -k1 A B X - k3 A B Y + k8,
    X' =  k1 A B X - 2 k2 X^2 + 2 k3 A B Y - k4 X + k6,
    Y' = -k3 A B Y + 2 k2 X^2 - k5 Y,

k1 = 0.1631021, k2 = 1250, k3 = 0.046875, k4 = 20, k5 = 1.104, k6 = 0.001,
k_7 = 0.1175, k8 = 0.5 (Steinmetz & Larter, J. Chem. Phys. 94, 1991; MATCONT's
tutorial "continuation of limit cycles", Govaerts & Kuznetsov).  Stiff (an eigenvalue
-92 next to -0.04) and four-dimensional.

Equilibria: subtracting the first two equations, A = (k7 - k8)/k_7, and the rest fixes
X, Y and the product A B (X = 0.01524586, Y = 0.17761127, independent of k7): one
equilibrium per k7, no fold.  AUTO-07p (these equations as a user file, NTST 150,
EPSL = EPSU = 1e-10): a Hopf point (HB) at k7 = 0.71247537258 (Newton on the Hopf
system, docs/zoo_refs.py: 0.7124753725759142, omega = 0.58675, l1 = -0.04042,
supercritical); its cycles have two
torus bifurcations (NS) at k7 = 0.71643356438 (T = 10.9121) and k7 = 0.81856588528
(T = 14.7224), and nothing else up to k7 = 2 (T = 19.01 there).
"""

import math

import casadi as ca

import workbench as wb

K = {"k1": 0.1631021, "k2": 1250.0, "k3": 0.046875, "k4": 20.0, "k5": 1.104,
     "k6": 0.001, "km7": 0.1175, "k8": 0.5}


def model():
    A, B, X, Y = (ca.SX.sym(n) for n in "ABXY")
    k7 = ca.SX.sym("k7")
    ks = {n: ca.SX.sym(n) for n in K}
    r1 = ks["k1"] * A * B * X
    r3 = ks["k3"] * A * B * Y
    return wb.Model.from_expressions(
        name="zoo-steinmetz-larter",
        states={"A": A, "B": B, "X": X, "Y": Y},
        parameters={"k7": (k7, 0.6, {"description": "O2 inflow"}),
                    **{n: (ks[n], v) for n, v in K.items()}},
        rhs=[-r1 - r3 + k7 - ks["km7"] * A, -r1 - r3 + ks["k8"],
             r1 - 2 * ks["k2"] * X ** 2 + 2 * r3 - ks["k4"] * X + ks["k6"],
             -r3 + 2 * ks["k2"] * X ** 2 - ks["k5"] * Y],
        description="Steinmetz-Larter peroxidase-oxidase model",
        reference="Steinmetz & Larter 1991; MATCONT tutorial")


CONTINUE = {"param": "k7", "range": (0.6, 2.0),
            "x0": [(0.6 - 0.5) / 0.1175, 54.33697104, 0.01524586, 0.17761127]}

REFERENCE = [
    {"kind": "HB", "value": 0.7124753725759142, "criticality": "supercritical",
     "period": 2 * math.pi / 0.586752273570203,
     "source": "Hopf defining system (Newton, docs/zoo_refs.py), l1 = -0.04042; "
               "AUTO-07p 0.71247537258"},
    {"kind": "NS", "value": 0.71643356438, "criticality": None,
     "source": "AUTO-07p (user file, NTST 150, EPSL 1e-10; T = 10.912126878)"},
    {"kind": "NS", "value": 0.81856588528, "criticality": None,
     "source": "AUTO-07p (user file, NTST 150, EPSL 1e-10; T = 14.722445722)"},
]
