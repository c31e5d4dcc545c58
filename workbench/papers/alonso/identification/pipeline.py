"""The identification pipeline: LS, then the OE fit from it, then held-out validation;
its tables and warnings.

Part of :mod:`workbench.papers.alonso.identification`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from ....core import Result, bad
from .experiments import Experiment
from .fits import FULL_PARAMS, FitOptions, FitResult, fit_output_error, nrmse_fit, predict
from .least_squares import least_squares
from .models import _model
from .signals import differentiate, signals

#: Positive floors of the OE starting values (LS estimates of small friction terms can
#: come out negative, outside the bounds theta >= 0 of the fit).
FLOORS = {"p1": 1.0, "sigma_a1": 1e-4, "sigma_v1": 1e-4, "sigma_b1": 1e-5, "p2": 1e-3,
          "p3": 1e-3, "rho": 1.0, "p2(1+rho)": 1e-2, "p3(1+rho)": 1e-2}


def start_values(estimates: Mapping[str, float], names: Sequence[str]) -> dict[str, float]:
    """OE starting values from LS estimates, floored inside the positive bounds."""
    return {k: max(float(estimates[k]), FLOORS.get(k, 1e-6)) for k in names}


@dataclass(frozen=True, eq=False, kw_only=True)
class IdentifyResult(Result):
    """The identification pipeline on one experiment (:func:`identify`).

    ``ls``: the LS set-ups that apply to the experiment's kind; ``oe``: the IPOPT
    output-error fit started from them; ``prediction``: the identified model simulated on
    the experiment; ``validation``: (experiment, prediction, fit %) per held-out file.
    """

    experiment: Experiment | None = None
    ls: dict = field(default_factory=dict)
    oe: FitResult | None = None
    prediction: np.ndarray = field(default_factory=lambda: np.zeros(0))
    fit_percent: dict = field(default_factory=dict)
    validation: list = field(default_factory=list)
    fixed: dict = field(default_factory=dict)


_FRICTION = ("sigma_a1", "sigma_v1", "sigma_b1")
#: Per kind of experiment: the LS set-ups, the OE parameters, the parameters whose OE
#: starting value is the prior rather than the LS estimate, and the measured signals (with
#: their index in the predicted state) on which the fit % is computed.  A chirp on the
#: complete system barely excites the pendulum friction: its LS estimates are erratic
#: (e.g. sigma_b1 200x too large on a 60 s record), and the OE fit started there needs
#: ~190 IPOPT iterations instead of ~10 (the paper identifies friction from the free
#: pendulum, theta^c).
PIPELINE = {
    "fixed": (("theta_a", "theta_b"), ("p2(1+rho)", "p3(1+rho)"), (), {"q4": 1}),
    "free": (("theta_c",), ("p1",) + _FRICTION, (), {"q1": 0}),
    "full": (("theta",), FULL_PARAMS, _FRICTION, {"q1": 0, "q2": 1}),
}


def measured_signal(e: Experiment, signal: str) -> np.ndarray:
    """A measured signal by name: q1, q2, or q4 (the smoothed derivative of q2)."""
    return {"q1": e.q1, "q2": e.q2, "q4": differentiate(e.q2, e.Ts)[0]}[signal]


def identify(e: Experiment, validation: Sequence[Experiment] = (),
             fixed: Mapping[str, float] | None = None,
             options: FitOptions | None = None) -> IdentifyResult:
    """Least squares (13), then the IPOPT output-error fit, then held-out fit %.

    Parameters
    ----------
    e : Experiment
        Measured ('fixed': pendulum fixed, (14); 'free': u = 0, (6); 'full': (9)).
    validation : experiments of the same kind, simulated with the identified model.
    fixed : values of the parameters not identified from this kind of experiment
        (default Table 1; e.g. p2, rho for a free-pendulum record), and the prior
        starting values of the pendulum friction for a complete-system record.
    """
    if e.kind not in PIPELINE:
        raise bad("experiment kind", e.kind, "one of " + ", ".join(PIPELINE))
    for v in validation:
        if v.kind != e.kind:
            raise bad(f"validation experiment {v.name!r} kind", v.kind,
                      f"{e.kind!r}, the kind of {e.name!r}")
    setups, names, from_prior, outputs = PIPELINE[e.kind]
    fixed = {**_model("compensated").param_values(), **dict(fixed or {})}
    s = signals(e)
    ls = {k: least_squares(k, s) for k in setups}
    first = ls[setups[0]]
    est = {**first.theta, **first.derived, **{k: fixed[k] for k in from_prior}}
    oe = fit_output_error(e, names, start_values(est, names), fixed=fixed, options=options)
    params = {**fixed, **oe.params}
    pred = predict(e, params if e.kind != "fixed" else oe.params, x0=oe.x0)
    fits = {sig: nrmse_fit(measured_signal(e, sig), pred[:, i]) for sig, i in outputs.items()}
    val = []
    for v in validation:
        pv = predict(v, params if e.kind != "fixed" else oe.params)
        val.append((v, pv, {sig: nrmse_fit(measured_signal(v, sig), pv[:, i])
                            for sig, i in outputs.items()}))
    return IdentifyResult(status=oe.status,
                          message=f"{e.name} ({e.kind}, {e.t.size} samples): {oe.message}",
                          options=oe.options, experiment=e, ls=ls, oe=oe, prediction=pred,
                          fit_percent=fits, validation=val,
                          fixed={} if e.kind == "fixed" else
                          {k: v for k, v in fixed.items() if k not in names})


def identify_tables(res: IdentifyResult) -> list:
    """Paper-ready tables of :func:`identify`: estimates with intervals, and fit %."""
    from ....report import Column, Table

    e, oe = res.experiment, res.oe
    assert e is not None and oe is not None     # identify() sets both

    est = Table("estimates", f"Identification of {e.name} "
                f"({e.kind} experiment): least squares (13) and IPOPT output "
                "error with 95 % intervals",
                [Column("parameter", symbols=True)] + [
                    Column(n, "", f, uniform=False) for n, f in (
                        ("LS", ".6g"), ("LS std error", ".2g"), ("IPOPT OE", ".6g"),
                        ("OE std error", ".2g"), ("OE 95 % low", ".6g"),
                        ("OE 95 % high", ".6g"))], [], oe.message)
    first = next(iter(res.ls.values()))
    lsv = {**first.theta, **first.derived}
    valid = oe.success      # intervals of a non-converged fit mean nothing
    for k in oe.params:
        lo, hi = oe.ci95[k] if valid else (None, None)
        est.add(k, lsv.get(k), first.se.get(k), oe.params[k],
                oe.se[k] if valid else None, lo, hi)
    warnings = fit_warnings(res)
    if warnings:
        est.notes = " ".join([est.notes] + warnings)
    fit = Table("fit_percent", "NRMSE fit of the identified model (estimation and "
                "held-out data)", [Column("experiment"), Column("signal", symbols=True),
                                   Column("fit", "%", ".2f"), Column("role")], [])
    for sig, f in res.fit_percent.items():
        fit.add(e.name, sig, f, "estimation")
    for v, _, fits in res.validation:
        for sig, f in fits.items():
            fit.add(v.name, sig, f, "validation")
    return [est, fit]


#: Parameters of (6)/(9) that are physical only when positive (the frictions may be 0).
POSITIVE = ("p1", "p2", "p3", "rho")


def fit_warnings(res: IdentifyResult) -> list[str]:
    """What a reader of :func:`identify`'s estimates must know: a fit that did not
    converge (its standard errors and intervals are not valid) and non-physical values."""
    out = []
    oe = res.oe
    assert oe is not None                       # identify() sets it
    if not oe.success:
        out.append(f"The output-error fit did not converge ({oe.message}): its standard "
                   "errors and 95 % intervals are not valid and are not reported.")
    for k, v in oe.params.items():
        if (k in POSITIVE and v <= 0) or (k not in POSITIVE and v < 0):
            out.append(f"The estimate {k} = {v:.4g} is non-physical "
                       f"({'must be > 0' if k in POSITIVE else 'a friction must be >= 0'}).")
    return out


# ------------------------------------------------------------------ measured data
