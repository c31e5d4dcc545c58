"""AUTO-07p demo 'enz': two reaction compartments with substrate inhibition, coupled by
diffusion (Doedel, Keller & Kernevez 1991), mu = 0 (the symmetric case), rho = 100,
kappa = 1, continued in the feed s0.

    s1' = (s0 - s1) + (s2 - s1) - rho R(s1),
    s2' = (s0 + mu - s2) + (s1 - s2) - rho R(s2),     R(s) = s / (1 + s + kappa s^2)

Closed forms on the symmetric branch s1 = s2 = s, s0 = s + rho R(s): the Jacobian
[[-2 - rho R'(s), 1], [1, -2 - rho R'(s)]] is symmetric (real eigenvalues, no Hopf point
anywhere, also off the symmetric branch), with the symmetric eigenvalue
-1 - rho R'(s) and the antisymmetric one -3 - rho R'(s), R'(s) = (1 - kappa s^2) /
(1 + s + kappa s^2)^2.  So

* folds (LP) where rho R'(s) = -1 and branch points (BP, symmetry breaking pitchforks)
  where rho R'(s) = -3, i.e. the positive roots s > 1 of the quartic
  rho (1 - kappa s^2) + c (1 + s + kappa s^2)^2 = 0 with c = 1 and c = 3 (numpy.roots,
  two each): LP s0 = 34.35690..., 18.88706..., BP s0 = 34.22288..., 22.18163....

The asymmetric branch (s1 != s2) joins the two BP points, once with s1 < s2 and once
mirrored, and folds twice on each half (LP 25.372714838 and 26.622071770, AUTO-07p:
the demo's enz.f90 with EPSL = EPSU = 1e-10, EPSS 1e-8, DS 0.01, DSMAX 0.1, ISP 2,
UZSTOP s0 in [0, 40]; each value on both mirror halves, to 1e-11).  AUTO's symmetric
branch agrees with the closed forms to the 11 digits it prints.
"""

import casadi as ca
import numpy as np

import workbench as wb

RHO, KAPPA = 100.0, 1.0


def _s0_where(c: float) -> list[float]:
    """s0 = s + rho R(s) at the roots s > 1 of rho (1 - kappa s^2) + c (1 + s + kappa s^2)^2."""
    q = np.polymul([KAPPA, 1.0, 1.0], [KAPPA, 1.0, 1.0]) * c
    q = np.polyadd(q, [-RHO * KAPPA, 0.0, RHO])
    out = []
    for r in np.roots(q):
        if abs(r.imag) < 1e-12 and r.real > 1:
            s = float(r.real)
            for _ in range(3):     # one Newton polish on the quartic
                s -= np.polyval(q, s) / np.polyval(np.polyder(q), s)
            out.append(float(s + RHO * s / (1 + s + KAPPA * s * s)))
    return sorted(out)


def model():
    s1, s2 = ca.SX.sym("s1"), ca.SX.sym("s2")
    s0, mu, rho, kappa = (ca.SX.sym(n) for n in ("s0", "mu", "rho", "kappa"))

    def r(s):
        return s / (1 + s + kappa * s ** 2)

    return wb.Model.from_expressions(
        name="zoo-enz",
        states={"s1": s1, "s2": s2},
        parameters={"s0": (s0, 0.0, {"description": "substrate feed"}), "mu": (mu, 0.0),
                    "rho": (rho, RHO), "kappa": (kappa, KAPPA)},
        rhs=[(s0 - s1) + (s2 - s1) - rho * r(s1), (s0 + mu - s2) + (s1 - s2) - rho * r(s2)],
        description="two coupled enzyme compartments (AUTO-07p demo enz)",
        reference="AUTO-07p demos/enz; Doedel, Keller & Kernevez 1991")


CONTINUE = {"param": "s0", "range": (0.0, 40.0), "x0": [0.0, 0.0]}

_AUTO = "AUTO-07p (demo enz.f90, EPSL = EPSU = 1e-10), on the {} asymmetric half"
REFERENCE = (
    [{"kind": "LP", "value": v, "criticality": None,
      "source": "closed form rho R'(s) = -1 (quartic), s0 = s + rho R(s)"}
     for v in _s0_where(1.0)]
    + [{"kind": "BP", "value": v, "criticality": None,
        "source": "closed form rho R'(s) = -3 (quartic), s0 = s + rho R(s)"}
       for v in _s0_where(3.0)]
    + [{"kind": "LP", "value": v, "criticality": None, "source": _AUTO.format(half)}
       for v in (25.372714838, 26.622071770) for half in ("s1 < s2", "s1 > s2")]
)
