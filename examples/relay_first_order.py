"""A first-order plant under a relay with hysteresis: a switched model (switching
surfaces, no smooth vector field) with every answer in closed form.  Used by the tests
through the command line.

    x' = -a x + b u,        u = -c sign(x) with hysteresis +-eps,

u switches to +c when x falls through -eps and to -c when it rises through eps
(:func:`workbench.hybrid.relay_feedback`).  With K = b c / a > eps the loop oscillates
between x = -eps and x = eps: each half period runs x from -+eps towards -+K,

    T / 2 = ln((K + eps) / (K - eps)) / a,      so    T = (2 / a) ln((K + eps) / (K - eps)),

the amplitude is eps (max x = eps, min x = -eps), and the only multiplier is the
trivial one (one state).  The family exists for 0 < eps < K (here K = 3): the period
grows without bound as eps -> K.

Run it with::

    workbench continue examples/relay_first_order.py --param eps --range 0.1 2.5

A model file with switching surfaces defines ``model()`` returning a
:class:`workbench.HybridModel`; ``start()`` (optional) says where the first orbit comes
from: a simulation (``x0``, ``mode``, ``t_transient``) or a guess (``sequence`` of
(mode, surface) pairs, ``durations`` and ``x`` of t); ``--x0``, ``--mode`` and
``--transient`` on the command line override it.
"""

import casadi as ca
import numpy as np

import workbench as wb


def model():
    x, p = ca.SX.sym("x", 1), ca.SX.sym("p", 4)
    a, b, c, eps = p[0], p[1], p[2], p[3]
    return wb.relay_feedback("relay-first-order", x, p, ["x"], ["a", "b", "c", "eps"],
                             {"a": 1.0, "b": 2.0, "c": 1.5, "eps": 0.3},
                             lambda u: -a * x + b * u, x[0], c, hysteresis=eps,
                             reference="closed form in the module docstring")


def start():
    """The first orbit: a simulation from x = 0 with u = +c, 3 s of transient."""
    return {"x0": [0.0], "mode": "u+", "t_transient": 3.0}


def period(a: float, b: float, c: float, eps: float) -> float:
    """The closed-form period (module docstring)."""
    K = b * c / a
    return 2 * np.log((K + eps) / (K - eps)) / a
