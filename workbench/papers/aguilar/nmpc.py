"""NMPC at 400 Hz on the Quanser IWP (1) tracking the oscillation of the two-relay design.

The relay loop of Aguilar et al. makes y = eta of (4) oscillate at (Omega, A1) through the
exact linearisation (3), (5).  Here the same oscillation is prescribed,
eta_r(t) = A1 sin(Omega t), and a nonlinear MPC computes the wheel torque tau of (1)
directly (no linearising feedback), sampled at 400 Hz like the experiment:

    min  int_t^{t+T} (|(eta, eta', eta'') - (eta_r, eta_r', eta_r'')|_S^2 + (tau / tau_s)^2) dt
         + 0.1 s x the same weights at t + T
    s.t. (1) discretised by RK4 (``substeps`` per 2.5 ms), |tau| <= tau_max,

with S = diag(1 / (0.1 A1), 1 / (0.1 A1 Omega), 1 / (0.1 A1 Omega^2))^2 (Bryson: 10 % of
each derivative's amplitude) and T one period 2 pi / Omega; eta, eta', eta'' are the
Lie derivatives of :mod:`workbench.models.aguilar`.  Solved by the real-time iteration
of :mod:`workbench.ocp` (one Gauss-Newton step on HPIPM per sample); the preparation is
done after each input is applied.

:func:`compare_with_relay` runs both loops from the same state and reports amplitude and
frequency reached, control effort and chattering (total variation of tau per second).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import casadi as ca
import numpy as np

from ...cas import RK4_WEIGHTS, rk4_stages
from ...core import Options, Result, Status
from ...ocp import GaussNewtonOCP, GNOptions, warm_start_inputs
from . import model as aguilar


@dataclass(frozen=True)
class OscillationNMPCOptions(Options):
    """Settings of the oscillation-tracking NMPC.

    Attributes
    ----------
    Ts : float
        Sampling period and OCP interval, s (0.0025: 400 Hz).
    periods : float
        Horizon in periods of the prescribed oscillation (1).
    substeps : int
        RK4 steps per interval (2).
    tau_max : float
        Torque bound, N m (0.5: a workbench choice, twice the relay loop's peak torque at
        the design point).
    tau_scale : float
        Bryson scale of the torque, N m (0.05).
    max_intervals : int
        Cap on the horizon's intervals (400: 1 s at 400 Hz), for slow oscillations.
    """

    Ts: float = 0.0025
    periods: float = 1.0
    substeps: int = 2
    tau_max: float = 0.5
    tau_scale: float = 0.05
    max_intervals: int = 400

    def validate(self) -> None:
        """Check the settings."""
        self.positive("Ts", "periods", "tau_max", "tau_scale")
        self.integer("substeps", 1, 50)
        self.integer("max_intervals", 1, 5000)

    def intervals(self, omega: float) -> int:
        """Intervals of the horizon: ``periods`` periods of ``omega``, capped."""
        return int(min(self.max_intervals,
                       max(1, round(self.periods * 2 * np.pi / omega / self.Ts))))


def _functions(values: Mapping[str, float], omega: float, A1: float,
               o: OscillationNMPCOptions, N: int) -> dict[str, Any]:
    """The stage and terminal functions, the warm start, the model and its parameters."""
    model = aguilar.plant()
    pv = model.p_vector(values)
    nf = model.functions["normal_form"]
    x, tau, t = ca.SX.sym("x", 4), ca.SX.sym("tau"), ca.SX.sym("t")
    sc = 0.1 * A1 * np.array([1.0, omega, omega ** 2])

    def err(z, tt):
        y = nf(z, pv)[:3]
        ref = A1 * ca.vertcat(ca.sin(omega * tt), omega * ca.cos(omega * tt),
                              -omega ** 2 * ca.sin(omega * tt))
        return (y - ref) / sc

    h, dt = o.Ts, o.Ts / o.substeps
    xs, res = x, []
    for s in range(o.substeps):
        pts, xs_next = rk4_stages(lambda z: model.f(z, tau, pv), xs, dt)
        for xp, tp, c in zip(pts, (0, dt / 2, dt / 2, dt), RK4_WEIGHTS, strict=True):
            res.append(np.sqrt(c * dt / 6) * err(xp, t + s * dt + tp))
        xs = xs_next
    res.append(np.sqrt(h) * tau / o.tau_scale)
    stage = ca.Function("iwp1_stage", [x, tau, t], [xs, ca.vertcat(*res)])
    tN = ca.SX.sym("tN")
    terminal = ca.Function("iwp1_terminal", [x, tN], [np.sqrt(0.1) * err(x, tN)])
    # the reference's times of the stages from the sample time t, and the warm start
    tm = ca.MX.sym("t")
    times = ca.Function("iwp1_times", [tm], [tm + h * ca.DM(np.arange(N)).T, tm + N * h])
    inputs = warm_start_inputs(stage, N, times, 1.0, f"iwp1_inputs_{N}")
    return {"stage": stage, "terminal": terminal, "inputs": inputs, "model": model, "pv": pv}


@dataclass(frozen=True, eq=False, kw_only=True)
class OscillationRun(Result):
    """A closed-loop run: t, states, the applied tau, eta, per-sample compute times (ms)
    and the oscillation of eta reached after ``t_from``."""

    t: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    x: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)), repr=False)
    tau: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    eta: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    step_ms: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    omega: float = np.nan
    amplitude: float = np.nan


def track(values: Mapping[str, float], omega: float, A1: float, x0: Sequence[float], *,
          t_final: float = 6.0, t_from: float | None = None,
          options: OscillationNMPCOptions | None = None, say=None) -> OscillationRun:
    """The NMPC loop on (1) from ``x0`` = (q1, q2, q1', q2'), sampled at ``Ts``."""
    from ...simulation import SimOptions, oscillation, simulate_sampled

    o = options or OscillationNMPCOptions()
    N = o.intervals(omega)
    fns = _functions(values, omega, A1, o, N)
    ocp = GaussNewtonOCP(fns["stage"], fns["terminal"], N, -o.tau_max, o.tau_max,
                         GNOptions(), say=say, inputs=fns["inputs"])
    times, failed = [], []

    def law(k, tk, xk):
        t0 = time.perf_counter()
        w, st, _ = ocp.realtime_iteration(           # first sample: from holding tau = 0
            xk, tk, tk + o.Ts, lambda: np.concatenate([np.tile(np.r_[xk, 0.0], N), xk]))
        if st == Status.STEP_FAILED:                      # the prepared plan was applied
            failed.append(tk)
        times.append(time.perf_counter() - t0)        # feedback and preparation
        return float(np.clip(float(w[4]), -o.tau_max, o.tau_max))

    t = np.arange(0.0, t_final + o.Ts / 2, o.Ts)
    r = simulate_sampled(fns["model"], x0, t, fns["pv"], law,
                         options=SimOptions(rtol=1e-10, atol=1e-12))
    eta = np.array(fns["model"].functions["normal_form"].map(t.size)(r.x.T, fns["pv"]))[0]
    osc = oscillation(t, eta, t_final / 2 if t_from is None else t_from)
    msg = r.message + "; " + ocp.message + (
        f"; {len(failed)} QPs failed (first at t = {failed[0]:.4g} s; the previous iterate "
        "was applied): try a larger tau_max or a smaller A1" if failed else "")
    assert r.u is not None                      # the inputs the law applied
    return OscillationRun(status=r.status, message=msg,
                          options=o, t=t, x=r.x, tau=r.u[0], eta=eta,
                          step_ms=1e3 * np.array(times), omega=osc["omega"],
                          amplitude=osc["amplitude"])


def effort(t: np.ndarray, tau: np.ndarray, t_from: float) -> dict[str, float]:
    """RMS and peak torque, and chattering as the total variation of tau per second,
    over t >= t_from (tau on the sample grid, held in between)."""
    m = (t[:-1] >= t_from) & np.isfinite(tau)
    tt, uu = t[:-1][m], tau[m]
    span = tt[-1] - tt[0] if tt.size > 1 else np.nan
    return {"tau_rms": float(np.sqrt(np.mean(uu ** 2))), "tau_peak": float(np.max(np.abs(uu))),
            "total_variation_per_s": float(np.sum(np.abs(np.diff(uu))) / span)}


def relay_torque(values: Mapping[str, float], X: np.ndarray, c1: float,
                 c2: float) -> np.ndarray:
    """The wheel torque tau of (3) applied by the sampled relay loop: u of (7) from the
    sign states, then v of (5) and tau of (3)."""
    m = aguilar.linearised_loop()
    pv = m.p_vector(values)
    u = -c1 * X[:, 4] - c2 * X[:, 5]
    z = X[:, :4].T
    v = np.array(m.functions["v_of_u"].map(X.shape[0])(z, u[None, :], pv)).ravel()
    return np.array(m.functions["tau_of_v"].map(X.shape[0])(z, v[None, :], pv)).ravel()


def compare_with_relay(values: Mapping[str, float], omega: float, A1: float, c1: float,
                       c2: float, x0: Sequence[float], *, t_final: float = 6.0,
                       options: OscillationNMPCOptions | None = None, say=None) -> dict:
    """Both loops at 400 Hz from ``x0``: one row each (amplitude and frequency of eta
    reached, RMS and peak torque, total variation of tau per second, the compute per
    sample for the NMPC), over the second half of the run."""
    from .relay import simulate as relay_simulate

    o = options or OscillationNMPCOptions()
    t_from = t_final / 2
    rel = relay_simulate(values, c1, c2, x0, nonlinear=True, t_final=t_final,
                         sampled_hz=1 / o.Ts, t_from=t_from)
    tau_r = relay_torque(values, rel.x, c1, c2)
    nm = track(values, omega, A1, x0, t_final=t_final, t_from=t_from, options=o, say=say)
    rows = [{"loop": "two relays (7), (3), (5)", "status": rel.status, "omega": rel.omega,
             "amplitude": rel.amplitude, **effort(rel.t, tau_r[:-1], t_from),
             "step_ms_p95": None},
            {"loop": "NMPC on (1), RTI", "status": nm.status, "omega": nm.omega,
             "amplitude": nm.amplitude, **effort(nm.t, nm.tau, t_from),
             "step_ms_p95": float(np.percentile(nm.step_ms, 95))}]
    return {"rows": rows, "relay": rel, "nmpc": nm, "relay_tau": tau_r, "t_from": t_from}
