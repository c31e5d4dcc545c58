"""One damped Newton (pluggable linear solve), one bisection, one scalar root finder.

Every Newton solve of the workbench (equilibria and Hopf points, collocation, the
continuation corrector, Poincare shooting, relay switching times) is :func:`newton` with
its own residual and linear solve:

    r_k, J_k = fun(x_k)          stop when |r_k|_inf <= tol (converged) or k = max_iter
    dx_k     = solve(J_k, -r_k)  (dense LU, least squares, sparse LU, a chord method
                                  reusing a factorisation, condensed collocation algebra)
    x_{k+1}  = x_k + lam dx_k    lam = 1, halved while ``accept(x, |r_k|)`` fails
                                  (``backtrack`` trials, stopping below ``min_step``)

The best iterate (smallest residual) is returned when the iteration fails; a callback
may end it with :class:`NewtonStop` and a message (a failed integration, a time limit).
The iteration never raises on a bad iterate: a non-finite residual or step, a residual
grown ``diverge`` times past the first, or one of :data:`FAILURES` raised by ``fun``
(an exception in the user's right-hand side, CasADi's evaluation errors) or by the solve
(a zero pivot of the condensed kernel, a singular LU) ends it unconverged, with the
reason in the report's ``message``.
:func:`bisect_threshold` is the bisection for the largest parameter at which a monotone
property holds (a disturbance bound the LMI verifies, a recoverable disturbance).
:func:`root_in_bracket` is the one scalar root finder (Brent's method on a sign change:
Hopf points as roots of a Hurwitz determinant, the location of a state event).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np


def splu(J: Any) -> Any:
    """Sparse LU of ``J`` (``scipy.sparse.linalg.splu``, imported on first use).

    An equilibrium run never loads scipy.sparse (about 0.3 s of start-up).
    """
    import scipy.sparse.linalg as spla

    return spla.splu(J)


class NewtonStop(Exception):
    """Raised by a callback of :func:`newton` to end the iteration with a message."""


#: What a failed evaluation or factorisation raises, caught by :func:`newton` (and by
#: the continuation driver) as a failed iteration: a zero pivot of the compiled
#: condensed kernel (ZeroDivisionError), overflow and floating-point errors, a singular
#: or non-finite dense or sparse factorisation (LinAlgError, SuperLU's RuntimeError),
#: CasADi's evaluation errors (RuntimeError) and numpy's ValueError on NaN input.  Bad
#: input (:class:`workbench.core.InputError`, a ValueError) is never caught.
FAILURES = (ArithmeticError, np.linalg.LinAlgError, RuntimeError, ValueError)


def failure(exc: BaseException) -> bool:
    """Whether ``exc`` is a failed evaluation (:data:`FAILURES`), not bad input."""
    from .core import InputError

    return isinstance(exc, FAILURES) and not isinstance(exc, InputError)


def attempt(fn: Callable, *args: Any) -> tuple[Any, str | None]:
    """Call ``fn(*args)``, catching a failed evaluation.

    Returns ``(fn(*args), None)``, or ``(None, why)`` when it raised one of
    :data:`FAILURES` (``why``: :func:`describe`); bad input and anything else is raised.
    """
    try:
        return fn(*args), None
    except Exception as exc:     # noqa: BLE001 - FAILURES only, the rest re-raised
        if not failure(exc):
            raise
        return None, describe(exc)


def describe(exc: BaseException) -> str:
    """One line naming a caught failure: ``ZeroDivisionError: division by zero``."""
    text = str(exc).strip().splitlines()
    return type(exc).__name__ + (f": {text[0][:160]}" if text else "")


@dataclass
class NewtonReport:
    """Outcome of :func:`newton`.

    ``w`` is the solution (or the best iterate), ``lu`` the linear solver's state at it
    (a factorisation or linearisation to reuse), ``message`` the message of a
    :class:`NewtonStop` that ended the iteration, and ``failure`` why a failed iteration
    stopped (whatever the cause).
    """

    converged: bool
    iterations: int
    residual: float
    w: np.ndarray
    lu: Any = None
    factorizations: int = 0
    message: str = ""
    #: index of the last iteration performed (``iterations`` is the best iterate's)
    steps: int = 0
    #: why an unconverged iteration ended: a caught exception (:data:`FAILURES`),
    #: divergence, a non-finite residual or step, the iteration limit ("" if converged)
    failure: str = ""


# --------------------------------------------------------------- linear solves
class DenseSolve:
    """dx = J^-1 b by LU (numpy); ``lstsq=True`` for a least-squares step."""

    needs_jacobian = True
    state = None
    factorizations = 0

    def __init__(self, lstsq: bool = False):
        self.lstsq = lstsq

    def __call__(self, x, r, J, nrm, fun) -> np.ndarray:
        """Return the Newton step for residual ``r`` and Jacobian ``J``."""
        A = np.asarray(J, dtype=float)
        return np.linalg.lstsq(A, -r, rcond=None)[0] if self.lstsq else np.linalg.solve(A, -r)

    def keep(self, J):
        """Return what the report keeps of the Jacobian (nothing)."""
        return None


class OperatorSolve:
    """Solve with the Jacobian object itself: dx = J.solve(b).

    For the condensed collocation linearisation; the state kept is that object.
    """

    needs_jacobian = True
    factorizations = 0

    def __call__(self, x, r, J, nrm, fun) -> np.ndarray:
        """Return the Newton step ``J.solve(-r)``."""
        return J.solve(-r)

    def keep(self, J):
        """Return the linearisation (to reuse)."""
        return J


class ChordSolve:
    """Solve with a factorisation reused as a chord method.

    Given a factorisation ``lu`` of a nearby Jacobian the iteration starts as a chord
    method and refactorises only when the residual falls by less than ``refactor`` per
    step.  ``factor(J)`` factorises a Jacobian into an object with ``solve`` (default
    a sparse LU, SuperLU; the identity for a Jacobian that solves itself, such as the
    condensed collocation linearisation).
    """

    def __init__(self, lu: Any = None, refactor: float = 0.95,
                 factor: Callable[[Any], Any] = splu):
        self.lu, self.refactor, self.factor = lu, refactor, factor
        self.chord = lu is not None
        self.prev = np.inf
        self.factorizations = 0

    @property
    def needs_jacobian(self) -> bool:
        """Whether the next step needs a new Jacobian."""
        return self.lu is None or not self.chord

    @property
    def state(self):
        """The current factorisation."""
        return self.lu

    def keep(self, J):
        """Return the current factorisation (to reuse)."""
        return self.lu

    def __call__(self, x, r, J, nrm, fun) -> np.ndarray:
        """Return the step, refactorising when the chord iteration stalls."""
        if self.lu is None or not self.chord or nrm > self.refactor * self.prev:
            if J is None:
                J = fun(x, True)[1]
            self.lu = self.factor(J)
            self.factorizations += 1
        self.prev = nrm
        return self.lu.solve(-r)


class BroydenSolve(ChordSolve):
    """Good Broyden on a reused factorisation (Kelley 1995, Alg. brsol).

    The steps are those of the chord method on ``lu`` corrected by the rank-one updates
    of the previous steps, kept as vectors,

        z = -B0^-1 r,  z += s_{j+1} (s_j . z) / |s_j|^2  (j < m-1),
        s_m = z / (1 - s_{m-1} . z / |s_{m-1}|^2),

    superlinear where the chord method is linear at the rate of the Jacobian's change
    (along a branch: of order the step).  Refactorises (and forgets the updates) when
    the residual falls by less than ``refactor`` per step, and gives up (a LinAlgError,
    which ends :func:`newton` unconverged) at the ``max_factor``-th refactorisation:
    the caller then falls back to full Newton.
    """

    def __init__(self, lu: Any = None, refactor: float = 0.95,
                 factor: Callable[[Any], Any] = splu, max_factor: int = 3):
        super().__init__(lu, refactor, factor)
        self.steps: list[np.ndarray] = []
        self.max_factor = max_factor

    def __call__(self, x, r, J, nrm, fun) -> np.ndarray:
        """Return the Broyden step."""
        if self.lu is None or not self.chord or nrm > self.refactor * self.prev:
            if self.factorizations >= self.max_factor:
                raise np.linalg.LinAlgError("Broyden stalls")
            if J is None:
                J = fun(x, True)[1]
            self.lu = self.factor(J)
            self.factorizations += 1
            self.steps = []
            self.chord = True
        self.prev = nrm
        z = self.lu.solve(-r)
        s = self.steps
        for j in range(len(s) - 1):
            z = z + s[j + 1] * (np.dot(s[j], z) / np.dot(s[j], s[j]))
        if s:
            z = z / (1.0 - np.dot(s[-1], z) / np.dot(s[-1], s[-1]))
        s.append(z)
        return z


# ---------------------------------------------------------------------- Newton
def newton(fun: Callable, x0: Any, solve: Any, *, tol: float | Callable, max_iter: int,
           backtrack: int = 0, min_step: float = 0.0,
           accept: Callable[[np.ndarray, float], bool] | None = None,
           check_step: Callable[[np.ndarray], None] | None = None,
           diverge: float = 1e10) -> NewtonReport:
    """Damped Newton on ``fun(x, jac) -> (r, J or None) = 0`` (module notes).

    Parameters
    ----------
    fun : callable
        ``fun(x, jac)``: the residual and, when ``jac`` is true, the Jacobian in the form
        ``solve`` understands (``jac`` is false when the solve reuses a factorisation).
    x0 : array_like
    solve : DenseSolve, OperatorSolve, ChordSolve or alike
        ``solve(x, r, J, |r|, fun) -> dx``; an exception of :data:`FAILURES` ends the
        iteration (unconverged).
    tol, max_iter : float or callable, int
        Convergence when max|r| <= tol (``tol(x)`` for a tolerance relative to the
        iterate); at most ``max_iter`` steps.
    backtrack : int
        Trials of the step halving (0: full steps).  The trial is taken when
        ``accept(x_trial, |r|)`` holds, when lam < ``min_step``, or after the last trial.
    accept : callable, optional
        Default: max|r(x_trial)| < |r|.
    check_step : callable, optional
        Called with the new iterate; may raise :class:`NewtonStop`.
    diverge : float
        The iteration is declared diverging (and ends) when max|r| exceeds ``diverge``
        times max(1, max|r_0|). Default 1e10.

    Returns
    -------
    NewtonReport
        Converged, or the best iterate with ``failure`` saying why the iteration ended
        (a :class:`NewtonStop` message, a caught exception, divergence, a non-finite
        residual or step, or the iteration limit).
    """
    x = np.array(x0, dtype=float)
    best = NewtonReport(False, 0, np.inf, x.copy())
    limit = tol if callable(tol) else (lambda _x: tol)
    it = 0
    why, stopped = f"no convergence in {max_iter} iterations", ""
    if accept is None:
        def accept(xt, nrm):
            rt = fun(xt, False)[0]
            return bool(np.all(np.isfinite(rt))) and float(np.max(np.abs(rt))) < nrm
    first = None
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            for it in range(max_iter + 1):
                r, J = fun(x, solve.needs_jacobian)
                nrm = float(np.abs(r).max()) if np.size(r) else 0.0
                if not np.isfinite(nrm):
                    why = f"non-finite residual at iteration {it}"
                    break
                first = nrm if first is None else first
                if nrm > diverge * max(1.0, first):
                    why = f"diverging (residual {nrm:.1e} at iteration {it})"
                    break
                if nrm <= limit(x):
                    return NewtonReport(True, it, nrm, x, solve.keep(J),
                                        solve.factorizations, steps=it)
                if nrm < best.residual:
                    best = NewtonReport(False, it, nrm, x.copy(), solve.keep(J),
                                        solve.factorizations)
                if it == max_iter:
                    break
                dx = solve(x, r, J, nrm, fun)
                if not np.isfinite(dx).all():
                    why = f"non-finite step at iteration {it}"
                    break
                if backtrack:
                    lam = 1.0
                    for _ in range(backtrack):
                        trial = x + lam * dx
                        if accept(trial, nrm) or lam < min_step:
                            break
                        lam *= 0.5
                    x = trial
                else:
                    x = x + dx
                if check_step is not None:
                    check_step(x)
    except NewtonStop as stop:
        why = stopped = str(stop)
    except Exception as exc:     # noqa: BLE001 - only FAILURES, re-raised otherwise
        if not failure(exc):
            raise
        why = f"{describe(exc)} at iteration {it}"
    best.message, best.failure = stopped, why
    best.factorizations = solve.factorizations
    best.steps = it
    return best


# -------------------------------------------------------------------- bisection
def bisect_threshold(holds: Callable[[float], bool], lo: float, hi: float, *, tol: float,
                     relative: bool = False) -> float | None:
    """Return the largest x in [lo, hi] at which a monotone property holds.

    The property is true below a threshold and false above it; the bisection stops at
    ``tol`` (times max(hi, 1e-3) when ``relative``).

    Returns None when it fails at ``lo`` and ``hi`` when it holds there; ``holds`` is
    called at lo, hi and the midpoints, in that order.
    """
    if not holds(lo):
        return None
    if holds(hi):
        return hi
    while hi - lo > (tol * max(hi, 1e-3) if relative else tol):
        mid = 0.5 * (lo + hi)
        if holds(mid):
            lo = mid
        else:
            hi = mid
    return lo


# ---------------------------------------------------------------- scalar roots
def root_in_bracket(f: Callable[[float], float], a: float, b: float, *, xtol: float,
                    rtol: float = 4 * np.finfo(float).eps, maxiter: int = 100) -> float:
    """Return a root of ``f`` in ``[a, b]``, where ``f(a)`` and ``f(b)`` differ in sign.

    Brent's method (R. P. Brent, *Algorithms for Minimization without Derivatives*,
    Prentice-Hall 1973, ch. 4: inverse quadratic interpolation, secant and bisection
    steps, the bracket kept), as ``scipy.optimize.brentq``; the workbench's only scalar
    root finder.

    Parameters
    ----------
    f : callable
        A continuous function of one float.
    a, b : float
        The bracket; ``f(a) * f(b) <= 0``.
    xtol, rtol : float
        The root is found to ``xtol + rtol * |root|``.
    maxiter : int
        Iteration limit.

    Returns
    -------
    float
        The root.

    Raises
    ------
    ValueError
        ``f(a)`` and ``f(b)`` have the same sign.
    RuntimeError
        No convergence in ``maxiter`` iterations.
    """
    from .brent import brentq  # scipy's brentq transcribed: no scipy.optimize import

    return float(brentq(f, a, b, xtol=xtol, rtol=rtol, maxiter=maxiter))
