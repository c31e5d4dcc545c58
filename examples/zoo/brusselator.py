"""The Brusselator, a = 1.5, continued in b.

    x' = a - (b + 1) x + x^2 y,     y' = b x - x^2 y.

The only equilibrium is (a, b/a) with Jacobian [[b - 1, a^2], [-b, -a^2]]: trace
b - 1 - a^2, determinant a^2 > 0, so a Hopf point (HB) at

    b = 1 + a^2 = 3.25,   omega = a = 1.5,

supercritical (l1 < 0; Kuznetsov 2004, Exercise 3.5.?; computed in docs/zoo_refs.py from
the normal-form formula, and the stable cycles exist for b > 1 + a^2 by shooting).  The
system is planar and its limit cycle is unique (Lefever & Nicolis 1971): no LPC, and a
planar system has no PD, NS or BPC.  The range b in [1.5, 4.5] keeps the equilibrium
stable below the HB and the cycles moderate above it.

Strogatz, Nonlinear Dynamics and Chaos, Exercise 7.3.2 / 8.2.x; Seydel, Practical
Bifurcation and Stability Analysis, Example 1.?; AUTO-07p demo 'bru' uses the PDE form.
"""

import casadi as ca

import workbench as wb

A = 1.5


def model():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    a, b = ca.SX.sym("a"), ca.SX.sym("b")
    return wb.Model.from_expressions(
        name="zoo-brusselator",
        states={"x": x, "y": y},
        parameters={"b": (b, 1.5), "a": (a, A)},
        rhs=[a - (b + 1) * x + x ** 2 * y, b * x - x ** 2 * y],
        description="Brusselator",
        reference="Prigogine & Lefever 1968; Strogatz, Sect. 7.3")


CONTINUE = {"param": "b", "range": (1.5, 4.5), "x0": [A, 1.5 / A]}

REFERENCE = [
    {"kind": "HB", "value": 1 + A ** 2, "criticality": "supercritical",
     "period": 2 * 3.141592653589793 / A,
     "source": "closed form b = 1 + a^2, omega = a; criticality: l1 < 0 (docs/zoo_refs.py)"},
]
