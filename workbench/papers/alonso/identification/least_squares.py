"""The least-squares set-ups (10)-(13): regressors and estimates with 95 % intervals.

Part of :mod:`workbench.papers.alonso.identification`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from ....core import InputError, Result, Status, bad
from .. import model as alonso
from .signals import Signals

SETUPS = ("theta", "theta_a", "theta_b", "theta_c", "theta_d")


@dataclass(frozen=True, eq=False, kw_only=True)
class LSResult(Result):
    """Linear least squares: ``theta`` (dict), ``se``, ``ci95``, residual std,
    condition number of Phi, and derived quantities (rho both ways)."""

    setup: str = ""
    theta: dict = field(default_factory=dict)
    se: dict = field(default_factory=dict)
    ci95: dict = field(default_factory=dict)
    sigma: float = np.nan
    cond: float = np.nan
    derived: dict = field(default_factory=dict)


def _ci95(names, est, se) -> dict[str, tuple[float, float]]:
    """Normal 95 % intervals est +- 1.96 se, by parameter name."""
    return {k: (float(v - 1.96 * e), float(v + 1.96 * e)) for k, v, e in zip(names, est, se,
                                                                             strict=False)}


def regressors(setup: str, s: Signals, theta_c: Mapping[str, float] | None = None):
    """(phi, Phi, names) of the set-ups (10)-(12), a, b, c, d."""
    c1, q3 = np.cos(s.q1), s.q3
    if setup == "theta":                                                   # (10)-(12)
        row3 = np.column_stack([-np.sin(s.q1), -np.abs(c1) * q3, -q3, -q3 ** 3, s.q4, -s.u,
                                0 * q3, 0 * q3])
        row4 = np.column_stack([np.sin(s.q1), np.abs(c1) * q3, q3, q3 ** 3, 0 * q3, 0 * q3,
                                -s.q4, s.u])
        return (np.concatenate([s.dq3, s.dq4]), np.vstack([row3, row4]),
                alonso.THETA_NAMES)
    if setup == "theta_a":
        return s.dq4, np.column_stack([-s.q4, s.u]), ("p2(1+rho)", "p3(1+rho)")
    if setup == "theta_b":     # the printed Phi^b has v; the compensated input is u
        return (s.dq4, np.column_stack([-s.q4, s.u, -np.sign(s.q4)]),
                ("p2(1+rho)", "p3(1+rho)", "sigma_c2(1+rho)"))
    if setup == "theta_c":
        return (s.dq3, np.column_stack([-np.sin(s.q1), -np.abs(c1) * q3, -q3, -q3 ** 3]),
                ("p1", "sigma_a1", "sigma_v1", "sigma_b1"))
    if setup == "theta_d":
        if theta_c is None:
            raise bad("theta_c", None, "the free-pendulum estimates for theta^d")
        # xi with the factor q3 on the rolling term restored (errata)
        xi = (theta_c["p1"] * np.sin(s.q1) + theta_c["sigma_a1"] * np.abs(c1) * q3
              + theta_c["sigma_v1"] * q3 + theta_c["sigma_b1"] * q3 ** 3)
        Phi = np.vstack([np.column_stack([s.q4, -s.u, 0 * q3, 0 * q3]),
                         np.column_stack([0 * q3, 0 * q3, -s.q4, s.u])])
        return (np.concatenate([s.dq3 + xi, s.dq4 - xi]), Phi,
                ("p2", "p3", "p2(1+rho)", "p3(1+rho)"))
    raise bad("setup", setup, "one of " + ", ".join(SETUPS))


def least_squares(setup: str, s: Signals, theta_c: Mapping[str, float] | None = None
                  ) -> LSResult:
    """Least squares (13) for one set-up, with standard errors sigma^2 (Phi'Phi)^-1."""
    phi, Phi, names = regressors(setup, s, theta_c)
    # a record that does not excite a parameter leaves its column of Phi zero, or
    # collinear with others: (Phi'Phi) is singular and (13) has no unique solution
    # (a column at rounding level, as the smoothed derivative of a constant angle, is zero)
    norms = np.linalg.norm(Phi, axis=0)
    flat = [n for n, c in zip(names, norms, strict=True) if not c > 1e-9 * norms.max()]
    if flat or np.linalg.cond(Phi / norms) > 1e10:
        raise InputError(f"the record does not excite {', '.join(flat or names)} (set-up "
                         f"{setup}: the regressors of (13) are "
                         + ("zero" if flat else "collinear")
                         + "); expected a record in which the input and the angles vary")
    th, *_ = np.linalg.lstsq(Phi, phi, rcond=None)
    r = phi - Phi @ th
    dof = max(phi.size - th.size, 1)
    sig2 = float(r @ r / dof)
    cov = sig2 * np.linalg.inv(Phi.T @ Phi)
    se = np.sqrt(np.diag(cov))
    theta = dict(zip(names, th.tolist(), strict=False))
    derived = {}
    if setup == "theta":
        derived = {"rho1": theta["p2(1+rho)"] / theta["p2"] - 1,
                   "rho2": theta["p3(1+rho)"] / theta["p3"] - 1}
    if setup == "theta_d":
        derived = {"rho1": th[2] / th[0] - 1, "rho2": th[3] / th[1] - 1}
    if derived:
        derived["rho"] = 0.5 * (derived["rho1"] + derived["rho2"])
    return LSResult(status=Status.SUCCESS,
                    message=f"{setup}: {phi.size} equations, {th.size} unknowns", options=None,
                    setup=setup, theta=theta, se=dict(zip(names, se.tolist(), strict=False)),
                    ci95=_ci95(names, th, se),
                    sigma=float(np.sqrt(sig2)), cond=float(np.linalg.cond(Phi)), derived=derived)


# ------------------------------------------------------------------ IPOPT fits
