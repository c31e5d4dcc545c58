"""Equilibria, Routh-Hurwitz stability, Hopf points and the first Lyapunov coefficient.

Everything here works for any :class:`~workbench.models.base.Model` and any named
parameter; nothing is special-cased for one system.

Algorithms
----------
* Characteristic polynomial: Faddeev-LeVerrier on the *symbolic* CasADi Jacobian, so the
  coefficients are SX expressions in the parameters.
* Routh array and Hurwitz determinants (Gantmacher, *The Theory of Matrices*, vol. 2,
  Ch. XV), and the Hurwitz conditions of a quartic in closed form.
* Hopf points in one parameter (:func:`hurwitz_scan`): scan the (n-1)-th Hurwitz
  determinant for sign changes,
  then solve the defining system  F(x, a) = 0,  J v = i w v,  c^H v = 1  for
  (x, Re v, Im v, w, a) with the damped Newton of :mod:`workbench.newton` (dense LU)
  and exact CasADi Jacobians (:func:`newton`).
* First Lyapunov coefficient: Kuznetsov's invariant formula with exact second and third
  derivatives from CasADi (Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed.,
  2004, Sect. 5.4, eq. (5.62)-(5.66))::

      l1 = Re[<p, C(q,q,qb)> - 2 <p, B(q, A^-1 B(q,qb))> + <p, B(qb, (2iw - A)^-1 B(q,q))>]
           / (2 w)

  with A q = i w q, A^T p = -i w p, <q, q> = 1, <p, q> = 1, <a, b> = conj(a)^T b.
  ``l1_matcont`` = w * l1 is the value MATCONT prints (and papers computed with it
  quote).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import casadi as ca
import numpy as np

from .core import Options, Result, Status, bad, check_int
from .models.base import Model
from .newton import DenseSolve, root_in_bracket
from .newton import newton as _newton


# --------------------------------------------------------------------------- helpers
def _setup(model: Model, p: Mapping[str, float] | np.ndarray, u: Any = None):
    pv = p if isinstance(p, np.ndarray) else model.p_vector(p)
    F = ca.substitute(model.rhs, model.u, ca.DM(model.u_vector(u)))
    return pv, F


def jacobian(model: Model, x: Any, p: Mapping[str, float] | np.ndarray,
             u: Any = None) -> np.ndarray:
    """State Jacobian of ``model`` at ``(x, u, p)`` (exact, CasADi AD)."""
    pv = p if isinstance(p, np.ndarray) else model.p_vector(p)
    return np.array(model.jac_x(x, model.u_vector(u), pv), dtype=float)


# ------------------------------------------------------------ characteristic polynomial
def faddeev_leverrier(A):
    """Coefficients [1, a1, ..., an] of det(lambda I - A) (works on numpy and SX).

    Recursion: M_0 = 0, c_n = 1; M_k = A M_{k-1} + c_{n-k+1} I; c_{n-k} = -tr(A M_k) / k.
    """
    n = A.shape[0]
    symbolic = isinstance(A, (ca.SX, ca.MX))
    eye = ca.SX.eye(n) if symbolic else np.eye(n)
    mm = (lambda X, Y: ca.mtimes(X, Y)) if symbolic else (lambda X, Y: X @ Y)
    tr = ca.trace if symbolic else np.trace
    coeffs: list[Any] = [1]
    M = 0 * eye
    for k in range(1, n + 1):
        M = mm(A, M) + coeffs[-1] * eye
        coeffs.append(-tr(mm(A, M)) / k)
    return ca.vertcat(*coeffs) if symbolic else np.array(coeffs, dtype=float)


def charpoly_function(model: Model, x_eq: Any, u: Any = None) -> ca.Function:
    """``casadi.Function`` p -> [1, a1, ..., an], the characteristic polynomial of the
    Jacobian at the fixed point ``x_eq`` as symbolic expressions in the parameters."""
    Jsym = ca.jacobian(_setup(model, model.p_vector(), u)[1], model.x)
    Jsym = ca.substitute(Jsym, model.x, ca.DM(np.asarray(x_eq, dtype=float)))
    return ca.Function(f"{model.name}_charpoly", [model.p], [faddeev_leverrier(Jsym)],
                       ["p"], ["coeffs"])


@dataclass(frozen=True, eq=False, kw_only=True)
class RouthResult(Result):
    """Routh array of a real polynomial.

    Attributes
    ----------
    table : list of list of float
        Rows s^n, s^(n-1), ..., s^0.
    first_column : ndarray
    sign_changes : int
        Number of roots with positive real part (when not ``degenerate``).
    stable : bool
        All roots in the open left half-plane.
    degenerate : bool
        A zero appeared in the first column (a root on or symmetric about the axis).
    """

    table: list = field(default_factory=list)
    first_column: np.ndarray = field(default_factory=lambda: np.zeros(0))
    sign_changes: int = 0
    stable: bool = False
    degenerate: bool = False


def routh_array(coeffs, rtol: float = 1e-12) -> RouthResult:
    """Routh array of ``coeffs`` = [a0 (leading), a1, ..., an] (module notes)."""
    c = np.asarray(coeffs, dtype=float)
    if c.ndim != 1 or c.size < 2 or c[0] == 0:
        raise bad("coeffs", coeffs, "a 1-D polynomial with non-zero leading coefficient")
    c = c / c[0]
    n = c.size - 1
    width = n // 2 + 1
    rows = [np.zeros(width), np.zeros(width)]
    rows[0][: len(c[0::2])] = c[0::2]
    rows[1][: len(c[1::2])] = c[1::2]
    scale = np.max(np.abs(c))
    degenerate = False
    for _ in range(n - 1):
        a, b = rows[-2], rows[-1]
        if abs(b[0]) <= rtol * scale:
            degenerate = True
            b = b.copy()
            b[0] = rtol * scale  # epsilon method: count as a small positive pivot
        new = np.zeros(width)
        for j in range(width - 1):
            new[j] = (b[0] * a[j + 1] - a[0] * b[j + 1]) / b[0]
        rows.append(new)
    first = np.array([r[0] for r in rows[: n + 1]])
    signs = np.sign(first[np.abs(first) > rtol * scale])
    changes = int(np.sum(signs[1:] != signs[:-1]))
    stable = (not degenerate) and bool(np.all(first > 0))
    msg = ("all roots in the open left half-plane" if stable else
           f"{changes} root(s) in the right half-plane" +
           (" (degenerate: zero pivot, epsilon method used)" if degenerate else ""))
    return RouthResult(status=Status.SUCCESS, message=msg, options=None,
                       table=[list(r) for r in rows[: n + 1]], first_column=first,
                       sign_changes=changes, stable=stable, degenerate=degenerate)


def hurwitz_determinants(coeffs) -> np.ndarray:
    """Leading principal minors Delta_1..Delta_n of the Hurwitz matrix of a monic poly."""
    c = np.asarray(coeffs, dtype=float)
    c = c / c[0]
    n = c.size - 1
    Hm = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            k = 2 * (j + 1) - (i + 1)
            if 0 <= k <= n:
                Hm[i, j] = c[k]
    return np.array([np.linalg.det(Hm[:k, :k]) for k in range(1, n + 1)])


def _hurwitz_sx(c: ca.SX) -> ca.SX:
    """Symbolic (n-1)-th Hurwitz determinant of monic coefficients ``c`` (SX column)."""
    n = c.numel() - 1
    Hm = ca.SX.zeros(n - 1, n - 1)
    for i in range(n - 1):
        for j in range(n - 1):
            k = 2 * (j + 1) - (i + 1)
            if 0 <= k <= n:
                Hm[i, j] = c[k]
    return ca.det(Hm)


def quartic_conditions(coeffs) -> dict[str, float]:
    """Hurwitz conditions for P = l^4 + a1 l^3 + a2 l^2 + a3 l + a4: every root in
    Re l < 0 iff all four returned values are positive (then a1 a2 - a3 > 0 and the
    fourth Hurwitz determinant a4 (a1 a2 a3 - a3^2 - a1^2 a4) > 0 follow)."""
    _, a1, a2, a3, a4 = (float(v) for v in np.asarray(coeffs) / coeffs[0])
    return {"a1": a1, "a3": a3, "a4": a4,
            "a1a2a3-a3^2-a1^2a4": a1 * a2 * a3 - a3 ** 2 - a1 ** 2 * a4}


# ----------------------------------------------------------------------- equilibria
@dataclass(frozen=True)
class NewtonOptions(Options):
    """Newton solves with exact CasADi Jacobians.

    Attributes
    ----------
    tol : float
        Residual tolerance (infinity norm). Default 1e-12.
    max_iter : int
        Iteration limit. Default 50.
    """

    tol: float = 1e-12
    max_iter: int = 50

    def validate(self) -> None:
        self.positive("tol")
        self.integer("max_iter", 1)


@dataclass(frozen=True, eq=False, kw_only=True)
class EquilibriumResult(Result):
    """An equilibrium with its Jacobian and eigenvalues."""

    x: np.ndarray = field(default_factory=lambda: np.zeros(0))
    jacobian: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    eigenvalues: np.ndarray = field(default_factory=lambda: np.zeros(0))
    residual: float = np.inf

    @property
    def stable(self) -> bool:
        return bool(np.all(self.eigenvalues.real < 0))


def newton(G: ca.Function, w0, args: tuple = (), options: NewtonOptions | None = None):
    """Damped Newton on ``G(w, *args) = 0`` with its exact CasADi Jacobian (dense LU,
    step halved while the residual does not fall; :func:`workbench.newton.newton`).

    Returns ``(w, residual_norm, iterations, converged)``; the best iterate is returned
    on failure.
    """
    opts = options or NewtonOptions()
    w = ca.SX.sym("w", G.size1_in(0))
    sym_args = [ca.SX.sym(f"a{i}", G.sparsity_in(i + 1)) for i in range(len(args))]
    r = G(w, *sym_args)
    RJ = ca.Function("RJ", [w, *sym_args], [r, ca.jacobian(r, w)])

    def fun(x, jac=True):
        res, J = RJ(x, *args)
        return np.array(res, dtype=float).ravel(), np.array(J, dtype=float)

    rep = _newton(fun, w0, DenseSolve(), tol=opts.tol, max_iter=opts.max_iter,
                  backtrack=20, min_step=1e-4)
    return rep.w, rep.residual, (rep.iterations if rep.converged else opts.max_iter), \
        rep.converged


def equilibrium(model: Model, x_guess: Any, p: Mapping[str, float] | np.ndarray, *,
                u: Any = None, options: NewtonOptions | None = None) -> EquilibriumResult:
    """Solve F(x) = 0 from ``x_guess`` by Newton and return the Jacobian and eigenvalues."""
    opts = options or NewtonOptions()
    pv, F = _setup(model, p, u)
    G = ca.Function("G", [model.x, model.p], [F])
    x, res, it, ok = newton(G, x_guess, (pv,), opts)
    J = jacobian(model, x, pv, u)
    status = Status.SUCCESS if ok else Status.NOT_CONVERGED
    msg = (f"converged in {it} Newton steps" if ok else
           f"Newton did not converge (residual {res:.2e}); try a closer x_guess or raise "
           "NewtonOptions.max_iter")
    return EquilibriumResult(status=status, message=msg, options=opts, x=x, jacobian=J,
                             eigenvalues=np.linalg.eigvals(J), residual=res)


# ------------------------------------------------------------------------- Hopf points
@dataclass(frozen=True)
class HurwitzOptions(Options):
    """Options of :func:`hurwitz_scan`.

    Attributes
    ----------
    n_scan : int
        Grid points for the sign scan of the Hurwitz determinant. Default 2001.
    newton : NewtonOptions
        For the defining system of the Hopf point.
    """

    n_scan: int = 2001
    newton: NewtonOptions = field(default_factory=NewtonOptions)

    def validate(self) -> None:
        self.integer("n_scan", 3)


@dataclass(frozen=True, eq=False, kw_only=True)
class HopfPoint(Result):
    """A located Hopf point of an equilibrium branch.

    Attributes
    ----------
    parameter : str
        Name of the bifurcation parameter.
    value : float
        Its critical value (from the Newton solve of the defining system).
    value_hurwitz : float
        The same point as a root of the (n-1)-th Hurwitz determinant (Brent,
        :func:`workbench.newton.root_in_bracket`).
    x : ndarray
        Equilibrium.
    omega, period : float
        Imaginary part of the critical pair and 2 pi / omega.
    dmu : float
        Transversality Re d lambda / d parameter (non-zero: the Hopf theorem's
        transversality condition).
    l1_kuznetsov, l1_matcont : float
        First Lyapunov coefficient, Kuznetsov (1/(2w)) and MATCONT (w * l1) conventions.
    criticality : str
        'subcritical' (l1 > 0) or 'supercritical' (l1 < 0).
    q, p : ndarray (complex)
        Right eigenvector (|q| = 1) and adjoint (<p, q> = 1).
    eigenvalues : ndarray
    residual : float
        Infinity norm of the defining system at the solution.
    """

    parameter: str = ""
    value: float = np.nan
    value_hurwitz: float = np.nan
    x: np.ndarray = field(default_factory=lambda: np.zeros(0))
    omega: float = np.nan
    period: float = np.nan
    dmu: float = np.nan
    l1_kuznetsov: float = np.nan
    l1_matcont: float = np.nan
    criticality: str = ""
    q: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    p: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    eigenvalues: np.ndarray = field(default_factory=lambda: np.zeros(0))
    residual: float = np.inf
    #: the full parameter vector at the Hopf point (the bifurcation parameter included)
    parameters: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)

    def summary(self) -> dict:
        return {self.parameter: self.value, "omega": self.omega, "period": self.period,
                "l1_kuznetsov": self.l1_kuznetsov, "l1_matcont": self.l1_matcont,
                "criticality": self.criticality}


@dataclass(frozen=True, eq=False, kw_only=True)
class HopfSearchResult(Result):
    """All Hopf points found in a parameter interval (sorted by the parameter)."""

    points: list = field(default_factory=list)
    scan: dict = field(default_factory=dict, repr=False)


def _with_param(pv: np.ndarray, k: int, value: float) -> np.ndarray:
    out = pv.copy()
    out[k] = value
    return out


def hurwitz_scan(model: Model, parameter: str, start: Any, interval: tuple[float, float],
                 params: Mapping[str, float] | None = None, *,
                 options: HurwitzOptions | None = None, u: Any = None) -> HopfSearchResult:
    """Locate the Hopf points of the equilibrium ``start`` for ``parameter`` in ``interval``.

    A scan of the (n-1)-th Hurwitz determinant at a fixed equilibrium, unlike
    :func:`workbench.hopf_points`, which follows the equilibrium branch by continuation.

    Parameters
    ----------
    model : Model
    parameter : str
        Name of the bifurcation parameter (any model parameter).
    start : array_like, shape (n,)
        The equilibrium (Newton-corrected at each Hopf point if it moves).
    interval : (float, float)
        Search interval, lo < hi.
    params : dict, optional
        Values of the other parameters (defaults where absent).
    options : HurwitzOptions, optional
        The scan's grid and the Newton options of the refinement.
    u : array_like, optional
        Constant inputs (default zeros).

    Returns
    -------
    HopfSearchResult
        ``points`` holds :class:`HopfPoint` objects with omega, period, transversality and
        both conventions of the first Lyapunov coefficient.

    Notes
    -----
    The scan evaluates the symbolic (n-1)-th Hurwitz determinant, which vanishes when a
    pair of eigenvalues sums to zero; a sign change with omega^2 <= 0 (a neutral saddle)
    is discarded.  Each crossing is then refined on the defining system with Newton.
    """
    opts = options or HurwitzOptions()
    lo, hi = (float(v) for v in interval)
    if not lo < hi:
        raise bad("interval", interval, "(lo, hi) with lo < hi")
    k = model.parameters.index(parameter)
    pv = model.p_vector(params or {})
    x_eq = np.asarray(start, dtype=float)
    cp = charpoly_function(model, x_eq, u)
    hurw = ca.Function("hurw", [model.p], [_hurwitz_sx(cp(model.p))])
    grid = np.linspace(lo, hi, check_int("HurwitzOptions.n_scan", opts.n_scan, 3))
    P = np.repeat(pv[:, None], grid.size, axis=1)
    P[k, :] = grid
    dvals = np.array(hurw.map(grid.size)(P), dtype=float).ravel()
    points: list[HopfPoint] = []
    roots = [float(grid[i]) for i in np.nonzero(dvals == 0)[0]]      # exactly on the grid
    for i in np.nonzero(np.sign(dvals[:-1]) * np.sign(dvals[1:]) < 0)[0]:
        roots.append(root_in_bracket(lambda a: float(hurw(_with_param(pv, k, a))),
                                     grid[i], grid[i + 1], xtol=1e-15,
                                     rtol=4 * np.finfo(float).eps, maxiter=200))
    for a_h in sorted(roots):
        hp = refine_hopf(model, k, a_h, pv, x_eq, u, opts.newton)
        # one point once: where the determinant vanishes identically at x_eq (the
        # equilibrium moves with the parameter) every grid root refines to it
        if hp is not None and not any(
                abs(q.value - hp.value) <= 1e-9 * max(1.0, abs(hp.value))
                and np.allclose(q.x, hp.x, atol=1e-8) for q in points):
            points.append(hp)
    points.sort(key=lambda h: h.value)
    msg = f"{len(points)} Hopf point(s) of {parameter} in [{lo:g}, {hi:g}]"
    return HopfSearchResult(status=Status.SUCCESS, message=msg, options=opts, points=points,
                            scan={"grid": grid, "hurwitz": dvals})


def refine_hopf(model: Model, k: int, a0: float, pv: np.ndarray, x_eq: np.ndarray,
                u: Any = None, nopts: NewtonOptions | None = None) -> HopfPoint | None:
    """The Hopf point near parameter ``p[k] = a0`` and equilibrium ``x_eq``, by Newton on
    the defining system F = 0, J v = i omega v (normalised); None at a neutral saddle.
    First Lyapunov coefficient and transversality at the solution."""
    nopts = nopts or NewtonOptions()
    n = model.nx
    _, F = _setup(model, pv, u)
    J0 = jacobian(model, x_eq, _with_param(pv, k, a0), u)
    lam, V = np.linalg.eig(J0)
    j = int(np.argmin(np.abs(lam.real) + (np.abs(lam.imag) < 1e-12) * 1e300))
    if abs(lam[j].imag) < 1e-12:
        return None  # neutral saddle: Hurwitz determinant zero with real eigenvalues
    if lam[j].imag < 0:
        lam, V = lam.conj(), V.conj()
    v0 = V[:, j] / np.linalg.norm(V[:, j])
    c = v0.copy()
    # Defining system in w = (x, vr, vi, omega, a):
    w = ca.SX.sym("w", 3 * n + 2)
    xs, vr, vi, om, a = w[:n], w[n:2 * n], w[2 * n:3 * n], w[3 * n], w[3 * n + 1]
    psym = ca.SX(ca.DM(pv))
    psym[k] = a
    Fa = ca.substitute(F, ca.vertcat(model.x, model.p), ca.vertcat(xs, psym))
    Ja = ca.jacobian(Fa, xs)
    cr, ci = c.real, c.imag
    res = ca.vertcat(Fa, ca.mtimes(Ja, vr) + om * vi, ca.mtimes(Ja, vi) - om * vr,
                     ca.dot(ca.DM(cr), vr) + ca.dot(ca.DM(ci), vi) - 1,
                     ca.dot(ca.DM(cr), vi) - ca.dot(ca.DM(ci), vr))
    G = ca.Function("hopf_system", [w], [res])
    w0 = np.concatenate([x_eq, v0.real, v0.imag, [lam[j].imag, a0]])
    sol, resid, _, ok = newton(G, w0, (), nopts)
    xh, omega, ah = sol[:n], float(sol[3 * n]), float(sol[3 * n + 1])
    ph = _with_param(pv, k, ah)
    l1 = first_lyapunov(model, xh, ph, u)
    dmu = eigenvalue_derivative(model, xh, ph, k, l1["q"], l1["p"], u)
    crit = ("subcritical" if l1["l1_kuznetsov"] > 0 else "supercritical"
            if l1["l1_kuznetsov"] < 0 else "degenerate")
    status = Status.SUCCESS if ok else Status.NOT_CONVERGED
    msg = (f"Hopf point {model.parameters.names[k]} = {ah:.12g}, omega = {omega:.10g}"
           if ok else f"Newton on the Hopf system did not converge (residual {resid:.1e})")
    return HopfPoint(status=status, message=msg, options=nopts,
                     parameter=model.parameters.names[k], value=ah, value_hurwitz=a0, x=xh,
                     omega=abs(omega),
                     period=2 * np.pi / abs(omega), dmu=dmu, l1_kuznetsov=l1["l1_kuznetsov"],
                     l1_matcont=l1["l1_matcont"],
                     criticality=crit, q=l1["q"], p=l1["p"],
                     eigenvalues=np.linalg.eigvals(jacobian(model, xh, ph, u)),
                     residual=resid, parameters=ph)


# -------------------------------------------------------- multilinear forms and l1
def multilinear_forms(model: Model, u: Any = None) -> tuple[ca.Function, ca.Function]:
    """Exact second and third derivatives of F as real multilinear Functions.

    ``B(x, p, a, b) = sum_jk d2F/dx_j dx_k a_j b_k`` and ``C(x, p, a, b, c)`` likewise,
    from nested directional derivatives (``casadi.jtimes``).
    """
    _, F = _setup(model, model.p_vector(), u)
    n = model.nx
    a, b, c = ca.SX.sym("a", n), ca.SX.sym("b", n), ca.SX.sym("c", n)
    Fa = ca.jtimes(F, model.x, a)
    Bab = ca.jtimes(Fa, model.x, b)
    Cabc = ca.jtimes(Bab, model.x, c)
    return (ca.Function("B", [model.x, model.p, a, b], [Bab]),
            ca.Function("C", [model.x, model.p, a, b, c], [Cabc]))


def _complex_multilinear(fn: ca.Function, x, pv, *vecs) -> np.ndarray:
    """Evaluate a real multilinear form on complex arguments by multilinearity."""
    out = np.zeros(len(x), dtype=complex)
    m = len(vecs)
    for mask in range(2 ** m):
        args, factor = [], 1.0 + 0j
        for i, v in enumerate(vecs):
            if mask >> i & 1:
                args.append(np.imag(v))
                factor *= 1j
            else:
                args.append(np.real(v))
        out += factor * np.array(fn(x, pv, *args), dtype=float).ravel()
    return out


def first_lyapunov(model: Model, x: Any, p: Mapping[str, float] | np.ndarray,
                   u: Any = None) -> dict[str, Any]:
    """First Lyapunov coefficient at a Hopf point (Kuznetsov's formula, exact derivatives).

    Returns a dict with ``l1_kuznetsov``, ``l1_matcont`` (= omega * l1_kuznetsov, the
    value MATCONT prints), ``omega``, the eigenvectors ``q`` (|q| = 1) and ``p``
    (<p, q> = 1), and ``c1`` (the normal-form coefficient, Re c1 = omega * l1).
    """
    pv = p if isinstance(p, np.ndarray) else model.p_vector(p)
    x = np.asarray(x, dtype=float)
    A = jacobian(model, x, pv, u)
    lam, V = np.linalg.eig(A)
    j = int(np.argmin(np.abs(lam.real) - 1e-300 * (lam.imag > 0) + (lam.imag <= 0) * 1e300))
    omega = float(lam[j].imag)
    q = V[:, j] / np.linalg.norm(V[:, j])
    lamT, W = np.linalg.eig(A.T)
    i = int(np.argmin(np.abs(lamT - (-1j * omega))))
    pvec = W[:, i]
    pvec = pvec / np.conj(np.vdot(pvec, q))  # <p, q> = conj(p)^T q = 1
    if np.linalg.cond(A) > 1e14:
        # a zero eigenvalue beside +-i omega (zero-Hopf, codimension 2): the centre
        # manifold is 3-dimensional and l1 of the Hopf normal form is not defined
        return {"l1_kuznetsov": float("nan"), "l1_matcont": float("nan"), "omega": omega,
                "q": q, "p": pvec, "c1": complex("nan")}
    Bf, Cf = multilinear_forms(model, u)
    qb = q.conj()
    Bqq = _complex_multilinear(Bf, x, pv, q, q)
    Bqqb = _complex_multilinear(Bf, x, pv, q, qb)
    Cqqqb = _complex_multilinear(Cf, x, pv, q, q, qb)
    h11 = np.linalg.solve(A, Bqqb)
    h20 = np.linalg.solve(2j * omega * np.eye(len(x)) - A, Bqq)
    g = (np.vdot(pvec, Cqqqb) - 2 * np.vdot(pvec, _complex_multilinear(Bf, x, pv, q, h11))
         + np.vdot(pvec, _complex_multilinear(Bf, x, pv, qb, h20)))
    l1 = float(g.real / (2 * omega))
    return {"l1_kuznetsov": l1, "l1_matcont": omega * l1, "omega": omega, "q": q,
            "p": pvec, "c1": g / 2}


def eigenvalue_derivative(model: Model, x: Any, pv: np.ndarray, k: int, q: np.ndarray,
                          pl: np.ndarray, u: Any = None) -> float:
    """Re d lambda / d p_k of the critical eigenvalue, equilibrium motion included.

    d lambda = <p, (J_a + J_x[dx/da]) q> with dx/da = -F_x^{-1} F_a and <p, q> = 1.
    """
    _, F = _setup(model, pv, u)
    fx = jacobian(model, x, pv, u)
    fa = np.array(model.jac_p(x, model.u_vector(u), pv), dtype=float)[:, k]
    if np.linalg.cond(fx) > 1e14:       # zero eigenvalue: the equilibrium does not move
        return float("nan")             # smoothly with the parameter (zero-Hopf point)
    dxda = -np.linalg.solve(fx, fa)
    xa = ca.SX.sym("xa", model.nx)
    dJq_dp = ca.Function("dJq", [model.x, model.p, xa],
                         [ca.jacobian(ca.jtimes(F, model.x, xa), model.p)])
    Bf, _ = multilinear_forms(model, u)
    dJq = (np.array(dJq_dp(x, pv, q.real), dtype=float)[:, k]
           + 1j * np.array(dJq_dp(x, pv, q.imag), dtype=float)[:, k]
           + _complex_multilinear(Bf, x, pv, q, dxda.astype(complex)))
    return float(np.vdot(pl, dJq).real)


# ------------------------------------------------------------------ stability charts
@dataclass(frozen=True, eq=False, kw_only=True)
class ChartResult(Result):
    """Stability of an equilibrium over a grid of two parameters.

    ``names`` the two parameters, ``grids`` their values, ``max_real`` (na, nb) the
    largest real part of the Jacobian's eigenvalues, ``stable`` = max_real < 0,
    ``jacobians`` (na, nb, n, n)."""

    names: tuple = ()
    grids: tuple = ()
    max_real: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    stable: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), dtype=bool))
    jacobians: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)


def stability_chart(model: Model, a: tuple[str, Any], b: tuple[str, Any],
                    p: Mapping[str, float] | np.ndarray, x_eq: Any, *, u: Any = None
                    ) -> ChartResult:
    """Linear stability of the equilibrium ``x_eq`` over the grid ``a`` x ``b``.

    Parameters
    ----------
    a, b : (str, array_like)
        Parameter names and their grid values.
    p : dict or ndarray
        The other parameters.
    x_eq : array_like
        The equilibrium (one that does not move with a and b, such as the origin of a
        feedback loop).

    Returns
    -------
    ChartResult
        The Jacobian at every grid point (one mapped CasADi evaluation) and the largest
        real part of its eigenvalues.
    """
    (na, ga), (nb, gb) = a, b
    ka, kb = model.parameters.index(na), model.parameters.index(nb)
    ga, gb = np.asarray(ga, dtype=float), np.asarray(gb, dtype=float)
    pv, _F = _setup(model, p, u)
    A, B = np.meshgrid(ga, gb, indexing="ij")
    P = np.repeat(pv[:, None], A.size, axis=1)
    P[ka], P[kb] = A.ravel(), B.ravel()
    n = model.nx
    Jf = model.jac_x.map(A.size)
    J = np.array(Jf(np.tile(np.asarray(x_eq, float)[:, None], A.size),
                    np.tile(model.u_vector(u)[:, None], A.size), P), dtype=float)
    J = J.reshape(n, A.size, n).transpose(1, 0, 2).reshape(*A.shape, n, n)
    maxre = np.linalg.eigvals(J).real.max(axis=-1)
    return ChartResult(status=Status.SUCCESS, message=f"{A.size} grid points in ({na}, {nb})",
                       names=(na, nb), grids=(ga, gb), max_real=maxre, stable=maxre < 0,
                       jacobians=J)
