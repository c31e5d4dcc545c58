"""Langford's torus system with its rotational symmetry kept (epsilon = 0), continued in
lambda; alpha = 0.95, beta = 0.7, omega = 3.5, rho = 0.25.

    x' = (z - beta) x - omega y,
    y' = omega x + (z - beta) y,
    z' = lambda + alpha z - z^3/3 - (x^2 + y^2)(1 + rho z) + epsilon z x^3

(Langford, in Nonlinear Dynamics and Turbulence, 1985; Kuznetsov, Elements of Applied
Bifurcation Theory, 3rd ed., Sect. 8.5 on the torus born in a fold-Hopf unfolding.)  With
epsilon = 0 the field commutes with rotations about the z-axis, and in (r, theta, z)
it reads r' = (z - beta) r, theta' = omega, z' = lambda + alpha z - z^3/3 - r^2 (1 + rho z):
every special point is in closed form.

* Equilibria (0, 0, z), lambda = z^3/3 - alpha z: folds (LP) at z = -+sqrt(alpha),
  lambda = +-(2/3) alpha^(3/2) = +-0.617293...; the Jacobian is block diagonal,
  (z - beta) +- i omega and alpha - z^2, so one Hopf point (HB) at z = beta (on the
  middle branch): lambda = beta^3/3 - alpha beta = -0.5506666..., omega = 3.5; the
  cycles exist for lambda above it where the xy-plane is attracting, so subcritical
  (l1 > 0, docs/zoo_refs.py).
* Cycles: z = beta, r^2 = (lambda + alpha beta - beta^3/3)/(1 + rho beta), period
  2 pi / omega = 1.7951958 for every orbit.  Their non-trivial multipliers are
  exp(T mu), mu the eigenvalues of [[0, r], [-2 r (1 + rho beta), alpha - beta^2 -
  rho r^2]]: determinant 2 r^2 (1 + rho beta) > 0, so no multiplier +1 or -1 (no LPC,
  BPC, PD), and |mu_1 mu_2| = 1 exactly where the trace vanishes, r^2 = (alpha -
  beta^2)/rho = 1.84: a Neimark-Sacker point (NS, the torus) at lambda = 1.84 (1 + rho
  beta) - alpha beta + beta^3/3 = 1.6113333..., multipliers exp(+-i T sqrt(4.324)) (angle
  3.733 rad, no strong resonance).
"""

import math

import casadi as ca

import workbench as wb

AL, BE, OM, RHO = 0.95, 0.7, 3.5, 0.25


def model():
    x, y, z = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("z")
    lam, al, be, om, rho, eps = (ca.SX.sym(n) for n in ("lam", "alpha", "beta", "omega",
                                                         "rho", "epsilon"))
    return wb.Model.from_expressions(
        name="zoo-langford",
        states={"x": x, "y": y, "z": z},
        parameters={"lam": (lam, -1.0), "alpha": (al, AL), "beta": (be, BE),
                    "omega": (om, OM), "rho": (rho, RHO), "epsilon": (eps, 0.0)},
        rhs=[(z - be) * x - om * y, om * x + (z - be) * y,
             lam + al * z - z ** 3 / 3 - (x ** 2 + y ** 2) * (1 + rho * z)
             + eps * z * x ** 3],
        description="Langford torus system (epsilon = 0)",
        reference="Langford 1985")


def _z0(lam):
    # the real root z < -sqrt(alpha) of z^3/3 - alpha z = lam (lam < -(2/3) alpha^1.5)
    import numpy as np
    r = np.roots([1 / 3, 0, -AL, -lam])
    return float(min(r.real[abs(r.imag) < 1e-12]))


CONTINUE = {"param": "lam", "range": (-1.0, 2.5), "x0": [0.0, 0.0, _z0(-1.0)]}

_LP = 2 / 3 * AL ** 1.5
_R2 = (AL - BE ** 2) / RHO

REFERENCE = [
    {"kind": "LP", "value": -_LP, "criticality": None,
     "source": "closed form lambda = -(2/3) alpha^(3/2) at z = sqrt(alpha)"},
    {"kind": "LP", "value": _LP, "criticality": None,
     "source": "closed form lambda = (2/3) alpha^(3/2) at z = -sqrt(alpha)"},
    {"kind": "HB", "value": BE ** 3 / 3 - AL * BE, "criticality": "subcritical",
     "period": 2 * math.pi / OM,
     "source": "closed form z = beta, lambda = beta^3/3 - alpha beta, omega; l1 > 0 "
               "(docs/zoo_refs.py)"},
    {"kind": "NS", "value": _R2 * (1 + RHO * BE) - AL * BE + BE ** 3 / 3,
     "criticality": None, "period": 2 * math.pi / OM,
     "source": "closed form: trace of the (r, z) Jacobian on the cycle z = beta vanishes "
               "at r^2 = (alpha - beta^2)/rho"},
]
