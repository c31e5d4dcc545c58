"""The Lorenz system (AUTO-07p demo 'lor'), sigma = 10, beta = 8/3, continued in rho.

    x' = sigma (y - x),   y' = rho x - y - x z,   z' = x y - beta z.

* the origin is an equilibrium for every rho; its Jacobian has the eigenvalue -beta and
  the roots of l^2 + (sigma + 1) l + sigma (1 - rho): a pitchfork branch point (BP) at
  rho = 1;
* the other branch C+- = (+-sqrt(beta (rho - 1)), +-sqrt(beta (rho - 1)), rho - 1)
  (both senses of the branch through the BP) has characteristic polynomial
  l^3 + (sigma + beta + 1) l^2 + beta (sigma + rho) l + 2 sigma beta (rho - 1), so a Hopf
  point (HB) on each of C+ and C- at

      rho = sigma (sigma + beta + 3) / (sigma - beta - 1) = 470/19 = 24.736842105263158,
      omega^2 = beta (sigma + rho) = 1760/19,

  subcritical (l1 > 0: the cycles exist below it, Sparrow 1982; docs/zoo_refs.py);
* the two families of unstable cycles run down in rho and end at the homoclinic
  explosion rho = 13.9265... (period growing without bound), which is a branch end,
  not a special point; shooting (docs/zoo_refs.py) finds no LPC, PD, BPC or NS on them.

Depth: EQ (origin, level 0) -> BP -> C+ and C- (level 1) -> HB -> cycles (level 2).
"""

import math

import casadi as ca

import workbench as wb

SIGMA, BETA = 10.0, 8.0 / 3.0
RHO_H = SIGMA * (SIGMA + BETA + 3) / (SIGMA - BETA - 1)


def model():
    x, y, z = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("z")
    rho, sigma, beta = ca.SX.sym("rho"), ca.SX.sym("sigma"), ca.SX.sym("beta")
    return wb.Model.from_expressions(
        name="zoo-lorenz",
        states={"x": x, "y": y, "z": z},
        parameters={"rho": (rho, 0.0), "sigma": (sigma, SIGMA), "beta": (beta, BETA)},
        rhs=[sigma * (y - x), rho * x - y - x * z, x * y - beta * z],
        description="Lorenz system",
        reference="Lorenz 1963; AUTO-07p demo 'lor'; Sparrow 1982")


CONTINUE = {"param": "rho", "range": (0.0, 30.0), "x0": [0.0, 0.0, 0.0]}

REFERENCE = [
    {"kind": "BP", "value": 1.0, "criticality": None,
     "source": "closed form: det J(0) = sigma beta (1 - rho)"},
    {"kind": "HB", "value": RHO_H, "criticality": "subcritical",
     "period": 2 * math.pi / math.sqrt(BETA * (SIGMA + RHO_H)),
     "source": "closed form rho = sigma (sigma + beta + 3) / (sigma - beta - 1), on C+"},
    {"kind": "HB", "value": RHO_H, "criticality": "subcritical",
     "period": 2 * math.pi / math.sqrt(BETA * (SIGMA + RHO_H)),
     "source": "closed form, on C- (the symmetric image)"},
]
