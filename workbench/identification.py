"""Identification of the inertia wheel pendulum benchmark (Alonso et al., Sect. 4-5).

No measurements are published, so experiments are synthesised from model (6) with the
asymmetric dead zone (5) (truth: Table 1, v+ = 31.8, v- = 30.4), encoder quantisation at
2000 counts/rev, Ts = 5 ms and optional seeded noise; measured data in the same format
(t, q1, q2, u) go through the same pipeline (:func:`load_csv`).

Estimators
----------
* Linear least squares (13) for the set-ups of Sect. 4-5: the full theta (10)-(12),
  theta^a (pendulum fixed, (14)), theta^b (with Coulomb), theta^c (free pendulum) and
  theta^d (reduced; xi with the factor q3 restored, errata), rho obtained both ways.
  theta^c is the paper's free-pendulum model, which omits the disk coupling p2 q4 that
  (6) keeps with u = 0 (the unpowered disk spins at ~10 rad/s after the release): with
  (6) as truth, noise-free data and Ts = 1 ms it biases sigma_a1, sigma_v1 by +50..70 %
  (an extra regressor q4 brings that to ~5 %); at Ts = 5 ms the differentiator's error in
  q3' (~0.2 % of p1 sin q1) is as large as the friction torque itself, so LS friction
  estimates are poor either way.  The output-error fit on (6) recovers them.
  (13) is computed as lstsq(Phi, phi) (its second transpose is a typo, errata).
* The dead zone from the static map (Fig. 2): straight-line fits of the steady disk
  speed on both sides, extrapolated to zero speed.
* IPOPT (CasADi): equation-error fits in the physical parameters, and output-error fits
  by multiple shooting over the recorded trajectory (RK4 between samples, continuity
  constraints between shooting intervals), with bounds and scaling; standard errors and
  95 % intervals from the Gauss-Newton Hessian of the constrained problem (KKT system),
  with the residual variance; NRMSE fit % on held-out data.

Velocities and accelerations come from the quantised positions by a smoothing
differentiator (Savitzky-Golay, the family of Lanczos' low-noise differentiators, [16]).
Note: equation-error LS with differentiated noisy signals is an errors-in-variables
problem and is biased under measurement noise; the output-error fit is consistent.
"""

from __future__ import annotations

import array
import csv
import math
import os
import time
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path
from typing import Mapping, Sequence

import casadi as ca
import numpy as np
from scipy.signal import savgol_filter

from .cas import rk4_step
from .core import InputError, Options, Result, bad, check_int, show
from .models import alonso
from .models.base import Model, free
from .simulation import SimOptions, simulate

TS = 0.005          # sample time, s (Sect. 5)
COUNTS = 2000       # encoder counts per revolution (Sect. 5)


# ------------------------------------------------------------------ experiments
@dataclass(frozen=True)
class ExperimentOptions(Options):
    """Synthetic-measurement settings.

    Attributes
    ----------
    Ts : float
        Sample time, s (5 ms).
    counts : int
        Encoder counts per revolution (2000); 0 disables quantisation.
    noise_std : float
        Std of additive Gaussian position noise before quantisation, rad (0).
    belt : bool
        Use the flexible-belt model (15) as truth for the pendulum-fixed experiments.
    compensation : str
        Dead-zone compensation (7)-(8) applied with the 'true' dead zone, with the
        'given' values ``comp_plus``, ``comp_minus`` (e.g. identified from the static map;
        default the nominal v+- = 31 of Sect. 5.1), or 'none'.
    comp_plus, comp_minus : float
        v+ and v- used by the compensation when ``compensation='given'``.
    """

    Ts: float = TS
    counts: int = COUNTS
    noise_std: float = 0.0
    belt: bool = False
    compensation: str = "true"
    comp_plus: float = 31.0
    comp_minus: float = 31.0

    def validate(self) -> None:
        self.positive("Ts")
        self.integer("counts", 0)
        self.positive("noise_std", "comp_plus", "comp_minus", strict=False)
        self.choice("compensation", ("true", "given", "none"))


@dataclass(frozen=True, eq=False)
class Experiment:
    """One experiment: sampled time ``t``, ideal input ``u``, applied command ``v``, the
    measured positions ``q1``, ``q2`` (and the true states, for synthetic data)."""

    name: str
    kind: str                      # 'full', 'fixed' (pendulum fixed), 'free'
    t: np.ndarray
    u: np.ndarray
    v: np.ndarray
    q1: np.ndarray
    q2: np.ndarray
    truth: np.ndarray | None = None
    description: str = ""
    seed: int | None = None

    @property
    def Ts(self) -> float:
        return float(self.t[1] - self.t[0])


def chirp(t: np.ndarray, amplitude: float, w0: float, rate: float) -> np.ndarray:
    """u = A sin(omega(t) t), omega(t) = w0 + rate t (Sect. 5.1, 5.2)."""
    return amplitude * np.sin((w0 + rate * t) * t)


def _measure(q: np.ndarray, opts: ExperimentOptions, rng: np.random.Generator) -> np.ndarray:
    y = q + (rng.normal(0.0, opts.noise_std, q.shape) if opts.noise_std else 0.0)
    if opts.counts:
        step = 2 * np.pi / opts.counts
        y = step * np.round(y / step)
    return y


def _command(u: np.ndarray, truth: Mapping[str, float], opts: ExperimentOptions) -> np.ndarray:
    if opts.compensation == "none":
        return u.copy()
    vp, vm = ((truth["vdz_plus"], truth["vdz_minus"]) if opts.compensation == "true"
              else (opts.comp_plus, opts.comp_minus))
    return alonso.compensation(u, vp, vm)                                   # (7)-(8)


#: The input is held over each sample, so trajectories are smooth between samples: RK4 with
#: 8 substeps per sample (0.6 ms) is exact to ~1e-10 here and 20x faster than CVODES
#: restarting at every sample (and differs from the fit models' 1-step RK4).
_SAMPLED_RK = SimOptions(method="rk", rk_substeps=8)


def synthesize(name: str, kind: str, t_final: float, u_fun, truth: Mapping[str, float],
               options: ExperimentOptions | None = None, *, seed: int | None = None,
               q0: Sequence[float] = (0.0, 0.0, 0.0, 0.0), description: str = ""
               ) -> Experiment:
    """Simulate the true system (6) (or (14)/(15) with the pendulum fixed) and measure it.

    ``u_fun(t)`` is the ideal input; the applied command is held over each sample (ZOH).
    """
    opts = options or ExperimentOptions()
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, t_final + opts.Ts / 2, opts.Ts)
    u = np.asarray(u_fun(t), dtype=float)
    v = _command(u, truth, opts)
    if kind == "fixed":          # states (q2, q4[, qm]) of (14) or the belt model (15)
        m = _model("belt" if opts.belt else "disk")
        x0, pv, uin = (([0.0, 0.0, 0.0], m.p_vector(), u) if opts.belt
                       else ([0.0, 0.0], _disk_params(truth), v))
        r = simulate(m, x0, t, pv, u=uin[:-1, None], options=_SAMPLED_RK)
        X = np.column_stack([np.zeros(t.size), r.x[:, 0], np.zeros(t.size), r.x[:, 1]])
    else:
        m = _model("uncompensated")
        r = simulate(m, list(q0), t, m.p_vector(truth), u=v[:-1, None], options=_SAMPLED_RK)
        X = r.x
    q1 = _measure(X[:, 0], opts, rng) if kind != "fixed" else np.zeros(t.size)
    q2 = _measure(X[:, 1], opts, rng)
    return Experiment(name, kind, t, u, v, q1, q2, X, description, seed)


@lru_cache(maxsize=None)
def _model(name: str) -> Model:
    """The truth and prediction models, built once: 'disk' (14), 'belt' (15),
    'uncompensated' (6), 'compensated' (9).  (Building a Model derives its Jacobians, and
    the cached RK4 integrator of :mod:`workbench.simulation` is keyed on the model.)"""
    return {"disk": _disk_model, "belt": alonso.belt_fixed_pendulum,
            "uncompensated": alonso.uncompensated, "compensated": alonso.compensated}[name]()


@lru_cache(maxsize=16)
def _fixed_fit_model(names: tuple[str, ...]) -> Model:
    """The pendulum-fixed fit model of :func:`_model_rhs` in the parameters ``names``."""
    x, u, th, rhs, _ = _model_rhs("fixed", names, {})
    return Model("fixed_fit", x, u, th, rhs, ("q2", "q4"), ("u",),
                 [free(k, 0.0, "", "fit", k) for k in names])


#: parameters of the disk model (14), in order
_DISK = ("p2", "p3", "rho", "vdz_plus", "vdz_minus", "sigma_c2")


def _disk_model() -> Model:
    """(14) with the dead zone and the optional Coulomb term: states (q2, q4), input v."""
    x, v = ca.SX.sym("x", 2), ca.SX.sym("v", 1)
    p = ca.SX.sym("p", len(_DISK))
    s = dict(zip(_DISK, [p[i] for i in range(len(_DISK))]))
    drive = s["p3"] * (v[0] - alonso.dead_zone_map(v[0], s["vdz_plus"], s["vdz_minus"]))
    rhs = ca.vertcat(x[1], (1 + s["rho"]) * (-s["p2"] * x[1] + drive
                                             - s["sigma_c2"] * ca.sign(x[1])))
    return Model("alonso_disk", x, v, p, rhs, ("q2", "q4"), ("v",),
                 [free(n, 0.0, "", "Alonso (14)", n) for n in _DISK])


def _disk_params(truth: Mapping[str, float]) -> np.ndarray:
    return np.array([truth[k] for k in _DISK])


def static_map(truth: Mapping[str, float], levels: np.ndarray,
               options: ExperimentOptions | None = None, *, compensated: bool = False,
               seed: int | None = None, settle: float = 4.0, record: float = 2.0
               ) -> dict[str, np.ndarray]:
    """The static relationship of Fig. 2: steady disk speed against a constant command,
    measured from the quantised disk angle (slope over the recording window).

    The map is always taken on the rigid disk model (14) with the dead zone (5): the
    flexible-belt model (15) is written for the compensated input and has no dead zone.
    """
    opts = replace(options or ExperimentOptions(), belt=False)
    rng = np.random.default_rng(seed)
    speeds = []
    for lev in levels:
        u_const = float(lev)
        e = synthesize("static", "fixed", settle + record, lambda t: np.full(t.size, u_const),
                       truth, replace(opts, compensation=opts.compensation if compensated
                                     else "none"),
                       seed=int(rng.integers(2 ** 31)))
        w = e.t >= settle
        speeds.append(np.polyfit(e.t[w], e.q2[w], 1)[0])
    return {"levels": np.asarray(levels, float), "speed": np.array(speeds)}


def identify_dead_zone(levels: np.ndarray, speed: np.ndarray, min_speed: float = 20.0
                       ) -> dict[str, float]:
    """v+ and v- from the straight parts of the static map (|speed| > min_speed),
    extrapolated to zero speed (Sect. 5.1)."""
    out = {}
    for side, sel in (("plus", (levels > 0) & (speed > min_speed)),
                      ("minus", (levels < 0) & (speed < -min_speed))):
        if sel.sum() < 2:
            raise bad("static map", f"{sel.sum()} points on the {side} side",
                      f"at least 2 points with |speed| > {min_speed}")
        a, b = np.polyfit(levels[sel], speed[sel], 1)
        out[f"vdz_{side}"] = float(-b / a) if side == "plus" else float(b / a)
        out[f"slope_{side}"] = float(a)
    return out


# ------------------------------------------------------------------ differentiation
def differentiate(q: np.ndarray, Ts: float, window: int = 21, polyorder: int = 3
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Smoothed first and second derivatives (Savitzky-Golay; Lanczos [16])."""
    if window % 2 == 0 or window <= polyorder:
        raise bad("window", window, f"an odd integer > polyorder = {polyorder}")
    return (savgol_filter(q, window, polyorder, deriv=1, delta=Ts, mode="interp"),
            savgol_filter(q, window, polyorder, deriv=2, delta=Ts, mode="interp"))


@dataclass(frozen=True)
class Signals:
    """Measured positions with their smoothed derivatives (trimmed at the ends)."""

    t: np.ndarray
    u: np.ndarray
    q1: np.ndarray
    q2: np.ndarray
    q3: np.ndarray
    q4: np.ndarray
    dq3: np.ndarray
    dq4: np.ndarray


def signals(e: Experiment, window: int = 21, trim: int | None = None, zoh: bool = True
            ) -> Signals:
    """Positions, smoothed derivatives and the input, aligned for the regressions (13).

    ``zoh``: the input is held over each sample, so the central differentiator at t_k sees
    the held values on both sides of t_k; pairing it with the mean (u_{k-1} + u_k) / 2
    removes the half-sample misalignment that otherwise biases theta^a by ~5 % (measured
    on noise-free data: -4.6 % / -1.0 % -> -0.3 % / -0.3 % with window 11).  The remaining
    bias is the differentiator's attenuation at the chirp's top frequency (about -1.2 %
    with the 21-sample window, -4 % with 41).
    """
    trim = window if trim is None else trim
    q3, dq3 = differentiate(e.q1, e.Ts, window)
    q4, dq4 = differentiate(e.q2, e.Ts, window)
    u = e.u.astype(float)
    if zoh:
        u = np.concatenate([u[:1], 0.5 * (u[1:] + u[:-1])])
    s = slice(trim, e.t.size - trim)
    return Signals(e.t[s], u[s], e.q1[s], e.q2[s], q3[s], q4[s], dq3[s], dq4[s])


# ------------------------------------------------------------------ least squares (13)
SETUPS = ("theta", "theta_a", "theta_b", "theta_c", "theta_d")


@dataclass(frozen=True, eq=False)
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
    return {k: (float(v - 1.96 * e), float(v + 1.96 * e)) for k, v, e in zip(names, est, se)}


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
    th, *_ = np.linalg.lstsq(Phi, phi, rcond=None)
    r = phi - Phi @ th
    dof = max(phi.size - th.size, 1)
    sig2 = float(r @ r / dof)
    cov = sig2 * np.linalg.inv(Phi.T @ Phi)
    se = np.sqrt(np.diag(cov))
    theta = dict(zip(names, th.tolist()))
    derived = {}
    if setup == "theta":
        derived = {"rho1": theta["p2(1+rho)"] / theta["p2"] - 1,
                   "rho2": theta["p3(1+rho)"] / theta["p3"] - 1}
    if setup == "theta_d":
        derived = {"rho1": th[2] / th[0] - 1, "rho2": th[3] / th[1] - 1}
    if derived:
        derived["rho"] = 0.5 * (derived["rho1"] + derived["rho2"])
    return LSResult("success", f"{setup}: {phi.size} equations, {th.size} unknowns", None,
                    setup, theta, dict(zip(names, se.tolist())),
                    _ci95(names, th, se),
                    float(np.sqrt(sig2)), float(np.linalg.cond(Phi)), derived)


# ------------------------------------------------------------------ IPOPT fits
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
    """The single place where IPOPT options are set (quiet unless print_level > 0).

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


@dataclass(frozen=True, eq=False)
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


def _model_rhs(kind: str, names: Sequence[str], fixed: Mapping[str, float]):
    """Symbolic RHS of the model (9) [full], (14) [fixed] or (6) with u = 0 [free] in the
    free parameters ``names`` (the rest fixed)."""
    if kind == "fixed":
        x, u = ca.SX.sym("x", 2), ca.SX.sym("u", 1)
        th = ca.SX.sym("th", len(names))
        s = dict(zip(names, [th[i] for i in range(len(names))]))
        c = s.get("sigma_c2(1+rho)", fixed.get("sigma_c2(1+rho)", 0.0))
        rhs = ca.vertcat(x[1], -s["p2(1+rho)"] * x[1] + s["p3(1+rho)"] * u[0]
                         - c * ca.tanh(x[1] / 0.05))   # smooth sign for the NLP
        return x, u, th, rhs, (0,)
    m = _model("compensated")
    x, u = m.x, m.u
    th = ca.SX.sym("th", len(names))
    pv = []
    for q in m.parameters:
        pv.append(th[list(names).index(q.name)] if q.name in names else fixed[q.name])
    rhs = ca.substitute(m.rhs, m.p, ca.vertcat(*pv))
    if kind == "free":
        rhs = ca.substitute(rhs, u, ca.DM([0.0]))
    return x, u, th, rhs, (0, 1)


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
    unknowns) is never formed (1e6 samples fit in well under 2 GiB).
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
        from .cas import FastFunction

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
                           for k, s_ in zip(names, scale)], np.full(P.nw - len(names), -np.inf)])
    ubx = np.concatenate([[bnd.get(k, (0.0, 100 * abs(theta0[k])))[1] / s_
                           for k, s_ in zip(names, scale)], np.full(P.nw - len(names), np.inf)])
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
    return FitResult("success" if ok else "not_converged",
                     msg if ok else msg + "; try a better initial guess or FitOptions.max_iter",
                     opts, e.kind, dict(zip(names, est.tolist())),
                     dict(zip(names, se.tolist())),
                     _ci95(names, est, se),
                     float(np.sqrt(sig2) * P.ys), int(stats["iter_count"]),
                     time.perf_counter() - t0, wopt[len(names):len(names) + P.nx], P.n_used)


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
    th = dict(zip(names, [w[i] * scale[i] for i in range(len(names))]))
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
    return FitResult("success" if stats["success"] else "not_converged",
                     f"IPOPT {stats['return_status']} in {stats['iter_count']} iterations",
                     opts, "equation_error", dict(zip(names, est.tolist())),
                     dict(zip(names, se.tolist())),
                     _ci95(names, est, se),
                     float(np.sqrt(sig2)), int(stats["iter_count"]),
                     time.perf_counter() - t0, np.zeros(0), s.t.size)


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
    x0 = x0 if x0 is not None else [e.q1[0], e.q2[0], q30, 0.0]
    return simulate(m, x0, e.t, full, u=u[:-1, None], options=_SAMPLED_RK).x


def nrmse_fit(y: np.ndarray, yhat: np.ndarray) -> float:
    """Fit % = 100 (1 - |y - yhat| / |y - mean(y)|) (NRMSE, as in MATLAB's compare)."""
    y, yhat = np.asarray(y, float), np.asarray(yhat, float)
    return float(100 * (1 - np.linalg.norm(y - yhat) / np.linalg.norm(y - y.mean())))


#: Positive floors of the OE starting values (LS estimates of small friction terms can
#: come out negative, outside the bounds theta >= 0 of the fit).
FLOORS = {"p1": 1.0, "sigma_a1": 1e-4, "sigma_v1": 1e-4, "sigma_b1": 1e-5, "p2": 1e-3,
          "p3": 1e-3, "rho": 1.0, "p2(1+rho)": 1e-2, "p3(1+rho)": 1e-2}


def start_values(estimates: Mapping[str, float], names: Sequence[str]) -> dict[str, float]:
    """OE starting values from LS estimates, floored inside the positive bounds."""
    return {k: max(float(estimates[k]), FLOORS.get(k, 1e-6)) for k in names}


@dataclass(frozen=True, eq=False)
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
    return IdentifyResult(oe.status, f"{e.name} ({e.kind}, {e.t.size} samples): {oe.message}",
                          oe.options, e, ls, oe, pred, fits, val,
                          {} if e.kind == "fixed" else
                          {k: v for k, v in fixed.items() if k not in names})


def identify_tables(res: IdentifyResult) -> list:
    """Paper-ready tables of :func:`identify`: estimates with intervals, and fit %."""
    from .report import Column, Table

    est = Table("estimates", f"Identification of {res.experiment.name} "
                f"({res.experiment.kind} experiment): least squares (13) and IPOPT output "
                "error with 95 % intervals",
                [Column("parameter"), Column("LS", "", ".6g"), Column("LS std error", "", ".2g"),
                 Column("IPOPT OE", "", ".6g"), Column("OE std error", "", ".2g"),
                 Column("OE 95 % low", "", ".6g"), Column("OE 95 % high", "", ".6g")], [],
                res.oe.message)
    first = next(iter(res.ls.values()))
    lsv = {**first.theta, **first.derived}
    valid = res.oe.success      # intervals of a non-converged fit mean nothing
    for k in res.oe.params:
        lo, hi = res.oe.ci95[k] if valid else (None, None)
        est.add(k, lsv.get(k), first.se.get(k), res.oe.params[k],
                res.oe.se[k] if valid else None, lo, hi)
    warnings = fit_warnings(res)
    if warnings:
        est.notes = " ".join([est.notes] + warnings)
    fit = Table("fit_percent", "NRMSE fit % of the identified model (estimation and "
                "held-out data)", [Column("experiment"), Column("signal"),
                                   Column("fit", "%", ".2f"), Column("role")], [])
    for sig, f in res.fit_percent.items():
        fit.add(res.experiment.name, sig, f, "estimation")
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
    if not res.oe.success:
        out.append(f"The output-error fit did not converge ({res.oe.message}): its standard "
                   "errors and 95 % intervals are not valid and are not reported.")
    for k, v in res.oe.params.items():
        if (k in POSITIVE and v <= 0) or (k not in POSITIVE and v < 0):
            out.append(f"The estimate {k} = {v:.4g} is non-physical "
                       f"({'must be > 0' if k in POSITIVE else 'a friction must be >= 0'}).")
    return out


# ------------------------------------------------------------------ measured data
REQUIRED = ("t", "q1", "q2", "u")
#: Largest record fitted (rows after the time window and decimation); a longer one is
#: refused as soon as the reader passes this many rows, with the options to use.
#: Measured end to end (``workbench identify``, complete system, Ts = 5 ms, 2 cores):
#: 1 000 000 rows (83 min of data) peak at 1.4 GiB and take about 2.5 minutes.
MAX_ROWS = 1_000_000
#: Largest magnitude accepted in any column (SI units: s, rad, input units).
MAX_ABS = 1e6


def _open_text(path: Path):
    """The file as a text stream: UTF-8 (with or without the BOM spreadsheets write) or
    UTF-16 with a BOM; a binary file is refused in one line."""
    with path.open("rb") as fh:
        head = fh.read(65536)
    if head.startswith((b"\xff\xfe", b"\xfe\xff")):
        encoding = "utf-16"
    elif b"\x00" in head:
        raise InputError(f"{path.name}: a binary file (NUL bytes), not a CSV text file")
    else:
        encoding = "utf-8-sig"
    return path.open("r", encoding=encoding, newline="")


def _read_rows(path: Path, t_start, t_end, step: int):
    """Parse the rows of the time window, every ``step``-th, as an (n, 4) array in the
    order of REQUIRED (stops reading past ``t_end``; refuses more than MAX_ROWS)."""
    out, rows = array.array("d"), array.array("q")
    kept = seen = 0
    encoding = "UTF-8"
    with _open_text(path) as fh:
        encoding = "UTF-16" if fh.encoding == "utf-16" else "UTF-8"
        reader = csv.reader(fh)
        rownum = 1
        try:
            try:
                header = [h.strip() for h in next(reader)]
            except StopIteration:
                raise bad("FILE", str(path), "a CSV file with a header row t,q1,q2,u") from None
            missing = [c for c in REQUIRED if c not in header]
            if missing:
                raise InputError(f"{path.name}: missing column(s) {', '.join(missing)}; "
                                 f"expected columns {', '.join(REQUIRED)} (found "
                                 f"{', '.join(header)})")
            cols = [(c, header.index(c)) for c in REQUIRED]
            for rownum, row in enumerate(reader, start=2):
                if not row or all(not x.strip() for x in row):
                    continue
                vals = []
                for c, i in cols:
                    try:
                        val = float(row[i])
                    except (ValueError, IndexError):
                        raise InputError(f"{path.name}: row {rownum}, column {c!r}: "
                                         f"{row[i] if i < len(row) else '(missing)'!r} is "
                                         "not a number") from None
                    if not math.isfinite(val):
                        raise InputError(f"{path.name}: row {rownum}, column {c!r}: {val} "
                                         "(NaN or infinite values are not accepted)")
                    if abs(val) > MAX_ABS:
                        raise InputError(f"{path.name}: row {rownum}, column {c!r}: "
                                         f"{val:g} is implausible (|value| > {MAX_ABS:g}; "
                                         "SI units: s, rad)")
                    vals.append(val)
                t = vals[0]
                if t_start is not None and t < t_start:
                    continue
                if t_end is not None and t > t_end:
                    break
                seen += 1
                if (seen - 1) % step:
                    continue
                kept += 1
                if kept > MAX_ROWS:
                    raise InputError(
                        f"{path.name}: more than {MAX_ROWS} rows to fit (the limit); fit a "
                        "time window (--t-start/--t-end) or decimate (--decimate N)")
                out.extend(vals)
                rows.append(rownum)
        except UnicodeDecodeError:
            raise InputError(f"{path.name}: not {encoding} text (near row {rownum + 1}); "
                             "save the CSV as UTF-8") from None
    return np.frombuffer(out, dtype=float).reshape(-1, len(REQUIRED)), np.frombuffer(rows,
                                                                                    "q")


def load_csv(path: str | Path, name: str | None = None, *, t_start: float | None = None,
             t_end: float | None = None, decimate: int = 1) -> Experiment:
    """Read measured data (columns t, q1, q2, u; SI units) and check them.

    ``t_start``/``t_end`` keep a time window and ``decimate`` every N-th sample of it
    (the rows kept may be at most :data:`MAX_ROWS`; the file itself may be longer).

    Raises InputError naming the row and column of the first problem: a file that is not
    UTF-8/UTF-16 text, missing columns, non-numeric, NaN or implausibly large entries,
    non-increasing time, a non-uniform or implausible sample time (outside 0.1 ms .. 1 s,
    or varying by more than 1 %).
    """
    path = Path(path)
    if not path.is_file():
        raise bad("FILE", str(path), "an existing CSV file")
    step = check_int("--decimate", decimate, 1)
    data, rownum = _read_rows(path, t_start, t_end, step)
    t = data[:, 0]
    if t.size < 100:
        raise InputError(f"{path.name}: {t.size} data rows; expected at least 100")
    dt = np.diff(t)
    bad_i = np.nonzero(dt <= 0)[0]
    if bad_i.size:
        raise InputError(f"{path.name}: row {rownum[bad_i[0] + 1]}, column 't': time "
                         f"{show(t[bad_i[0] + 1])} does not increase "
                         f"(previous {show(t[bad_i[0]])})")
    Ts = float(np.median(dt))
    if not 1e-4 <= Ts <= 1.0:
        raise InputError(f"{path.name}: column 't': sample time {Ts:g} s is implausible; "
                         "expected 0.1 ms to 1 s (t in seconds)")
    off = np.nonzero(np.abs(dt - Ts) > 0.01 * Ts)[0]
    if off.size:
        raise InputError(f"{path.name}: row {rownum[off[0] + 1]}, column 't': step "
                         f"{dt[off[0]]:g} s "
                         f"differs from the sample time {Ts:g} s by more than 1 %")
    q1, u = data[:, 1].copy(), data[:, 3].copy()
    kind = "fixed" if np.ptp(q1) < 1e-9 else ("free" if not np.any(u) else "full")
    return Experiment(name or path.stem, kind, t.copy(), u, u, q1, data[:, 2].copy(), None,
                      f"measured data from {path.name}")


def write_csv(e: Experiment, path: str | Path) -> None:
    """Write an experiment in the measured-data format (t, q1, q2, u)."""
    with Path(path).open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(REQUIRED)
        for row in zip(e.t, e.q1, e.q2, e.u):
            w.writerow([repr(float(x)) for x in row])
