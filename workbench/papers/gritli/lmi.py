"""LMI design of the limit-cycle tracking law (Gritli et al. 2017, Sect. 4, Appendix 2).

Error model (21), as corrected in ``docs/papers.md``::

    e' = A e + Dbar (f(x1) - f(x1r)) + Bbar w,   e = (e1, e3, e4),
    A = [[0, 1/I, 0], [bg - gamma - k1, -k3, -k4], [gamma + k1, k3, k4]],
    Bbar = [0, -1, 1],  Dbar = [0, bg - gamma, gamma],  C = [1, 0, 0]  (a 3-vector).

Theorem 2 (LMIs (71a)-(71d)) in S, R, M, alpha_1,2, beta_1,2 > 0, xi1 < 0, xi2 > 0, with
gamma_L = 2 (sigma - sin sigma) (the *second* gamma of the paper, (29b), (55)) and
q = 1 / (4 sigma)::

    (71a) [[xi2, xi2, xi2], [., q alpha1, 0], [., ., q alpha2]]                        > 0
    (71b) [[xi1, xi1, xi1], [., -q beta1, 0], [., ., -q beta2]]                        < 0
    (71c) [[S, -q S C, q S C, S], [., q alpha1 - xi2, -xi2, 0],
           [., ., q alpha2 - xi2, 0], [., ., ., eps xi2 I]]                           > 0   (8x8)
    (71d) [[A S + Bbar R + (.)' + M, 0, q S C, -q S C, S],
           [., -M - xi1 gL^2 Dbar Dbar', xi1 gL Dbar, xi1 gL Dbar, 0],
           [., ., -q beta1 - xi1, -xi1, 0], [., ., ., -q beta2 - xi1, 0],
           [., ., ., ., eps xi1 I]]                                                    < 0   (11x11)

(errata: in (54) "QG" means G Q, in (71d) zeta_1 is xi_1, the second block row reads
(-M - xi1 gL^2 Dbar Dbar', xi1 gL Dbar, xi1 gL Dbar, 0)); K = R S^{-1}.

A-posteriori verification (independent of the solver's status): the eigenvalues of every
block at the returned point; Theorem 1's (29a), (29b) with P = S^{-1}, mu3 = 1/(eps xi2),
mu_i = 1/alpha_i, eta_i = 1/beta_i, eta3 = -1/(eps xi1); and A + Bbar K Hurwitz.

Robust variant (Appendix 2, (92)-(95)), linearised here as in Sect. 4.3
---------------------------------------------------------------------------
With friction and disturbance, (93) adds A~ x + D5 zeta = delta1 D2 x3 + delta2 D3 x3
+ delta2 D4 x4 + D5 zeta.  Young's inequality (94) bounds each cross term with its own
M_i > 0, so (29b) becomes (95) with sum_i P M_i P in the (1,1) block and
Dfr' Mfr^{-1} Dfr = gL^2 Dbar' M1^{-1} Dbar + (d1 x3)^2 D2' M2^{-1} D2 + (d2 x3)^2 D3' M3^{-1} D3
+ (d2 x4)^2 D4' M4^{-1} D4 + rho^2 D5' M5^{-1} D5 in the (2,2) entry, where
Dfr = [gL Dbar; d1 x3 D2; d2 x3 D3; d2 x4 D4; rho D5] (15) and Mfr = diag(M1..M5).
The steps (39)-(55) go through unchanged with gamma Dbar -> Dfr and M -> Mfr: the
congruence with diag(S, 1) turns sum P M_i P into sum M_i; the Schur complement on Mfr
gives a 15x15 block; the matrix-inversion-lemma steps act only on the scalar phi_1.  The
robust (71d) is therefore the 23x23 LMI

    [[A S + Bbar R + (.)' + sum M_i, 0, q S C, -q S C, S],
     [., -Mfr - xi1 Dfr Dfr', xi1 Dfr, xi1 Dfr, 0],
     [., ., -q beta1 - xi1, -xi1, 0], [., ., ., -q beta2 - xi1, 0],
     [., ., ., ., eps xi1 I]]  < 0,

with (71a)-(71c) unchanged, and it is verified against (95) directly.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field, replace
from typing import Any, Mapping

import cvxpy as cp
import numpy as np

from ...core import Options, Result, Status, bad
from ...newton import bisect_threshold
from . import model as gritli


@dataclass(frozen=True)
class LMIOptions(Options):
    """Options of :func:`design`.

    Attributes
    ----------
    solver : str
        Any installed cvxpy SDP solver (default 'CLARABEL'; 'SCS', ...).
    mode : str
        'feasible' (find a point with strictness margin ``margin``), 'feasp' (maximise the
        margin t, as MATLAB's feasp, with every variable bounded by ``radius``) or
        'normalized' (maximise t with tr(S) = 1: the LMIs are homogeneous, so this fixes
        only the scale; best conditioned, used for the robust variant).
    margin : float
        Strictness margin of the 'feasible' mode (X > margin I). Default 1e-6.
    radius : float
        Variable bound in 'feasp' mode (Frobenius norm / absolute value). Default 1e3.
    verify_tol : float
        A strict inequality X > 0 counts as verified when lambda_min(X) > verify_tol |X|_2.
        Default 1e3 * machine epsilon (2.2e-13): a backward-stable symmetric eigensolver
        computes lambda_min to O(eps |X|_2), so a margin a thousand times above that is
        certified.  (The LMIs are homogeneous and their blocks mix eps xi I with entries
        of order 1e3 and more, so relative margins shrink like eps^2 as eps -> 0.)
    """

    solver: str = "CLARABEL"
    mode: str = "feasible"
    margin: float = 1e-6
    radius: float = 1e3
    verify_tol: float = 1e3 * float(np.finfo(float).eps)

    def validate(self) -> None:
        installed = tuple(cp.installed_solvers())
        if self.solver not in installed:
            raise bad("LMIOptions.solver", self.solver,
                      "an installed cvxpy solver: " + ", ".join(installed))
        self.choice("mode", ("feasible", "feasp", "normalized"))
        self.positive("margin", "radius", "verify_tol")


@dataclass(frozen=True)
class RobustBounds:
    """Bounds of Appendix 2: |delta1| <= d1, |delta2| <= d2, |x3| < x3, |x4| < x4,
    |zeta| < rho."""

    d1: float = 1e-3
    d2: float = 1e-3
    x3: float = 0.1
    x4: float = 0.12
    rho: float = 0.5

    def __post_init__(self):
        for k in ("d1", "d2", "x3", "x4", "rho"):
            if not getattr(self, k) >= 0:
                raise bad(f"RobustBounds.{k}", getattr(self, k), "a number >= 0")


@dataclass(frozen=True, eq=False, kw_only=True)
class LMIResult(Result):
    """An LMI design: ``K`` (3,), the decision variables, the closed-loop eigenvalues of
    A + Bbar K, per-block ``margins`` (min eigenvalue, sign-adjusted: > 0 is satisfied)
    and ``relative_margins`` (divided by the block's norm), ``verified`` (every relative
    margin > verify_tol: all blocks, (29a)/(29b) or (95), A + Bbar K Hurwitz),
    ``violated`` (names of the violated inequalities) and the solve time."""

    epsilon: float = np.nan
    K: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    variables: dict = field(default_factory=dict, repr=False)
    closed_loop_eigenvalues: np.ndarray = field(default_factory=lambda: np.zeros(0))
    margins: dict = field(default_factory=dict)
    relative_margins: dict = field(default_factory=dict)
    verified: bool = False
    violated: tuple = ()
    solver_status: str = ""
    solve_time: float = np.nan
    robust: RobustBounds | None = None


def error_matrices(values: Mapping[str, float]) -> dict[str, np.ndarray]:
    """A, Bbar, Dbar, C of (21) (corrected) and D2..D5 of Appendix 2."""
    m = gritli.matrices(values)
    d = gritli.derived(values)
    I, I2 = d["I"], values["I2"]
    return {"A": m["A"], "Bbar": m["Bbar"], "Dbar": m["Dbar"], "C": m["C"],
            "D2": np.array([0, -1, 0]) / I, "D3": np.array([0, -1, 1]) / I,
            "D4": np.array([0, 1, -1]) / I2, "D5": np.array([0, 1.0, 0])}


def _col(v) -> np.ndarray:
    return np.asarray(v, dtype=float).reshape(-1, 1)


def _sc(x) -> cp.Expression:
    return cp.reshape(x, (1, 1), order="C")


def _blocks(S, R, Ms, a1, a2, b1, b2, x1, x2, A, Bb, Dfr, C, sigma, eps, lib):
    """The four LMI matrices (71a)-(71d) (robust if Dfr stacks several blocks).

    ``lib`` is ``cp`` (expressions) or ``np`` (numbers, for the verification)."""
    q = 1 / (4 * sigma)
    Cc, Bc = _col(C), _col(Bb)
    nD = Dfr.shape[0]
    if lib is cp:
        bm, eye, zero = cp.bmat, np.eye, np.zeros
        s = _sc
        Mfr = cp.bmat([[Ms[i] if i == j else np.zeros((3, 3)) for j in range(len(Ms))]
                       for i in range(len(Ms))]) if len(Ms) > 1 else Ms[0]
        Msum = sum(Ms[1:], Ms[0])
    else:
        bm, eye, zero = np.block, np.eye, np.zeros

        def s(x):
            return np.array([[x]])

        Mfr = np.block([[Ms[i] if i == j else np.zeros((3, 3)) for j in range(len(Ms))]
                        for i in range(len(Ms))])
        Msum = sum(Ms[1:], Ms[0])
    SC = S @ Cc
    Dc = _col(Dfr)
    L71a = bm([[s(x2), s(x2), s(x2)], [s(x2), s(q * a1), zero((1, 1))],
               [s(x2), zero((1, 1)), s(q * a2)]])
    L71b = bm([[s(x1), s(x1), s(x1)], [s(x1), s(-q * b1), zero((1, 1))],
               [s(x1), zero((1, 1)), s(-q * b2)]])
    L71c = bm([[S, -q * SC, q * SC, S],
               [-q * SC.T, s(q * a1 - x2), s(-x2), zero((1, 3))],
               [q * SC.T, s(-x2), s(q * a2 - x2), zero((1, 3))],
               [S, zero((3, 1)), zero((3, 1)), eps * x2 * eye(3)]])
    AS = A @ S + Bc @ R
    L71d = bm([[AS + AS.T + Msum, zero((3, nD)), q * SC, -q * SC, S],
               [zero((nD, 3)), -Mfr - x1 * (Dc @ Dc.T), x1 * Dc, x1 * Dc, zero((nD, 3))],
               [q * SC.T, x1 * Dc.T, s(-q * b1 - x1), s(-x1), zero((1, 3))],
               [-q * SC.T, x1 * Dc.T, s(-x1), s(-q * b2 - x1), zero((1, 3))],
               [S, zero((3, nD)), zero((3, 1)), zero((3, 1)), eps * x1 * eye(3)]])
    return {"71a": (L71a, +1), "71b": (L71b, -1), "71c": (L71c, +1), "71d": (L71d, -1)}


def _sym(X):
    return (X + X.T) / 2


def _disturbance_stack(E: dict, gL: float, robust: RobustBounds | None) -> np.ndarray:
    if robust is None:
        return gL * E["Dbar"]
    r = robust
    return np.concatenate([gL * E["Dbar"], r.d1 * r.x3 * E["D2"], r.d2 * r.x3 * E["D3"],
                           r.d2 * r.x4 * E["D4"], r.rho * E["D5"]])


def design(values: Mapping[str, float], epsilon: float, sigma_deg: float, *,
           robust: RobustBounds | None = None,
           options: LMIOptions | None = None) -> LMIResult:
    """Solve Theorem 2 (or its robust variant) for the gain K of (22).

    Parameters
    ----------
    values : dict
        Model parameters (Table 1, gains at the reference k4).
    epsilon : float
        Dead-zone radius of (22), > 0.
    sigma_deg : float
        Constraint bound sigma of (1), in degrees, in (0, 90].
    robust : RobustBounds, optional
        Solve the linearised (95) of Appendix 2 instead of (71d).
    options : LMIOptions

    Returns
    -------
    LMIResult
        Status 'success' exactly when the a-posteriori verification holds (the solver's
        own status is recorded but not trusted); 'infeasible' or 'inaccurate' otherwise,
        with the violated inequalities and their margins in ``message``.
    """
    opts = options or LMIOptions()
    if not epsilon > 0:
        raise bad("epsilon", epsilon, "a number > 0")
    if not 0 < sigma_deg <= 90:
        raise bad("sigma", sigma_deg, "0 < sigma <= 90 deg")
    sigma = np.deg2rad(sigma_deg)
    gL = 2 * (sigma - np.sin(sigma))                      # the gamma of (29b), (55)
    E = error_matrices(values)
    Dfr = _disturbance_stack(E, gL, robust)
    nM = 1 if robust is None else 5
    S = cp.Variable((3, 3), symmetric=True)
    R = cp.Variable((1, 3))
    Ms = [cp.Variable((3, 3), symmetric=True) for _ in range(nM)]
    a1, a2, b1, b2, x1, x2 = (cp.Variable() for _ in range(6))
    L = _blocks(S, R, Ms, a1, a2, b1, b2, x1, x2, E["A"], E["Bbar"], Dfr, E["C"], sigma,
                epsilon, cp)
    t = cp.Variable() if opts.mode in ("feasp", "normalized") else opts.margin
    cons = []
    for (X, sgn) in L.values():
        cons.append(sgn * _sym(X) >> t * np.eye(X.shape[0]))
    cons += [Mi >> t * np.eye(3) for Mi in Ms]
    cons += [a1 >= t, a2 >= t, b1 >= t, b2 >= t, x1 <= -t, x2 >= t]
    if opts.mode == "feasp":
        r = opts.radius
        cons += [cp.norm(S, "fro") <= r, cp.norm(R) <= r] + [cp.norm(Mi, "fro") <= r
                                                             for Mi in Ms]
        cons += [cp.abs(v) <= r for v in (a1, a2, b1, b2, x1, x2)]
        obj: cp.Maximize | cp.Minimize = cp.Maximize(t)
    elif opts.mode == "normalized":
        # the LMIs are homogeneous of degree one (a cone): fix the scale by tr(S) = 1 and
        # maximise the margin t; t* > 0 certifies feasibility, K = R S^-1 is scale-free
        cons += [cp.trace(S) == 1]
        obj = cp.Maximize(t)
    else:
        obj = cp.Minimize(0)
    prob = cp.Problem(obj, cons)
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():   # "may be inaccurate": the verification decides
            warnings.simplefilter("ignore", UserWarning)
            prob.solve(solver=opts.solver)
    except cp.error.SolverError as e:
        return LMIResult(status=Status.SOLVER_ERROR,
                         message=f"{opts.solver} failed: {e}; try another solver",
                         options=opts, epsilon=epsilon, solver_status="error",
                         solve_time=time.perf_counter() - t0, robust=robust)
    elapsed = time.perf_counter() - t0
    if S.value is None:
        return LMIResult(status=Status.INFEASIBLE,
                         message=f"{opts.solver} status '{prob.status}': no point "
                         "returned; the LMIs are infeasible for these data (try a larger "
                         "epsilon or sigma)", options=opts, epsilon=epsilon,
                         solver_status=prob.status,
                         solve_time=elapsed, robust=robust)
    var = {"S": S.value, "R": R.value, "M": [Mi.value for Mi in Ms],
           "alpha1": a1.value, "alpha2": a2.value, "beta1": b1.value, "beta2": b2.value,
           "xi1": x1.value, "xi2": x2.value,
           "t": (t.value if isinstance(t, cp.Variable) else t)}
    return verify(values, epsilon, sigma_deg, var, prob.status, elapsed, opts, robust)


def verify(values: Mapping[str, float], epsilon: float, sigma_deg: float, var: dict,
           solver_status: str = "given", solve_time: float = np.nan,
           options: LMIOptions | None = None,
           robust: RobustBounds | None = None) -> LMIResult:
    """Check a candidate point a posteriori: LMI blocks, (29a), (29b) or (95), Hurwitz.

    Also usable on a gain alone: pass ``var = {"K": K}`` to check only A + Bbar K.
    """
    opts = options or LMIOptions()
    E = error_matrices(values)
    sigma = np.deg2rad(sigma_deg)
    gL = 2 * (sigma - np.sin(sigma))
    A, Bb, C = E["A"], E["Bbar"], E["C"]
    margins: dict[str, Any] = {}                # floats (numpy's among them)
    norms: dict[str, Any] = {}
    if "S" in var:
        S, R = np.asarray(var["S"]), np.asarray(var["R"]).reshape(1, 3)
        Ms = [np.asarray(Mi) for Mi in var["M"]]
        a1, a2, b1, b2, x1, x2 = (float(var[k]) for k in
                                  ("alpha1", "alpha2", "beta1", "beta2", "xi1", "xi2"))
        Dfr = _disturbance_stack(E, gL, robust)
        for name, (X, sgn) in _blocks(S, R, Ms, a1, a2, b1, b2, x1, x2, A, Bb, Dfr, C, sigma,
                                      epsilon, np).items():
            margins[name], norms[name] = _margin(sgn * _sym(X)), np.linalg.norm(X, 2)
        for i, Mi in enumerate(Ms, start=1):
            margins[f"M{i} > 0"], norms[f"M{i} > 0"] = _margin(_sym(Mi)), np.linalg.norm(Mi, 2)
        margins["scalars"] = min(a1, a2, b1, b2, -x1, x2)
        norms["scalars"] = max(abs(a1), abs(a2), abs(b1), abs(b2), abs(x1), abs(x2))
        # Theorem 1, reconstructed: P = S^-1 and the S-procedure multipliers
        P = np.linalg.inv(_sym(S))
        K = (R @ P).ravel()
        mu3, mu1, mu2 = 1 / (epsilon * x2), 1 / a1, 1 / a2
        eta1, eta2, eta3 = 1 / b1, 1 / b2, -1 / (epsilon * x1)
        Cc = _col(C)
        m29a = np.block([[P - mu3 * np.eye(3), (mu1 - mu2) * Cc],
                         [(mu1 - mu2) * Cc.T,
                          np.array([[epsilon * mu3 - 4 * sigma * (mu1 + mu2)]])]])
        PMP = sum(P @ Mi @ P for Mi in Ms)
        blocksD = ([gL * E["Dbar"]] if robust is None else
                   [gL * E["Dbar"], robust.d1 * robust.x3 * E["D2"],
                    robust.d2 * robust.x3 * E["D3"], robust.d2 * robust.x4 * E["D4"],
                    robust.rho * E["D5"]])
        dMd = sum(float(D @ np.linalg.solve(Mi, D)) for D, Mi in zip(blocksD, Ms, strict=False))
        PA = P @ A + P @ _col(Bb) @ K[None, :]
        m29b = np.block([[PA + PA.T + PMP + eta3 * np.eye(3), -(eta1 - eta2) * Cc],
                         [-(eta1 - eta2) * Cc.T,
                          np.array([[dMd - epsilon * eta3 + 4 * sigma * (eta1 + eta2)]])]])
        margins["29a"], norms["29a"] = _margin(_sym(m29a)), np.linalg.norm(m29a, 2)
        k29 = "95" if robust else "29b"
        margins[k29], norms[k29] = _margin(-_sym(m29b)), np.linalg.norm(m29b, 2)
    else:
        K = np.asarray(var["K"], dtype=float).ravel()
    eig = np.linalg.eigvals(A + _col(Bb) @ K[None, :])
    margins["Hurwitz A+BK"] = float(-eig.real.max())
    norms["Hurwitz A+BK"] = float(np.abs(eig).max())
    # a strict inequality holds numerically when its smallest eigenvalue exceeds
    # verify_tol times the matrix's norm (relative margin), whatever the solver said
    relative = {k: margins[k] / max(norms[k], 1e-300) for k in margins}
    violated = tuple(k for k, m in relative.items() if m <= opts.verify_tol)
    verified = not violated
    if verified:
        status = Status.SUCCESS
        msg = (f"verified a posteriori: every block, Theorem 1 and Hurwitz hold (smallest "
               f"relative margin {min(relative.values()):.2e}; solver '{solver_status}')")
    elif solver_status in ("infeasible", "infeasible_inaccurate"):
        status, msg = Status.INFEASIBLE, f"solver reports '{solver_status}'"
    else:
        status = Status.INACCURATE
        msg = (f"solver status '{solver_status}'; violated: " + ", ".join(
            f"{k} (margin {margins[k]:.2e})" for k in violated))
    return LMIResult(status=status, message=msg, options=opts, epsilon=epsilon, K=K, variables=var,
                     closed_loop_eigenvalues=eig, margins=margins, relative_margins=relative,
                     verified=verified,
                     violated=violated, solver_status=solver_status, solve_time=solve_time,
                     robust=robust)


def _margin(X: np.ndarray) -> float:
    """Smallest eigenvalue of a symmetric matrix (positive: the LMI X > 0 holds)."""
    return float(np.linalg.eigvalsh(X).min())


def robust_frontier(values: Mapping[str, float], epsilon: float, sigma_deg: float,
                    bounds: RobustBounds, rho_hi: float = 5.0, tol: float = 0.01,
                    options: LMIOptions | None = None) -> dict:
    """Largest disturbance bound rho for which the robust LMI verifies (bisection).

    Each trial is a full :func:`design` with its a-posteriori verification; returns
    {"rho_max", "design" (at rho_max), "trials"}."""
    opts = options or LMIOptions(mode="normalized")
    trials = []

    def ok(rho):
        r = design(values, epsilon, sigma_deg, robust=replace(bounds, rho=rho), options=opts)
        trials.append((rho, r.verified))
        return r

    designs = {}

    def holds(rho):
        designs[rho] = ok(rho)
        return designs[rho].verified

    rho_max = bisect_threshold(holds, 0.0, rho_hi, tol=tol, relative=True)
    return {"rho_max": rho_max, "design": designs[0.0 if rho_max is None else rho_max],
            "trials": trials}
