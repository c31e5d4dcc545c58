"""An inverted pendulum balanced by a reaction wheel under linear state feedback with
a saturating actuator, continued in the rate gain k2 (the controlled mechanical system
of the zoo, the kind this project studies).

    theta'' = a sin(theta) - tau,     Omega' = c tau,
    tau = u_max tanh(u / u_max),      u = k1 theta + k2 theta' + k3 Omega

(theta the pendulum's angle from the upright, Omega the wheel's absolute speed; the
torque scaled by the pendulum's inertia, c the ratio of the pendulum's to the wheel's
inertia: Spong, Corke & Lozano, Automatica 37, 2001, with the wheel's angle dropped
because no feedback acts on it), a = 10, c = 1, k1 = 20, k3 = 0.5, u_max = 8.

Closed form (Routh-Hurwitz): the upright x = 0 is an equilibrium for every gain, the
only one near the range (the others have sin theta = 0 and theta = pi), with the
characteristic polynomial of its linearisation

    lambda^3 + (k2 - c k3) lambda^2 + (k1 - a) lambda + c a k3,

so it is stable where (k2 - c k3)(k1 - a) > c a k3 and has a Hopf point (HB) at
k2 = c k3 k1 / (k1 - a) = 1 with omega^2 = k1 - a = 10 (the product of the roots
gives the third, -c a k3 / omega^2 = -1/2).  The cubic terms of sin and tanh decide
its criticality: l1 = 0.01739 > 0 (docs/zoo_refs.py), subcritical: the unstable cycles
surround the stable upright for k2 > 1, the region of attraction shrinking.

The cycles: shooting (docs/zoo_refs.py, l1 = 0.01739) follows the unstable family from
the Hopf point (first orbit at k2 = 1 + 5e-10) to k2 = 3.03 (72 orbits), its largest multiplier
growing to 459 and its period from 2 pi / sqrt 10 = 1.987 to 5.16: no fold, period doubling,
torus or branch point of cycles in the range.
"""

import math

import casadi as ca

import workbench as wb

A, C, K1, K3, UMAX = 10.0, 1.0, 20.0, 0.5, 8.0


def model():
    th, om, W = ca.SX.sym("theta"), ca.SX.sym("theta_dot"), ca.SX.sym("Omega")
    k2 = ca.SX.sym("k2")
    a, c, k1, k3, umax = (ca.SX.sym(n) for n in ("a", "c", "k1", "k3", "u_max"))
    tau = umax * ca.tanh((k1 * th + k2 * om + k3 * W) / umax)
    return wb.Model.from_expressions(
        name="zoo-reaction-wheel",
        states={"theta": th, "theta_dot": om, "Omega": W},
        parameters={"k2": (k2, 0.5, {"description": "rate gain"}),
                    "a": (a, A), "c": (c, C), "k1": (k1, K1), "k3": (k3, K3),
                    "u_max": (umax, UMAX)},
        rhs=[om, a * ca.sin(th) - tau, c * tau],
        description="reaction-wheel pendulum under saturated linear state feedback",
        reference="Spong, Corke & Lozano 2001")


CONTINUE = {"param": "k2", "range": (0.6, 3.0), "x0": [0.0, 0.0, 0.0]}

REFERENCE = [
    {"kind": "HB", "value": C * K3 * K1 / (K1 - A), "criticality": "subcritical",
     "period": 2 * math.pi / math.sqrt(K1 - A),
     "source": "closed form k2 = c k3 k1/(k1 - a), omega^2 = k1 - a (Routh-Hurwitz); "
               "l1 = 0.01739 > 0 (docs/zoo_refs.py); shooting: no cycle event to k2 = 3"},
]
