"""The Oregonator (Belousov-Zhabotinsky reaction) in Tyson's two-variable reduction,
continued in the stoichiometric factor f: stiff (epsilon = 0.04), with relaxation
oscillations between two Hopf points.

    epsilon x' = x (1 - x) - f z (x - q) / (x + q),     z' = x - z

(Field & Noyes, J. Chem. Phys. 60, 1974; Tyson & Fife, J. Chem. Phys. 73, 1980; Murray,
Mathematical Biology I, 3rd ed., Sect. 8.?), epsilon = 0.04, q = 0.0008.  Closed forms:
the equilibrium has z = x and x^2 - (1 - q - f) x - q (1 + f) = 0, its positive root
x = ((1 - q - f) + sqrt((1 - q - f)^2 + 4 q (1 + f))) / 2, one per f (no fold, no
branch point); the Jacobian

    [[(1 - 2 x - 2 q f x / (x + q)^2) / epsilon, -f (x - q) / ((x + q) epsilon)],
     [1, -1]]

has a positive determinant, and its trace vanishes twice (brentq): Hopf points (HB) at
f = 0.5226119872771534 (omega^2 = 12.0217) and f = 2.338040179520905 (omega^2 = 23.9502);
The cycles between them: see below.

OPEN (not in the zoo: ``workbench continue`` on its defaults exits 1).  Both cycle
families run into a canard explosion, at f = 0.51254265 from the first Hopf point and
at f = 2.2937973 from the second: the period changes (10.6 to 10.3, 8.8 to 6.2) while f
stays constant to 1e-9, the orbits follow the repelling slow manifold and the
non-trivial multiplier reaches 1e17 (1e34 at ntst = 160), and every step fails down to
ds_min (status step_failed; the corrector does not converge in 15 iterations).  AUTO-07p
(this file's equations as a user file, NTST 150, EPSL 1e-10, DSMAX 0.05) does no better
on the first family: 3000 steps at f = 0.512543, 350 "LP" labels there, the period
only down to 7.38; on the second it passes the explosion (period 8.8 to 8.1, 9 "LP"
labels at f = 2.29380) and ends at its step budget at f = 0.725.  The workbench's two
Hopf points agree with the closed form to 2e-16 and 3.2e-11; its criticality of the first
(subcritical) and second (supercritical) is not yet checked by docs/zoo_refs.py, hence
``criticality: None`` below.
"""

import math

import casadi as ca

import workbench as wb

EPS, Q = 0.04, 0.0008


def model():
    x, z = ca.SX.sym("x"), ca.SX.sym("z")
    f, eps, q = ca.SX.sym("f"), ca.SX.sym("epsilon"), ca.SX.sym("q")
    return wb.Model.from_expressions(
        name="zoo-oregonator",
        states={"x": x, "z": z},
        parameters={"f": (f, 0.3, {"description": "stoichiometric factor"}),
                    "epsilon": (eps, EPS), "q": (q, Q)},
        rhs=[(x * (1 - x) - f * z * (x - q) / (x + q)) / eps, x - z],
        description="Oregonator (Tyson's two-variable reduction)",
        reference="Field & Noyes 1974; Tyson & Fife 1980")


_X0 = 0.7006842633898592    # the closed form at f = 0.3
CONTINUE = {"param": "f", "range": (0.3, 3.0), "x0": [_X0, _X0]}

REFERENCE = [
    {"kind": "HB", "value": 0.5226119872771534, "criticality": None,
     "period": 2 * math.pi / math.sqrt(12.02174235861594),
     "source": "closed form: trace = 0 on the equilibrium curve (brentq), det > 0"},
    {"kind": "HB", "value": 2.338040179520905, "criticality": None,
     "period": 2 * math.pi / math.sqrt(23.950209412217124),
     "source": "closed form: trace = 0 on the equilibrium curve (brentq), det > 0"},
]
