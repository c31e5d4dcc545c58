"""Simulation on CasADi integrators, and the simulation-based bifurcation diagram.

:func:`simulate` integrates ``model`` on a time grid in one CVODES call (inputs piecewise
constant on the grid).  :func:`flow` is the time-T map with its sensitivities, which
shooting and the recheck of collocated orbits use.  :func:`simulation_diagram` is the
paper's route to a bifurcation diagram (simulate long, read off the maximum); it is the
baseline against which continuation is measured.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Mapping, Sequence

import casadi as ca
import numpy as np

from .cas import rk4_step, rk8_step
from .core import Options, Result, Status, bad
from .models.base import Model
from .newton import root_in_bracket


@dataclass(frozen=True)
class SimOptions(Options):
    """Integrator settings.

    Attributes
    ----------
    method : str
        'cvodes' (BDF/Adams, adaptive; default), or a fixed step per grid interval, iterated
        in compiled C (:class:`workbench.compiled.Loop`; CasADi's ``mapaccum`` without a
        C compiler): 'rk' (classical RK4) or 'rk8' (the 8th-order Dormand-Prince formula
        of DOP853).  The fixed-step methods ignore rtol/atol: their accuracy follows from
        the grid and ``rk_substeps`` and is to be measured (on the 500 s run of Fig. 5 on a
        2 ms grid, 'rk8' is within 4e-12 rad of DOP853 at rtol 1e-13).
    rtol, atol : float
        Tolerances of the adaptive method. Defaults 1e-10, 1e-12.
    max_num_steps : int
        CVODES step limit per output interval. Default 100000.
    stiff : bool
        CVODES with BDF (stiff) instead of Adams-Moulton (non-stiff, the default: about 3x
        fewer steps on the IWP closed loops, whose fastest rates are ~10 1/s).
    rk_substeps : int
        Steps per output interval of the fixed-step methods (default 1).
    max_order : int or None
        Maximum multistep order (CVODES default 5 for BDF, 12 for Adams).  BDF above order
        2 is not A-stable; on the saturated high-gain tracking loops order 5 fails at the
        saturation kinks where order 3 succeeds at the same tolerance (measured).
    """

    method: str = "cvodes"
    rtol: float = 1e-10
    atol: float = 1e-12
    max_num_steps: int = 100000
    stiff: bool = False
    max_order: int | None = None
    rk_substeps: int = 1

    def validate(self) -> None:
        self.choice("method", ("cvodes", "rk", "rk8"))
        if self.max_order is not None:
            self.integer("max_order", 1, 12)
        self.positive("rtol", "atol")
        self.integer("max_num_steps", 1)
        self.integer("rk_substeps", 1, 1000)


@dataclass(frozen=True, eq=False, kw_only=True)
class SimResult(Result):
    """A trajectory: ``t`` (m,), ``x`` (m, n), the inputs used and the wall time."""

    t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    x: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    u: np.ndarray | None = field(default=None, repr=False)
    wall_time: float = 0.0


def _inputs(model: Model, u: Any, m: int) -> np.ndarray:
    """Inputs as an (nu, m-1) array, piecewise constant on the m-point grid."""
    if u is None:
        return np.zeros((model.nu, m - 1))
    arr = np.asarray(u, dtype=float)
    if arr.ndim == 1 and arr.size == model.nu:
        return np.repeat(arr[:, None], m - 1, axis=1)
    if arr.shape == (m - 1, model.nu):
        return arr.T.copy()
    raise bad("u", f"array of shape {arr.shape}",
              f"({model.nu},) constant or ({m - 1}, {model.nu}) piecewise constant")


def simulate(model: Model, x0: Any, t: Sequence[float] | np.ndarray,
             p: Mapping[str, float] | np.ndarray, *, u: Any = None,
             options: SimOptions | None = None) -> SimResult:
    """Integrate ``model`` from ``x0`` on the grid ``t`` (strictly increasing).

    Parameters
    ----------
    model : Model
    x0 : array_like, shape (n,)
    t : array_like, shape (m,)
        Output grid; t[0] is the initial time.
    p : dict or ndarray
    u : array_like, optional
        Constant inputs (nu,) or piecewise-constant (m-1, nu) on the grid.
    options : SimOptions

    Returns
    -------
    SimResult
        Status 'success', or 'integrator_failed' with the trajectory up to the failure.
    """
    opts = options or SimOptions()
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
        raise bad("t", f"array of shape {t.shape}", "a strictly increasing grid of >= 2 times")
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (model.nx,):
        raise bad("x0", x0.tolist(), f"{model.nx} states ({', '.join(model.states)})")
    pv = p if isinstance(p, np.ndarray) else model.p_vector(p)
    U = _inputs(model, u, t.size)
    t0 = time.perf_counter()
    if opts.method in ("rk", "rk8"):
        loop = _fixed_step_loop(model, opts.method, opts.rk_substeps)
        X, k = loop(x0, U.T, pv, np.diff(t))
        status = Status.SUCCESS if k == X.shape[0] else Status.INTEGRATOR_FAILED
        msg = (f"fixed-step {dict(rk='RK4', rk8='RK8')[opts.method]} "
               f"({opts.rk_substeps} per grid interval; "
               + ("compiled C" if loop.is_compiled else loop.message) + ")")
        if k < X.shape[0]:
            X[k:] = np.nan
            msg += f": non-finite state at t = {t[k + 1]:.6g}; try more rk_substeps"
    else:
        # Piecewise-constant inputs make CVODES restart at every grid point; constant ones
        # are substituted into the right-hand side so that it integrates straight through.
        constant = U.size == 0 or bool(np.all(U == U[:, :1]))
        if constant:
            u0 = U[:, 0] if U.size else np.zeros(model.nu)
            dae = {"x": model.x, "p": model.p,
                   "ode": ca.substitute(model.rhs, model.u, ca.DM(u0))}
        else:
            dae = {"x": model.x, "u": model.u, "p": model.p, "ode": model.rhs}
        I = ca.integrator("sim", "cvodes", dae, float(t[0]), list(t[1:]),
                          cvodes_options(opts.rtol, opts.atol, opts.stiff, opts.max_num_steps,
                                         opts.max_order))
        try:
            X = (I(x0=x0, p=pv) if constant else I(x0=x0, p=pv, u=U))["xf"].full().T
            status, msg = Status.SUCCESS, f"CVODES (rtol {opts.rtol:g}, atol {opts.atol:g})"
        except RuntimeError as e:
            X = np.full((t.size - 1, model.nx), np.nan)
            status = Status.INTEGRATOR_FAILED
            msg = (f"CVODES failed ({str(e).splitlines()[0][:120]}); try looser tolerances, "
                   "a larger max_num_steps or method='rk'")
    X = np.vstack([x0, X])
    return SimResult(status=status, message=msg, options=opts, t=t, x=X, u=U,
                     wall_time=time.perf_counter() - t0)


@lru_cache(maxsize=16)
def _fixed_step_loop(model: Model, method: str, substeps: int):
    from .compiled import Loop

    return Loop((rk4_step if method == "rk" else rk8_step)(model.f, substeps))


def cvodes_options(rtol: float, atol: float, stiff: bool = False,
                   max_num_steps: int = 100000, max_order: int | None = None) -> dict:
    """CasADi CVODES options: tolerances and the multistep method (Adams unless stiff)."""
    out = {"abstol": atol, "reltol": rtol, "max_num_steps": max_num_steps,
           "linear_multistep_method": "bdf" if stiff else "adams",
           "disable_internal_warnings": True}   # failures surface as statuses instead
    if max_order is not None:
        out["max_order"] = max_order
    return out


# ---------------------------------------------------------------- flow with sensitivity
@lru_cache(maxsize=32)
def flow(model: Model, u: tuple = (), tol: float = 1e-12) -> ca.Function:
    """Time-T map ``(x0, T, p) -> x(T)`` with CVODES (time-scaled to [0, 1]).

    CasADi differentiates it by forward sensitivities, so ``ca.jacobian`` of its output
    gives the monodromy matrix dx(T)/dx0 and dx(T)/dT.
    """
    F = model.vector_field(np.array(u) if u else None)
    x = ca.SX.sym("x", model.nx)
    T = ca.SX.sym("T")
    p = ca.SX.sym("p", model.p.numel())
    I = ca.integrator("flow", "cvodes", {"x": x, "p": ca.vertcat(T, p), "ode": T * F(x, p)},
                      0, 1, cvodes_options(tol, tol, max_num_steps=200000))
    x0, Tm, pm = ca.MX.sym("x0", model.nx), ca.MX.sym("T"), ca.MX.sym("p", model.p.numel())
    return ca.Function("flowT", [x0, Tm, pm], [I(x0=x0, p=ca.vertcat(Tm, pm))["xf"]],
                       ["x0", "T", "p"], ["xT"])


@lru_cache(maxsize=32)
def flow_sensitivities(model: Model, u: tuple = (), tol: float = 1e-12) -> ca.Function:
    """``(x0, T, p) -> (x(T), dx(T)/dx0, dx(T)/dT)`` by CVODES forward sensitivities."""
    fl = flow(model, u, tol)
    x0, Tm, pm = ca.MX.sym("x0", model.nx), ca.MX.sym("T"), ca.MX.sym("p", model.p.numel())
    xT = fl(x0, Tm, pm)
    return ca.Function("flow_sens", [x0, Tm, pm],
                       [xT, ca.jacobian(xT, x0), ca.jacobian(xT, Tm)])


# ------------------------------------------------------------- simulation diagram
@dataclass(frozen=True, eq=False, kw_only=True)
class DiagramResult(Result):
    """Simulation-based bifurcation diagram: per parameter value the max and min of one
    state over the recording window after a transient."""

    parameter: str = ""
    values: np.ndarray = field(default_factory=lambda: np.zeros(0))
    maxima: np.ndarray = field(default_factory=lambda: np.zeros(0))
    minima: np.ndarray = field(default_factory=lambda: np.zeros(0))
    wall_time: float = 0.0


def simulation_diagram(model: Model, name: str, values: Sequence[float], x0: Any,
                       p: Mapping[str, float], state: int, *, t_transient: float,
                       t_record: float, dt: float = 1e-3,
                       options: SimOptions | None = None) -> DiagramResult:
    """For each value of parameter ``name``: simulate ``t_transient + t_record`` from
    ``x0`` and record max/min of ``state`` over the last ``t_record`` seconds."""
    opts = options or SimOptions(rtol=1e-8, atol=1e-10)
    pv = model.p_vector(p)
    k = model.parameters.index(name)
    rec = np.arange(t_transient, t_transient + t_record + dt / 2, dt)
    t = rec if t_transient <= 0 else np.concatenate([[0.0], rec])
    maxima, minima = [], []
    t0 = time.perf_counter()
    for v in values:
        pp = pv.copy()
        pp[k] = v
        r = simulate(model, x0, t, pp, options=opts)
        maxima.append(float(np.max(r.x[1:, state])))
        minima.append(float(np.min(r.x[1:, state])))
    return DiagramResult(status=Status.SUCCESS, message=f"{len(values)} simulations", options=opts,
                         parameter=name,
                         values=np.asarray(values, float), maxima=np.array(maxima),
                         minima=np.array(minima),
                         wall_time=time.perf_counter() - t0)


# ------------------------------------------------------------------- event-driven
@dataclass(frozen=True)
class Event:
    """A state event: ``guard(X)`` maps states (m, n) to values (m,); the event fires when
    the guard crosses zero in ``direction`` (+1 upwards, -1 downwards, 0 either way), and
    ``reset(x, t)`` returns the state after it.  Discrete modes are extra states with zero
    derivative that the reset changes (relay signs, a stuck/free flag).  A ``terminal``
    event ends the run (status 'terminated', later states nan)."""

    name: str
    guard: Any
    reset: Any = None
    direction: int = 0
    terminal: bool = False


@dataclass(frozen=True, eq=False, kw_only=True)
class EventSimResult(SimResult):
    """A trajectory with its located events: list of (time, name, x_before, x_after)."""

    events: list = field(default_factory=list, repr=False)


@lru_cache(maxsize=32)
def _chunk_integrator(model: Model, m: int, dt: float, rtol: float, atol: float,
                      stiff: bool, max_order: int | None) -> ca.Function:
    dae = {"x": model.x, "u": model.u, "p": model.p, "ode": model.rhs}
    return ca.integrator("chunk", "cvodes", dae, 0.0, [dt * (k + 1) for k in range(m)],
                         cvodes_options(rtol, atol, stiff, max_order=max_order))


@lru_cache(maxsize=32)
def _step(model: Model, rtol: float, atol: float, stiff: bool,
          max_order: int | None = None) -> ca.Function:
    """One integration step of variable length h with constant input (time-scaled)."""
    h = ca.SX.sym("h")
    dae = {"x": model.x, "p": ca.vertcat(model.p, model.u, h), "ode": h * model.rhs}
    return ca.integrator("step", "cvodes", dae, 0.0, 1.0,
                         cvodes_options(rtol, atol, stiff, max_order=max_order))


def simulate_events(model: Model, x0: Any, t: Sequence[float] | np.ndarray,
                    p: Mapping[str, float] | np.ndarray, events: Sequence[Event], *,
                    u: Any = None, options: SimOptions | None = None, chunk: int = 200,
                    max_events: int = 10000) -> EventSimResult:
    """Integrate with state events on a uniform grid ``t`` (outputs on the grid).

    The grid is integrated in chunks of ``chunk`` steps (one CVODES call each) and the
    guards are evaluated on the outputs.  A grid step with a sign change is redone event
    by event: the first crossing in the step is bracketed on 16 sub-steps and located by
    Brent's method (:func:`workbench.newton.root_in_bracket`) to 1e-12 s, on the side
    where the guard has crossed; the reset is applied and the rest of the step
    is checked again, with the guard that just fired taken on its post-reset side (so a
    sequence of impacts inside one step is resolved one by one).  Events piling up faster
    than 1e-12 s apart end the run with status 'zeno'.
    """
    opts = options or SimOptions()
    t = np.asarray(t, dtype=float)
    dt = float(t[1] - t[0])
    if t.ndim != 1 or t.size < 2 or not np.allclose(np.diff(t), dt, rtol=1e-9, atol=0):
        raise bad("t", f"grid of {t.size} points", "a uniform, increasing grid")
    pv = p if isinstance(p, np.ndarray) else model.p_vector(p)
    U = _inputs(model, u, t.size)
    X = np.zeros((t.size, model.nx))
    X[0] = np.asarray(x0, dtype=float)
    log: list = []
    step = _step(model, opts.rtol, opts.atol, opts.stiff, opts.max_order)

    def advance(x, h, uk):
        if h <= 0:
            return x
        return np.array(step(x0=x, p=np.concatenate([pv, uk, [h]]))["xf"]).ravel()

    def g(ev, x):
        return float(np.asarray(ev.guard(x[None, :]), dtype=float)[0])

    def crossed(g0, g1, d):
        return (g0 < 0 <= g1) if d > 0 else (g0 > 0 >= g1) if d < 0 else (g0 * g1 < 0)

    def first_crossing(x, h, uk, fired):
        """Earliest (s, event, x_s) in (0, h] from state x, or None."""
        g0 = {}
        for ev in events:
            v0 = g(ev, x)
            if ev is fired:          # at the boundary after its reset: post-reset side
                v0 = -ev.direction if ev.direction else v0
            g0[id(ev)] = v0
        xe = advance(x, h, uk)
        hits = [ev for ev in events if crossed(g0[id(ev)], g(ev, xe), ev.direction)]
        if not hits:
            return None, xe
        # bracket on sub-steps, then Brent on the earliest bracket
        subs = np.linspace(0, h, 17)
        xs_prev, best = x, None
        for a_, b_ in zip(subs[:-1], subs[1:], strict=False):
            xb = advance(x, b_, uk)
            for ev in hits:
                ga = g0[id(ev)] if a_ == 0 else g(ev, xs_prev)
                if crossed(ga, g(ev, xb), ev.direction):
                    best = (a_, b_, ev, ga)
                    break
            if best:
                break
            xs_prev = xb
        if best is None:
            return None, xe
        a, b, ev, ga = best
        # Brent (the toolkit's one scalar root finder) on the bracketing sub-step, then
        # the end of the root's uncertainty on the crossed side (the event fires there)
        tol, seen = 1e-12, {a: ga}      # at a: ga (the post-reset side of a fired guard)

        def gs(s_: float) -> float:
            if s_ not in seen:
                seen[s_] = g(ev, advance(x, s_, uk))
            return seen[s_]

        try:
            r = root_in_bracket(gs, a, b, xtol=tol / 4)
        except ValueError:            # the re-evaluated ends no longer bracket: b crosses
            r = b
        b = next(s_ for s_ in (r, min(b, r + tol / 2), b) if crossed(ga, gs(s_),
                                                                       ev.direction))
        return (b, ev, advance(x, b, uk)), xe

    k = 0
    status, msg = Status.SUCCESS, "integrated with event location"
    t0 = time.perf_counter()
    while k < t.size - 1 and status == Status.SUCCESS:
        m = min(chunk, t.size - 1 - k)
        I = _chunk_integrator(model, m, dt, opts.rtol, opts.atol, opts.stiff, opts.max_order)
        try:
            out = I(x0=X[k], p=pv, u=U[:, k:k + m])["xf"].full().T
        except RuntimeError as e:
            status = Status.INTEGRATOR_FAILED
            msg = (f"CVODES failed in [{t[k]:.6g}, {t[k + m]:.6g}] s "
                   f"({str(e).splitlines()[-1][:100]}); states after t = {t[k]:.6g} are nan")
            X[k + 1:] = np.nan
            break
        seg = np.vstack([X[k], out])
        jmin = m
        for ev in events:
            gv = np.asarray(ev.guard(seg), dtype=float)
            idx = [j for j in range(m) if crossed(gv[j], gv[j + 1], ev.direction)]
            if idx:
                jmin = min(jmin, idx[0])
        X[k + 1:k + jmin + 1] = out[:jmin]
        k += jmin
        if jmin == m:
            continue
        # redo step k event by event
        x, tcur, fired, uk = X[k].copy(), t[k], None, U[:, k]
        while True:
            hit, xe = first_crossing(x, t[k + 1] - tcur, uk, fired)
            if hit is None:
                X[k + 1] = xe
                break
            s, ev, xs = hit
            tcur += s
            if ev.terminal:
                log.append((tcur, ev.name, xs, xs))
                status, msg = Status.TERMINATED, f"terminal event {ev.name!r} at t = {tcur:.6g} s"
                X[k + 1:] = np.nan
                break
            x = np.asarray(ev.reset(xs, tcur), dtype=float)
            log.append((tcur, ev.name, xs, x))
            fired = ev
            if len(log) >= max_events or (len(log) > 3 and log[-1][0] - log[-4][0] < 1e-12):
                status = Status.ZENO if len(log) < max_events else Status.MAX_EVENTS
                msg = (f"{len(log)} events, the last at t = {tcur:.9g} ({ev.name}); events "
                       "accumulate: add a sticking mode or raise max_events")
                X[k + 1:] = np.nan
                break
        k += 1
    return EventSimResult(status=status, message=msg, options=opts, t=t, x=X, u=U,
                          wall_time=time.perf_counter() - t0, events=log)


def simulate_sampled(model: Model, x0: Any, t: Sequence[float] | np.ndarray,
                     p: Mapping[str, float] | np.ndarray, controller, *, u: Any = None,
                     input_index: int = 0, options: SimOptions | None = None) -> SimResult:
    """Sampled-data simulation: ``controller(k, t_k, x_k)`` sets input ``input_index`` at
    each grid instant, held constant (zero-order hold) until the next one; the other
    inputs follow ``u`` (piecewise constant on the grid)."""
    opts = options or SimOptions()
    t = np.asarray(t, dtype=float)
    pv = p if isinstance(p, np.ndarray) else model.p_vector(p)
    U = _inputs(model, u, t.size)
    X = np.zeros((t.size, model.nx))
    X[0] = np.asarray(x0, dtype=float)
    step = _step(model, opts.rtol, opts.atol, opts.stiff, opts.max_order)
    t0 = time.perf_counter()
    status, msg = Status.SUCCESS, "sampled-data controller (zero-order hold)"
    for k in range(t.size - 1):
        U[input_index, k] = controller(k, t[k], X[k])
        try:
            X[k + 1] = np.array(step(x0=X[k], p=np.concatenate(
                [pv, U[:, k], [t[k + 1] - t[k]]]))["xf"]).ravel()
        except RuntimeError as e:
            X[k + 1:] = np.nan
            status, msg = Status.INTEGRATOR_FAILED, f"CVODES failed at t = {t[k]:.6g}: {e}"
            break
    return SimResult(status=status, message=msg, options=opts, t=t, x=X, u=U,
                     wall_time=time.perf_counter() - t0)


def oscillation(t: np.ndarray, y: np.ndarray, t_from: float) -> dict[str, float]:
    """Frequency (mean period between upward zero crossings) and amplitude (half the
    peak-to-peak) of a signal after ``t_from``."""
    m = (t >= t_from) & np.isfinite(y)
    tt, yy = t[m], y[m]
    i = np.nonzero((yy[:-1] < 0) & (yy[1:] >= 0))[0]
    if i.size < 2:
        return {"omega": np.nan, "amplitude": np.nan, "periods": 0}
    tc = tt[i] - yy[i] * (tt[i + 1] - tt[i]) / (yy[i + 1] - yy[i])
    T = float(np.mean(np.diff(tc)))
    return {"omega": 2 * np.pi / T, "amplitude": float((yy.max() - yy.min()) / 2),
            "periods": int(i.size - 1)}


def envelope_time_constant(t: np.ndarray, y: np.ndarray, level: float,
                           window: tuple[float, float]) -> tuple[float, tuple]:
    """Time constant tau of a decaying oscillation's envelope: the least-squares fit of
    log|peak_k - level| = a - t_k / tau over the peaks of ``y`` inside ``window``
    (peaks refined by a parabola through the three samples around each).

    Returns ``(tau, (t_peaks, y_peaks))``; ``level`` is what the peaks approach (the
    limit cycle's maximum).  ``tau`` is NaN when fewer than three peaks lie inside the
    window (no oscillation there to fit, e.g. a run that left the cycle).
    """
    i = np.nonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:]))[0] + 1
    y0, y1, y2 = y[i - 1], y[i], y[i + 1]
    den = y0 - 2 * y1 + y2
    off = np.where(den != 0, 0.5 * (y0 - y2) / den, 0.0)
    tp = t[i] + off * (t[1] - t[0])
    yp = y1 - 0.25 * (y0 - y2) * off
    sel = (tp >= window[0]) & (tp <= window[1]) & (np.abs(yp - level) > 0)
    if np.count_nonzero(sel) < 3:
        return float("nan"), (tp, yp)
    slope = np.polyfit(tp[sel], np.log(np.abs(yp[sel] - level)), 1)[0]
    return float(-1.0 / slope), (tp, yp)
