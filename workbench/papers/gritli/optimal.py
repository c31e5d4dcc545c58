"""Optimal tracking of the self-generated limit cycle (Gritli et al. 2017, Sect. 3-5).

The same plant, reference, saturation and scenarios as :mod:`workbench.papers.gritli.tracking`; the
controllers differ only in how v is computed.

Cost (one definition for every controller)
------------------------------------------
J = int_0^T (e_bar' Q e_bar + r v^2) dt with e_bar = (e1, e3, e4) the error of (21) and
Bryson weights :class:`CostWeights`: Q = diag(1/e1s^2, 1/p1s^2, 1/p2s^2), r = 1/vs^2,
e1s = 1 deg, p1s, p2s = 10 % of the reference cycle's max |p1|, |p2|, vs = 1 N m.

Controllers
-----------
* LQR (:func:`lqr_design`): python-control's ``lqr`` on the error dynamics (A, Bbar) of
  (21) with the weights above; w = K e_bar with K = -K_lqr, then the law (20), (73) of the
  LMI design: v = sat(-k2 e2 + w).  Checked by its Riccati residual.
* NMPC (:class:`NMPC`): on the nonlinear closed loop (8)/(15) (nominal: no friction, no
  disturbance), horizon ~ one period, |v| <= vmax, v held over the sampling period Ts.
  Multiple shooting with RK4 steps (intervals of ~10 ms, :class:`NMPCOptions`); the
  reference is predicted by the same model from its current state and enters the stages
  as parameters (:func:`ocp_functions`); terminal cost e_bar' P e_bar with the LQR's
  Riccati solution P (the cost-to-go of the linearisation), so the finite horizon
  approximates the infinite one.  Solved by the real-time iteration on HPIPM (default,
  :mod:`workbench.ocp`), or by CasADi's SQP, IPOPT or FATROP on the same NLP, each
  warm-started from the shifted previous solution.
* Optimal transfer (:func:`transfer`): open loop from the scenario's initial state onto
  the cycle, one OCP: minimum J over [0, T] (the bound the feedback designs are measured
  against on the nominal scenario), or minimum time with e_bar(T) = 0.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import casadi as ca
import numpy as np

from ...cas import RK4_WEIGHTS, rk4_stages, rk4_step
from ...core import Options, Result, Status, bad
from ...ocp import GaussNewtonOCP, GNOptions, warm_start_inputs
from . import model as gritli
from . import tracking as T
from .lmi import design as lmi_design
from .lmi import error_matrices


# ------------------------------------------------------------------------- cost
@dataclass(frozen=True)
class CostWeights(Options):
    """Bryson scales of the tracking cost: e1 (deg), p1, p2 (N m s) and v (N m).

    Defaults: 1 deg, and 10 % of the reference cycle's max |p1| = 0.0719 and
    max |p2| = 0.1015 N m s (Table 1, k4 = 27.201); 1 N m (the IDA-PBC torque is ~3 N m).
    """

    e1_deg: float = 1.0
    p1: float = 0.0072
    p2: float = 0.0101
    v: float = 1.0

    def validate(self) -> None:
        self.positive("e1_deg", "p1", "p2", "v")

    @property
    def Q(self) -> np.ndarray:
        """Weight on e_bar = (e1, e3, e4)."""
        return np.diag([1 / np.deg2rad(self.e1_deg) ** 2, 1 / self.p1 ** 2, 1 / self.p2 ** 2])

    @property
    def r(self) -> float:
        return 1 / self.v ** 2


def stage_cost(e: np.ndarray, v: np.ndarray, w: CostWeights) -> np.ndarray:
    """e_bar' Q e_bar + r v^2 for rows e = (e1, e2, e3, e4)."""
    eb = np.asarray(e)[..., [0, 2, 3]]
    return np.einsum("...i,ij,...j->...", eb, w.Q, eb) + w.r * np.asarray(v) ** 2


def tracking_cost(res, weights: CostWeights) -> float:
    """J of a :class:`~workbench.papers.gritli.tracking.TrackingResult` (trapezoidal rule
    on its grid)."""
    return T.integral(res.t, stage_cost(res.e, res.v, weights))


# ------------------------------------------------------------------------- LQR
@dataclass(frozen=True, eq=False, kw_only=True)
class LQRResult(Result):
    """LQR on (A, Bbar): gain K of w = K e_bar, Riccati solution P, closed-loop
    eigenvalues, and the relative Riccati residual."""

    K: np.ndarray = field(default_factory=lambda: np.zeros(3))
    P: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    eigenvalues: np.ndarray = field(default_factory=lambda: np.zeros(0))
    riccati_residual: float = np.nan
    Q: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    R: float = np.nan


def riccati_residual(A, B, Q, R, P) -> float:
    """|A'P + PA - P B R^-1 B' P + Q| / |Q| (Frobenius): zero for the CARE solution."""
    B = np.asarray(B, float).reshape(A.shape[0], -1)
    Rm = np.atleast_2d(R)
    res = A.T @ P + P @ A - P @ B @ np.linalg.solve(Rm, B.T @ P) + Q
    return float(np.linalg.norm(res) / np.linalg.norm(Q))


def lqr_design(values: Mapping[str, float], weights: CostWeights | None = None) -> LQRResult:
    """python-control ``lqr`` on the corrected error dynamics (21) (module notes)."""
    import control

    w = weights or CostWeights()
    E = error_matrices(values)
    A, B = E["A"], E["Bbar"].reshape(3, 1)
    Klqr, P, ev = control.lqr(A, B, w.Q, np.array([[w.r]]))
    K = -np.asarray(Klqr).ravel()
    res = riccati_residual(A, B, w.Q, w.r, np.asarray(P))
    return LQRResult(status=Status.SUCCESS,
                     message=f"LQR: closed-loop eigenvalues {np.round(ev, 3)}",
                     options=w, K=K,
                     P=np.asarray(P), eigenvalues=np.asarray(ev), riccati_residual=res, Q=w.Q,
                     R=w.r)


# ------------------------------------------------------------------------- OCP pieces
def _augmented(values: Mapping[str, float], weights: CostWeights) -> ca.Function:
    """F(z, v) of z = (x, x_r, c): the plant under (8) with v (nominal: no friction or
    disturbance), the reference (16) and the running cost c' = e_bar' Q e_bar + r v^2."""
    cl = gritli.closed_loop()
    pv = cl.p_vector({**values, "delta1": 0.0, "delta2": 0.0})
    z, v = ca.SX.sym("z", NZ + 1), ca.SX.sym("v")
    eb = _ebar(z)
    f = ca.vertcat(cl.f(z[:4], ca.vertcat(v, 0), pv), cl.f(z[4:8], ca.vertcat(0, 0), pv),
                   ca.bilin(ca.DM(weights.Q), eb, eb) + weights.r * v ** 2)
    return ca.Function("F", [z, v, ca.SX.sym("p", 0)], [f])


#: size of the augmented state (x, x_r); the OCPs carry the running cost as one more
NZ = 8


def _rk4(F: ca.Function, substeps: int) -> ca.Function:
    """step(z, v, h) -> (z(h), cost over the step): RK4 with the running cost as a
    quadrature state (so the OCP costs are integrals, not node sums)."""
    z, v, h = ca.SX.sym("z", NZ), ca.SX.sym("v"), ca.SX.sym("h")
    zf = rk4_step(F, substeps)(ca.vertcat(z, 0), v, ca.DM.zeros(0, 1), h)
    return ca.Function("step", [z, v, h], [zf[:NZ], zf[NZ]])


# ------------------------------------------------------------------------- NMPC
#: QP solvers of the SQP NMPC, with the options that keep them quiet and non-fatal
QP_QUIET = {"qrqp": {"print_iter": False, "print_header": False, "error_on_fail": False,
                     "max_iter": 200},   # a QP never runs unbounded (a stalled step fails)
            "osqp": {"osqp": {"verbose": False}, "error_on_fail": False}}

#: NMPC solvers: the structure-exploiting Gauss-Newton SQP on HPIPM (workbench.ocp), and
#: CasADi's sqpmethod, IPOPT and FATROP on the same NLP
SOLVERS = ("hpipm", "sqp", "ipopt", "fatrop")

#: the 400 Hz configuration, the fastest of benchmarks/bench_nmpc.py that met the target
#: (p95 <= 2.5 ms, J within 0.5 % of IPOPT): one Gauss-Newton iteration per sample on the
#: default intervals (10 ms: 60 over the one-period horizon)
RT400: dict[str, Any] = dict(Ts=0.0025, horizon=0.6, solver="hpipm", max_iter=1)

#: the Gauss-Newton statuses in the words of CasADi's nlpsol (one log for every solver)
GN_STATUS: dict[str, str] = {Status.SUCCESS: "Solve_Succeeded",
                             Status.NOT_CONVERGED: "Maximum_Iterations_Exceeded"}

#: the default OCP interval, s (NMPCOptions.interval None: the multiple of Ts nearest it)
DEFAULT_INTERVAL = 0.01


@dataclass(frozen=True)
class NMPCOptions(Options):
    """NMPC settings.

    Attributes
    ----------
    Ts : float
        Sampling period, s (0.01: 100 Hz; 0.0025 is the 400 Hz of Aguilar et al.).
    horizon : float
        Prediction horizon, s (0.6, about one period of the cycle).
    interval : float or None
        Length of the OCP's intervals, s (v is constant on each; the first is applied for
        Ts only, then the OCP is solved again): a multiple of Ts.  None (default): the
        multiple of Ts nearest 10 ms (Ts itself from 100 Hz down).  At 400 Hz the 10 ms
        intervals (60 over 0.6 s) cost 0.37 % more J than 240 intervals of 2.5 ms with
        IPOPT, at half the p95 time (benchmarks/bench_nmpc.py).
    substeps : int
        RK4 steps per interval in the prediction (2).
    solver : str
        'hpipm' (default: Gauss-Newton SQP with HPIPM's Riccati interior point,
        :mod:`workbench.ocp`, the stage functions compiled to C; ``max_iter`` 1 is the
        real-time iteration, with the linearisation for the next sample done after the
        input is applied), 'sqp' (CasADi sqpmethod with ``qpsol``, exact Hessian),
        'ipopt' or 'fatrop' (interior point on the whole NLP; FATROP exploits the stage
        structure).
    qpsol : str
        QP solver of 'sqp': 'qrqp' (CasADi's active set) or 'osqp'.  qpOASES is not
        offered: on this OCP it stalled (minutes per QP).
    max_iter : int
        Iteration limit per sample.
    tol : float
        Optimality tolerance (IPOPT/FATROP ``tol``; SQP ``tol_du``/``tol_pr``; 'hpipm':
        the largest step component).
    terminal : bool
        Terminal cost e_bar' P e_bar with the LQR's Riccati matrix.
    """

    Ts: float = 0.01
    horizon: float = 0.6
    interval: float | None = None
    substeps: int = 2
    solver: str = "hpipm"
    qpsol: str = "qrqp"
    max_iter: int = 1
    tol: float = 1e-6
    terminal: bool = True

    def validate(self) -> None:
        self.positive("Ts", "horizon", "tol")
        self.integer("substeps", 1, 50)
        self.integer("max_iter", 1)
        self.choice("solver", SOLVERS)
        self.choice("qpsol", tuple(QP_QUIET))
        if self.interval is not None:
            self.positive("interval")
            m = self.interval / self.Ts
            if m < 1 - 1e-9 or abs(m - round(m)) > 1e-9 * m:
                raise bad("NMPCOptions.interval", self.interval,
                          f"a multiple of Ts = {self.Ts:g} s")
        if self.horizon < self.h:
            raise bad("NMPCOptions.horizon", self.horizon, f">= the interval {self.h:g} s")

    @property
    def h(self) -> float:
        """The OCP's interval length, s."""
        if self.interval is None:     # nearest 10 ms, at most the horizon
            return self.Ts * max(1, min(round(DEFAULT_INTERVAL / self.Ts),
                                        int(self.horizon / self.Ts + 1e-9)))
        return self.interval

    @property
    def intervals(self) -> int:
        return max(1, int(round(self.horizon / self.h)))


def ocp_functions(values: Mapping[str, float], weights: CostWeights, h: float,
                  substeps: int, terminal: bool = True) -> dict[str, ca.Function]:
    """The NMPC's OCP in least-squares form (module notes; the cost of
    :func:`stage_cost` integrated by the RK4 of the prediction).

    ``stage(x, v, R) -> (x+, r)``: ``substeps`` RK4 steps of the plant (8) over h with v
    held, and the residual r whose |r|^2 is the RK4 quadrature of e_bar' Q e_bar + r v^2
    (weights h/6 (1, 2, 2, 1) at the stage points), given the reference's RK4 stage
    states R (4, 4 substeps).  ``reference(xr) -> (xr+, R)``: the reference (16) over one
    interval.  ``terminal(x, xr) -> L' e_bar`` with P = L L' (zero without a terminal
    cost).  Integrating the reference with the plant (as the augmented state of
    :func:`transfer` does) gives the same numbers: the plant's RK4 stages do not depend
    on it.
    """
    cl = gritli.closed_loop()
    pv = cl.p_vector({**values, "delta1": 0.0, "delta2": 0.0})
    x, v, xr = ca.SX.sym("x", 4), ca.SX.sym("v"), ca.SX.sym("xr", 4)
    R = ca.SX.sym("R", 4, 4 * substeps)
    qh = np.sqrt(np.diag(weights.Q))
    dt = h / substeps

    def rk4_points(x0, u):
        return rk4_stages(lambda z: cl.f(z, ca.vertcat(u, 0), pv), x0, dt)

    xs, res = x, []
    for s in range(substeps):
        pts, xs_next = rk4_points(xs, v)
        for j, (xp, c) in enumerate(zip(pts, RK4_WEIGHTS, strict=True)):
            res.append(np.sqrt(c * dt / 6) * qh * _ebar(ca.vertcat(xp, R[:, 4 * s + j])))
        xs = xs_next
    res.append(np.sqrt(weights.r * h) * v)
    xrs, Rs = xr, []
    for _ in range(substeps):
        pts, xrs = rk4_points(xrs, 0)
        Rs += list(pts)
    L = np.linalg.cholesky(lqr_design(values, weights).P) if terminal else np.zeros((3, 3))
    return {"stage": ca.Function("iwp_stage", [x, v, R], [xs, ca.vertcat(*res)]),
            "reference": ca.Function("iwp_reference", [xr], [xrs, ca.horzcat(*Rs)]),
            "terminal": ca.Function("iwp_terminal", [x, xr],
                                    [ca.DM(L.T) @ _ebar(ca.vertcat(x, xr))])}


def _ebar(z):
    return ca.vertcat(z[0] - z[4], z[2] - z[6], z[3] - z[7])


class NMPC:
    """Nonlinear MPC of the tracking error (module notes), a sampled-data controller.

    Call ``ctrl(k, t, x, xr)`` on the simulation grid (``dt``): a new v is computed every
    ``Ts / dt`` steps and held in between.  ``log`` holds per sample the compute time
    (s; for 'hpipm' the feedback QP plus the preparation of the next sample), the solver
    status and the iteration count; ``feedback_log`` the feedback part alone.
    """

    def __init__(self, values: Mapping[str, float], vmax: float = 10.0, dt: float = 1e-3,
                 weights: CostWeights | None = None, options: NMPCOptions | None = None,
                 say=None):
        # say: receives the message when the stage functions cannot be compiled
        self.opts = o = options or NMPCOptions()
        self.w = weights or CostWeights()
        self.vmax = float(vmax)
        self.every = int(round(o.Ts / dt))
        if self.every < 1 or abs(self.every * dt - o.Ts) > 1e-9:
            raise bad("NMPCOptions.Ts", o.Ts, f"a multiple of the simulation step {dt}")
        self.N = N = o.intervals
        self.fraction = o.Ts / o.h          # of an interval per sample (the warm-start shift)
        fns = ocp_functions(values, self.w, o.h, o.substeps, o.terminal)
        self._stage = fns["stage"]
        xr = ca.MX.sym("xr", 4)
        Xr, R = fns["reference"].mapaccum(N)(xr)
        # (w_prev, xr, shift) -> (w, R, xr_N): the warm start and the reference rolled out
        self._inputs = warm_start_inputs(fns["stage"], N, ca.Function(
            "iwp_reference_roll", [xr], [R, Xr[:, N - 1]]), self.fraction,
            f"iwp_nmpc_inputs_{N}")
        self._ref_Ts = ocp_functions(values, self.w, o.Ts, o.substeps, False)["reference"]
        self.ocp: GaussNewtonOCP | None = None
        if o.solver == "hpipm":
            self.ocp = GaussNewtonOCP(fns["stage"], fns["terminal"], N, -self.vmax, self.vmax,
                                      GNOptions(max_iter=o.max_iter, tol=o.tol,
                                                qp_tol=min(1e-6, 10 * o.tol)), say=say,
                                      inputs=self._inputs)
        else:
            self._nlp_solver(fns)
        self._w: Any = None                 # the last solution (stage order; a DM for hpipm)
        self._v = 0.0
        self.log: list[tuple[float, str, int]] = []
        self.feedback_log: list[float] = []

    # ------------------------------------------------------------ NLP solvers
    def _nlp_solver(self, fns) -> None:
        o, N = self.opts, self.N
        X = [ca.MX.sym(f"x{k}", 4) for k in range(N + 1)]
        V = [ca.MX.sym(f"v{k}") for k in range(N)]
        R = ca.MX.sym("R", 4, fns["stage"].size2_in(2) * N)
        xrN, x0 = ca.MX.sym("xrN", 4), ca.MX.sym("x0", 4)
        m = fns["stage"].size2_in(2)
        J, g, w = 0, [X[0] - x0], []
        for k in range(N):
            xn, r = fns["stage"](X[k], V[k], R[:, m * k:m * (k + 1)])
            J += ca.sumsqr(r)
            g.append(X[k + 1] - xn)          # FATROP's form: x_{k+1} - F(x_k, u_k)
            w += [X[k], V[k]]
        w.append(X[N])
        J += ca.sumsqr(fns["terminal"](X[N], xrN))
        nlp = {"x": ca.vertcat(*w), "p": ca.vertcat(ca.vec(R), xrN, x0), "f": J,
               "g": ca.vertcat(*g)}
        common: dict[str, Any] = {"expand": True, "print_time": False}
        sopts: dict[str, Any]
        if o.solver == "ipopt":
            sopts = {**common, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": o.tol,
                     "ipopt.bound_relax_factor": 0,     # the same bound as the others
                     "ipopt.max_iter": o.max_iter, "ipopt.warm_start_init_point": "yes",
                     "ipopt.mu_init": 1e-3, "ipopt.warm_start_bound_push": 1e-6,
                     "ipopt.warm_start_mult_bound_push": 1e-6}
        elif o.solver == "fatrop":
            sopts = {**common, "structure_detection": "auto",
                     "equality": [True] * (4 * (N + 1)),
                     "fatrop": {"print_level": 0, "tol": o.tol, "max_iter": o.max_iter}}
        else:
            sopts = {**common, "qpsol": o.qpsol, "print_header": False,
                     "print_iteration": False, "print_status": False, "max_iter": o.max_iter,
                     "tol_du": o.tol, "tol_pr": o.tol, "hessian_approximation": "exact",
                     "error_on_fail": False, "qpsol_options": QP_QUIET[o.qpsol]}
        self.solver = ca.nlpsol("nmpc", {"sqp": "sqpmethod"}.get(o.solver, o.solver), nlp,
                                sopts)
        nw = 5 * N + 4
        self._iu = np.arange(4, 5 * N, 5)
        self.lbx = np.full(nw, -np.inf)
        self.lbx[self._iu] = -self.vmax
        self.ubx = -self.lbx
        self._lam = (np.zeros(4 * (N + 1)), np.zeros(nw))

    # ------------------------------------------------------------ helpers
    def _cold(self, x: np.ndarray, xr: np.ndarray) -> np.ndarray:
        """Cold start (stage order): v = 0 rolled out from x."""
        w = np.zeros(5 * self.N + 4)
        w[:4] = x
        R = np.array(self._inputs(w, xr, 0)[1])
        m = R.shape[1] // self.N
        for k in range(self.N):
            w[5 * k + 5:5 * k + 9] = np.array(self._stage(w[5 * k:5 * k + 4], 0.0,
                                                          R[:, m * k:m * (k + 1)])[0]).ravel()
        return w

    @property
    def planned_inputs(self) -> np.ndarray:
        """The inputs of the last solution over the horizon (N,)."""
        return np.array(self._w).ravel()[4::5]

    def _start(self, x: np.ndarray, xr: np.ndarray) -> tuple[np.ndarray, int]:
        """The previous solution to shift (shift 1), or the cold start (shift 0)."""
        return (self._cold(x, xr), 0) if self._w is None else (self._w, 1)

    # ------------------------------------------------------------ solves
    def solve(self, z0: np.ndarray, max_iter: int | None = None) -> tuple[float, str, int, float]:
        """One NMPC solve from z0 = (x, x_r): (v0, status, iterations, wall time)."""
        t0 = time.perf_counter()
        x, xr = np.asarray(z0[:4], float), np.asarray(z0[4:8], float)
        w_prev, shift = self._start(x, xr)
        if self.ocp is not None:
            sol = self.ocp.solve(x, w_prev, xr, shift, max_iter=max_iter)
            self._w = self.ocp.point
            return (float(sol.w[4]), GN_STATUS.get(sol.status, sol.status), sol.iterations,
                    time.perf_counter() - t0)
        w0, R, xrN = (np.array(a_).ravel(order="F") for a_ in self._inputs(w_prev, xr, shift))
        w0[:4] = x
        nsol = self.solver(x0=w0, p=np.concatenate([R, xrN, x]), lbx=self.lbx,
                           ubx=self.ubx, lbg=0, ubg=0, lam_g0=self._lam[0],
                           lam_x0=self._lam[1])
        st = self.solver.stats()
        self._lam = (np.array(nsol["lam_g"]).ravel(), np.array(nsol["lam_x"]).ravel())
        self._w = np.array(nsol["x"]).ravel()
        v0 = float(self._w[4])
        # the solver's own return status (IPOPT's names), not a workbench Status
        ret = str(st.get("return_status", ""))
        if self.opts.solver == "fatrop":        # FATROP returns 0 on success
            ret = {"0": "Solve_Succeeded"}.get(ret, ret)
            if not st.get("success", False) and ret == "Solve_Succeeded":
                ret = "Maximum_Iterations_Exceeded"
        return v0, ret, int(st.get("iter_count", 0)), time.perf_counter() - t0

    def _rti(self, x: np.ndarray, xr: np.ndarray) -> tuple[float, str, int, float, float]:
        """The real-time iteration (:meth:`workbench.ocp.GaussNewtonOCP.realtime_iteration`),
        the next sample's reference predicted one sample on."""
        t0 = time.perf_counter()
        assert self.ocp is not None                 # the RTI runs on the Gauss-Newton OCP
        self._w, status, it = self.ocp.realtime_iteration(
            x, xr, self._ref_Ts(xr)[0], lambda: self._cold(x, xr))
        return (float(self._w[4]), GN_STATUS.get(status, status), it,
                time.perf_counter() - t0, self.ocp.feedback_time)

    def __call__(self, k: int, t: float, x: np.ndarray, xr: np.ndarray) -> float:
        if k % self.every == 0:
            if self.ocp is not None and self.opts.max_iter == 1:
                v, status, it, wall, t_fb = self._rti(x, xr)
            else:
                v, status, it, wall = self.solve(np.concatenate([x, xr]))
                t_fb = wall
            self.log.append((wall, status, it))
            self.feedback_log.append(t_fb)
            self._v = float(np.clip(v, -self.vmax, self.vmax))
        return self._v

    def step_times_ms(self) -> np.ndarray:
        return 1e3 * np.array([w for w, _, _ in self.log])


# ------------------------------------------------------------------------- transfer OCP
@dataclass(frozen=True)
class TransferOptions(Options):
    """Open-loop optimal transfer onto the cycle.

    Attributes
    ----------
    kind : str
        'cost' (minimum J over [0, t_final]) or 'time' (minimum T with e_bar(T) = 0).
    h : float
        Control interval of the 'cost' OCP, s (0.01; v piecewise constant).
    intervals : int
        Number of intervals of the 'time' OCP (h = T / intervals). Default 100.
    substeps : int
        RK4 steps per interval (2 for 'cost', the same for 'time').
    t_max : float
        Upper bound on T of the 'time' OCP, s (5).
    tol, max_iter : IPOPT tolerance (1e-8) and iteration limit (500).
    """

    kind: str = "cost"
    h: float = 0.01
    intervals: int = 100
    substeps: int = 2
    t_max: float = 5.0
    tol: float = 1e-8
    max_iter: int = 500

    def validate(self) -> None:
        self.choice("kind", ("cost", "time"))
        self.positive("h", "t_max", "tol")
        self.integer("intervals", 2)
        self.integer("substeps", 1, 50)
        self.integer("max_iter", 1)


@dataclass(frozen=True, eq=False, kw_only=True)
class TransferResult(Result):
    """An optimal transfer: the piecewise-constant v on ``t`` (interval starts), the
    predicted states ``z`` = (x, x_r) at the interval ends, the optimal cost J (or time
    T) and IPOPT's statistics."""

    t: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    v: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    z: np.ndarray = field(default_factory=lambda: np.zeros((0, 8)), repr=False)
    cost: float = np.nan
    T: float = np.nan
    h: float = np.nan
    iterations: int = 0
    wall_time: float = np.nan

    def schedule(self, dt: float):
        """The open-loop v as a sampled controller on a simulation grid of step ``dt``
        (``h`` must be a multiple of it): for :func:`workbench.papers.gritli.tracking.run`."""
        m = int(round(self.h / dt))
        if m < 1 or abs(m * dt - self.h) > 1e-9 * max(1.0, self.h):
            raise bad("dt", dt, f"a divisor of the OCP interval h = {self.h:g}")
        v = self.v

        def law(k, t, x, xr):
            return float(v[min(k // m, v.size - 1)])

        return law


def transfer(values: Mapping[str, float], z0: Sequence[float] | np.ndarray, t_final: float,
             vmax: float = 10.0, weights: CostWeights | None = None,
             options: TransferOptions | None = None) -> TransferResult:
    """The open-loop optimal transfer from z0 = (x0, x_r0) onto the reference cycle.

    'cost': min J = int (e_bar' Q e_bar + r v^2) dt over [0, t_final], |v| <= vmax (the
    integral carried by RK4 as a quadrature state);
    'time': min T subject to e_bar(T) = 0, |v| <= vmax (bang-bang; the wheel-angle error
    e2 is free, as in the LMI law).  Multiple shooting with RK4, solved by IPOPT.
    """
    o = options or TransferOptions()
    w = weights or CostWeights()
    nz = NZ
    step = _rk4(_augmented(values, w), o.substeps)
    z0 = np.asarray(z0, dtype=float)
    t0 = time.perf_counter()
    h: ca.DM | ca.MX
    if o.kind == "cost":
        N = int(round(t_final / o.h))
        if N < 1 or abs(N * o.h - t_final) > 1e-9 * t_final:
            raise bad("t_final", t_final, f"a multiple of TransferOptions.h = {o.h:g}")
        h = ca.DM(o.h)
    else:
        N = o.intervals
        Tv = ca.MX.sym("T")
        h = Tv / N
    Z = ca.MX.sym("Z", nz, N + 1)
    V = ca.MX.sym("V", N)
    Zn, C = step.map(N)(Z[:, :N], V.T, h)
    g = [ca.vec(Z[:, 0] - z0), ca.vec(Zn - Z[:, 1:])]
    lbg = [np.zeros(nz), np.zeros(nz * N)]
    if o.kind == "cost":
        J = ca.sum2(C)
        x = ca.veccat(Z, V)
        lbx = np.concatenate([np.full(nz * (N + 1), -np.inf), np.full(N, -vmax)])
        ubx = -lbx
        guess = _rollout_guess(step, z0, N, o.h)
    else:
        J = Tv
        g.append(_ebar(Z[:, N]))
        lbg.append(np.zeros(3))
        x = ca.veccat(Z, V, Tv)
        lbx = np.concatenate([np.full(nz * (N + 1), -np.inf), np.full(N, -vmax), [1e-3]])
        ubx = np.concatenate([np.full(nz * (N + 1), np.inf), np.full(N, vmax), [o.t_max]])
        T0 = min(1.0, o.t_max)
        guess = np.concatenate([_rollout_guess(step, z0, N, T0 / N), [T0]])
    nlp = {"x": x, "f": J, "g": ca.vertcat(*g)}
    solver = ca.nlpsol("transfer", "ipopt", nlp, {
        "ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": o.tol,
        "ipopt.max_iter": o.max_iter})
    lb = np.concatenate(lbg)
    sol = solver(x0=guess, lbx=lbx, ubx=ubx, lbg=lb, ubg=lb)
    st = solver.stats()
    xs = np.array(sol["x"]).ravel()
    Zs = xs[:nz * (N + 1)].reshape(N + 1, nz)
    Vs = xs[nz * (N + 1):nz * (N + 1) + N]
    T = float(xs[-1]) if o.kind == "time" else float(t_final)
    hh = T / N
    ok = bool(st["success"])
    msg = (f"IPOPT {st['return_status']} in {st['iter_count']} iterations "
           f"({N} intervals of {hh * 1e3:.3g} ms)")
    return TransferResult(status=Status.SUCCESS if ok else Status.NOT_CONVERGED,
                          message=msg if ok else msg + "; try TransferOptions.max_iter or a "
                                                       "coarser h",
                          options=o, t=np.arange(N) * hh, v=Vs, z=Zs,
                          cost=float(sol["f"]) if o.kind == "cost"
                          else np.nan, T=T, h=hh, iterations=int(st["iter_count"]),
                          wall_time=time.perf_counter() - t0)


def _rollout_guess(step: ca.Function, z0: np.ndarray, N: int, h: float) -> np.ndarray:
    """States of v = 0 rolled out (the reference stays on its cycle, the plant drifts)."""
    Z = [np.asarray(z0, dtype=float)]
    for _ in range(N):
        Z.append(np.array(step(Z[-1], 0.0, h)[0]).ravel())
    return np.concatenate([np.ravel(Z), np.zeros(N)])


# ------------------------------------------------------------------------- comparison
#: Controllers of the comparison (issue 7): the LMI law without and with the dead zone
#: (22), the saturated LQR, the NMPC at its Ts, and the NMPC at 400 Hz (Aguilar's
#: experimental rate; :data:`RT400`, simulated on a 0.5 ms grid).
CONTROLLERS = ("lmi", "lmi-dz", "lqr", "nmpc", "nmpc-400")


@dataclass(frozen=True, eq=False, kw_only=True)
class ComparisonResult(Result):
    """Every controller on every scenario: ``rows`` (one dict per pair, the metrics of
    :func:`workbench.papers.gritli.tracking.metrics` plus the cost J and the step times), ``runs``
    ({(controller, scenario): TrackingResult}), the LQR design and the LMI gains."""

    rows: list = field(default_factory=list)
    runs: dict = field(default_factory=dict, repr=False)
    lqr: LQRResult | None = None
    lmi_gains: dict = field(default_factory=dict)
    weights: CostWeights | None = None


def sampling_grid(Ts: float, dt: float) -> float:
    """The simulation step for a controller sampled every ``Ts``: ``dt`` when it divides
    Ts, else the largest step below it that does (Ts / ceil(Ts / dt))."""
    m = Ts / dt
    if abs(m - round(m)) <= 1e-9 * max(1.0, m) and round(m) >= 1:
        return dt
    return Ts / np.ceil(m)


def _step_times(law, r) -> np.ndarray:
    """Wall time of one evaluation of a law at each recorded sample, ms."""
    out = np.empty(r.t.size)
    for k in range(r.t.size):
        t0 = time.perf_counter()
        law(k, r.t[k], r.x[k], r.xr[k])
        out[k] = time.perf_counter() - t0
    return 1e3 * out


def compare(values: Mapping[str, float], scenarios: Sequence, *,
            controllers: Sequence[str] = CONTROLLERS, seed: int = 0,
            options=None, nmpc: NMPCOptions | None = None,
            weights: CostWeights | None = None, sigma_deg: float = 10.0,
            progress=None) -> ComparisonResult:
    """Run every controller on every scenario with identical plant, reference, saturation,
    signals and seeds (:func:`workbench.papers.gritli.tracking.scenario_seed`).

    The LMI gains are those of gritli-tracking (Theorem 2 for each scenario's epsilon);
    the LMI and LQR laws act in continuous time (inside the model) except with the dead
    zone, which is sampled at 1/dt like in gritli-tracking; their step time is one
    evaluation of the law.  The NMPC runs at its own Ts (a new solve every Ts / dt steps;
    the NMPC's runs use a finer simulation step where dt does not divide Ts,
    :func:`sampling_grid`);
    'nmpc-400' is the NMPC of :data:`RT400` (Ts = 2.5 ms, the horizon and weights of
    ``nmpc``), on a 0.5 ms simulation grid.
    """
    bad_c = [c for c in controllers if c not in CONTROLLERS]
    if bad_c or not controllers:
        raise bad("controllers", ",".join(bad_c) or "(none)",
                  "names from " + ", ".join(CONTROLLERS))
    say = progress or (lambda m: None)
    topts = options or T.TrackingOptions()
    w = weights or CostWeights()
    lq = lqr_design(values, w)
    gains = {e: lmi_design(values, e, sigma_deg).K
             for e in sorted({s.epsilon for s in scenarios})}
    rows, runs = [], {}
    for scn in scenarios:
        s_seed = T.scenario_seed(seed, scn)
        for c in controllers:
            say(f"{scn.name}: {c}")
            o = topts.replace(deadzone=(c == "lmi-dz"))
            K = lq.K if c == "lqr" else gains[scn.epsilon]
            if c.startswith("nmpc"):
                no = nmpc or NMPCOptions()
                if c == "nmpc-400":
                    no = no.replace(Ts=RT400["Ts"], interval=None, solver=RT400["solver"],
                                    max_iter=RT400["max_iter"])
                    o = o.replace(dt=RT400["Ts"] / 5)
                o = o.replace(dt=sampling_grid(no.Ts, o.dt))
                ctrl = NMPC(values, o.vmax, o.dt, w, no)
                r = T.run(scn, [0.0, 0.0, 0.0], values, seed=s_seed, options=o,
                          sampled=ctrl, controller=c)
                st = ctrl.step_times_ms()
                fails = sum(1 for _, s_, _ in ctrl.log
                            if s_ not in ("Solve_Succeeded", "Maximum_Iterations_Exceeded"))
                extra = {"sampling_s": ctrl.opts.Ts, "solver_failures": fails,
                         "iterations_median": float(np.median([i_ for *_, i_ in ctrl.log]))}
            else:
                r = T.run(scn, K, values, seed=s_seed, options=o, controller=c)
                st = _step_times(T.sampled_law(K, scn.epsilon, values, o), r)
                extra = {"sampling_s": o.dt if c == "lmi-dz" else 0.0}
            runs[(c, scn.name)] = r
            m = r.metrics
            rows.append({"controller": c, "scenario": scn.name, "seed": s_seed,
                         "status": r.status, "cost": tracking_cost(r, w),
                         **{k: m[k] for k in ("settle_time_s", "iae", "ise", "energy",
                                              "peak_abs_v", "saturated_fraction",
                                              "recovery_s", "final_v")},
                         "step_ms_median": float(np.median(st)),
                         "step_ms_p95": float(np.percentile(st, 95)), **extra})
    ok = all(r["status"] == Status.SUCCESS for r in rows)
    return ComparisonResult(status=Status.SUCCESS if ok else Status.SIMULATION_FAILED,
                            message=f"{len(controllers)} controllers x {len(scenarios)} scenarios"
                            + ("" if ok else ": some runs failed (see rows' status)"),
                            options=topts, rows=rows, runs=runs, lqr=lq, lmi_gains=gains, weights=w)
