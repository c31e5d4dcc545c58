"""Poincare-section shooting for periodic orbits (Gritli 2017, Sect. 2.4, eq. (11)).

The orbit is a fixed point of the first-return map to the section
S = {x : c^T x = offset, direction * c^T f(x) > 0}.  Newton solves, in y = (x0, T),

    phi_T(x0) - x0 = 0,     c^T x0 - offset = 0,

with the Jacobian [[M - I, f(phi_T(x0))], [c^T, 0]] from CVODES forward sensitivities
(M = d phi_T / d x0, the monodromy matrix).  The solution is then checked to be the
*first* return in the chosen direction.  This is independent of the collocation code
(different discretisation, different linear algebra) and is used to cross-check it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from .collocation import floquet
from .core import Options, Result, bad
from .models.base import Model
from .simulation import SimOptions, flow_sensitivities, simulate


@dataclass(frozen=True)
class Section:
    """Poincare section c^T x = offset, crossed with sign(c^T f) = direction."""

    normal: tuple
    offset: float = 0.0
    direction: int = -1

    def __post_init__(self):
        if self.direction not in (-1, 1):
            raise bad("Section.direction", self.direction, "-1 or +1")
        if not np.any(np.asarray(self.normal, dtype=float)):
            raise bad("Section.normal", self.normal, "a non-zero vector")


@dataclass(frozen=True)
class ShootingOptions(Options):
    """Attributes: ``tol`` Newton tolerance, relative to max(1, |x0|_inf) (1e-10),
    ``max_iter`` (30), ``integrator_tol``
    CVODES tolerance (1e-12), ``check_samples`` grid points per period for the
    first-return check and the extrema (2000), ``max_time`` wall-clock limit in seconds
    (60; the best iterate is returned as 'not_converged'), ``period_range`` the factor
    by which an iterate's return time may differ from the guess (10)."""

    tol: float = 1e-10
    max_iter: int = 30
    integrator_tol: float = 1e-12
    check_samples: int = 2000
    max_time: float = 60.0
    period_range: float = 10.0

    def validate(self) -> None:
        self.positive("tol", "integrator_tol", "max_time", "period_range")
        self.integer("max_iter", 1)
        self.integer("check_samples", 10)


@dataclass(frozen=True, eq=False, kw_only=True)
class ShootingResult(Result):
    """Fixed point ``x0`` on the section, return time ``period``, ``multipliers`` (eig of
    the monodromy matrix), ``stable``, and samples ``t``, ``x`` over one period."""

    x0: np.ndarray = field(default_factory=lambda: np.zeros(0))
    period: float = np.nan
    multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0))
    trivial_error: float = np.nan
    stable: bool = False
    residual: float = np.inf
    iterations: int = 0
    t: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    x: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)

    def extreme(self, index: int) -> tuple[float, float]:
        return float(self.x[:, index].min()), float(self.x[:, index].max())


def crossings(t: np.ndarray, x: np.ndarray, section: Section) -> tuple[np.ndarray, np.ndarray]:
    """Times and states (linear interpolation) where a sampled trajectory crosses the
    section in its direction."""
    c = np.asarray(section.normal, dtype=float)
    g = x @ c - section.offset
    i = np.nonzero((np.sign(g[:-1]) != np.sign(g[1:])) & (np.sign(g[1:] - g[:-1])
                                                          == section.direction))[0]
    s = g[i] / (g[i] - g[i + 1])
    return t[i] + s * (t[i + 1] - t[i]), x[i] + s[:, None] * (x[i + 1] - x[i])


def guess_from_trajectory(t: np.ndarray, x: np.ndarray, section: Section
                          ) -> tuple[np.ndarray, float]:
    """Shooting guess from a simulation: the last crossing and the last return time."""
    tc, xc = crossings(t, x, section)
    if tc.size < 2:
        raise bad("trajectory", f"{tc.size} section crossing(s)",
                  "a simulation that crosses the section at least twice")
    return xc[-1], float(tc[-1] - tc[-2])


def poincare_orbit(model: Model, x_guess: Any, T_guess: float,
                   p: Mapping[str, float] | np.ndarray, section: Section, *, u: Any = None,
                   options: ShootingOptions | None = None) -> ShootingResult:
    """Periodic orbit through the section by Newton shooting (module notes).

    Parameters
    ----------
    x_guess : array_like, shape (n,)
        A point near the orbit (projected onto the section first).
    T_guess : float
        Approximate return time.
    """
    opts = options or ShootingOptions()
    pv = p if isinstance(p, np.ndarray) else model.p_vector(p)
    uu = tuple(model.u_vector(u).tolist())
    c = np.asarray(section.normal, dtype=float)
    if c.shape != (model.nx,):
        raise bad("section.normal", section.normal, f"{model.nx} components")
    x0 = np.asarray(x_guess, dtype=float).copy()
    x0 = x0 - c * (c @ x0 - section.offset) / (c @ c)
    T = float(T_guess)
    if not T > 0:
        raise bad("T_guess", T_guess, "a positive number")
    sens = flow_sensitivities(model, uu, opts.integrator_tol)
    F = model.vector_field(np.array(uu) if uu else None)
    n = model.nx
    best = (np.inf, x0.copy(), T, None)
    it, failure = 0, ""

    def flow(x, T_):
        """The flow and its sensitivities, or CVODES's error message (a string) where it
        fails (a diverging iterate, a far too long return time): the step is rejected."""
        try:
            return [np.array(v, dtype=float) for v in sens(x, T_, pv)]
        except RuntimeError as e:
            return str(e).strip().splitlines()[-1][-160:]

    t_start, T_lo, T_hi = time.perf_counter(), T / opts.period_range, T * opts.period_range
    for it in range(opts.max_iter + 1):
        if time.perf_counter() - t_start > opts.max_time:
            failure = f"; stopped after ShootingOptions.max_time = {opts.max_time:g} s"
            break
        out = flow(x0, T)
        if isinstance(out, str):
            failure = f"; the integration failed at iterate {it} (T = {T:.4g} s: {out})"
            break
        xT, M, dT = out
        xT = xT.ravel()
        r = np.concatenate([xT - x0, [c @ x0 - section.offset]])
        nrm = float(np.max(np.abs(r)))
        if nrm < best[0]:
            best = (nrm, x0.copy(), T, M)
        if nrm <= opts.tol * max(1.0, float(np.max(np.abs(x0)))) or it == opts.max_iter:
            break
        Jm = np.zeros((n + 1, n + 1))
        Jm[:n, :n] = M - np.eye(n)
        Jm[:n, n] = dT.ravel()
        Jm[n, :n] = c
        try:
            dy = np.linalg.solve(Jm, -r)
        except np.linalg.LinAlgError:
            break
        lam = 1.0   # backtracking on the residual norm (damped Newton)
        for _ in range(12):
            xt, Tt = x0 + lam * dy[:n], T + lam * dy[n]
            if time.perf_counter() - t_start > opts.max_time:
                break       # the outer loop reports the time limit
            if T_lo < Tt < T_hi:     # a return time far from the guess: reject the step
                out = flow(xt, Tt)
                if not isinstance(out, str) and np.max(np.abs(np.concatenate(
                        [out[0].ravel() - xt, [c @ xt - section.offset]]))) < nrm:
                    break
            lam *= 0.5
        if not T_lo < Tt < T_hi:
            failure = f"; the return time left [{T_lo:.3g}, {T_hi:.3g}] s"
            break
        x0, T = xt, Tt
    nrm, x0, T, M = best
    converged = M is not None and nrm <= opts.tol * max(1.0, float(np.max(np.abs(x0))))
    if not converged:
        return ShootingResult(status="not_converged",
                              message=f"shooting Newton did not converge (best residual {nrm:.2e})"
                              f"{failure}; try a closer guess or a larger "
                              "ShootingOptions.max_iter", options=opts, x0=x0, period=T,
                              residual=nrm,
                              iterations=it)
    mu, triv, stable = floquet(M)
    if np.linalg.norm(np.array(F(x0, pv)).ravel()) < 1e-8 * max(1.0, np.linalg.norm(x0)):
        return ShootingResult(status="equilibrium",
                              message="Newton converged to an equilibrium (a trivial "
                              "fixed point of phi_T); start from a point on the cycle, e.g. "
                              "guess_from_trajectory", options=opts, x0=x0, period=T,
                              multipliers=mu, trivial_error=triv, stable=False, residual=nrm,
                              iterations=it)
    t = np.linspace(0, T, opts.check_samples + 1)
    sim = simulate(model, x0, t, pv, u=np.array(uu) if uu else None,
                   options=SimOptions(rtol=opts.integrator_tol, atol=opts.integrator_tol))
    f0 = float(c @ np.array(F(x0, pv)).ravel())
    inner = crossings(sim.t[1:-1], sim.x[1:-1], section)[0]
    if np.sign(f0) != section.direction:
        status, msg = "wrong_direction", (f"the orbit crosses the section with sign "
                                          f"{np.sign(f0):+.0f}, not {section.direction:+d}")
    elif inner.size:
        status, msg = "not_first_return", (f"{inner.size} earlier crossing(s) of the "
                                           "section: a multiple of the period was found")
    else:
        status, msg = "success", (f"converged in {it} Newton steps, T = {T:.10g}, "
                                  f"trivial multiplier error {triv:.1e}")
    return ShootingResult(status=status, message=msg, options=opts, x0=x0, period=T,
                          multipliers=mu, trivial_error=triv, stable=stable, residual=nrm,
                          iterations=it, t=sim.t, x=sim.x)
