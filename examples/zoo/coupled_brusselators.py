"""Two Brusselators coupled by diffusion (a two-cell reaction-diffusion system, the
Turing mechanism), a = 1.5, d1 = 0.05, d2 = 0.5, continued in b.

    x_i' = a - (b + 1) x_i + x_i^2 y_i + d1 (x_j - x_i),
    y_i' = b x_i - x_i^2 y_i + d2 (y_j - y_i),          (i, j) = (1, 2), (2, 1)

(Prigogine & Lefever 1968; Turing 1952; Nicolis & Prigogine, Self-Organization in
Nonequilibrium Systems, 1977, Ch. 7; Strogatz Exercise 8.3.?).  Four-dimensional and
Z2-symmetric (cell exchange).  Closed forms on the homogeneous branch (a, b/a, a, b/a):
the Jacobian splits into the in-phase block J = [[b - 1, a^2], [-b, -a^2]] and the
anti-phase block J - 2 diag(d1, d2):

* in-phase: trace b - 1 - a^2 = 0, a Hopf point (HB) at b = 1 + a^2 = 3.25, omega = a
  (the single Brusselator's, supercritical: l1 < 0, docs/zoo_refs.py);
* anti-phase: determinant (b - 1 - 2 d1)(-a^2 - 2 d2) + b a^2 = 0, a symmetry-breaking
  pitchfork (BP) at b = (1 + 2 d1)(a^2 + 2 d2) / (2 d2) = 3.575 (the Turing point); its
  trace vanishes at b = 1 + a^2 + 2 d1 + 2 d2 = 4.35 where the determinant is already
  negative: a neutral saddle (real eigenvalues +-0.88), no Hopf point.

The two mirror-image Turing branches through the BP (level 1) fold back (LP) at
b = 3.5669047558 and have a Hopf point (HB) at b = 3.5686228459 each (AUTO-07p, these
equations as a user file, EPSL = EPSU = 1e-10; Newton on the Hopf system,
docs/zoo_refs.py: 3.56862284594208, omega = 1.47119, l1 = -18.71, supercritical).
Cycle families from the three Hopf points run to b = 4.5 with no LPC, BPC, PD or NS
(AUTO-07p, NTST 100, ISP = 2).
"""

import math

import casadi as ca

import workbench as wb

A, D1, D2 = 1.5, 0.05, 0.5


def model():
    x1, y1, x2, y2 = (ca.SX.sym(n) for n in ("x1", "y1", "x2", "y2"))
    b, a, d1, d2 = (ca.SX.sym(n) for n in ("b", "a", "d1", "d2"))
    return wb.Model.from_expressions(
        name="zoo-coupled-brusselators",
        states={"x1": x1, "y1": y1, "x2": x2, "y2": y2},
        parameters={"b": (b, 1.5), "a": (a, A), "d1": (d1, D1), "d2": (d2, D2)},
        rhs=[a - (b + 1) * x1 + x1 ** 2 * y1 + d1 * (x2 - x1),
             b * x1 - x1 ** 2 * y1 + d2 * (y2 - y1),
             a - (b + 1) * x2 + x2 ** 2 * y2 + d1 * (x1 - x2),
             b * x2 - x2 ** 2 * y2 + d2 * (y1 - y2)],
        description="two diffusively coupled Brusselators",
        reference="Prigogine & Lefever 1968; Turing 1952")


CONTINUE = {"param": "b", "range": (1.5, 4.5), "x0": [A, 1.5 / A, A, 1.5 / A]}

REFERENCE = [
    {"kind": "HB", "value": 1 + A ** 2, "criticality": "supercritical",
     "period": 2 * math.pi / A,
     "source": "closed form b = 1 + a^2, omega = a (in-phase block); l1 < 0 "
               "(docs/zoo_refs.py)"},
    {"kind": "BP", "value": (1 + 2 * D1) * (A ** 2 + 2 * D2) / (2 * D2), "criticality": None,
     "source": "closed form: anti-phase determinant zero, b = (1 + 2 d1)(a^2 + 2 d2)/(2 d2)"},
    {"kind": "LP", "value": 3.5669047558, "criticality": None,
     "source": "AUTO-07p (user file, EPSL 1e-10), Turing branch (x1 > x2)"},
    {"kind": "LP", "value": 3.5669047558, "criticality": None,
     "source": "AUTO-07p (user file, EPSL 1e-10), mirror branch (x1 < x2)"},
    {"kind": "HB", "value": 3.56862284594208, "criticality": "supercritical",
     "period": 2 * math.pi / 1.47118608014634,
     "source": "Hopf defining system (Newton, docs/zoo_refs.py), l1 = -18.71, Turing branch; "
               "AUTO-07p 3.5686228459"},
    {"kind": "HB", "value": 3.56862284594208, "criticality": "supercritical",
     "period": 2 * math.pi / 1.47118608014634,
     "source": "Hopf defining system (Newton, docs/zoo_refs.py), l1 = -18.71, mirror branch; "
               "AUTO-07p 3.5686228459"},
]
