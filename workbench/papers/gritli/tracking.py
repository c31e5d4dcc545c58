"""Limit-cycle tracking simulations (Gritli et al. 2017, Sect. 3-5), scenarios and metrics.

The loop
--------
* Plant (17): the closed loop (8) with friction delta1(t), delta2(t), the disturbance
  zeta(t) on the pendulum and the tracking input v (model :func:`loop_model`).
* Reference (16): the nominal closed loop (8), started from the reference initial
  condition of Sect. 3 (theta coordinates, errata).
* Law (20), (22), (72), (73): v = sat(-k2 e2 + w), w = K e_bar with e_bar = (e1, e3, e4),
  or, with the dead zone (22), w = K e_bar only where |e_bar| > epsilon; sat at +-vmax.
  Without the dead zone this is v = sat(K_hat e), K_hat = [K1, -k2, K2, K3] of (72).
* Optional mechanical stops at |theta1| = sigma (the paper ignores them): an impact
  reverses p1 with restitution e (p2 = I2 q2' is unchanged: the stop's impulse acts on the
  pendulum only); below a rebound speed the pendulum sticks (q1 = +-sigma, p1 = 0) until
  the unconstrained p1' points back inside.

Everything random (friction, disturbance) is drawn from a seeded numpy Generator on a
grid of ``random_dt`` and held constant in between.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Callable, Mapping, Sequence

import casadi as ca
import numpy as np

from ...core import Options, Result, bad
from ...models.base import Model, Parameter, free, sym
from ...newton import bisect_threshold
from ...simulation import Event, SimOptions, simulate, simulate_events, simulate_sampled
from . import model as gritli

#: extra parameters of the loop model (after the closed-loop ones)
LAW = ("K1", "K2", "K3", "epsilon", "vmax", "deadzone", "feedback")


def loop_model(norm: str = "2", stops: bool = False) -> Model:
    """Plant (17) + reference (16) + law (72)/(73), states (x, x_r[, mode]).

    Inputs (v_ext, delta1, delta2, zeta): an external (sampled) tracking input added to the
    law (the NMPC uses it with ``feedback`` = 0), the joint frictions and the disturbance.
    Parameters: those of :func:`workbench.models.gritli.closed_loop` and K1..K3, epsilon,
    vmax, deadzone (0/1), feedback (0/1).  ``norm`` is the norm of (22): '2' or 'inf'.
    With ``stops`` a ninth state holds the mode (0 free, +-1 stuck at +-sigma), and the
    parameters end with sigma (rad).
    """
    if norm not in ("2", "inf"):
        raise bad("deadzone norm", norm, "'2' or 'inf'")
    cl = gritli.closed_loop()
    n = 4
    x, xr = sym("x", n), sym("xr", n)
    u = sym("u", 4)
    law_params = [free(k, 0.0, "-", "Gritli 2017, (22), (72)-(73)", f"law parameter {k}")
                  for k in LAW]
    extra = [free("sigma_rad", np.deg2rad(10.0), "rad", "Gritli 2017, (1)", "stop angle")]
    params = list(cl.parameters) + law_params + (extra if stops else [])
    p = sym("p", len(params))
    pcl = p[:len(cl.parameters)]
    s = {q.name: p[i] for i, q in enumerate(params)}
    e = x - xr
    ebar = ca.vertcat(e[0], e[2], e[3])
    K = ca.vertcat(s["K1"], s["K2"], s["K3"])
    nrm = ca.norm_2(ebar) if norm == "2" else ca.norm_inf(ebar)
    w = ca.dot(K, ebar)
    w = ca.if_else(s["deadzone"] > 0.5, ca.if_else(nrm > s["epsilon"], w, 0.0), w)   # (22)
    v_law = s["feedback"] * (-s["k2"] * e[1] + w)                                     # (20)
    v = ca.fmin(ca.fmax(v_law + u[0], -s["vmax"]), s["vmax"])                          # (73)
    # plant (17): friction and disturbance as inputs (the parameter frictions are unused)
    pf = ca.vertcat(pcl)
    pf = ca.substitute(pf, ca.vertcat(pcl[cl.parameters.index("delta1")],
                                      pcl[cl.parameters.index("delta2")]),
                       ca.vertcat(u[1], u[2]))
    xdot = cl.f(x, ca.vertcat(v, u[3]), pf)
    p_nom = ca.vertcat(pcl)
    p_nom[cl.parameters.index("delta1")] = 0
    p_nom[cl.parameters.index("delta2")] = 0
    xrdot = cl.f(xr, ca.vertcat(0, 0), p_nom)                                          # (16)
    states = [f"{q}" for q in cl.states] + [f"{q}_r" for q in cl.states]
    X = ca.vertcat(x, xr)
    rhs = ca.vertcat(xdot, xrdot)
    if stops:
        mode = sym("mode", 1)
        free_ = 1 - ca.fabs(mode[0])
        rhs = ca.vertcat(free_ * xdot[0], xdot[1], free_ * xdot[2], xdot[3], xrdot, 0)
        X = ca.vertcat(X, mode)
        states.append("mode")
    fns = {"v": ca.Function("v", [X, u, p], [v], ["x", "u", "p"], ["v"]),
           "p1dot_free": ca.Function("p1dot", [X, u, p], [xdot[2]])}
    return Model(f"gritli_tracking_{norm}{'_stops' if stops else ''}", X, u, p, rhs,
                 states, ("v_ext", "delta1", "delta2", "zeta"), params,
                 "Gritli 2017, (15)-(17), (20), (22), (72), (73)", fns)


_MODELS: dict = {}


def _model(norm: str, stops: bool) -> Model:
    if (norm, stops) not in _MODELS:
        _MODELS[(norm, stops)] = loop_model(norm, stops)
    return _MODELS[(norm, stops)]


# ----------------------------------------------------------------------- scenarios
@dataclass(frozen=True)
class Disturbance:
    """zeta(t) on [t_on, t_off): 'constant' (rho), 'random' (rho (2 U - 1), redrawn every
    random_dt), 'sin' (rho sin(omega t)), 'exp' (rho exp(-lam (t - t_on))) (Remark 6)."""

    kind: str = "constant"
    rho: float = 0.5
    t_on: float = 2.0
    t_off: float = 5.0
    omega: float = 10.0
    lam: float = 1.0

    def __post_init__(self):
        if self.kind not in ("constant", "random", "sin", "exp"):
            raise bad("Disturbance.kind", self.kind, "constant, random, sin or exp")
        if not self.t_off > self.t_on:
            raise bad("Disturbance.t_off", self.t_off, f"> t_on = {self.t_on}")


@dataclass(frozen=True)
class Scenario:
    """A tracking scenario of Sect. 5.

    ``theta0`` is the plant's initial condition (theta1 in deg, theta2 rad, rates rad/s);
    ``epsilon`` picks the LMI gain of Table 2; frictions are numbers or 'random' (uniform
    in [0, friction_max], redrawn every random_dt); ``disturbance`` as above."""

    name: str
    theta0: tuple = (10.0, 0.0, 0.0, 0.0)
    epsilon: float = 0.1
    delta1: float | str = 0.0
    delta2: float | str = 0.0
    friction_max: float = 1e-3
    disturbance: Disturbance | None = None
    description: str = ""

    @property
    def random(self) -> bool:
        return ("random" in (self.delta1, self.delta2)
                or (self.disturbance is not None and self.disturbance.kind == "random"))


def paper_scenarios(rhos: Sequence[float] = (0.5, 1.5)) -> list[Scenario]:
    """The scenarios of Sect. 5 and Remark 6 (gains: eps = 0.1 nominal, 0.005 otherwise)."""
    out = [Scenario("nominal_10deg", (10.0, 0, 0, 0), 0.1,
                    description="Fig. 6-7: from (10 deg, 0, 0, 0)"),
           Scenario("nominal_0deg", (0.0, 0, 0, 0), 0.1, description="Fig. 8"),
           Scenario("nominal_90deg", (90.0, 0, 0, 0), 0.1, description="Fig. 9(a)-(b)"),
           Scenario("nominal_180deg", (180.0, 0, 0, 0), 0.1, description="Fig. 9(c)-(d)"),
           Scenario("friction_const", (10.0, 0, 0, 0), 0.005, 1e-3, 1e-3,
                    description="Fig. 10(a)-(c): delta1 = delta2 = 1e-3"),
           Scenario("friction_random", (10.0, 0, 0, 0), 0.005, "random", "random",
                    description="Fig. 10(d)-(f): delta in [0, 1e-3], random")]
    for rho in rhos:
        out.append(Scenario(f"disturbance_const_{rho:g}", (10.0, 0, 0, 0), 0.005,
                            disturbance=Disturbance("constant", rho),
                            description=f"Fig. 11: zeta = {rho:g} on [2, 5) s"))
    out += [Scenario("disturbance_random_5", (10.0, 0, 0, 0), 0.005,
                     disturbance=Disturbance("random", 5.0),
                     description="Fig. 12: zeta = 5 (2U - 1) on [2, 5) s"),
            Scenario("disturbance_sin", (10.0, 0, 0, 0), 0.005,
                     disturbance=Disturbance("sin", 1.5, omega=10.0),
                     description="Remark 6: zeta = 1.5 sin(10 t) on [2, 5) s"),
            Scenario("disturbance_exp", (10.0, 0, 0, 0), 0.005,
                     disturbance=Disturbance("exp", 1.5, lam=1.0),
                     description="Remark 6: zeta = 1.5 exp(-(t - 2)) on [2, 5) s")]
    return out


def caption_name(name: str) -> str:
    """A scenario's or controller's name as a caption writes it (the display name of
    :data:`workbench.notation.NAMES`, degrees as math): ``"nominal_10deg"`` ->
    ``"nominal, 10$^\\circ$"``, ``"lmi-dz"`` -> ``"LMI, dead zone"``."""
    from ...notation import display

    return display(name).replace("\N{DEGREE SIGN}", "$^\\circ$")


def scenario_seed(seed: int, scn: Scenario) -> int | None:
    """The seed of a scenario's random signals: ``seed`` + its index among
    :func:`paper_scenarios` (None for deterministic scenarios), so that a scenario sees the
    same realisation in every problem and for every controller."""
    if not scn.random:
        return None
    names = [s.name for s in paper_scenarios()]
    return seed + (names.index(scn.name) if scn.name in names else len(names))


@dataclass(frozen=True)
class TrackingOptions(Options):
    """Simulation settings of :func:`run`.

    Attributes
    ----------
    t_final : float
        Simulated time, s. Default 10.
    dt : float
        Output grid (and input hold) step, s. Default 1e-3.
    random_dt : float
        Hold time of the random signals, s. Default 0.01.
    deadzone : bool
        Apply the dead zone (22). Default False (the paper's figures match this; errata).
    norm : str
        Norm of (22): '2' or 'inf'. Default '2'.
    vmax : float
        Saturation (73). Default 10.
    stops : bool
        Enforce mechanical stops at +-sigma. Default False.
    sigma_deg, restitution, stick_speed : float
        Stop angle (10 deg), restitution coefficient (0.5) and the rebound speed below which
        the pendulum sticks (0.01 rad/s).
    wheel_speed_limit : float
        With stops: the run ends (status 'terminated') when |theta2'| exceeds it, rad/s
        (2000).  Pressed on a stop, the wheel alone is unstable under (7): p2' = k4 p2 + ...
    settle_tol_deg : float
        |e1| threshold of the settling time. Default 0.1 deg.
    rtol, atol : float
        CVODES (BDF, order <= 3: see SimOptions.max_order) tolerances. Defaults 1e-8, 1e-10.
    """

    t_final: float = 10.0
    dt: float = 1e-3
    random_dt: float = 0.01
    deadzone: bool = False
    norm: str = "2"
    vmax: float = 10.0
    stops: bool = False
    sigma_deg: float = 10.0
    restitution: float = 0.5
    stick_speed: float = 0.01
    wheel_speed_limit: float = 2000.0
    settle_tol_deg: float = 0.1
    rtol: float = 1e-8
    atol: float = 1e-10

    def validate(self) -> None:
        self.positive("t_final", "dt", "random_dt", "vmax", "sigma_deg", "settle_tol_deg",
                      "rtol", "atol")
        self.positive("restitution", "stick_speed", strict=False)
        self.choice("norm", ("2", "inf"))
        if self.dt > self.random_dt:
            raise bad("TrackingOptions.dt", self.dt, f"<= random_dt = {self.random_dt}")


@dataclass(frozen=True, eq=False, kw_only=True)
class TrackingResult(Result):
    """A tracking run: time, plant and reference states, e, v, inputs and the metrics."""

    scenario: Scenario | None = None
    t: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    x: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)), repr=False)
    xr: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)), repr=False)
    v: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    inputs: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)), repr=False)
    metrics: dict = field(default_factory=dict)
    seed: int | None = None
    events: list = field(default_factory=list, repr=False)
    controller: str = ""

    @property
    def e(self) -> np.ndarray:
        return self.x - self.xr


def signals(scn: Scenario, t: np.ndarray, opts: TrackingOptions,
            rng: np.random.Generator) -> np.ndarray:
    """(len(t) - 1, 3) piecewise-constant (delta1, delta2, zeta) on the grid."""
    tm = t[:-1]
    hold = np.floor(tm / opts.random_dt).astype(int)
    nh = hold.max() + 1
    out = np.zeros((tm.size, 3))
    for j, d in enumerate((scn.delta1, scn.delta2)):
        if d == "random":
            out[:, j] = rng.uniform(0.0, scn.friction_max, nh)[hold]
        else:
            out[:, j] = float(d)
    dist = scn.disturbance
    if dist is not None:
        on = (tm >= dist.t_on) & (tm < dist.t_off)
        if dist.kind == "constant":
            z = np.full(tm.size, dist.rho)
        elif dist.kind == "random":
            z = (dist.rho * (2 * rng.uniform(size=nh) - 1))[hold]
        elif dist.kind == "sin":
            z = dist.rho * np.sin(dist.omega * tm)
        else:
            z = dist.rho * np.exp(-dist.lam * (tm - dist.t_on))
        out[:, 2] = np.where(on, z, 0.0)
    return out


def held_inputs(res, t: np.ndarray) -> np.ndarray:
    """The piecewise-constant (delta1, delta2, zeta) of a run at the times ``t`` (runs on
    different grids compare on one)."""
    k = np.clip(np.searchsorted(res.t, t, side="right") - 1, 0, res.inputs.shape[0] - 1)
    return res.inputs[k, 1:]


def law_vector(K: Sequence[float] | np.ndarray, epsilon: float, opts: TrackingOptions,
               feedback: bool = True) -> list[float]:
    return [float(K[0]), float(K[1]), float(K[2]), float(epsilon), float(opts.vmax),
            1.0 if opts.deadzone else 0.0, 1.0 if feedback else 0.0]


def initial_state(scn: Scenario, values: Mapping[str, float],
                  reference_x0: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    th = np.array(scn.theta0, dtype=float)
    th[0] = np.deg2rad(th[0])
    x0 = gritli.theta_to_x(th, values)
    xr0 = gritli.reference_ic(values) if reference_x0 is None else np.asarray(reference_x0)
    return x0, xr0


def run(scn: Scenario, K: Sequence[float] | np.ndarray, values: Mapping[str, float], *,
        seed: int | None = None, options: TrackingOptions | None = None,
        reference_x0: np.ndarray | None = None, v_external: np.ndarray | None = None,
        controller: str = "lmi", sampled: Callable | None = None) -> TrackingResult:
    """Simulate one scenario with the gain ``K`` (3,) of (22).

    Parameters
    ----------
    scn : Scenario
    K : (3,) gain of w = K e_bar
    values : dict
        Closed-loop parameters (Table 1, gains at k4 = 27.201).
    seed : int
        Seed of the random signals (required when the scenario is random).
    reference_x0 : (4,), optional
        Reference initial state (default: the paper's reference IC).
    sampled : callable, optional
        A sampled-data controller ``sampled(k, t_k, x_k, xr_k) -> v`` called on the grid
        (the law in the model is then switched off); it returns the held v.
    """
    opts = options or TrackingOptions()
    if scn.random and seed is None:
        raise bad("seed", seed, f"an integer: scenario {scn.name!r} is random")
    if opts.deadzone and sampled is None:
        # (22) is discontinuous at |e_bar| = epsilon: a continuous-time integration chatters
        # there; the law is evaluated at the grid instants (a 1/dt Hz controller) instead
        sampled = sampled_law(K, scn.epsilon, values, opts)
    rng = np.random.default_rng(seed)
    model = _model(opts.norm, opts.stops)
    t = np.arange(0.0, opts.t_final + opts.dt / 2, opts.dt)
    sig = signals(scn, t, opts, rng)
    x0, xr0 = initial_state(scn, values, reference_x0)
    cl_names = gritli.closed_loop().parameters.names
    pv = np.array([values[k] for k in cl_names]
                  + law_vector(K, scn.epsilon, opts, feedback=sampled is None)
                  + ([np.deg2rad(opts.sigma_deg)] if opts.stops else []))
    U = np.zeros((t.size - 1, 4))
    U[:, 1:] = sig
    if v_external is not None:
        U[:, 0] = v_external
    X0 = np.concatenate([x0, xr0] + ([[0.0]] if opts.stops else []))
    sopt = SimOptions(rtol=opts.rtol, atol=opts.atol, stiff=True, max_order=3)
    events = []
    if sampled is not None:
        res = simulate_sampled(model, X0, t, pv, lambda k, tk, x: sampled(k, tk, x[:4], x[4:8]),
                               u=U, options=sopt)
        X, status, msg = res.x, res.status, res.message
        assert res.u is not None            # the inputs the sampled law applied
        U = res.u.T
    elif opts.stops:
        res = simulate_events(model, X0, t, pv, _stop_events(model, pv, opts, U), u=U,
                              options=sopt)
        X, status, msg, events = res.x, res.status, res.message, res.events
    else:
        res = simulate(model, X0, t, pv, u=U, options=sopt)
        X, status, msg = res.x, res.status, res.message
    Uo = np.vstack([U, U[-1]])
    v = np.array(model.functions["v"].map(t.size)(X.T, Uo.T, pv)).ravel()
    out = TrackingResult(status=status, message=msg, options=opts, scenario=scn, t=t,
                         x=X[:, :4], xr=X[:, 4:8], v=v, inputs=Uo, metrics={}, seed=seed,
                         events=events, controller=controller)
    return replace(out, metrics=metrics(out))


def sampled_law(K, epsilon: float, values: Mapping[str, float], opts: TrackingOptions):
    """The law (20), (73), with the dead zone (22) if ``opts.deadzone``, as a function
    ``law(k, t, x, xr) -> v`` (sampled-data form; also used to time one control step)."""
    K = np.asarray(K, dtype=float)
    k2 = values["k2"]
    order = np.inf if opts.norm == "inf" else 2

    def law(k, t, x, xr):
        e = x - xr
        eb = e[[0, 2, 3]]
        w = K @ eb if not opts.deadzone or np.linalg.norm(eb, order) > epsilon else 0.0
        return float(np.clip(-k2 * e[1] + w, -opts.vmax, opts.vmax))

    return law


def _stop_events(model: Model, pv: np.ndarray, opts: TrackingOptions, U: np.ndarray):
    sig = np.deg2rad(opts.sigma_deg)
    I = gritli.derived(dict(zip(gritli.closed_loop().parameters.names, pv, strict=False)))["I"]
    e_rest, vstick = opts.restitution, opts.stick_speed
    p1dot = model.functions["p1dot_free"]

    def impact(x, t):
        x = x.copy()
        side = np.sign(x[0])
        x[0] = side * sig
        if abs(x[2]) * e_rest / I < vstick:        # too slow to bounce: stick
            x[2], x[8] = 0.0, side
        else:
            x[2] = -e_rest * x[2]                  # p2 = I2 q2' is unchanged
        return x

    def release(x, t):
        x = x.copy()
        x[8] = 0.0
        return x

    def gap(X):          # > 0 inside the stops, free mode only
        return np.where(np.abs(X[:, 8]) > 0.5, 1.0, sig - np.abs(X[:, 0]))

    t_grid = np.arange(U.shape[0]) * opts.dt

    def push(X, t=None):  # stuck: mode * (unconstrained p1') > 0 while pressed on the stop
        # the inputs of the step being checked (the guard sees one step at a time when it
        # matters; on a chunk the zeta hold of the chunk's first step is a fine proxy)
        k = 0 if t is None else int(np.clip(np.searchsorted(t_grid, t, "right") - 1, 0,
                                            U.shape[0] - 1))
        uu = np.repeat(U[k:k + 1].T, X.shape[0], axis=1)
        f = np.array(p1dot.map(X.shape[0])(X.T, uu, pv)).ravel()
        return np.where(np.abs(X[:, 8]) > 0.5, X[:, 8] * f, 1.0)

    I2 = float(pv[gritli.closed_loop().parameters.index("I2")])

    def runaway(X):       # > 0 while the wheel speed theta2' = q2' - q1' is below the limit
        return opts.wheel_speed_limit - np.abs(X[:, 3] / I2 - X[:, 2] / I)

    return [Event("impact", gap, impact, -1), Event("release", push, release, -1),
            Event("wheel_runaway", runaway, direction=-1, terminal=True)]


# ------------------------------------------------------------------------- metrics
def integral(t: np.ndarray, y: np.ndarray) -> float:
    """Trapezoidal rule of y on the grid t (the one quadrature of every metric and cost)."""
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def metrics(r: TrackingResult, t_dist_end: float | None = None) -> dict[str, Any]:
    """Metrics of Sect. 5 and of the comparison (issue 7), the same for every controller.

    settle_time_s   time after which |e1| < settle_tol for good (nan: never settled)
    max_abs_e1_deg_after, max_abs_e4_after   maxima after settling
    peak_abs_v, final_v, saturated_fraction  on the whole run
    iae, ise        integrals of |e1| (rad s) and e1^2 (rad^2 s)
    energy          integral of v^2 (N^2 m^2 s)
    recovery_s      settle time minus the end of the disturbance (if any)
    """
    opts = r.options
    assert isinstance(opts, TrackingOptions)  # run() records its TrackingOptions
    e = r.e
    e1 = e[:, 0]
    tol = np.deg2rad(opts.settle_tol_deg)
    bad_ = np.nonzero(~(np.abs(e1) < tol))[0]
    if bad_.size == 0:
        ts = 0.0
    elif bad_[-1] == e1.size - 1:
        ts = np.nan
    else:
        ts = float(r.t[bad_[-1] + 1])
    after = r.t >= (ts if np.isfinite(ts) else np.inf)
    dist = r.scenario.disturbance if r.scenario else None
    t_end = t_dist_end if t_dist_end is not None else (dist.t_off if dist else None)
    sat = np.abs(r.v) >= opts.vmax * (1 - 1e-9)
    return {
        "settle_time_s": ts,
        "max_abs_e1_deg_after": float(np.rad2deg(np.max(np.abs(e1[after])))) if after.any()
        else np.nan,
        "max_abs_e4_after": float(np.max(np.abs(e[after, 3]))) if after.any() else np.nan,
        "peak_abs_v": float(np.max(np.abs(r.v))),
        "final_v": float(r.v[-1]),
        "saturated_fraction": float(np.mean(sat)),
        "iae": integral(r.t, np.abs(e1)), "ise": integral(r.t, e1 ** 2),
        "energy": integral(r.t, r.v ** 2),
        "recovery_s": (ts - t_end) if (t_end is not None and np.isfinite(ts)) else np.nan,
        "impacts": sum(1 for ev in r.events if ev[1] == "impact"),
    }


def largest_recoverable_rho(K, values, *, seed=None, options: TrackingOptions | None = None,
                            lo: float = 0.5, hi: float = 5.0, tol: float = 0.05,
                            epsilon: float = 0.005) -> dict:
    """Bisection for the largest constant disturbance on [2, 5) s after which tracking is
    recovered (settles before t_final).  Returns rho_max and the trials."""
    opts = options or TrackingOptions(t_final=12.0)
    trials = []

    def ok(rho):
        r = run(Scenario(f"rho_{rho:g}", epsilon=epsilon,
                         disturbance=Disturbance("constant", rho)), K, values, seed=seed,
                options=opts)
        good = bool(np.isfinite(r.metrics["settle_time_s"]))
        trials.append({"rho": rho, "recovered": good,
                       "settle_time_s": r.metrics["settle_time_s"]})
        return good

    return {"rho_max": bisect_threshold(ok, lo, hi, tol=tol), "trials": trials}


def reference_parameters() -> list[Parameter]:
    """The model parameters of the tracking problem (closed loop at k4 = 27.201)."""
    return gritli.physical_parameters() + gritli.gain_parameters()
