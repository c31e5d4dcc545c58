"""The genetic toggle switch (symmetric, Hill exponent 2), continued in the synthesis
rate a.

    u' = a / (1 + v^2) - u,     v' = a / (1 + u^2) - v

(Gardner, Cantor & Collins, Nature 403, 2000; Strogatz, Nonlinear Dynamics and Chaos,
2nd ed., Exercise 8.1.14 / Sect. 8.1's symmetric form.)  Closed forms:

* symmetric equilibria u = v, a = u (1 + u^2): one for every a; the Jacobian
  [[-1, -g], [-g, -1]] with g = 2 a u / (1 + u^2)^2 is singular in the antisymmetric
  direction where g = 1, i.e. 2 u^2 / (1 + u^2) = 1: u = 1, a = 2, a pitchfork branch
  point (BP) at a = 2;
* asymmetric equilibria: subtracting the two equations gives (u - v)(1 - u v) = 0, so
  u v = 1 and u + 1/u = a (a > 2), two mirror branches through the BP; their Jacobian
  has trace -2 and determinant 1 - g_u g_v > 0 for a > 2: no fold, no Hopf, no further
  branch point.
* the trace is -2 everywhere: no Hopf point, hence no cycles.

So the only special point in a in [1, 4] is BP a = 2 (met once from the symmetric
branch and once again from each asymmetric branch, reported once).
"""

import casadi as ca

import workbench as wb


def model():
    u, v = ca.SX.sym("u"), ca.SX.sym("v")
    a = ca.SX.sym("a")
    return wb.Model.from_expressions(
        name="zoo-toggle-switch",
        states={"u": u, "v": v},
        parameters={"a": (a, 1.0, {"description": "repressor synthesis rate"})},
        rhs=[a / (1 + v ** 2) - u, a / (1 + u ** 2) - v],
        description="genetic toggle switch (symmetric, n = 2)",
        reference="Gardner, Cantor & Collins 2000; Strogatz, Sect. 8.1")


# a = 1: u (1 + u^2) = 1, u = 0.6823278038280193 (real root of u^3 + u - 1)
CONTINUE = {"param": "a", "range": (1.0, 4.0),
            "x0": [0.6823278038280193, 0.6823278038280193]}

REFERENCE = [
    {"kind": "BP", "value": 2.0, "criticality": None,
     "source": "closed form: g = 2 a u/(1 + u^2)^2 = 1 on u = v, a = u (1 + u^2): u = 1, "
               "a = 2 (pitchfork)"},
]
