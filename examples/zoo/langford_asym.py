"""Langford's torus system with the symmetry-breaking term on (epsilon = 0.1), continued
in lambda; alpha = 0.95, beta = 0.7, omega = 3.5, rho = 0.25 (the equations of
examples/zoo/langford.py; Langford 1985).

On the z-axis epsilon z x^3 vanishes, so the equilibria, their folds (LP) at
lambda = +-(2/3) alpha^(3/2) and the Hopf point (HB) at lambda = beta^3/3 - alpha beta
are those of langford.py in closed form, and so is the Hopf point's l1 (the term is
cubic and acts on z only, which the Hopf point's left eigenvector does not see:
subcritical, l1 = 1.460, docs/zoo_refs.py on langford.py).  The angle still obeys
theta' = omega, so every cycle has period 2 pi / omega; but the cycles are no longer
circles and their torus bifurcation (NS) moves from 1.6113333 to
lambda = 1.5870810781 (AUTO-07p, these equations as a user file, NTST 150,
EPSL = EPSU = 1e-10; its only cycle label up to lambda = 2.5).
"""

import math

import casadi as ca

import workbench as wb

AL, BE, OM, RHO, EPS = 0.95, 0.7, 3.5, 0.25, 0.1


def model():
    x, y, z = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("z")
    lam, al, be, om, rho, eps = (ca.SX.sym(n) for n in ("lam", "alpha", "beta", "omega",
                                                         "rho", "epsilon"))
    return wb.Model.from_expressions(
        name="zoo-langford-asym",
        states={"x": x, "y": y, "z": z},
        parameters={"lam": (lam, -1.0), "alpha": (al, AL), "beta": (be, BE),
                    "omega": (om, OM), "rho": (rho, RHO), "epsilon": (eps, EPS)},
        rhs=[(z - be) * x - om * y, om * x + (z - be) * y,
             lam + al * z - z ** 3 / 3 - (x ** 2 + y ** 2) * (1 + rho * z)
             + eps * z * x ** 3],
        description="Langford torus system (epsilon = 0.1)",
        reference="Langford 1985")


# lambda = -1: the real root z < -sqrt(alpha) of z^3/3 - alpha z = lambda (numpy.roots)
CONTINUE = {"param": "lam", "range": (-1.0, 2.5), "x0": [0.0, 0.0, -2.0729688285751893]}

_LP = 2 / 3 * AL ** 1.5

REFERENCE = [
    {"kind": "LP", "value": -_LP, "criticality": None,
     "source": "closed form lambda = -(2/3) alpha^(3/2) at z = sqrt(alpha)"},
    {"kind": "LP", "value": _LP, "criticality": None,
     "source": "closed form lambda = (2/3) alpha^(3/2) at z = -sqrt(alpha)"},
    {"kind": "HB", "value": BE ** 3 / 3 - AL * BE, "criticality": "subcritical",
     "period": 2 * math.pi / OM,
     "source": "closed form z = beta, lambda = beta^3/3 - alpha beta, omega; l1 as "
               "langford.py (docs/zoo_refs.py)"},
    {"kind": "NS", "value": 1.5870810781, "criticality": None, "period": 2 * math.pi / OM,
     "source": "AUTO-07p (user file, NTST 150, EPSL 1e-10: TR at 1.5870810781, "
               "T = 1.7951958021)"},
]
