"""AUTO-07p demo 'abc': the consecutive exothermic reactions A -> B -> C in a CSTR
(Doedel & Heinemann 1983), alpha = 1, beta = 1.55, B = 8, s = 0.04, continued in the
Damkoehler number D.

    x1' = -x1 + D (1 - x1) e^x3,
    x2' = -x2 + D e^x3 ((1 - x1) - s x2),
    x3' = -x3 - beta x3 + D B e^x3 ((1 - x1) + alpha s x2)     (AUTO's abc.f90)

References: the four Hopf points (HB) by Newton on the Hopf defining system with
Kuznetsov's l1 (docs/zoo_refs.py abc: 0.2041845357006137, 0.2298390376484667,
0.2599578542445166, 0.3462085216073893, l1 = -0.03104, -0.4269, +0.8610, -0.3025, the
third subcritical; AUTO-07p's labels 0.204185, 0.229839, 0.259958, 0.346208 agree to the
6 digits it prints, its saved HB rows 0.2298390278, 0.34620849499 to 8e-8 relative, its
EPSL); no fold of equilibria in D in [0, 0.4] (AUTO: none).  Two cycle
families, each joining two Hopf points: HB1 -> HB4 with folds (LPC) at
D = 0.213697369218615 (T = 7.61103891964) and 0.211903277123424 (T = 8.28920420045), by
single shooting (docs/zoo_refs.py abc_cycles: DOP853 at 1e-12, the second multiplier at
1 to 3e-6 there), and HB2 -> HB3 with one fold at D = 0.22496205879 (T = 6.5253106).
AUTO-07p (the demo's abc.f90, EPSL = EPSU = 1e-10, EPSS 1e-8, NTST 150 and 300 alike,
ISP 2, ILP 1; the cycle runs from every HB, each family found twice, once from each end;
no PD or TR label; its "BP" labels at D = 0.25993 are the family passing through HB3,
the Hopf end, as on selkov) puts the first two folds at 0.21369735727 and 0.21190326672,
5.6e-8 and 4.9e-8 below the shooting values, as its Hopf points are 4e-8 to 8e-8 off the
Newton values: the fold at 0.22496205879 is AUTO's, good to about 5e-8 (the workbench:
0.2249620655, 3.0e-8 above it; with 160 intervals the same to 1e-11).
"""

import casadi as ca

import workbench as wb

ALPHA, BETA, B, S = 1.0, 1.55, 8.0, 0.04


def model():
    x1, x2, x3 = ca.SX.sym("x1"), ca.SX.sym("x2"), ca.SX.sym("x3")
    d, alpha, beta, b, s = (ca.SX.sym(n) for n in ("D", "alpha", "beta", "B", "s"))
    e = ca.exp(x3)
    return wb.Model.from_expressions(
        name="zoo-abc",
        states={"x1": x1, "x2": x2, "x3": x3},
        parameters={"D": (d, 0.0, {"description": "Damkoehler number"}),
                    "alpha": (alpha, ALPHA), "beta": (beta, BETA), "B": (b, B), "s": (s, S)},
        rhs=[-x1 + d * (1 - x1) * e, -x2 + d * e * ((1 - x1) - s * x2),
             -x3 - beta * x3 + d * b * e * ((1 - x1) + alpha * s * x2)],
        description="A -> B -> C reactions in a CSTR (AUTO-07p demo abc)",
        reference="AUTO-07p demos/abc/abc.f90; Doedel & Heinemann 1983")


CONTINUE = {"param": "D", "range": (0.0, 0.4), "x0": [0.0, 0.0, 0.0]}

_AUTO = "AUTO-07p (demo abc.f90, NTST 150, EPSL = EPSU = 1e-10), T = {}"
REFERENCE = [
    {"kind": "HB", "value": 0.2041845357006137, "criticality": "supercritical",
     "source": "Newton on the Hopf system (docs/zoo_refs.py abc), l1 = -0.03104"},
    {"kind": "HB", "value": 0.2298390376484667, "criticality": "supercritical",
     "source": "Newton on the Hopf system (docs/zoo_refs.py abc), l1 = -0.4269"},
    {"kind": "HB", "value": 0.2599578542445166, "criticality": "subcritical",
     "source": "Newton on the Hopf system (docs/zoo_refs.py abc), l1 = +0.8610"},
    {"kind": "HB", "value": 0.3462085216073893, "criticality": "supercritical",
     "source": "Newton on the Hopf system (docs/zoo_refs.py abc), l1 = -0.3025"},
    {"kind": "LPC", "value": 0.213697369218615, "criticality": None,
     "source": "single shooting (docs/zoo_refs.py abc_cycles), T = 7.61103891964; "
               "AUTO-07p 0.21369735727"},
    {"kind": "LPC", "value": 0.211903277123424, "criticality": None,
     "source": "single shooting (docs/zoo_refs.py abc_cycles), T = 8.28920420045; "
               "AUTO-07p 0.21190326672"},
    {"kind": "LPC", "value": 0.22496205879, "criticality": None,
     "source": _AUTO.format("6.5253106")},
]
