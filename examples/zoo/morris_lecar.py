"""The Morris-Lecar neuron in Rinzel & Ermentrout's Hopf (class II) regime, continued
in the applied current I.

    C V' = I - gL (V - VL) - gCa m_inf(V) (V - VCa) - gK w (V - VK),
    w'   = phi (w_inf(V) - w) / tau_w(V),
    m_inf = (1 + tanh((V - V1)/V2))/2,  w_inf = (1 + tanh((V - V3)/V4))/2,
    tau_w = 1 / cosh((V - V3)/(2 V4)),

C = 20, gL = 2, VL = -60, gCa = 4.4, VCa = 120, gK = 8, VK = -84, V1 = -1.2, V2 = 18,
V3 = 2, V4 = 30, phi = 0.04 (Morris & Lecar 1981; Rinzel & Ermentrout, in Methods in
Neuronal Modeling, 1989, Fig. 7.?; MATCONT's Morris-Lecar tutorial; Ermentrout,
Simulating, Analyzing and Animating Dynamical Systems, 2002).  States of very different
sizes (V in mV, w in [0, 1]) and a slow-fast cycle: a test of scaling.

Closed form of the equilibria: w = w_inf(V) and
I(V) = gL (V - VL) + gCa m_inf(V) (V - VCa) + gK w_inf(V) (V - VK), increasing in V here
(one equilibrium per I, no fold).  The Hopf points (HB) are the roots of the trace of
the Jacobian along that curve (brentq, xtol 1e-15): V = -25.270104879582682,
I = 93.85761837372544, omega = 0.0797798 and V = 7.800663866971201, I = 212.0188161003744,
omega = 0.1486022; both subcritical (l1 > 0, docs/zoo_refs.py).  One family of cycles
joins them and folds twice (LPC), at I = 88.293250543 (T = 135.386) and
I = 216.89980139 (T = 77.9291): AUTO-07p (these equations as a user file, NTST 150,
EPSL = EPSU = 1e-10; the periods there are not references: at a fold the period moves
at first order in the arclength, the parameter at second, and the workbench and AUTO
differ by 8e-7 in T).  AUTO's runs agree with the Hopf values to 1e-10; single shooting
(docs/zoo_refs.py) confirms l1 and follows the family towards the first fold.  A
planar system has no PD, NS or BPC.
"""

import math

import casadi as ca

import workbench as wb


def model():
    V, w = ca.SX.sym("V"), ca.SX.sym("w")
    I = ca.SX.sym("I")  # noqa: E741 (the name of the physics)
    m_inf = 0.5 * (1 + ca.tanh((V + 1.2) / 18))
    w_inf = 0.5 * (1 + ca.tanh((V - 2) / 30))
    tau = 1 / ca.cosh((V - 2) / 60)
    return wb.Model.from_expressions(
        name="zoo-morris-lecar",
        states={"V": V, "w": w},
        parameters={"I": (I, 60.0, {"description": "applied current"})},
        rhs=[(I - 2 * (V + 60) - 4.4 * m_inf * (V - 120) - 8 * w * (V + 84)) / 20,
             0.04 * (w_inf - w) / tau],
        description="Morris-Lecar neuron (Hopf regime)",
        reference="Morris & Lecar 1981; Rinzel & Ermentrout 1989")


# I = 60: brentq on I(V) = 60
CONTINUE = {"param": "I", "range": (60.0, 250.0),
            "x0": [-36.754741513539884, 0.07019815700256804]}

REFERENCE = [
    {"kind": "HB", "value": 93.85761837372544, "criticality": "subcritical",
     "period": 2 * math.pi / 0.07977978411459638,
     "source": "closed form equilibrium curve I(V), trace = 0 by brentq; l1 > 0 "
               "(docs/zoo_refs.py); AUTO-07p: 93.857618382"},
    {"kind": "HB", "value": 212.0188161003744, "criticality": "subcritical",
     "period": 2 * math.pi / 0.14860217074445406,
     "source": "closed form equilibrium curve I(V), trace = 0 by brentq; l1 > 0 "
               "(docs/zoo_refs.py); AUTO-07p: 212.0188158"},
    {"kind": "LPC", "value": 88.293250543, "criticality": None,
     "source": "AUTO-07p (user file, NTST 150, EPSL 1e-10; T = 135.38614)"},
    {"kind": "LPC", "value": 216.89980139, "criticality": None,
     "source": "AUTO-07p (user file, NTST 150, EPSL 1e-10; T = 77.929052)"},
]
