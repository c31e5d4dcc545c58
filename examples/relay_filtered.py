"""A relay loop whose segment sequence changes along the branch: the hysteresis relay
of ``relay_first_order.py`` with its output filtered and a gain that switches on the
filtered output.  Used by the tests through the command line (``--on-event switch``).

    x' = -a x + b u g(y),    y' = r (x - y),    u = +-c (hysteresis +-eps on x),
    g = 1 below y = theta ('lo' modes), gamma above it ('hi' modes), r = 5.

Above the largest y of the plain relay orbit (g = 1), y_max (closed form in
:func:`ymax`), the orbit has two segments and never reaches y = theta; at
theta = y_max it touches y = theta tangentially inside a segment (an interior grazing),
and below it the orbit crosses y = theta twice a period: four segments.  Run::

    workbench continue examples/relay_filtered.py --param theta --range -0.2 0.9 \\
        --on-event switch

The branch from theta = 0.5 (the default) up keeps the two-segment orbit, whose period
and amplitude do not depend on theta; down it ends at the grazing (``--on-event stop``)
or goes on with the four-segment orbits found by a simulation just past it
(``switch``).
"""

import casadi as ca
import numpy as np

import workbench as wb

#: the filter's rate r
RATE = 5.0


def model():
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p", 6)
    a, b, c, eps, th, g = (p[i] for i in range(6))
    fields, trs = {}, []
    for u, us in (("u+", 1), ("u-", -1)):
        for reg, gain in (("lo", 1), ("hi", g)):
            fields[f"{u} {reg}"] = ca.vertcat(-a * x[0] + b * us * c * gain,
                                              RATE * (x[0] - x[1]))
    for reg in ("lo", "hi"):
        trs.append(wb.Transition(f"u- {reg}", "x+eps", f"u+ {reg}", -1))
        trs.append(wb.Transition(f"u+ {reg}", "x-eps", f"u- {reg}", +1))
    for u in ("u+", "u-"):
        trs.append(wb.Transition(f"{u} lo", "y", f"{u} hi", +1))
        trs.append(wb.Transition(f"{u} hi", "y", f"{u} lo", -1))
    return wb.HybridModel("relay-filtered", x, p, ["x", "y"],
                          ["a", "b", "c", "eps", "theta", "gamma"],
                          {"a": 2.0, "b": 4.0, "c": 1.0, "eps": 0.5, "theta": 0.5,
                           "gamma": 0.5}, fields,
                          {"x+eps": x[0] + eps, "x-eps": x[0] - eps, "y": x[1] - th}, trs)


def start():
    """The first orbit: a simulation from the origin in 'u+ lo', 5 s of transient."""
    return {"x0": [0.0, 0.0], "mode": "u+ lo", "t_transient": 5.0}


def ymax(a=2.0, b=4.0, c=1.0, eps=0.5, r=RATE):
    """y_max of the plain relay orbit (g = 1) and its time after the u- segment's start.

    In u+ from x = -eps: x = K + (-eps - K) e^{-a t}, y = e^{-r t} y0 + K (1 - e^{-r t})
    + r (-eps - K) (e^{-a t} - e^{-r t}) / (r - a), K = b c / a, the half period
    h = ln((K + eps) / (K - eps)) / a; the symmetry y(h) = -y0 gives y0; the minimum of
    y on the u+ half (y' = 0: x = y, by brentq) is -y_max, half a period from the
    maximum."""
    from scipy.optimize import brentq

    K = b * c / a
    h = np.log((K + eps) / (K - eps)) / a

    def part(t):
        return K * (1 - np.exp(-r * t)) + r * (-eps - K) * (np.exp(-a * t) - np.exp(-r * t)
                                                            ) / (r - a)
    y0 = -part(h) / (1 + np.exp(-r * h))
    ts = brentq(lambda t: K + (-eps - K) * np.exp(-a * t) - np.exp(-r * t) * y0 - part(t),
                1e-9, h, xtol=1e-15)
    return -(np.exp(-r * ts) * y0 + part(ts)), ts
