"""Structure-exploiting Gauss-Newton SQP for least-squares optimal control problems.

The problem (multiple shooting, N intervals, stage parameters p_k known in advance)::

    min  sum_k |r(x_k, u_k, p_k)|^2 + |r_N(x_N, p_N)|^2
    s.t. x_{k+1} = F(x_k, u_k, p_k),  x_0 = x_hat,  lbu <= u_k <= ubu.

Each SQP iteration linearises F and r at the current iterate (w_k = (x_k, u_k)) and solves
the QP with the Gauss-Newton Hessian 2 J_k' J_k, gradient 2 J_k' r_k and dynamics
A_k dx_k + B_k du_k - dx_{k+1} = x_{k+1} - F_k by HPIPM (Frison & Diehl 2020; CasADi's
``hpipm`` conic, given the stage structure N, nx, nu so that its Riccati recursion runs
over the horizon).  The Gauss-Newton fixed point is a KKT point of the problem itself:
only the rate of convergence depends on the Hessian approximation.

For model predictive control the iteration splits in two (Diehl, Bock & Schloeder 2005,
the real-time iteration): :meth:`GaussNewtonOCP.prepare` linearises at the shifted
previous solution before the next state is known, :meth:`GaussNewtonOCP.feedback` solves
the QP once it is.  ``max_iter`` > 1 repeats both until the step is below ``tol``.

The linearisation of all N stages is one compiled C function (:mod:`workbench.compiled`,
CasADi code generation; CasADi's VM without a C compiler).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .compiled import compiled
from .core import Options, Result, Status, bad


@dataclass(frozen=True)
class GNOptions(Options):
    """Gauss-Newton SQP settings.

    Attributes
    ----------
    max_iter : int
        SQP iterations per solve (1: the real-time iteration).
    tol : float
        Stop when the largest step component is below it.
    qp_mode : str
        HPIPM's preset: 'speed_abs' (default: the fewest iterations on these QPs,
        measured), 'speed', 'balance' or 'robust'.
    qp_iter_max : int
        HPIPM's iteration limit.
    qp_tol : float
        HPIPM's tolerance on the stationarity, equality, inequality and complementarity
        residuals (``res_g_max`` ... ``res_m_max``; default 1e-6, HPIPM's own).  It bounds
        the accuracy of the converged iterate: with 1e-6 the gradient of the cost at the
        fixed point is off by ~5e-6 (measured on the test pendulum), with 1e-12 the
        optimum agrees with IPOPT's to 1e-10.
    compile : bool
        Generate and compile the stage linearisation (default True).
    """

    max_iter: int = 1
    tol: float = 1e-10
    qp_mode: str = "speed_abs"
    qp_iter_max: int = 50
    qp_tol: float = 1e-6
    compile: bool = True

    def validate(self) -> None:
        """Check the settings."""
        self.integer("max_iter", 1)
        self.positive("tol", "qp_tol")
        self.choice("qp_mode", ("speed_abs", "speed", "balance", "robust"))
        self.integer("qp_iter_max", 1)


@dataclass(frozen=True, eq=False, kw_only=True)
class GNSolution(Result):
    """One solve.

    The iterate ``w`` (stage order x0 u0 x1 ... xN), the cost at it, the SQP iterations
    and the last step's size.
    """

    w: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    cost: float = np.nan
    iterations: int = 0
    step: float = np.nan
    wall_time: float = np.nan


class GaussNewtonOCP:
    """The least-squares OCP of the module notes, solved by Gauss-Newton SQP on HPIPM.

    Parameters
    ----------
    stage : casadi.Function
        ``(x, u, p) -> (x_next, r)``: the discretised dynamics over one interval and the
        stage residual (SX).
    terminal : casadi.Function
        ``(x, pN) -> rN``: the terminal residual.
    N : int
        Number of intervals.
    lbu, ubu : array_like
        Input bounds (nu,).
    options : GNOptions
    say : callable, optional
        Receives the compiler fallback message.
    inputs : casadi.Function, optional
        Maps the arguments of :meth:`prepare` to the linearisation point and the
        parameters ``(w, P, pN)`` (e.g. the shifted previous solution and the parameters
        rolled out from a measured signal), compiled with the rest.
    """

    def __init__(self, stage: ca.Function, terminal: ca.Function, N: int, lbu, ubu,
                 options: GNOptions | None = None, say=None,
                 inputs: ca.Function | None = None):
        self.opts = o = options or GNOptions()
        if int(N) != N or N < 1:
            raise bad("N", N, "a positive integer number of intervals")
        self.N = N = int(N)
        self.nx, self.nu = nx, nu = stage.nnz_in(0), stage.nnz_in(1)
        self.nw = nw = (nx + nu) * N + nx
        self.lbu = np.broadcast_to(np.asarray(lbu, float), (nu,)).copy()
        self.ubu = np.broadcast_to(np.asarray(ubu, float), (nu,)).copy()
        if np.any(self.lbu > self.ubu):
            raise bad("lbu", self.lbu.tolist(), f"<= ubu = {self.ubu.tolist()}")
        x, u, p = (ca.SX.sym(n, stage.sparsity_in(i)) for i, n in enumerate("xup"))
        xn, r = stage(x, u, p)
        z = ca.vertcat(x, u)
        J = ca.jacobian(r, z)
        lin = ca.Function("gn_stage", [x, u, p],
                          [xn, ca.jacobian(xn, x), ca.jacobian(xn, u), 2 * J.T @ J,
                           2 * J.T @ r, ca.sumsqr(r)])
        pN = ca.SX.sym("pN", terminal.sparsity_in(1))
        rN = terminal(x, pN)
        JN = ca.jacobian(rN, x)
        lin_N = ca.Function("gn_terminal", [x, pN], [2 * JN.T @ JN, 2 * JN.T @ rN,
                                                    ca.sumsqr(rN)])
        pr, pc = stage.size_in(2)
        W, P = ca.MX.sym("w", nw), ca.MX.sym("p", pr, pc * N)
        PN = ca.MX.sym("pN", terminal.nnz_in(1))
        Wk = ca.reshape(W[:(nx + nu) * N], nx + nu, N)
        Xn, A, B, H, g, c = lin.map(N, "serial")(Wk[:nx, :], Wk[nx:, :], P)
        xN = W[(nx + nu) * N:]
        HN, gN, cN = lin_N(xN, PN)
        Hq = ca.diagcat(*[H[:, (nx + nu) * k:(nx + nu) * (k + 1)] for k in range(N)], HN)
        rows = []
        for k in range(N):
            blk = [ca.horzcat(A[:, nx * k:nx * (k + 1)], B[:, nu * k:nu * (k + 1)]),
                   -ca.MX.eye(nx)]
            left, right = (nx + nu) * k, nw - (nx + nu) * (k + 1) - nx
            rows.append(ca.horzcat(*([ca.MX(nx, left)] if left else []), *blk,
                                   *([ca.MX(nx, right)] if right else [])))
        Aq = ca.vertcat(*rows)
        Xnext = ca.reshape(ca.vertcat(W[nx + nu:], ca.MX.zeros(nu)), nx + nu, N)[:nx, :]
        b = ca.vec(Xnext - Xn)
        lin_all = ca.Function(f"gn_lin_{N}", [W, P, PN],
                              [Hq, ca.densify(ca.vertcat(ca.vec(g), gN)), Aq, ca.densify(b),
                               ca.sum2(c) + cN])
        fns = [lin_all] + ([inputs] if inputs is not None else [])
        cps = [compiled(f, say=say) if o.compile else None for f in fns]
        self.compiled = all(cp is not None and cp.is_compiled for cp in cps)
        self.message = cps[0].message if cps[0] else "stage linearisation in CasADi's VM"
        self._lin_fn = cps[0].function if cps[0] else lin_all
        self._pre = None if inputs is None else (cps[1].function if cps[1] else inputs)
        qp = ca.conic("gn_qp", "hpipm", {"h": Hq.sparsity(), "a": Aq.sparsity()}, {
            "N": N, "nx": [nx] * (N + 1), "nu": [nu] * N + [0], "ng": [0] * (N + 1),
            "hpipm": {"iter_max": o.qp_iter_max, "mode": o.qp_mode,
                      **{k: o.qp_tol for k in ("res_g_max", "res_b_max", "res_d_max",
                                               "res_m_max")}}, "error_on_fail": False,
            "print_time": False})
        # the feedback: bounds of the step, the QP, the inputs clipped and the dynamics'
        # residual of the step, on DMs throughout (converting the QP data from numpy
        # costs about half of HPIPM's time).  The conic is called on its own: in CasADi
        # 3.8 the hpipm conic returns stale solutions under buffer evaluation and crashes
        # inside an MX function.
        lo = np.concatenate([np.r_[np.full(nx, -np.inf), self.lbu]] * N + [np.full(nx, -np.inf)])
        hi = np.concatenate([np.r_[np.full(nx, np.inf), self.ubu]] * N + [np.full(nx, np.inf)])
        Wm, x0, dw = ca.MX.sym("w", nw), ca.MX.sym("x0", nx), ca.MX.sym("dw", nw)
        Am, bm = ca.MX.sym("A", Aq.sparsity()), ca.MX.sym("b", nx * N)
        self._bounds = ca.Function("gn_bounds", [Wm, x0],
                                   [ca.vertcat(x0 - Wm[:nx], ca.DM(lo[nx:]) - Wm[nx:]),
                                    ca.vertcat(x0 - Wm[:nx], ca.DM(hi[nx:]) - Wm[nx:])])
        self._post = ca.Function("gn_post", [Wm, dw, Am, bm],
                                 [ca.fmin(ca.fmax(Wm + dw, ca.DM(lo)), ca.DM(hi)),
                                  ca.mmax(ca.fabs(Am @ dw - bm)), ca.mmax(ca.fabs(bm)),
                                  ca.mmax(ca.fabs(dw))])
        self._qp = qp
        # (w, H, g, A, b, cost, P, pN) of the last preparation
        self._lin: tuple = ()
        self.feedback_time = np.nan

    # ---------------------------------------------------------------- phases
    def prepare(self, *args) -> None:
        """Linearise at ``(w, P, pN)``, or at what the ``inputs`` function makes of ``args``.

        Stage k's parameters are the columns k m .. (k+1) m - 1 of P for a stage parameter
        of m columns.
        """
        w, P, pN = self._pre(*args) if self._pre is not None else args
        self._linearise(w, P, pN)

    def _linearise(self, w, P, pN) -> None:
        H, g, A, b, c = self._lin_fn(w, P, pN)
        self._lin = (w, H, g, A, b, c, P, pN)

    @property
    def cost(self) -> float:
        """The cost at the last linearisation point."""
        return float(self._lin[5])

    @property
    def point(self):
        """The last linearisation point (a CasADi DM)."""
        return self._lin[0]

    def feedback(self, x0) -> tuple[ca.DM, Status, float]:
        """Solve the QP of the last preparation for the initial state ``x0``.

        Returns the new iterate (a DM; inputs clipped to their bounds), 'success' or
        'step_failed' (a step that is not finite or does not satisfy the linearised
        dynamics), and the step's largest component.
        """
        if not self._lin:
            raise RuntimeError("GaussNewtonOCP.feedback before prepare")
        w, H, g, A, b = self._lin[:5]
        lbx, ubx = self._bounds(w, x0)
        dw = self._qp(h=H, g=g, a=A, lba=b, uba=b, lbx=lbx, ubx=ubx)["x"]
        w_new, res, bmax, step = self._post(w, dw, A, b)
        res, step = float(res), float(step)
        ok = np.isfinite(step) and res <= 1e-6 * (1 + float(bmax))
        return w_new, Status.SUCCESS if ok else Status.STEP_FAILED, step

    def realtime_iteration(self, x0, q, q_next, cold) -> tuple[ca.DM, str, int]:
        """Run one sample of the real-time iteration.

        For ``inputs`` made by :func:`warm_start_inputs` (arguments ``(w, q, shift)``).
        The first call (nothing prepared yet) converges from the guess ``cold()`` with the
        parameters of ``q`` (at most 30 iterations); later calls solve the QP prepared at
        the previous call for ``x0`` (and apply the prepared, shifted plan itself when it
        fails).  Then the next sample's QP is prepared from this solution shifted and the
        parameters of ``q_next``.  Returns the solution, its status ('success' or
        'not_converged' from the first call; 'not_converged', one step, or 'step_failed'
        afterwards) and the Gauss-Newton iterations; ``feedback_time`` is the wall time
        until the solution was known (s).
        """
        t0 = time.perf_counter()
        if not self._lin:
            sol = self.solve(x0, cold(), q, 0, max_iter=30)
            w, status, it = self.point, sol.status, sol.iterations
        else:
            w, status, _ = self.feedback(x0)
            if status == Status.SUCCESS:
                status = Status.NOT_CONVERGED
            else:
                w = self.point
            it = 1
        self.feedback_time = time.perf_counter() - t0
        self.prepare(w, q_next, 1)
        return w, status, it

    def solve(self, x0, *args, max_iter: int | None = None) -> GNSolution:
        """Prepare from ``args``, then iterate until the step is below ``tol``.

        As :meth:`prepare`, then feedback and linearisation at most ``max_iter`` times.
        """
        t0 = time.perf_counter()
        self.prepare(*args)
        P, pN = self._lin[6], self._lin[7]
        n = max_iter or self.opts.max_iter
        status, step = Status.NOT_CONVERGED, np.nan
        i = 0
        for i in range(n):  # noqa: B007 (i counts the iterations for the message)
            w, st, step = self.feedback(x0)
            self._linearise(w, P, pN)
            if st != Status.SUCCESS:
                status = st
                break
            if step < self.opts.tol:
                status = Status.SUCCESS
                break
        cost = self.cost
        msg = (f"Gauss-Newton SQP: {i + 1} iterations, last step {step:.2e}, cost {cost:.10g}"
               + ("" if status == Status.SUCCESS else
                  "; the iteration limit was reached: raise max_iter"
                  if status == Status.NOT_CONVERGED
                  else f"; the QP failed ({status}): check the bounds and the initial state"))
        return GNSolution(status=status, message=msg, options=self.opts,
                          w=np.array(self.point).ravel(), cost=cost, iterations=i + 1,
                          step=step, wall_time=time.perf_counter() - t0)


def unpack(w, N: int, nx: int, nu: int):
    """Split an iterate in stage order into states (nx, N+1) and inputs (nu, N)."""
    Z = ca.reshape(ca.vertcat(w, ca.DM.zeros(nu)), nx + nu, N + 1)
    return Z[:nx, :], Z[nx:, :N]


def pack(X, U):
    """Join states (nx, N+1) and inputs (nu, N) into an iterate (x0 u0 x1 ... xN)."""
    nx, nu = X.size1(), U.size1()
    return ca.vec(ca.vertcat(X, ca.horzcat(U, ca.DM.zeros(nu, 1))))[:X.size2() * (nx + nu)
                                                                     - nu]


def warm_start_inputs(stage: ca.Function, N: int, params: ca.Function,
                      fraction: float = 1.0, name: str = "gn_inputs") -> ca.Function:
    """Build the ``inputs`` of :class:`GaussNewtonOCP` for MPC.

    ``(w_prev, q, shift) -> (w, P, pN)`` with ``(P, pN) = params(q)``.

    ``shift`` = 1: w_prev advanced by ``fraction`` of an interval (one sample), states
    interpolated linearly and inputs held; past the horizon the last input is repeated
    and the last state propagated by ``stage`` with the last stage's parameters.
    ``shift`` = 0: w_prev as it is (a cold start's guess).
    """
    nx, nu = stage.nnz_in(0), stage.nnz_in(1)
    m = stage.size2_in(2)
    w = ca.MX.sym("w", (nx + nu) * N + nx)
    q = ca.MX.sym("q", params.sparsity_in(0))
    flag = ca.MX.sym("shift")
    P, pN = params(q)
    X, U = unpack(w, N, nx, nu)
    xe = stage(X[:, N], U[:, N - 1], P[:, m * (N - 1):])[0]
    Xe, Ue = ca.horzcat(X, xe), ca.horzcat(U, U[:, N - 1])
    s = np.arange(N + 1) + fraction
    i = np.minimum(np.floor(s + 1e-9).astype(int), N)
    a = np.clip(s - i, 0.0, 1.0)
    Xs = (Xe[:, list(i)] @ ca.diag(ca.DM(1 - a))
          + Xe[:, list(np.minimum(i + 1, N + 1))] @ ca.diag(ca.DM(a)))
    ws = pack(Xs, Ue[:, list(i[:-1])])
    return ca.Function(name, [w, q, flag], [ca.if_else(flag, ws, w), P, pN])
