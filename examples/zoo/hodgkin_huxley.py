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
system); the folds of cycles (LPC) from AUTO-07p (this file's equations as a user file, NTST 150
and 300 alike, EPSL = EPSU = 1e-10): 7.8423471202 (T = 16.713796806), 7.9177854943
(T = 20.707294114) and 6.2603212745 (T = 19.895240737) on the family from HB1, which
ends at HB2.

OPEN (not in the zoo: ``workbench continue`` on its defaults exits 1, 33.8 s CPU).  The
workbench finds HB 9.77543799540824 (subcritical) and 154.52243366581763
(supercritical; AUTO 9.77544, 154.522), LPC 7.842347119716503 (AUTO: 6e-12 relative)
and 7.917785471721258 (2.9e-9), and two PD between those folds, 7.845337397217409
(T = 17.15852) and 7.917777653051394 (T = 20.68216), which AUTO does not report and no
second method has checked yet (docs/zoo_refs.py's shooting fails at its first orbit,
CVODES "too much work").  The third fold, at I = 6.2603, was located (6.260327039205342)
but dropped, its Jordan pair split to 0.9896 and 1.0105; since this session it is kept
(``continuation._jordan_pair_at_one``), 9.2e-7 relative from AUTO's value, a gap not
yet explained (the fold's location on a spike orbit).  Each PD starts a doubled family
that runs to the other PD, where it meets the double cover of the primary family (a
pitchfork of the doubled-period problem), turns back and retraces itself: 40 "LPC"
labels at 7.845338 and 7.917777 until the branch's 120 s time limit.  A doubled family
that reaches another PD point of its parent should end there, as a family that reaches
a Hopf point does.
"""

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

REFERENCE = []
