"""The Wilson-Cowan model of an excitatory and an inhibitory population, continued in
the excitatory input P (c1 = 16, c2 = 12, c3 = 15, c4 = 3, Q = -2).

    E' = -E + S(c1 E - c2 I + P),     I' = -I + S(c3 E - c4 I + Q),
    S(u) = 1 / (1 + exp(-u))

(Wilson & Cowan, Biophys. J. 12, 1972; Borisyuk & Kirillov, Biol. Cybern. 66, 1992, for
its bifurcation diagram in (P, Q); Ermentrout & Terman 2010, Sect. 11).  Closed form of
the equilibria: for given E the second equation fixes I (I - S(c3 E - c4 I + Q) is
increasing in I: brentq), and then P(E) = ln(E / (1 - E)) - c1 E + c2 I: an S-shaped
curve with folds (LP) where P'(E) = 0 and a Hopf point (HB) where the trace of the
Jacobian [[-1 + c1 s_E, -c2 s_E], [c3 s_I, -1 - c4 s_I]] (s = S (1 - S) at the
equilibrium, i.e. E (1 - E) and I (1 - I)) vanishes with a positive determinant (brentq;
the other zero of the trace, P = 0.1019, has det < 0: a neutral saddle, no HB).  The
range starts on the lower branch, P = -1.5.

References: LP 3.285061401452083 (E = 0.46799) and LP -0.2957758803212638 (E = 0.93291),
brentq on the exact P'(E) = 1/(E (1 - E)) - c1 + c2 c3 s_I / (1 + c4 s_I); HB
0.8752127496803253 (E = 0.22023, omega = 2.156187, l1 = -2.837, supercritical,
docs/zoo_refs.py).  Shooting (docs/zoo_refs.py) follows the stable cycles from the Hopf
point: a fold (LPC) at P = 1.07690389323801 (T = 4.55379982019), after which the
unstable cycles run down to the homoclinic orbit of the middle (saddle) equilibrium at
P = 1.0517372 (period past 10 times the first), the parameter approaching it
monotonically: nothing else.
"""

import math

import casadi as ca

import workbench as wb

C1, C2, C3, C4, Q = 16.0, 12.0, 15.0, 3.0, -2.0


def model():
    E, I = ca.SX.sym("E"), ca.SX.sym("I")  # noqa: E741 (the name of the population)
    P, q = ca.SX.sym("P"), ca.SX.sym("Q")
    c = {n: ca.SX.sym(n) for n in ("c1", "c2", "c3", "c4")}

    def S(u):
        return 1 / (1 + ca.exp(-u))
    return wb.Model.from_expressions(
        name="zoo-wilson-cowan",
        states={"E": E, "I": I},
        parameters={"P": (P, -1.5, {"description": "excitatory input"}), "Q": (q, Q),
                    "c1": (c["c1"], C1), "c2": (c["c2"], C2), "c3": (c["c3"], C3),
                    "c4": (c["c4"], C4)},
        rhs=[-E + S(c["c1"] * E - c["c2"] * I + P), -I + S(c["c3"] * E - c["c4"] * I + q)],
        description="Wilson-Cowan excitatory-inhibitory populations",
        reference="Wilson & Cowan 1972; Borisyuk & Kirillov 1992")


CONTINUE = {"param": "P", "range": (-1.5, 4.5),
            "x0": [0.07079510042390692, 0.18393842377576744]}

REFERENCE = [
    {"kind": "HB", "value": 0.8752127496803253, "criticality": "supercritical",
     "period": 2 * math.pi / 2.15618725193703,
     "source": "closed form: trace = 0 on the equilibrium curve P(E) (brentq), det > 0; "
               "l1 = -2.837 (docs/zoo_refs.py)"},
    {"kind": "LP", "value": 3.285061401452083, "criticality": None,
     "source": "closed form: P'(E) = 0 (brentq)"},
    {"kind": "LP", "value": -0.2957758803212638, "criticality": None,
     "source": "closed form: P'(E) = 0 (brentq)"},
    {"kind": "LPC", "value": 1.07690389323801, "criticality": None,
     "period": 4.55379982019,
     "source": "shooting (DOP853 rtol 1e-12, Brent on the tangent's P component; "
               "docs/zoo_refs.py)"},
]
