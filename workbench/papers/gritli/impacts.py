"""Periodic orbits of the tracking loop that hit the mechanical stops (Gritli 2017, (1)).

The paper's pendulum is confined to |theta1| <= sigma (1) but its analysis ignores the
stops.  Here the tracking loop of Sect. 4-5 -- plant (17) under the law (20), (72), (73)
with the LMI gain, and the reference (16) -- is written as a
:class:`workbench.hybrid.HybridModel`: one mode, the surfaces sigma_s - q1 (upper stop)
and sigma_s + q1 (lower stop), and at each an impact p1 -> -e p1 (p2 = I2 q2' unchanged:
the stop's impulse acts on the pendulum only; the rule of
:mod:`workbench.papers.gritli.tracking`).  The stop angle sigma_s is a parameter of its
own, apart from the sigma of the LMI design (29b), which stays at the paper's 10 deg.

What it finds
-------------
* On the paper's defaults (sigma = 10 deg) no periodic orbit hits the stops: the
  reference cycle (16) has max theta1 = 7.24 deg (errata) and the LMI law makes the error
  decay, so every motion ends on the reference, inside the stops.  The evidence:
  :func:`defaults_evidence` (event-driven runs with the stops and the sticking rule from
  random initial states; impacts only in the transient).
* Below the reference's amplitude, sigma_s < max theta1^r, the symmetric orbits with one
  impact on each stop per reference period exist (:func:`impact_branch`, continued in
  sigma_s by :func:`workbench.hybrid.continue_hybrid`).  The family is born at the
  grazing of the reference cycle (sigma_s = max theta1^r, impact speed 0) and ends below
  it where, after an impact, the pendulum touches the same stop again inside the
  segment (an interior grazing: beyond it the orbit chatters).  Every orbit of it is
  unstable (the saltation at a slow impact): the simulations never settle on them.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Mapping, Sequence

import casadi as ca
import numpy as np

from ... import hybrid as H
from ...continuation import ContinuationOptions
from ...core import InputError, Options, Result, Status, bad
from ...shooting import Section, guess_from_trajectory, poincare_orbit
from . import model as gritli
from . import tracking as T

#: the parameters of the hybrid loop after the closed-loop ones
EXTRA = ("K1", "K2", "K3", "vmax", "sigma_s", "e")
#: the events that end the family (a row's ``special``; workbench.hybrid.STRUCTURE_TESTS)
ENDS = H.STRUCTURE_TESTS


def stops_loop(values: Mapping[str, float], K: Sequence[float], vmax: float = 10.0,
               restitution: float = 0.5, sigma_deg: float = 10.0) -> H.HybridModel:
    """The tracking loop (17), (20), (72), (73) + reference (16) with impacts on the stops.

    States (q1, q2, p1, p2) of the plant and of the reference (suffix _r); parameters
    those of :func:`workbench.papers.gritli.model.closed_loop`, then K1..K3, vmax, the
    stop angle sigma_s (rad) and the restitution e.
    """
    cl = gritli.closed_loop()
    names = list(cl.parameters.names)
    x, xr = ca.SX.sym("x", 4), ca.SX.sym("xr", 4)
    p = ca.SX.sym("p", len(names) + len(EXTRA))
    pcl = p[:len(names)]
    K1, K2, K3, vm, sig, e = (p[len(names) + i] for i in range(len(EXTRA)))
    er = x - xr
    # (20), (72), (73): v = sat(-k2 e2 + K e_bar), e_bar = (e1, e3, e4), no dead zone
    v = ca.fmin(ca.fmax(-pcl[names.index("k2")] * er[1] + K1 * er[0] + K2 * er[2]
                        + K3 * er[3], -vm), vm)
    f = ca.vertcat(cl.f(x, ca.vertcat(v, 0), pcl), cl.f(xr, ca.vertcat(0, 0), pcl))
    X = ca.vertcat(x, xr)
    reset = ca.vertcat(x[0], x[1], -e * x[2], x[3], xr)         # p1 -> -e p1 at a stop
    vals = {k: float(values[k]) for k in names}
    vals.update(K1=float(K[0]), K2=float(K[1]), K3=float(K[2]), vmax=float(vmax),
                sigma_s=float(np.deg2rad(sigma_deg)), e=float(restitution))
    states = ["q1", "q2", "p1", "p2", "q1_r", "q2_r", "p1_r", "p2_r"]
    return H.HybridModel("gritli_tracking_stops", X, p, states, names + list(EXTRA), vals,
                         {"free": f}, {"upper": sig - x[0], "lower": sig + x[0]},
                         [H.Transition("free", "upper", "free", -1, reset),
                          H.Transition("free", "lower", "free", -1, reset)],
                         "Gritli 2017, (1), (16), (17), (20), (72), (73)")


def reference_cycle(values: Mapping[str, float]):
    """The reference cycle (16) by Newton shooting from the paper's reference IC
    (section q1 = 0.1 rad): the orbit, its period and max theta1 (rad)."""
    cl = gritli.closed_loop()
    sec, pv = Section((1, 0, 0, 0), 0.1, 1), cl.param_values(values)
    ref = poincare_orbit(cl, gritli.reference_ic(values), 0.59, pv, sec)
    if ref.status == Status.SUCCESS:
        return ref
    # other values (an inertia, a gain): the period moves away from the paper's 0.59 s;
    # a second guess comes from a simulation of (16) (its last return to the section)
    from ...simulation import simulate

    sim = simulate(cl, gritli.reference_ic(values), np.linspace(0.0, 30.0, 30001), pv)
    try:
        x0, T0 = guess_from_trajectory(sim.t, sim.x, sec)
    except InputError:                 # no cycle to come back to: keep the first shot
        return replace(ref, message=(
            "a 30 s simulation of (16) from the reference IC crosses q1 = 0.1 upwards "
            f"fewer than twice (no reference cycle there); the shot from T = 0.59 s: "
            f"{ref.message}"))
    second = poincare_orbit(cl, x0, T0, pv, sec)
    # the better of the two shots (on the paper's values the first closes to 3.8e-11 but
    # reports 'wrong_direction', the section's direction, and the second stalls at 2.4e-5:
    # the first is kept, as before; the branch's message says which was used)
    return second if second.residual < ref.residual else ref


#: A shot whose best iterate misses closing by more than this (the norm of x(T) - x(0))
#: is no reference cycle: the impacting family is not looked for.
CLOSING_TOL = 1e-3


def cycle_max(ref) -> float:
    """max q1 on the reference cycle (rad): the largest node of the shooting orbit,
    refined on a cubic spline through its output (a node misses it by about
    (omega dt)^2 / 2 of the amplitude)."""
    from scipy.interpolate import CubicSpline

    k = int(np.argmax(ref.x[:, 0]))
    lo, hi = ref.t[max(k - 2, 0)], ref.t[min(k + 2, ref.t.size - 1)]
    ts = np.linspace(lo, hi, 20001)
    return float(max(np.max(CubicSpline(ref.t, ref.x[:, 0])(ts)), ref.x[k, 0]))


@dataclass(frozen=True)
class ImpactOptions(Options):
    """Settings of :func:`impact_branch`.

    ``sigma0_deg`` the stop angle of the first orbit (7 deg), ``ntst`` intervals per
    segment (20), ``recheck_periods`` (2: the orbits are unstable, a re-simulation drifts
    off them by |mu|^k times the start error), ``tol`` of the corrector (1e-8: the
    residual's rounding floor is about 1e-10 with the wheel angle near 25 rad, and the
    driver's 1e-10 stalls), ``max_time`` per direction (s), ``directions`` (-1: down
    in sigma_s to the interior grazing, +1: up to the grazing of the reference; both
    by default, fast mode takes the short way down only).
    """

    sigma0_deg: float = 7.0
    ntst: int = 20
    recheck_periods: int = 2
    tol: float = 1e-8
    max_time: float = 120.0
    directions: tuple = (-1, 1)

    def validate(self) -> None:
        """Check the fields."""
        self.positive("sigma0_deg", "tol", "max_time")
        if not self.directions or any(d not in (-1, 1) for d in self.directions):
            raise bad("ImpactOptions.directions", self.directions, "a tuple of -1 and +1")
        self.integer("ntst", 2)
        self.integer("recheck_periods", 1)


@dataclass(frozen=True, eq=False, kw_only=True)
class ImpactBranch(Result):
    """The family of stop-impacting orbits in sigma_s: ``rows`` (one per orbit, in
    increasing sigma_s), ``ends`` (the located end points), the reference cycle's
    ``amplitude_deg`` and ``period``, and the two :class:`BranchResult` s."""

    rows: list = field(default_factory=list)
    ends: list = field(default_factory=list)
    amplitude_deg: float = np.nan
    period: float = np.nan
    #: I = m1 l1^2 + m2 l2^2 + I1 (theta1' = p1 / I)
    inertia: float = np.nan
    branches: list = field(default_factory=list, repr=False)
    orbits: list = field(default_factory=list, repr=False)


def first_orbit(model: H.HybridModel, ref, sigma_s: float, ntst: int = 20) -> H.HybridOrbit:
    """The symmetric impacting orbit at sigma_s (rad) from the guess 'plant on the
    reference cycle': segment 0 from the lower stop to the upper, segment 1 back."""
    from scipy.interpolate import CubicSpline

    cs = CubicSpline(ref.t, ref.x, axis=0)
    Tr = ref.period
    ts = np.linspace(0.0, Tr, 4001)
    q = cs(ts)[:, 0]

    def cross(level, sign):
        g = q - level
        k = np.nonzero((np.sign(g[:-1]) != np.sign(g[1:]))
                       & (np.sign(g[1:] - g[:-1]) == sign))[0][0]
        return ts[k]

    ta, tb = cross(sigma_s, 1), cross(-sigma_s, -1)
    t_up = ta if ta > tb else ta + Tr
    seq = [model.transitions[("free", "upper")], model.transitions[("free", "lower")]]

    def x_of_t(t):
        s = cs((tb + t) % Tr)
        return np.concatenate([s, s])

    return H.orbit_from_guess(model, seq, [t_up - tb, Tr - (t_up - tb)], x_of_t,
                              model.p_vector({"sigma_s": sigma_s}),
                              options=H.HybridOptions(ntst=ntst))


def impact_branch(values: Mapping[str, float], K: Sequence[float], *, vmax: float = 10.0,
                  restitution: float = 0.5, stick_speed: float = 0.01,
                  options: ImpactOptions | None = None) -> ImpactBranch:
    """Continue the stop-impacting orbits of the tracking loop in the stop angle sigma_s.

    From the orbit at ``options.sigma0_deg`` both ways (:func:`workbench.hybrid.
    continue_hybrid`), each to the event that ends the segment sequence.  Per row:
    sigma_s (deg), the period, the impact speed theta1' at the stop and the rebound
    speed e theta1' (against ``stick_speed``, below which the pendulum would stick),
    the largest |mu|, stability, peak |v| (against ``vmax``: the saturation (73) stays
    inactive) and the re-check by event-driven simulation (period and impact times).
    """
    opts = options or ImpactOptions()
    model = stops_loop(values, K, vmax, restitution)
    ref = reference_cycle(values)
    if not np.size(ref.x) or not ref.residual <= CLOSING_TOL:
        # a user's values where the shooting finds no reference cycle: a status, no
        # traceback (the problem's checks then fail with this message)
        return ImpactBranch(status=Status.NO_CYCLE, options=opts,
                            message=f"no reference cycle (16) by shooting: {ref.message}")
    amp = float(np.rad2deg(cycle_max(ref)))
    o = first_orbit(model, ref, float(np.deg2rad(opts.sigma0_deg)), opts.ntst)
    if o.status != Status.SUCCESS:
        return ImpactBranch(status=o.status, message=f"the first orbit failed: {o.message}",
                            options=opts, amplitude_deg=amp, period=float(ref.period))
    I = gritli.derived(values)["I"]
    vfun = ca.Function("v", [model.x, model.p], [_law(model)])
    rows, ends, branches, orbits = [], [], [], []
    for direction in opts.directions:
        br = H.continue_hybrid(o, "sigma_s", direction=direction, options=ContinuationOptions(
            p_min=float(np.deg2rad(0.5)), p_max=float(np.deg2rad(min(amp + 1.0, 89.0))),
            ds=0.01, ds_max=0.1, tol=opts.tol, max_time=opts.max_time, max_steps=200))
        branches.append(br)
        for i, r in enumerate(br.rows):
            again = direction == 1 and i == 0 and -1 in opts.directions
            tie = (r.get("special") == "SLIDING" and i == len(br.rows) - 2
                   and br.rows[-1].get("special") == "TRANSVERSAL")
            if again or tie:
                # the first orbit is in both directions; at the grazing impact SLIDING
                # and TRANSVERSAL vanish together (v+ = -e v-): one row
                continue
            # polished by Newton at its sigma_s to the collocation tolerance (the
            # corrector's 1e-8 leaves 1e-9 in the state, which |mu|^k amplifies)
            pt = br.points[i]
            ob = H.solve_orbit(pt.segments, pt.z[:-1], pt.parameters)
            orbits.append(ob)
            rows.append(_row(r, ob, I, restitution, stick_speed, vmax, vfun, opts))
        if br.special_points:
            last = br.special_points[-1]
            if last.kind in H.STRUCTURE_TESTS:
                ends.append({"kind": last.kind, "sigma_s_deg": float(np.rad2deg(
                    last.parameter)), "message": br.message})
    order = np.argsort([r["sigma_s_deg"] for r in rows])
    rows = [rows[k] for k in order]
    orbits = [orbits[k] for k in order]
    ok = all(b.status in (Status.SUCCESS, Status.STRUCTURE_MISMATCH) for b in branches)
    msg = (f"{len(rows)} impacting orbits for sigma_s in [{rows[0]['sigma_s_deg']:.6g}, "
           f"{rows[-1]['sigma_s_deg']:.6g}] deg; ends: "
           + "; ".join(b.message for b in branches)
           + f"; the reference cycle (16) by shooting: {ref.status}, closing residual "
           f"{ref.residual:.1e}" + ("" if ref.status == Status.SUCCESS else
                                    " (its best iterate used)"))
    return ImpactBranch(status=Status.SUCCESS if ok else Status.STEP_FAILED, message=msg,
                        rows=rows, ends=ends, branches=branches, orbits=orbits,
                        inertia=I, options=opts, amplitude_deg=amp, period=float(ref.period))


def _law(model: H.HybridModel) -> ca.SX:
    """v of (20), (72), (73) as an expression of the hybrid loop's x and p."""
    n = model.parameters
    p, x = model.p, model.x
    e = x[:4] - x[4:]
    w = (-p[n.index("k2")] * e[1] + p[n.index("K1")] * e[0] + p[n.index("K2")] * e[2]
         + p[n.index("K3")] * e[3])
    return ca.fmin(ca.fmax(w, -p[n.index("vmax")]), p[n.index("vmax")])


def _row(r: dict, ob: H.HybridOrbit, I: float, restitution: float, stick: float,
         vmax: float, vfun, opts: ImpactOptions) -> dict:
    """One table row of an impacting orbit (:func:`impact_branch`)."""
    speed = float(abs(ob.switches[0]["x_minus"][2]) / I)
    _t, X = ob.states()
    peak_v = float(np.max(np.abs(np.array(vfun.map(X.shape[0])(X.T, ob.parameters)))))
    # the step bound: a slow impact's unconstrained path leaves the stop's side for a
    # short time only, which a longer step would pass over (hybrid.simulate)
    chk = H.recheck(ob, periods=opts.recheck_periods,
                    max_step=float(np.min(ob.durations)) / 200)
    mu = np.abs(ob.nontrivial)
    return {"sigma_s_deg": float(np.rad2deg(r["sigma_s"])), "period": float(ob.period),
            "impact_speed": speed, "rebound_speed": restitution * speed,
            "sticks": bool(restitution * speed < stick), "mu_max": float(mu.max()),
            "stable": bool(ob.stable), "peak_v": peak_v, "saturated": peak_v >= vmax,
            "special": r.get("special") or "", "same_sequence": chk["same_sequence"],
            "period_error": chk["period_error"], "impact_time_error":
            chk["switch_time_error"], "status": str(ob.status)}


def defaults_evidence(values: Mapping[str, float], K: Sequence[float], *, n_runs: int = 8,
                      seed: int = 0, t_final: float = 6.0, tail: float = 2.0,
                      options: T.TrackingOptions | None = None) -> dict:
    """Event-driven runs of the tracking loop with the stops (sigma = 10 deg, e = 0.5,
    sticking below 0.01 rad/s; :func:`workbench.papers.gritli.tracking.run`) from
    ``n_runs`` random initial states inside the stops (theta1 uniform in +-sigma,
    theta1' in +-2 rad/s, theta2' in +-20 rad/s): the impacts in all and in the last
    ``tail`` seconds of each run (a periodic impacting orbit would keep hitting)."""
    topts = (options or T.TrackingOptions()).replace(stops=True, t_final=t_final)
    rng = np.random.default_rng(seed)
    runs = []
    for i in range(n_runs):
        th0 = (rng.uniform(-1, 1) * topts.sigma_deg * 0.95, 0.0, rng.uniform(-2, 2),
               rng.uniform(-20, 20))
        r = T.run(T.Scenario(f"stops_seed_{i}", th0, 0.1), K, values, options=topts)
        late = sum(1 for ev in r.events if ev[1] == "impact" and ev[0] > t_final - tail)
        q1 = np.abs(r.x[r.t > t_final - tail, 0])
        q1 = q1[np.isfinite(q1)]            # a run ended by the wheel-speed limit: NaN
        runs.append({"theta0": th0, "status": str(r.status), "impacts":
                     r.metrics["impacts"], "late_impacts": late,
                     "max_theta1_late_deg": float(np.rad2deg(q1.max())) if q1.size
                     else None})
    return {"runs": runs, "late_impacts": sum(r["late_impacts"] for r in runs),
            "impacts": sum(r["impacts"] for r in runs)}
