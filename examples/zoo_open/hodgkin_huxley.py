"""The Hodgkin-Huxley squid axon (6.3 degC), continued in the applied current I:
four-dimensional and stiff (gating time constants from 0.1 to 8 ms).

    C V' = I - gNa m^3 h (V - ENa) - gK n^4 (V - EK) - gL (V - EL),
    y'   = alpha_y(V) (1 - y) - beta_y(V) y,     y = m, h, n,

alpha_m = 0.1 (V + 40) / (1 - exp(-(V + 40)/10)), beta_m = 4 exp(-(V + 65)/18),
alpha_h = 0.07 exp(-(V + 65)/20), beta_h = 1 / (1 + exp(-(V + 35)/10)),
alpha_n = 0.01 (V + 55) / (1 - exp(-(V + 55)/10)), beta_n = 0.125 exp(-(V + 65)/80),
C = 1, gNa = 120, gK = 36, gL = 0.3, ENa = 50, EK = -77, EL = -54.387 (Hodgkin &
Huxley, J. Physiol. 117, 1952, in the modern sign convention; Dayan & Abbott,
Theoretical Neuroscience, 2001; Rinzel & Miller, Math. Biosci. 49, 1980, and Guckenheimer
& Labouriau, Bull. Math. Biol. 55, 1993, for its bifurcations).  The rates are written
as a user writes them, with their removable singularities at V = -40 and V = -55.

Closed form of the equilibria: y = y_inf(V) = alpha_y / (alpha_y + beta_y), and I(V)
the total ionic current at V, increasing (one equilibrium per I).  The Hopf points
(HB) are where the Hurwitz determinant of the Jacobian's characteristic polynomial
vanishes on that curve (brentq); omega and l1 from docs/zoo_refs.py (Newton on the Hopf
system); the folds of cycles (LPC) and the period doublings (PD) as in REFERENCE.

References.  HB (closed form: brentq on the Hurwitz determinant a1 a2 a3 - a3^2 - a1^2 a4
of det(lambda - J) along I(V), J by CasADi's AD; I(V) increasing): I = 9.775437995393094
(V = -59.654, omega = 0.586234, l1 = +0.01479, subcritical) and I = 154.52243366580782
(V = -43.058, omega = 1.062922, l1 = -0.004729, supercritical), l1 by Kuznetsov's formula
(docs/zoo_refs.py).  The family from HB1 (decreasing I) folds at 7.8423471202,
doubles its period at 7.845337391 and 7.917777675 between two close folds, folds at
7.9177854943 and 6.2603212745, and ends at HB2.  Folds: AUTO-07p (this file's
equations as a user file, NTST 150 and 300 agree to 1e-10, EPSL = EPSU = 1e-10); the
shooting refinement below gives 7.842347120055 and 7.917785488469.  PD points: AUTO
reports none; single shooting (CVODES at rtol = atol = 1e-12, exact variational
equations; unknowns x0 and I at fixed T, Brent on the multiplier nearest -1) puts them
at I = 7.845337390757155 (T = 17.15852) and 7.917777675174657 (T = 20.68217), and
DOP853 shooting at the first confirms the multipliers (-43.68, -1.000000, 1, 0).  The
doubled family from the first PD runs to the second (a period-doubling bubble) and ends
there.  The workbench's default mesh (40 intervals throughout, mesh error estimates 1e-5 to
8e-5 near the fold) puts the
fold at 6.2603 at 6.260327039, 9.2e-7 from AUTO: a discretisation error (160 intervals
give 6.26032127454), inside the zoo's 1e-6 with little margin.  (Growing the mesh also
where the solved orbit's own error on an equidistributed mesh exceeds mesh_tol gave
6.260321277066, 4.0e-10 from AUTO, but cost ab its fold of cycles next to the
homoclinic orbit: docs/zoo.md, "Issue 22's hidden set"; not adopted.)

OPEN (here, not in the zoo, for want of references at depth 2).  Since this session
``workbench continue`` on its defaults exits 0 in 5.7 s CPU (before: exit 1 after a
120 s time limit, 33.8 s CPU, the doubled family retracing itself between the two PD
points with 40 "LPC" labels; now it ends there, 'pd_end') and reports every point
above to 1e-6 (HB 1.5e-12 and 6.3e-14, LPC 4.3e-11, 2.9e-9 and 9.2e-7, PD 8.2e-10 and
2.8e-9).  On the doubled family (depth 2) it reports PD 7.846481431711 (T = 34.335),
LPC 7.906804133792 (T = 36.406) and LPC 7.855722778259 (T = 39.689), which no second
method has checked yet: the shooting refinement fails there (CVODES "too much work" on
the doubled orbits), AUTO starts no branch at a PD it does not detect, and the scan of
docs/zoo_refs.py from the spiking orbit (``hodgkin_huxley``) is too slow to have reached
them in this session.
"""

import math

import casadi as ca

import workbench as wb

GNA, GK, GL, ENA, EK, EL = 120.0, 36.0, 0.3, 50.0, -77.0, -54.387


def rates(V, exp=ca.exp):
    """(alpha_m, beta_m, alpha_h, beta_h, alpha_n, beta_n) at V."""
    return (0.1 * (V + 40) / (1 - exp(-(V + 40) / 10)), 4 * exp(-(V + 65) / 18),
            0.07 * exp(-(V + 65) / 20), 1 / (1 + exp(-(V + 35) / 10)),
            0.01 * (V + 55) / (1 - exp(-(V + 55) / 10)), 0.125 * exp(-(V + 65) / 80))


def model():
    V, m, h, n = (ca.SX.sym(s) for s in ("V", "m", "h", "n"))
    I = ca.SX.sym("I")  # noqa: E741 (the name of the physics)
    am, bm, ah, bh, an, bn = rates(V)
    return wb.Model.from_expressions(
        name="zoo-hodgkin-huxley",
        states={"V": V, "m": m, "h": h, "n": n},
        parameters={"I": (I, 0.0, {"description": "applied current (uA/cm^2)"})},
        rhs=[I - GNA * m ** 3 * h * (V - ENA) - GK * n ** 4 * (V - EK) - GL * (V - EL),
             am * (1 - m) - bm * m, ah * (1 - h) - bh * h, an * (1 - n) - bn * n],
        description="Hodgkin-Huxley squid axon",
        reference="Hodgkin & Huxley 1952")


CONTINUE = {"param": "I", "range": (0.0, 200.0), "x0": [-65.0, 0.053, 0.596, 0.318]}

_AUTO = "AUTO-07p (user file of these equations, NTST 150 and 300)"
_SHOOT = "single shooting (CVODES rtol 1e-12, Brent on mu = -1 at fixed T; docs/zoo.md)"
#: the level-1 points (the equilibrium branch and the family from HB1); the doubled
#: family's are not checked (see above)
REFERENCE = [
    {"kind": "HB", "value": 9.775437995393094, "criticality": "subcritical",
     "period": 2 * math.pi / 0.5862338131302921,
     "source": "closed form: Hurwitz determinant along I(V) (brentq); l1 = +0.01479"},
    {"kind": "HB", "value": 154.52243366580782, "criticality": "supercritical",
     "period": 2 * math.pi / 1.0629218067603357,
     "source": "closed form: Hurwitz determinant along I(V) (brentq); l1 = -0.004729"},
    {"kind": "LPC", "value": 7.8423471202, "criticality": None, "source": _AUTO},
    {"kind": "LPC", "value": 7.9177854943, "criticality": None, "source": _AUTO},
    {"kind": "LPC", "value": 6.2603212745, "criticality": None, "source": _AUTO},
    {"kind": "PD", "value": 7.845337390757155, "criticality": None, "period": 17.15852,
     "source": _SHOOT},
    {"kind": "PD", "value": 7.917777675174657, "criticality": None, "period": 20.68217,
     "source": _SHOOT},
]
