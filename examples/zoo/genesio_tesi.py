"""The Genesio-Tesi jerk system, b = 1.1, c = 1, continued in a (a period-doubling
route to chaos as a decreases).

    x' = y,     y' = z,     z' = -c x - b y - a z + x^2

(Genesio & Tesi, Automatica 28, 1992; Sprott, Elegant Chaos, 2010, Sect. 3.?).  The
origin is an equilibrium for every a, with characteristic polynomial
lambda^3 + a lambda^2 + b lambda + c: by Routh-Hurwitz it is stable for a b > c and has a
Hopf point (HB) at a = c/b = 10/11 with omega = sqrt(b) (closed form).  The other
equilibrium (c, 0, 0) has lambda^3 + a lambda^2 + b lambda - c, a real root > 0 for
every a: it is not on the branch through the origin (no fold, no branch point).

The cycles born at the HB (supercritical, l1 = -0.2754, docs/zoo_refs.py; stable for
a < c/b) double their period (PD) and the doubled cycles (level 2) double again, the
start of the cascade that ends in Genesio-Tesi's chaotic attractor at a = 0.44; the two
PD values are from AUTO-07p (these equations as a user file, NTST 150, EPSL 1e-10) and
tight shooting (docs/zoo_refs.py, DOP853 at rtol = atol = 1e-12).  Nothing else on either
family down to a = 0.5.
"""

import math

import casadi as ca

import workbench as wb

B, C = 1.1, 1.0


def model():
    x, y, z = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("z")
    a, b, c = ca.SX.sym("a"), ca.SX.sym("b"), ca.SX.sym("c")
    return wb.Model.from_expressions(
        name="zoo-genesio-tesi",
        states={"x": x, "y": y, "z": z},
        parameters={"a": (a, 1.2, {"description": "damping"}), "b": (b, B), "c": (c, C)},
        rhs=[y, z, -c * x - b * y - a * z + x ** 2],
        description="Genesio-Tesi jerk system",
        reference="Genesio & Tesi 1992")


CONTINUE = {"param": "a", "range": (0.5, 1.2), "x0": [0.0, 0.0, 0.0]}

REFERENCE = [
    {"kind": "HB", "value": C / B, "criticality": "supercritical",
     "period": 2 * math.pi / math.sqrt(B),
     "source": "closed form a = c/b (Routh-Hurwitz), omega = sqrt(b); l1 < 0 "
               "(docs/zoo_refs.py)"},
    {"kind": "PD", "value": 0.553012408328045, "criticality": None,
     "period": 6.0512891153808885,
     "source": "shooting (DOP853 rtol 1e-12, Brent on prod(mu + 1); docs/zoo_refs.py); "
               "AUTO-07p: PD 0.553012, T = 6.05129"},
    {"kind": "PD", "value": 0.503699338792117, "criticality": None,
     "period": 12.0815030407,
     "source": "shooting on the doubled family (level 2; docs/zoo_refs.py); AUTO-07p: "
               "PD 0.503699, T = 12.0815"},
]
