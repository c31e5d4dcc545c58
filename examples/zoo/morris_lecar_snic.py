"""The Morris-Lecar neuron in Rinzel & Ermentrout's SNIC (class I) regime, continued in
the applied current I: a family of cycles that ends at a saddle-node on an invariant
circle (period without bound).

    C V' = I - gL (V - VL) - gCa m_inf(V) (V - VCa) - gK w (V - VK),
    w'   = phi (w_inf(V) - w) / tau_w(V),

as examples/zoo/morris_lecar.py but gCa = 4, V3 = 12, V4 = 17.4, phi = 1/15 (Rinzel &
Ermentrout 1989; Ermentrout & Terman, Mathematical Foundations of Neuroscience, 2010,
Sect. 3.?; MATCONT's Morris-Lecar tutorial continues the same homoclinic/SNIC end).

Closed form of the equilibria: w = w_inf(V), I(V) as in morris_lecar.py, now S-shaped:
folds (LP) where I'(V) = 0, V = -29.389777405484395, I = 39.96315309274536 and
V = -4.048517787942299, I = -9.949039322623122 (brentq, xtol 1e-15); the trace of the
Jacobian vanishes at V = 8.341593796955692, I = 97.78788896402432 with determinant
0.0636 > 0, a Hopf point (HB), subcritical (l1 > 0, docs/zoo_refs.py), and at
V = -23.56, I = 36.67 with determinant -0.0062 < 0: a neutral saddle, no Hopf point.

The cycles born at the HB fold once (LPC) at I = 116.109537168783 (T = 37.1593609574,
shooting, docs/zoo_refs.py; AUTO-07p 116.10953717) and then run down to the SNIC at the
fold I = 39.96315 (AUTO-07p, these equations as a user file, NTST 150,
EPSL = EPSU = 1e-10: period 1000 at I = 39.9959); nothing else.  The
range starts at I = -20 so that the branch from the lower state passes both folds.
"""

import math

import casadi as ca

import workbench as wb


def model():
    V, w = ca.SX.sym("V"), ca.SX.sym("w")
    I = ca.SX.sym("I")  # noqa: E741 (the name of the physics)
    m_inf = 0.5 * (1 + ca.tanh((V + 1.2) / 18))
    w_inf = 0.5 * (1 + ca.tanh((V - 12) / 17.4))
    tau = 1 / ca.cosh((V - 12) / 34.8)
    return wb.Model.from_expressions(
        name="zoo-morris-lecar-snic",
        states={"V": V, "w": w},
        parameters={"I": (I, -20.0, {"description": "applied current"})},
        rhs=[(I - 2 * (V + 60) - 4 * m_inf * (V - 120) - 8 * w * (V + 84)) / 20,
             (w_inf - w) / tau / 15],
        description="Morris-Lecar neuron (SNIC regime)",
        reference="Morris & Lecar 1981; Rinzel & Ermentrout 1989")


# I = -20: brentq on I(V) = -20 on the lower branch
CONTINUE = {"param": "I", "range": (-20.0, 150.0),
            "x0": [-69.81934497591025, 8.234401690593307e-05]}

REFERENCE = [
    {"kind": "LP", "value": -9.949039322623122, "criticality": None,
     "source": "closed form: I'(V) = 0 on the equilibrium curve (brentq); AUTO-07p "
               "-9.9490393226"},
    {"kind": "LP", "value": 39.96315309274536, "criticality": None,
     "source": "closed form: I'(V) = 0 on the equilibrium curve (brentq); AUTO-07p "
               "39.963153093"},
    {"kind": "HB", "value": 97.78788896402432, "criticality": "subcritical",
     "period": 2 * math.pi / math.sqrt(0.06360254946487032),
     "source": "closed form: trace = 0 on the equilibrium curve (brentq), det > 0; "
               "l1 > 0 (docs/zoo_refs.py); AUTO-07p 97.787889964"},
    {"kind": "LPC", "value": 116.109537168783, "criticality": None,
     "period": 37.1593609574,
     "source": "shooting (docs/zoo_refs.py: Brent on the tangent's parameter component, "
               "DOP853 rtol 1e-12); AUTO-07p 116.10953717, T = 37.159360971"},
]
