"""Poincare-section shooting for periodic orbits: a fixed point of the first-return map.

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

from .core import Options, Result, Status, bad
from .floquet import floquet
from .models.base import Model
from .newton import DenseSolve, NewtonStop, newton
from .simulation import SimOptions, flow_sensitivities, simulate


class _MonodromySolve(DenseSolve):
    """Dense Newton step on ((Jacobian), M); keeps the monodromy matrix M."""

    def __call__(self, x, r, J, nrm, fun):
        return np.linalg.solve(J[0], -r)

    def keep(self, J):
        return None if J is None else J[1]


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

    def flow(x, T_):
        """The flow and its sensitivities, or CVODES's error message (a string) where it
        fails (a diverging iterate, a far too long return time): the step is rejected."""
        try:
            return [np.array(v, dtype=float) for v in sens(x, T_, pv)]
        except RuntimeError as e:
            return str(e).strip().splitlines()[-1][-160:]

    def gap(x, xT):
        return np.concatenate([xT.ravel() - x, [c @ x - section.offset]])

    t_start, T_lo, T_hi = time.perf_counter(), T / opts.period_range, T * opts.period_range
    count = [0]

    def fun(y, jac=True):
        """Residual (phi_T(x0) - x0, c^T x0 - offset) and ((Jacobian), M)."""
        it = count[0]
        count[0] += 1
        if time.perf_counter() - t_start > opts.max_time:
            raise NewtonStop(f"; stopped after ShootingOptions.max_time = {opts.max_time:g} s")
        out = flow(y[:n], y[n])
        if isinstance(out, str):
            raise NewtonStop(f"; the integration failed at iterate {it} (T = {y[n]:.4g} s: "
                             f"{out})")
        xT, M, dT = out
        Jm = np.zeros((n + 1, n + 1))
        Jm[:n, :n] = M - np.eye(n)
        Jm[:n, n] = dT.ravel()
        Jm[n, :n] = c
        return gap(y[:n], xT), (Jm, M)

    def accept(yt, nrm):
        """Backtracking on the residual norm; a return time far from the guess is
        rejected (the step halves); past the time limit the trial is taken and the next
        iteration reports it."""
        if time.perf_counter() - t_start > opts.max_time:
            return True
        if not T_lo < yt[n] < T_hi:
            return False
        out = flow(yt[:n], yt[n])
        return not isinstance(out, str) and np.max(np.abs(gap(yt[:n], out[0]))) < nrm

    def in_range(y):
        if not T_lo < y[n] < T_hi:
            raise NewtonStop(f"; the return time left [{T_lo:.3g}, {T_hi:.3g}] s")

    rep = newton(fun, np.concatenate([x0, [T]]), _MonodromySolve(),
                 tol=lambda y: opts.tol * max(1.0, float(np.max(np.abs(y[:n])))),
                 max_iter=opts.max_iter, backtrack=12, accept=accept, check_step=in_range)
    nrm, x0, T, M, it, failure = (rep.residual, rep.w[:n], float(rep.w[n]), rep.lu,
                                  rep.steps, rep.message)
    scale = max(1.0, float(np.max(np.abs(x0))))
    converged = M is not None and nrm <= opts.tol * scale
    # The residual phi_T(x0) - x0 carries the integrator's global error, which the flow
    # amplifies like |M|: below about integrator_tol |M| |x0| no Newton step can reduce
    # it (an orbit that passes near a saddle, |M| >> 1).  A Newton that stalls under
    # 100 times that floor has converged to the attainable accuracy, and says so.
    floor = (100 * opts.integrator_tol * max(1.0, float(np.max(np.abs(M)))) * scale
             if M is not None else 0.0)
    attained = not converged and M is not None and nrm <= floor
    if not (converged or attained):
        return ShootingResult(status=Status.NOT_CONVERGED,
                              message=f"shooting Newton did not converge (best residual {nrm:.2e})"
                              f"{failure}; try a closer guess or a larger "
                              "ShootingOptions.max_iter", options=opts, x0=x0, period=T,
                              residual=nrm,
                              iterations=it)
    mu, triv, stable = floquet(M)
    if np.linalg.norm(np.array(F(x0, pv)).ravel()) < 1e-8 * max(1.0, float(np.linalg.norm(x0))):
        return ShootingResult(status=Status.EQUILIBRIUM,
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
        status, msg = Status.WRONG_DIRECTION, (f"the orbit crosses the section with sign "
                                          f"{np.sign(f0):+.0f}, not {section.direction:+d}")
    elif inner.size:
        status, msg = Status.NOT_FIRST_RETURN, (f"{inner.size} earlier crossing(s) of the "
                                           "section: a multiple of the period was found")
    else:
        status, msg = Status.SUCCESS, (f"converged in {it} Newton steps, T = {T:.10g}, "
                                  f"trivial multiplier error {triv:.1e}")
        if attained:
            msg += (f" (residual {nrm:.1e}: the attainable accuracy, 100 integrator_tol "
                    f"|M| |x0| = {floor:.1e}, above tol)")
    return ShootingResult(status=status, message=msg, options=opts, x0=x0, period=T,
                          multipliers=mu, trivial_error=triv, stable=stable, residual=nrm,
                          iterations=it, t=sim.t, x=sim.x)
