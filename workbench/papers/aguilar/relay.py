"""Two-relay oscillations: describing-function design and exact relay orbits
(Aguilar, Boiko, Fridman, Freidovich; Sect. III).

Describing-function design (python-control)
-------------------------------------------
W(s) = C (sI - A)^{-1} B of (6).  The two-relay element u = -c1 sign(y) - c2 sign(y') has
N(A1) = 4 (c1 + j c2) / (pi A1)  (9); harmonic balance W(j Omega) N(A1) = -1  (10)-(12):

    xi = c2 / c1 = -Im W / Re W                                            (13)
    c1 = +-(pi/4) A1 / |W| / sqrt(1 + xi^2)  (+ in Q2, Q3; - elsewhere)    (15)
    c2 = xi c1                                                              (16)

Necessary condition for an orbitally stable oscillation (17)/(23):
    d arg W / d ln omega |_Omega  <  -xi / (xi^2 + 1),
with d arg W / d omega = Re(W'(j w) / W(j w)), so that (17) and (23) are the same test.

Exact relay orbit
-----------------
On the symmetric orbit y goes 0 -> max -> 0 -> min -> 0 with the input levels
u1 = -c1 - c2 (y > 0, y' > 0), u2 = -c1 + c2 (y > 0, y' < 0), then -u1, -u2.  With the
segment solution x(tau) = e^{A tau} x0 + int_0^tau e^{A s} ds B u (one matrix exponential
of the augmented matrix [[A, B u], [0, 0]]), the half period is the boundary-value problem
in (x0 on y = 0, tau1, tau2):

    y'(tau1) = 0,     x(tau1 + tau2) = -x0           (symmetry x -> -x)

solved by Newton with the exact Jacobian (d x / d tau = A x + B u, d x / d x0 = e^{A tau}).
The monodromy matrix is the product of the segment maps and the saltation matrices
S = I + (f+ - f-) n^T / (n^T f-) at the four switches (n the normal of y = 0 or y' = 0);
one multiplier is 1, the others decide orbital stability.  A switch where n^T f- and
n^T f+ differ in sign (or vanish) would start a sliding motion; it is reported.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any, Mapping

import control as ct
import numpy as np
from scipy.linalg import expm

from ...core import Options, Result, Status, bad
from ...floquet import floquet, nontrivial
from ...models.base import Model, free
from ...newton import DenseSolve, newton
from . import model as aguilar


# ---------------------------------------------------------------- the linear plant
def plant(values: Mapping[str, float]) -> tuple[ct.StateSpace, ct.TransferFunction]:
    """W(s) of (6) as python-control state-space and transfer-function objects."""
    A, B, C = aguilar.linear_plant(values)
    ss = ct.ss(A, B, C, 0.0, name="W")
    return ss, ct.minreal(ct.ss2tf(ss), verbose=False)


def quadrant(W: complex) -> str:
    """Quadrant of W(j Omega) as defined in Sect. III-A (Q1..Q4)."""
    re, im = W.real, W.imag
    if re > 0 and im >= 0:
        return "Q1"
    if re <= 0 and im >= 0:
        return "Q2"
    if re <= 0 and im < 0:
        return "Q3"
    return "Q4"


def log_phase_slope(tf: ct.TransferFunction, omega: float) -> float:
    """d arg W / d ln omega = omega Re(W'(j omega) / W(j omega)) (from (21) to (23))."""
    num = np.poly1d(np.asarray(tf.num[0][0], dtype=float))
    den = np.poly1d(np.asarray(tf.den[0][0], dtype=float))
    s = 1j * omega
    dlnW = num.deriv()(s) / num(s) - den.deriv()(s) / den(s)
    return float(omega * dlnW.real)


@dataclass(frozen=True, eq=False, kw_only=True)
class RelayDesign(Result):
    """DF design for (Omega, A1): W(j Omega), quadrant, xi, c1, c2, the stability test
    (lhs < rhs) and the harmonic-balance residual |1 + W N|."""

    omega: float = np.nan
    A1: float = np.nan
    W: complex = complex(np.nan)
    quadrant: str = ""
    xi: float = np.nan
    c1: float = np.nan
    c2: float = np.nan
    stability_lhs: float = np.nan
    stability_rhs: float = np.nan
    df_stable: bool = False
    hb_residual: float = np.nan


def design(values: Mapping[str, float], omega: float, A1: float) -> RelayDesign:
    """Gains c1, c2 for the desired frequency ``omega`` and amplitude ``A1`` of y."""
    if not omega > 0:
        raise bad("Omega", omega, "a frequency > 0 rad/s")
    if not A1 > 0:
        raise bad("A1", A1, "an amplitude > 0")
    _, tf = plant(values)
    W = complex(tf(1j * omega))
    q = quadrant(W)
    xi = -W.imag / W.real                                                  # (13)
    sgn = 1.0 if q in ("Q2", "Q3") else -1.0
    c1 = sgn * np.pi / 4 * A1 / abs(W) / np.sqrt(1 + xi ** 2)              # (15)
    c2 = xi * c1                                                            # (16)
    N = 4 * (c1 + 1j * c2) / (np.pi * A1)                                   # (9)
    lhs = log_phase_slope(tf, omega)                                        # (23)
    rhs = -xi / (xi ** 2 + 1)
    return RelayDesign(status=Status.SUCCESS, message=f"{q}: c1 = {c1:.6g}, c2 = {c2:.6g}",
                       options=None, omega=omega, A1=A1, W=W, quadrant=q,
                       xi=xi, c1=c1, c2=c2, stability_lhs=lhs, stability_rhs=rhs,
                       df_stable=bool(lhs < rhs), hb_residual=float(abs(1 + W * N)))


class TwoRelay(ct.DescribingFunctionNonlinearity):
    """u = c1 sign(y) + c2 sign(y') as a python-control nonlinearity (in the negative
    feedback path), with the analytic describing function 4 (c1 + j c2) / (pi A) of (9).

    It is not a static map of y (the second relay sees y'), so ``__call__`` is not
    available and python-control uses ``describing_function``.
    """

    def __init__(self, c1: float, c2: float):
        super().__init__()
        self.c1, self.c2 = float(c1), float(c2)

    def __call__(self, x):
        raise NotImplementedError("the two-relay element depends on y', not only on y")

    def describing_function(self, A):
        return 4 * (self.c1 + 1j * self.c2) / (np.pi * A)

    def _isstatic(self):
        return False


def df_crosscheck(values: Mapping[str, float], d: RelayDesign) -> dict:
    """Intersections of W(j w) with -1/N(A) by ``control.describing_function_response``;
    returns the one closest to the design point and its relative distance."""
    _, tf = plant(values)
    # -1/N(A) is a straight ray (linear in A): a few amplitude points represent it exactly;
    # the Nyquist curve is piecewise linear between the frequencies (error ~ spacing^2)
    amps = np.linspace(0.2 * d.A1, 5 * d.A1, 20)
    omegas = np.logspace(np.log10(d.omega) - 0.5, np.log10(d.omega) + 0.5, 800)
    # python-control 0.10.2 discards segment intersections whose cross product is below an
    # absolute 1e-8 ("TODO: fix magic number" in control/descfcn.py); |W| ~ 3.5e-4 here.
    # Harmonic balance is invariant under W -> k W, N -> N / k, so scale both to O(1):
    k = 1.0 / abs(d.W)
    with warnings.catch_warnings():   # its refinement may fail; the grid estimate stays
        warnings.simplefilter("ignore", UserWarning)
        resp = ct.describing_function_response(k * tf, TwoRelay(d.c1 / k, d.c2 / k), amps,
                                               omegas, warn_nyquist=False)
    pts = [(float(a), float(w)) for a, w in resp.intersections if w > 0]
    if not pts:
        return {"found": False, "intersections": []}
    a, w = min(pts, key=lambda p: abs(p[1] - d.omega) / d.omega + abs(p[0] - d.A1) / d.A1)
    return {"found": True, "A": a, "omega": w, "intersections": pts,
            "rel_error_A": abs(a - d.A1) / d.A1, "rel_error_omega": abs(w - d.omega) / d.omega}


# --------------------------------------------------------------- exact relay orbits
@dataclass(frozen=True)
class RelayOrbitOptions(Options):
    """Newton settings: ``tol`` (1e-13, relative to the state scale), ``max_iter`` (60),
    ``check_samples`` per segment for the sign-structure check (200)."""

    tol: float = 1e-13
    max_iter: int = 60
    check_samples: int = 200

    def validate(self) -> None:
        self.positive("tol")
        self.integer("max_iter", 1)
        self.integer("check_samples", 2)


@dataclass(frozen=True, eq=False, kw_only=True)
class RelayOrbit(Result):
    """Exact symmetric relay orbit.

    Attributes: ``omega``, ``period``, ``amplitude`` (max y), ``tau`` (the four segment
    durations), ``x0`` (state at the upward crossing of y = 0), ``switches`` (state at
    each switch), ``multipliers`` (monodromy with saltation), ``stable``,
    ``transversality`` (min |n^T f| over the switches, both sides), ``sliding`` (list of
    switches where a sliding motion would start), ``residual``.
    """

    c1: float = np.nan
    c2: float = np.nan
    omega: float = np.nan
    period: float = np.nan
    amplitude: float = np.nan
    tau: tuple = ()
    x0: np.ndarray = field(default_factory=lambda: np.zeros(0))
    switches: list = field(default_factory=list, repr=False)
    multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0))
    stable: bool = False
    transversality: float = np.nan
    sliding: list = field(default_factory=list)
    residual: float = np.inf
    A: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)
    B: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)

    def states(self, n: int = 200) -> tuple[np.ndarray, np.ndarray]:
        """(t, x) over one period from the segment formulas."""
        ts, xs, t0 = [], [], 0.0
        levels = _levels(self.c1, self.c2)
        x = self.x0.copy()
        for tau, u in zip(self.tau, levels, strict=False):
            for s in np.linspace(0, tau, n, endpoint=False):
                ts.append(t0 + s)
                xs.append(_segment(self.A, self.B, u, x, s)[0])
            x = _segment(self.A, self.B, u, x, tau)[0]
            t0 += tau
        ts.append(t0)
        xs.append(x)
        return np.array(ts), np.array(xs)


def _levels(c1: float, c2: float) -> tuple[float, float, float, float]:
    return (-c1 - c2, -c1 + c2, c1 + c2, c1 - c2)


def _segment(A: np.ndarray, B: np.ndarray, u: float, x0: np.ndarray, tau: float):
    """x(tau) and e^{A tau} for constant input u (augmented matrix exponential)."""
    n = A.shape[0]
    Mx = np.zeros((n + 1, n + 1))
    Mx[:n, :n] = A
    Mx[:n, n] = B.ravel() * u
    E = expm(Mx * tau)
    return E[:n, :n] @ x0 + E[:n, n], E[:n, :n]


def exact_orbit(values: Mapping[str, float], c1: float, c2: float, omega_guess: float,
                A1_guess: float, options: RelayOrbitOptions | None = None) -> RelayOrbit:
    """Exact symmetric periodic solution of (6) under u = -c1 sign(y) - c2 sign(y').

    Starts from the describing-function estimate (y ~ A1 sin(Omega t)).  Returns status
    'success', 'not_converged', 'structure_mismatch' (the signs of y, y' on a segment are
    not those assumed: the orbit has more switches) or 'invalid' (a non-positive segment).
    """
    opts = options or RelayOrbitOptions()
    A, B, _ = aguilar.linear_plant(values)
    J1, K = values["J1"], values["K"]
    n = A.shape[0]
    u1, u2, _, _ = _levels(c1, c2)
    W = 1 / (1j * J1 * omega_guess + K)
    z = np.array([A1_guess * omega_guess, 0.0, A1_guess * abs(W) * np.sin(np.angle(W)),
                  np.pi / (2 * omega_guess), np.pi / (2 * omega_guess)])
    scale = max(A1_guess * omega_guess, A1_guess)

    def residual(z):
        x0 = np.concatenate([[0.0], z[:3]])
        x1, E1 = _segment(A, B, u1, x0, z[3])
        x2, E2 = _segment(A, B, u2, x1, z[4])
        r = np.concatenate([[x1[1]], x2 + x0])
        J = np.zeros((n + 1, 5))
        dx1_dx0 = E1[:, 1:]
        dx1_dt1 = A @ x1 + B.ravel() * u1
        J[0, :3] = dx1_dx0[1]
        J[0, 3] = dx1_dt1[1]
        J[1:, :3] = E2 @ dx1_dx0 + np.eye(n)[:, 1:]
        J[1:, 3] = E2 @ dx1_dt1
        J[1:, 4] = A @ x2 + B.ravel() * u2
        return r, J

    def accept(zt, nrm):           # damped: keep the segment durations positive
        return zt[3] > 0 and zt[4] > 0 and np.max(np.abs(residual(zt)[0])) < nrm

    rep = newton(lambda zz, jac=True: residual(zz), z, DenseSolve(lstsq=True),
                 tol=opts.tol * scale, max_iter=opts.max_iter, backtrack=30, accept=accept)
    nrm, z = rep.residual, rep.w
    x0 = np.concatenate([[0.0], z[:3]])
    tau = (z[3], z[4], z[3], z[4])
    base: dict[str, Any] = dict(c1=c1, c2=c2, A=A, B=B, x0=x0, tau=tau, residual=nrm)
    if nrm > opts.tol * scale * 1e3:
        return RelayOrbit(status=Status.NOT_CONVERGED,
                          message=f"Newton on the switching-time BVP did not "
                          f"converge (residual {nrm:.1e}); the DF guess may be too far, or "
                          "no symmetric two-switch orbit exists", options=opts, **base)
    if min(tau) <= 0:
        return RelayOrbit(status=Status.INVALID, message="a segment duration is not positive",
                          options=opts, **base)
    return _analyse(A, B, c1, c2, x0, tau, nrm, opts)


def _analyse(A, B, c1, c2, x0, tau, nrm, opts) -> RelayOrbit:
    levels = _levels(c1, c2)
    n = A.shape[0]
    # normals of the switching surfaces at the ends of the segments: y' = 0, y = 0, ...
    normals = [np.eye(n)[1], np.eye(n)[0], np.eye(n)[1], np.eye(n)[0]]
    M = np.eye(n)
    x = x0.copy()
    switches, trans, sliding = [], [], []
    structure_ok = True
    signs = [(1, 1), (1, -1), (-1, -1), (-1, 1)]         # (sign y, sign y') per segment
    for k in range(4):
        u = levels[k]
        for s in np.linspace(0, tau[k], opts.check_samples + 1)[1:-1]:
            xs = _segment(A, B, u, x, s)[0]
            if np.sign(xs[0]) != signs[k][0] or np.sign(xs[1]) != signs[k][1]:
                structure_ok = False
                break
        x_end, E = _segment(A, B, u, x, tau[k])
        nv = normals[k]
        fm = A @ x_end + B.ravel() * u
        fp = A @ x_end + B.ravel() * levels[(k + 1) % 4]
        a, b = float(nv @ fm), float(nv @ fp)
        trans.append(min(abs(a), abs(b)))
        if a * b <= 0:
            sliding.append({"switch": k, "state": x_end, "n_f_minus": a, "n_f_plus": b})
        S = np.eye(n) + np.outer(fp - fm, nv) / a if a != 0 else np.full((n, n), np.nan)
        M = S @ E @ M
        switches.append(x_end)
        x = x_end
    mu, _triv, _stable = floquet(M)
    nontriv = nontrivial(mu)
    period = float(sum(tau))
    amp = float(switches[0][0])
    base = dict(c1=c1, c2=c2, omega=2 * np.pi / period, period=period, amplitude=amp,
                tau=tuple(float(t) for t in tau), x0=x0, switches=switches, multipliers=mu,
                stable=bool(np.all(np.abs(nontriv) < 1)), transversality=float(min(trans)),
                sliding=sliding, residual=nrm, A=A, B=B)
    if not structure_ok:
        return RelayOrbit(status=Status.STRUCTURE_MISMATCH,
                          message="y or y' changes sign inside a segment: the "
                          "orbit has more than four switches per period", options=opts, **base)
    msg = (f"Omega = {base['omega']:.8g} rad/s, amplitude {amp:.6g}, multipliers "
           f"{np.round(np.abs(nontriv), 6).tolist()}, "
           + ("no sliding (all switches transversal)" if not sliding else
              f"sliding at {len(sliding)} switch(es)"))
    return RelayOrbit(status=Status.SUCCESS, message=msg, options=opts, **base)


# ------------------------------------------------------- closed-loop relay simulations
def loop_model(nonlinear: bool) -> "Model":
    """The relay loop with the relay signs as states (s1 = sign y, s2 = sign y').

    nonlinear=False: the linear plant (6), states (x1..x4, s1, s2).
    nonlinear=True:  the Quanser IWP (1) under (3) and (5), states (q1, q2, q1', q2', s1,
    s2), with y = eta and y' = eta' from the normal-form map (4).
    Parameters: those of the Aguilar model, then c1, c2.
    """
    import casadi as ca

    base = aguilar.linearised_loop()
    params = list(base.parameters) + [free("c1", 0.0, "-", "Aguilar (7)", "relay gain c1"),
                                      free("c2", 0.0, "-", "Aguilar (7)", "relay gain c2")]
    p = ca.SX.sym("p", len(params))
    pb = p[:len(base.parameters)]
    z = ca.SX.sym("z", 4)
    sgn = ca.SX.sym("s", 2)
    u = -p[-2] * sgn[0] - p[-1] * sgn[1]                                      # (7)
    if nonlinear:
        f = base.f(z, u, pb)
        y = base.functions["normal_form"](z, pb)[:2]
        states = base.states
    else:
        J1, K = pb[base.parameters.index("J1")], pb[base.parameters.index("K")]
        a0, a1, a2 = (pb[base.parameters.index(k)] for k in ("a0", "a1", "a2"))
        f = ca.vertcat(z[1], z[2], -a0 * z[0] - a1 * z[1] - a2 * z[2] + u,
                       z[0] / J1 - K / J1 * z[3])                             # (6)
        y = z[:2]
        states = ("eta", "deta", "ddeta", "p1")
    X = ca.vertcat(z, sgn)
    fns = {"y": ca.Function("y", [X, p], [y]), "u": ca.Function("u", [X, p], [u])}
    return Model("aguilar_relay_" + ("nonlinear" if nonlinear else "linear"), X,
                 ca.SX.sym("w", 0), p, ca.vertcat(f, 0, 0), states + ("s1", "s2"), (),
                 params, "Aguilar et al., (1), (3), (5)-(7)", fns)


_LOOPS: dict = {}


def _loop(nonlinear: bool):
    if nonlinear not in _LOOPS:
        _LOOPS[nonlinear] = loop_model(nonlinear)
    return _LOOPS[nonlinear]


@dataclass(frozen=True, eq=False, kw_only=True)
class RelaySim(Result):
    """A relay-loop simulation: t, states, y and y', u, the switch log, and the measured
    oscillation of y (and of q1 around pi for the pendulum) after ``t_from``."""

    t: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    x: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)
    y: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)), repr=False)
    u: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    switches: list = field(default_factory=list, repr=False)
    omega: float = np.nan
    amplitude: float = np.nan
    pendulum_amplitude: float = np.nan
    sampled_hz: float | None = None


def simulate(values: Mapping[str, float], c1: float, c2: float, x0, *, nonlinear: bool,
             t_final: float = 10.0, dt: float = 1e-3, t_from: float | None = None,
             sampled_hz: float | None = None) -> RelaySim:
    """Simulate the relay loop from ``x0`` (plant states, without the relay signs).

    Event-driven at the relay switches y = 0 and y' = 0 (no fixed-step chattering), or,
    with ``sampled_hz``, the relays evaluated at that rate and held (the experiment's
    400 Hz implementation).  For the pendulum the run ends (status 'terminated') when q1
    leaves (pi - 1.5, pi + 1.5), where H(q) of (5) would vanish.
    """
    from ...simulation import Event, SimOptions, oscillation, simulate_events

    m = _loop(nonlinear)
    pv = np.array([values[k] for k in aguilar.linearised_loop().parameters.names] + [c1, c2])
    yfun = m.functions["y"]
    x0 = np.asarray(x0, dtype=float)
    y0 = np.array(yfun(np.concatenate([x0, [1, 1]]), pv)).ravel()
    s1 = np.sign(y0[0]) or np.sign(y0[1]) or 1.0
    s2 = np.sign(y0[1]) or -s1
    X0 = np.concatenate([x0, [s1, s2]])
    opts = SimOptions(rtol=1e-10, atol=1e-12)
    if sampled_hz:
        dt = 1.0 / sampled_hz
    t = np.arange(0.0, t_final + dt / 2, dt)

    def ys(X):
        return np.array(yfun.map(X.shape[0])(X.T, pv)).T        # (m, 2)

    def flip(i):
        def reset(x, te):
            x = x.copy()
            x[4 + i] = -x[4 + i]
            return x
        return reset

    if sampled_hz:
        # the relay signs are states: set from y(t_k), y'(t_k) and held over the sample
        res, log = _sampled_relay(m, X0, t, pv, yfun, opts, nonlinear), []
    else:
        events = [Event("y = 0", lambda X: X[:, 4] * ys(X)[:, 0], flip(0), -1),
                  Event("y' = 0", lambda X: X[:, 5] * ys(X)[:, 1], flip(1), -1)]
        if nonlinear:
            events.append(Event("left the domain of (5)",
                                lambda X: 1.5 - np.abs(X[:, 0] - np.pi), direction=-1,
                                terminal=True))
        res = simulate_events(m, X0, t, pv, events, options=opts, chunk=100)
        log = res.events
    X = res.x
    ok = np.all(np.isfinite(X), axis=1)
    Y = np.full((t.size, 2), np.nan)
    Y[ok] = ys(X[ok])
    U = -c1 * X[:, 4] - c2 * X[:, 5]
    t_from = t_final / 2 if t_from is None else t_from
    osc = oscillation(t, Y[:, 0], t_from)
    pend = np.nan
    if nonlinear:
        q = X[(t >= t_from) & ok, 0]
        pend = float((q.max() - q.min()) / 2) if q.size else np.nan
    return RelaySim(status=res.status, message=res.message, options=None, t=t, x=X, y=Y, u=U,
                    switches=log, omega=osc["omega"],
                    amplitude=osc["amplitude"], pendulum_amplitude=pend, sampled_hz=sampled_hz)


def _sampled_relay(m, X0, t, pv, yfun, opts, nonlinear):
    """Relays evaluated at the grid instants: the sign states are reset before each step."""
    from ...simulation import SimResult, _step

    step = _step(m, opts.rtol, opts.atol, opts.stiff, opts.max_order)
    X = np.zeros((t.size, m.nx))
    X[0] = X0
    status, msg = Status.SUCCESS, f"relays sampled at {1 / (t[1] - t[0]):g} Hz (zero-order hold)"
    for k in range(t.size - 1):
        yy = np.array(yfun(X[k], pv)).ravel()
        X[k, 4:6] = np.where(yy >= 0, 1.0, -1.0)
        X[k + 1] = np.array(step(x0=X[k], p=np.concatenate([pv, [t[k + 1] - t[k]]]))["xf"]
                            ).ravel()
        if nonlinear and abs(X[k + 1, 0] - np.pi) > 1.5:
            X[k + 2:] = np.nan
            status, msg = Status.TERMINATED, f"q1 left (pi - 1.5, pi + 1.5) at t = {t[k + 1]:.4g}"
            break
    return SimResult(status=status, message=msg, options=opts, t=t, x=X, u=None, wall_time=0.0)
