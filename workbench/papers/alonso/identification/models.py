"""The models the identification simulates and fits: (6), (9) with the parameters
fixed or free, the fixed-pendulum model (14) and the disk model.

Part of :mod:`workbench.papers.alonso.identification`.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Mapping, Sequence

import casadi as ca
import numpy as np

from ....models.base import Model, free
from .. import model as alonso


@lru_cache(maxsize=None)
def _model(name: str) -> Model:
    """The truth and prediction models, built once: 'disk' (14), 'belt' (15),
    'uncompensated' (6), 'compensated' (9).  (Building a Model derives its Jacobians, and
    the cached RK4 integrator of :mod:`workbench.simulation` is keyed on the model.)"""
    return {"disk": _disk_model, "belt": alonso.belt_fixed_pendulum,
            "uncompensated": alonso.uncompensated, "compensated": alonso.compensated}[name]()


@lru_cache(maxsize=16)
def _fixed_fit_model(names: tuple[str, ...]) -> Model:
    """The pendulum-fixed fit model of :func:`_model_rhs` in the parameters ``names``."""
    x, u, th, rhs, _ = _model_rhs("fixed", names, {})
    return Model("fixed_fit", x, u, th, rhs, ("q2", "q4"), ("u",),
                 [free(k, 0.0, "", "fit", k) for k in names])


#: parameters of the disk model (14), in order
_DISK = ("p2", "p3", "rho", "vdz_plus", "vdz_minus", "sigma_c2")


def _disk_model() -> Model:
    """(14) with the dead zone and the optional Coulomb term: states (q2, q4), input v."""
    x, v = ca.SX.sym("x", 2), ca.SX.sym("v", 1)
    p = ca.SX.sym("p", len(_DISK))
    s = dict(zip(_DISK, [p[i] for i in range(len(_DISK))], strict=False))
    drive = s["p3"] * (v[0] - alonso.dead_zone_map(v[0], s["vdz_plus"], s["vdz_minus"]))
    rhs = ca.vertcat(x[1], (1 + s["rho"]) * (-s["p2"] * x[1] + drive
                                             - s["sigma_c2"] * ca.sign(x[1])))
    return Model("alonso_disk", x, v, p, rhs, ("q2", "q4"), ("v",),
                 [free(n, 0.0, "", "Alonso (14)", n) for n in _DISK])


def _disk_params(truth: Mapping[str, float]) -> np.ndarray:
    return np.array([truth[k] for k in _DISK])


def _model_rhs(kind: str, names: Sequence[str], fixed: Mapping[str, float]):
    """Symbolic RHS of the model (9) [full], (14) [fixed] or (6) with u = 0 [free] in the
    free parameters ``names`` (the rest fixed)."""
    if kind == "fixed":
        x, u = ca.SX.sym("x", 2), ca.SX.sym("u", 1)
        th = ca.SX.sym("th", len(names))
        s = dict(zip(names, [th[i] for i in range(len(names))], strict=False))
        c = s.get("sigma_c2(1+rho)", fixed.get("sigma_c2(1+rho)", 0.0))
        rhs = ca.vertcat(x[1], -s["p2(1+rho)"] * x[1] + s["p3(1+rho)"] * u[0]
                         - c * ca.tanh(x[1] / 0.05))   # smooth sign for the NLP
        return x, u, th, rhs, (0,)
    m = _model("compensated")
    x, u = m.x, m.u
    th = ca.SX.sym("th", len(names))
    pv = []
    for q in m.parameters:
        pv.append(th[list(names).index(q.name)] if q.name in names else fixed[q.name])
    rhs = ca.substitute(m.rhs, m.p, ca.vertcat(*pv))
    if kind == "free":
        rhs = ca.substitute(rhs, u, ca.DM([0.0]))
    return x, u, th, rhs, (0, 1)


