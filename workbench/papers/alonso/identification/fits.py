"""IPOPT fits: output error by multiple shooting (structured Gauss-Newton, derivatives
reduced chunk by chunk) and equation error; prediction and the fit %.

Part of :mod:`workbench.papers.alonso.identification`.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import casadi as ca
import numpy as np

from ....cas import rk4_step
from ....core import Options, Result, Status
from ....simulation import simulate
from .experiments import _SAMPLED_RK, Experiment
from .least_squares import _ci95, regressors
from .models import _fixed_fit_model, _model, _model_rhs
from .signals import Signals, differentiate

FULL_PARAMS = ("p1", "sigma_a1", "sigma_v1", "sigma_b1", "p2", "p3", "rho")


@dataclass(frozen=True)
class FitOptions(Options):
    """IPOPT fit settings: ``interval`` samples per shooting interval (20), ``tol`` (1e-9),
    ``max_iter`` (200), ``print_level`` of IPOPT (0), ``substeps`` of RK4 per sample (1)."""

    interval: int = 20
    tol: float = 1e-9
    max_iter: int = 200
    print_level: int = 0
    substeps: int = 1

    def validate(self) -> None:
        self.integer("interval", 1)
        self.positive("tol")
        self.integer("max_iter", 1)
        self.integer("print_level", 0, 12)
        self.integer("substeps", 1, 20)


def ipopt_options(opts: FitOptions) -> dict:
    """The IPOPT options of the identification fits (quiet unless print_level > 0); the
    optimal-control solvers of :mod:`workbench.papers.gritli.optimal` set their own.

    The adaptive barrier with a small initial mu suits fits started near the optimum (the
    LS estimates): about a third fewer iterations than the monotone default, same optimum.
    """
    return {"ipopt.tol": opts.tol, "ipopt.max_iter": opts.max_iter,
            "ipopt.print_level": opts.print_level, "print_time": False,
            "ipopt.sb": "yes", "ipopt.linear_solver": "mumps",
            "ipopt.mu_strategy": "adaptive", "ipopt.mu_init": 1e-5,
            # trial points with NaN (e.g. a diverging shooting interval) are rejected by
            # IPOPT's line search; do not print a warning for each
            "show_eval_warnings": False}


@dataclass(frozen=True, eq=False, kw_only=True)
class FitResult(Result):
    """An IPOPT fit: parameters, standard errors, 95 % intervals, residual std, the
    IPOPT status and iterations, the wall time and the estimated initial state."""

    kind: str = ""
    params: dict = field(default_factory=dict)
    se: dict = field(default_factory=dict)
    ci95: dict = field(default_factory=dict)
    sigma: float = np.nan
    iterations: int = 0
    wall_time: float = np.nan
    x0: np.ndarray = field(default_factory=lambda: np.zeros(0))
    n_samples: int = 0


#: Shooting intervals whose Jacobian blocks are evaluated at once (a few MB).
CHUNK = 2048


def _rk4(x, u, th, rhs, h, substeps):
    """One sample of RK4 (``substeps`` steps) of the fit model: step(x, u, theta)."""
    step = rk4_step(ca.Function("f", [x, u, th], [rhs]), substeps)
    return ca.Function("step", [x, u, th], [step(x, u, th, h)])


class _ShootingLS:
    """The multiple-shooting output-error least-squares problem, structured.

    Decision variables w = (xi, S): scaled parameters theta = xi * scale and the node
    states S (nx x (N + 1)).  Residuals r = (Yhat - Y) / ys per sample; constraints
    g_j = x_end(s_j, u_j, theta) - s_{j+1}.  One mapped SX function gives, per interval,
    the outputs, the end state and their dense Jacobians in (s_j, theta).  IPOPT needs
    the gradient J_r' r, the sparse J_g and the Gauss-Newton Hessian J_r' J_r; all three
    are reduced interval by interval from those blocks, evaluated in chunks of
    :data:`CHUNK` intervals, so the memory is O(N (nx + np)^2) and J_r (samples x
    unknowns) is never formed (1e6 samples fit in 1.5 GiB end to end).
    """

    def __init__(self, kind, names, fixed, e, M, substeps, scale):
        x, u, th, rhs, meas = _model_rhs(kind, names, fixed)
        self.nx, self.np_, self.M = x.numel(), len(names), M
        step = _rk4(x, u, th, rhs, e.Ts, substeps)
        self.meas = list(meas) if kind != "fixed" else [0]
        self.ny = len(self.meas)
        n = e.t.size
        self.N = N = (n - 1) // M
        self.n_used = N * M + 1
        Y = np.column_stack([e.q1, e.q2])[:self.n_used][:, [0, 1] if kind != "fixed" else [1]]
        self.U = e.u[:self.n_used - 1].reshape(N, M).T            # (M, N)
        self.ys = float(np.std(Y)) or 1.0
        self.Ymeas = Y
        self.scale = scale
        xs, ub, ths = ca.SX.sym("xs", self.nx), ca.SX.sym("ub", M), ca.SX.sym("ths", self.np_)
        outs, xk = [], xs
        for k in range(M):
            outs.append(ca.vertcat(*[xk[i] for i in self.meas]))
            xk = step(xk, ub[k], ths)
        Yv = ca.vec(ca.horzcat(*outs))                              # sample-major
        val = ca.Function("val", [xs, ub, ths], [Yv, xk])
        # one Jacobian of (Y, x_end) in (s, theta): a single AD pass over the RK4 chain
        # (about half the instructions of four separate Jacobians)
        out = ca.vertcat(Yv, xk)
        sens = ca.Function("sens", [xs, ub, ths],
                           [out, ca.densify(ca.jacobian(out, ca.vertcat(xs, ths)))])
        from ....cas import FastFunction

        # the intervals are independent: evaluate them on all cores, a chunk at a time
        threads = max(1, min(os.cpu_count() or 1, 8))
        mode = ("thread", threads) if threads > 1 else ("serial",)
        self._val = FastFunction(val.map(N, *mode))
        self.chunk = min(N, CHUNK)
        self._sens = FastFunction(sens.map(self.chunk, *mode))
        self.nw = self.np_ + self.nx * (N + 1)
        self.nr = self.ny * (self.n_used)
        self.ng = self.nx * N
        self._cache: dict = {}
        self._patterns()

    # -- sparsity patterns (fixed) -------------------------------------------------------
    def _patterns(self):
        N, nx, npp = self.N, self.nx, self.np_
        col_s = npp + nx * np.arange(N + 1)
        # J_g: interval j rows [j nx, (j+1) nx): theta, s_j, -I on s_{j+1}
        ri = np.arange(nx)
        g_th = np.arange(N)[:, None, None] * nx + ri[None, :, None] + 0 * np.arange(npp)
        gc_th = np.broadcast_to(np.arange(npp), g_th.shape)
        g_s = np.arange(N)[:, None, None] * nx + ri[None, :, None] + 0 * np.arange(nx)
        gc_s = col_s[:N, None, None] + np.arange(nx)[None, None, :] + 0 * ri[None, :, None]
        g_i = (np.arange(N)[:, None] * nx + ri[None, :]).ravel()
        gc_i = (col_s[1:, None] + ri[None, :]).ravel()
        self._jg = self._csc_plan(np.concatenate([g_th.ravel(), g_s.ravel(), g_i]),
                                  np.concatenate([gc_th.ravel(), gc_s.ravel(), gc_i]),
                                  (self.ng, self.nw))
        # upper triangle of J_r' J_r: theta-theta, theta-s_j, s_j-s_j, final node
        iu, su = np.triu_indices(npp), np.triu_indices(nx)
        shape = (N, npp, nx)
        h_r = [iu[0], np.broadcast_to(np.arange(npp)[None, :, None], shape).ravel(),
               (col_s[:N, None] + su[0][None, :]).ravel(), col_s[N] + su[0]]
        h_c = [iu[1], np.broadcast_to(col_s[:N, None, None] + np.arange(nx)[None, None, :],
                                      shape).ravel(),
               (col_s[:N, None] + su[1][None, :]).ravel(), col_s[N] + su[1]]
        self._h = self._csc_plan(np.concatenate(h_r), np.concatenate(h_c), (self.nw, self.nw))
        self._iu, self._su = iu, su

    @staticmethod
    def _csc_plan(rows, cols, shape):
        order = np.lexsort((rows, cols))
        r, c = rows[order], cols[order]
        indptr = np.searchsorted(c, np.arange(shape[1] + 1))
        sparsity = ca.Sparsity(shape[0], shape[1], indptr.tolist(), r.tolist())
        return {"order": order, "sparsity": sparsity}

    # -- evaluations ---------------------------------------------------------------------
    def _split(self, w):
        th = w[:self.np_] * self.scale
        S = w[self.np_:].reshape(self.N + 1, self.nx).T            # nodes as columns
        return th, S

    def values(self, w):
        key = ("v", w.tobytes())
        if key not in self._cache:
            th, S = self._split(w)
            Yv, Xe = self._val(S[:, :self.N], self.U, np.tile(th[:, None], self.N))
            self._cache[key] = self._assemble_values(Yv, Xe, S)
        return self._cache[key]

    def _assemble_values(self, Yv, Xe, S):
        Yhat = Yv.reshape(self.N, self.M, self.ny)
        yfin = S[self.meas, self.N]
        r = np.concatenate([Yhat.reshape(-1, self.ny).ravel(), yfin])
        r = (r - self.Ymeas.ravel()) / self.ys
        g = (Xe.reshape(self.N, self.nx).T - S[:, 1:]).T.ravel()
        return r, g

    def _blocks(self, S, th):
        """Per chunk of intervals [a, b): (a, b, Yv, Xe, dYs, dYt, dXs, dXt), the values
        and scaled Jacobian blocks from one mapped evaluation (the last chunk is padded
        with copies of its last interval, whose results are dropped)."""
        N, nx, npp, ny, M, C = self.N, self.nx, self.np_, self.ny, self.M, self.chunk
        nyM = ny * M
        thc = np.tile(th[:, None], C)
        for a in range(0, N, C):
            b = min(a + C, N)
            idx = np.minimum(np.arange(a, a + C), N - 1)
            out, J = self._sens(S[:, idx], self.U[:, idx], thc)
            m = b - a
            out = out.reshape(C, nyM + nx)[:m]
            J = J.reshape(C, nx + npp, nyM + nx)[:m].transpose(0, 2, 1)
            yield (a, b, out[:, :nyM].ravel(), out[:, nyM:].ravel(),
                   J[:, :nyM, :nx] / self.ys, J[:, :nyM, nx:] * self.scale / self.ys,
                   J[:, nyM:, :nx], J[:, nyM:, nx:] * self.scale)

    def jacobians(self, w):
        """Residuals, constraints, gradient J_r' r, J_g and the Gauss-Newton Hessian
        (upper triangle) at w, reduced chunk by chunk (cached for the newest w)."""
        key = ("j", w.tobytes())
        if key not in self._cache:
            # IPOPT asks for the derivatives at one iterate at a time: keep the newest
            stale = list(self._cache) if len(self._cache) > 8 else [
                k for k in self._cache if k[0] == "j"]
            for k in stale:
                del self._cache[k]
            th, S = self._split(w)
            N, nx, npp, ny, M = self.N, self.nx, self.np_, self.ny, self.M
            Yv, Xe = np.empty(N * M * ny), np.empty(N * nx)
            jth, js = np.empty((N, nx, npp)), np.empty((N, nx, nx))
            Hts, Hss = np.empty((N, npp, nx)), np.empty((N, len(self._su[0])))
            Htt, grad = np.zeros((npp, npp)), np.zeros(self.nw)
            Ymeas = self.Ymeas.ravel()
            for a, b, yv, xe, dYs, dYt, dXs, dXt in self._blocks(S, th):
                Yv[a * M * ny:b * M * ny], Xe[a * nx:b * nx] = yv, xe
                jth[a:b], js[a:b] = dXt, dXs
                rc = ((yv - Ymeas[a * M * ny:b * M * ny]) / self.ys).reshape(b - a, -1)
                grad[:npp] += np.einsum("nri,nr->i", dYt, rc)
                grad[npp + nx * a:npp + nx * b] = np.einsum("nri,nr->ni", dYs, rc).ravel()
                Htt += np.einsum("nri,nrj->ij", dYt, dYt)
                Hts[a:b] = np.einsum("nri,nrj->nij", dYt, dYs)
                Hss[a:b] = np.einsum("nri,nrj->nij", dYs, dYs)[:, self._su[0], self._su[1]]
            r, g = self._assemble_values(Yv, Xe, S)
            grad[npp + nx * N + np.array(self.meas)] += r[-ny:] / self.ys
            jg = np.concatenate([jth.ravel(), js.ravel(), -np.ones(N * nx)])
            fin = np.zeros((nx, nx))
            for i in self.meas:
                fin[i, i] = 1 / self.ys ** 2
            h = np.concatenate([Htt[self._iu], Hts.ravel(), Hss.ravel(), fin[self._su]])
            self._cache[key] = {"r": r, "g": g, "grad": grad, "jg": jg, "h": h}
            self._cache[("v", w.tobytes())] = (r, g)
        return self._cache[key]

    def condensed_covariance(self, w):
        """Residuals and (J_red' J_red)^-1 in (xi, s_0) at a point satisfying the
        continuity constraints: the sensitivities are condensed through the intervals,
        D_{j+1} = dX/ds_j D_j + [dX/dxi, 0], dY_j = dY/ds_j D_j + [dY/dxi, 0].  This is the
        theta block of the inverse KKT matrix of the constrained Gauss-Newton problem."""
        th, S = self._split(w)
        nx, npp = self.nx, self.np_
        r, _ = self.values(w)
        D = np.hstack([np.zeros((nx, npp)), np.eye(nx)])           # d s_0 / d(xi, s_0)
        A = np.zeros((npp + nx, npp + nx))
        for _a, _b, _yv, _xe, dYs, dYt, dXs, dXt in self._blocks(S, th):
            for j in range(dYs.shape[0]):
                Jy = dYs[j] @ D
                Jy[:, :npp] += dYt[j]
                A += Jy.T @ Jy
                D = dXs[j] @ D
                D[:, :npp] += dXt[j]
        Jf = D[self.meas] / self.ys
        A += Jf.T @ Jf
        return r, np.linalg.inv(A)


class _CB(ca.Callback):
    """A CasADi callback over :class:`_ShootingLS` (value and, optionally, Jacobian)."""

    def __init__(self, name, prob, what):
        ca.Callback.__init__(self)
        self.prob, self.what = prob, what
        self._jac = None
        self.construct(name, {"enable_fd": False})

    def get_n_in(self):
        return {"f": 1, "g": 1, "jf": 2, "jg": 2, "h": 4}[self.what]

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        P = self.prob
        if self.what in ("f", "g") or i == 0:
            return ca.Sparsity.dense(P.nw, 1)
        if self.what == "jf":
            return ca.Sparsity.dense(1, 1)
        if self.what == "jg":
            return ca.Sparsity.dense(P.ng, 1)
        return [ca.Sparsity.dense(P.nw, 1), ca.Sparsity(0, 0), ca.Sparsity.dense(1, 1),
                ca.Sparsity.dense(P.ng, 1)][i]

    def get_sparsity_out(self, i):
        P = self.prob
        return {"f": ca.Sparsity.dense(1, 1), "g": ca.Sparsity.dense(P.ng, 1),
                "jf": ca.Sparsity.dense(1, P.nw), "jg": P._jg["sparsity"],
                "h": P._h["sparsity"]}[self.what]

    def get_name_in(self, i):
        return (["x", "p", "lam_f", "lam_g"][i] if self.what == "h" else
                ["x", "out"][i])

    def get_name_out(self, i):
        return "hess_gamma_x_x" if self.what == "h" else "out"

    def eval(self, arg):
        P = self.prob
        w = np.array(arg[0]).ravel()
        if self.what == "f":
            r, _ = P.values(w)
            return [0.5 * float(r @ r)]
        if self.what == "g":
            return [P.values(w)[1]]
        J = P.jacobians(w)
        if self.what == "jf":
            return [ca.DM(J["grad"][None, :])]
        if self.what == "jg":
            return [ca.DM(P._jg["sparsity"], J["jg"][P._jg["order"]])]
        lam = float(arg[2])
        return [ca.DM(P._h["sparsity"], lam * J["h"][P._h["order"]])]

    def has_jacobian(self):
        return self.what in ("f", "g")

    def has_jac_sparsity(self, oind, iind):
        return self.what in ("f", "g")

    def get_jac_sparsity(self, oind, iind, symmetric):
        # without this CasADi assumes a dense Jacobian (and IPOPT factorises a dense KKT)
        return (ca.Sparsity.dense(1, self.prob.nw) if self.what == "f"
                else self.prob._jg["sparsity"])

    def get_jacobian(self, name, inames, onames, opts):
        self._jac = _CB(name, self.prob, "j" + self.what)
        return self._jac


def fit_output_error(e: Experiment, names: Sequence[str], theta0: Mapping[str, float],
                     fixed: Mapping[str, float] | None = None,
                     bounds: Mapping[str, tuple] | None = None,
                     options: FitOptions | None = None) -> FitResult:
    """Output-error fit by multiple shooting with IPOPT (module notes).

    Parameters
    ----------
    e : Experiment
        'full' (model (9), outputs q1, q2), 'fixed' ((14), output q2) or 'free' ((6),
        u = 0, outputs q1, q2).
    names : sequence of str
        Free parameters (e.g. FULL_PARAMS, or ('p2(1+rho)', 'p3(1+rho)') for 'fixed').
    theta0 : dict
        Initial values (also the scales of the decision variables).
    fixed : dict
        Values of the other model parameters.
    bounds : dict of (lo, hi)
        Parameter bounds (default: 0 <= theta <= 100 theta0, the parameters are positive).

    Notes
    -----
    IPOPT gets the Gauss-Newton Hessian sigma J_r' J_r (constraint curvature dropped, as
    in CasADi's system-identification example) and structured Jacobians; the covariance of
    theta is sigma^2 times the theta block of the inverse KKT matrix [[J_r'J_r, J_g'],
    [J_g, 0]] at the solution, sigma^2 = |r|^2 / (n_r - n_theta - n_x).
    """
    opts = options or FitOptions()
    fixed = dict(fixed or {})
    t0 = time.perf_counter()
    scale = np.array([abs(theta0[k]) or 1.0 for k in names])
    P = _ShootingLS(e.kind, tuple(names), fixed, e, opts.interval, opts.substeps, scale)
    fcb, gcb, hcb = _CB("f", P, "f"), _CB("g", P, "g"), _CB("h", P, "h")
    wsym = ca.MX.sym("w", P.nw)
    nlp = {"x": wsym, "f": fcb(wsym), "g": gcb(wsym)}
    solver = ca.nlpsol("oe", "ipopt", nlp, {**ipopt_options(opts), "hess_lag": hcb})
    bnd = bounds or {}
    lbx = np.concatenate([[bnd.get(k, (0.0, 100 * abs(theta0[k])))[0] / s_
                           for k, s_ in zip(names, scale, strict=False)],
                           np.full(P.nw - len(names), -np.inf)])
    ubx = np.concatenate([[bnd.get(k, (0.0, 100 * abs(theta0[k])))[1] / s_
                           for k, s_ in zip(names, scale, strict=False)],
                           np.full(P.nw - len(names), np.inf)])
    nodes = _node_guess(e, P.N, P.M, P.nx)                          # (nx, N + 1)
    x_init = np.concatenate([np.array([theta0[k] for k in names]) / scale, nodes.T.ravel()])
    sol = solver(x0=x_init, lbx=lbx, ubx=ubx, lbg=0, ubg=0)
    stats = solver.stats()
    wopt = np.array(sol["x"]).ravel()
    est = wopt[:len(names)] * scale
    rv, cov_red = P.condensed_covariance(wopt)
    sig2 = float(rv @ rv / max(rv.size - (len(names) + P.nx), 1))
    se = np.sqrt(np.abs(np.diag(cov_red))[:len(names)] * sig2) * scale
    ok = bool(stats["success"])
    msg = (f"IPOPT {stats['return_status']} in {stats['iter_count']} iterations "
           f"({P.N} shooting intervals of {P.M} samples, {P.n_used} samples)")
    return FitResult(status=Status.SUCCESS if ok else Status.NOT_CONVERGED,
                     message=msg if ok else msg + "; try a better initial guess or "
                                                  "FitOptions.max_iter",
                     options=opts, kind=e.kind, params=dict(zip(names, est.tolist(), strict=False)),
                     se=dict(zip(names, se.tolist(), strict=False)),
                     ci95=_ci95(names, est, se),
                     sigma=float(np.sqrt(sig2) * P.ys), iterations=int(stats["iter_count"]),
                     wall_time=time.perf_counter() - t0, x0=wopt[len(names):len(names) + P.nx],
                     n_samples=P.n_used)


def _node_guess(e: Experiment, N: int, M: int, nx: int) -> np.ndarray:
    q3, _ = differentiate(e.q1, e.Ts) if e.kind != "fixed" else (np.zeros(e.t.size), None)
    q4, _ = differentiate(e.q2, e.Ts)
    idx = np.arange(N + 1) * M
    if e.kind == "fixed":
        return np.vstack([e.q2[idx], q4[idx]])
    return np.vstack([e.q1[idx], e.q2[idx], q3[idx], q4[idx]])


def fit_equation_error(s: Signals, theta0: Mapping[str, float],
                       options: FitOptions | None = None) -> FitResult:
    """Equation-error fit of (6)/(9) in the physical parameters FULL_PARAMS with IPOPT
    (nonlinear in them: p2 (1 + rho), p3 (1 + rho)), bounds theta >= 0, scaled."""
    opts = options or FitOptions()
    t0 = time.perf_counter()
    names = FULL_PARAMS
    scale = np.array([abs(theta0[k]) for k in names])
    w = ca.MX.sym("w", len(names))
    th = dict(zip(names, [w[i] * scale[i] for i in range(len(names))], strict=False))
    phi, Phi, tn = regressors("theta", s)
    lin = ca.vertcat(th["p1"], th["sigma_a1"], th["sigma_v1"], th["sigma_b1"], th["p2"],
                     th["p3"], th["p2"] * (1 + th["rho"]), th["p3"] * (1 + th["rho"]))
    r = ca.mtimes(ca.DM(Phi), lin) - ca.DM(phi)
    nlp = {"x": w, "f": 0.5 * ca.sumsqr(r)}
    solver = ca.nlpsol("ee", "ipopt", nlp, ipopt_options(opts))
    sol = solver(x0=np.ones(len(names)), lbx=np.zeros(len(names)), ubx=np.full(len(names),
                                                                             1e3))
    stats = solver.stats()
    wopt = np.array(sol["x"]).ravel()
    J = np.array(ca.Function("J", [w], [ca.jacobian(r, w)])(wopt))
    rv = np.array(ca.Function("r", [w], [r])(wopt)).ravel()
    sig2 = float(rv @ rv / max(rv.size - len(names), 1))
    se = np.sqrt(np.diag(sig2 * np.linalg.inv(J.T @ J))) * scale
    est = wopt * scale
    return FitResult(status=Status.SUCCESS if stats["success"] else Status.NOT_CONVERGED,
                     message=f"IPOPT {stats['return_status']} in {stats['iter_count']} iterations",
                     options=opts, kind="equation_error", params=dict(zip(names, est.tolist(),
                                                                          strict=False)),
                     se=dict(zip(names, se.tolist(), strict=False)),
                     ci95=_ci95(names, est, se),
                     sigma=float(np.sqrt(sig2)), iterations=int(stats["iter_count"]),
                     wall_time=time.perf_counter() - t0, x0=np.zeros(0), n_samples=s.t.size)


# ------------------------------------------------------------------ validation
def predict(e: Experiment, params: Mapping[str, float], x0: np.ndarray | None = None
            ) -> np.ndarray:
    """Open-loop simulation of the identified model on an experiment's input.

    Returns the predicted (q2, q4) for 'fixed' experiments and (q1, q2, q3, q4)
    otherwise, on the experiment's samples (ZOH input)."""
    if e.kind == "fixed":
        m = _fixed_fit_model(tuple(params))
        r = simulate(m, x0 if x0 is not None else [e.q2[0], 0.0], e.t,
                     np.array(list(params.values())), u=e.u[:-1, None], options=_SAMPLED_RK)
        return r.x
    m = _model("compensated")
    full = m.param_values({k: v for k, v in params.items() if k in m.parameters})
    u = e.u if e.kind == "full" else np.zeros(e.t.size)
    q30 = differentiate(e.q1, e.Ts)[0][0]
    start = x0 if x0 is not None else [e.q1[0], e.q2[0], q30, 0.0]
    return simulate(m, start, e.t, full, u=u[:-1, None], options=_SAMPLED_RK).x


def nrmse_fit(y: np.ndarray, yhat: np.ndarray) -> float:
    """Fit % = 100 (1 - |y - yhat| / |y - mean(y)|) (NRMSE, as in MATLAB's compare)."""
    y, yhat = np.asarray(y, float), np.asarray(yhat, float)
    return float(100 * (1 - np.linalg.norm(y - yhat) / np.linalg.norm(y - y.mean())))


