"""The sweeps of Gritli's loop (``workbench sweep NAME``, :mod:`workbench.sweeps`).

* ``gritli-stability-map``: over two gains (default k3 x k4), the largest real part of
  the eigenvalues of the upright equilibrium of (8) (Jacobian (10)), and where a cycle
  is born at a supercritical Hopf point in the second gain, its period, max theta1 and
  stability: one chunk is one line of the grid, on which the cycle branch is continued
  from the Hopf point with the grid values as located user points (continuation from a
  neighbouring point, not a solve from scratch).
* ``gritli-basin``: the outcome of the IDA-PBC loop (8) at a chosen k4, or of the LMI
  tracking loop (17)/(72), from a grid of initial (theta1, theta1') (theta2 = theta2' =
  0): the runs of a chunk integrated together (one mapped CasADi RK4 over the chunk).
  At k4 just above the subcritical HB1 the unstable cycle born there bounds the basin
  of the upright equilibrium; the figure draws it.
* ``tracking-monte-carlo``: the tracking laws (LMI, LMI with dead zone, LQR, NMPC) on
  sampled plants (masses, inertias and lengths within +-spread), random joint friction
  and a random disturbance on [2, 5) s.  The LMI and LQR gains and the NMPC's internal
  model are the nominal ones, as for a controller designed on the paper's model; the
  reference (16) is the closed loop (8) with the sampled plant's parameters (the loop
  model of :mod:`.tracking` gives plant and reference one parameter set), so the law
  tracks the cycle the realised loop generates.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any, Mapping, Sequence

import casadi as ca
import numpy as np

from ... import collocation as col
from ... import continuation as cn
from ... import stability as st
from ...cas import rk4_step
from ...core import InputError, Status, bad
from ...sweeps import SweepDefinition
from . import model as gritli
from . import tracking as T


@lru_cache(maxsize=1)
def _loop():
    """The closed loop (8), built once per process: every chunk a worker runs reuses it
    (and the collocation systems cached for it)."""
    return gritli.closed_loop()


def _values(settings: Mapping[str, Any], **extra: float) -> dict[str, float]:
    """The loop's parameter values: its defaults, the sweep's settings that are
    parameters of (8), then ``extra``."""
    cl = _loop()
    return cl.param_values({**{k: v for k, v in settings.items() if k in cl.parameters},
                            **extra})


def _model_settings() -> dict[str, float]:
    return dict(_loop().param_values())


def _check_axes(names: Sequence[str], allowed: Sequence[str], sweep: str) -> None:
    for n in names:
        if n not in allowed:
            raise bad("--grid", n, f"a parameter of {sweep}: one of " + ", ".join(allowed))


# ------------------------------------------------------------------ stability map
MAP_COLUMNS = ("max_real_eig", "stable", "cycle", "period", "theta1_max_deg",
               "cycle_stable")


def _map_check(settings: Mapping[str, Any], axes) -> None:
    if len(axes) != 2:
        raise bad("--grid", len(axes), "two axes (NAME=LO:HI:N twice)")
    _check_axes([a[0] for a in axes], _loop().parameters.names, "gritli-stability-map")
    _values(settings)
    # every grid value within its parameter's range, checked before any work: the ranges
    # are intervals, so the ends of the axes (and the corners, for the constraints that
    # couple parameters) stand for the whole grid
    def grid(ax) -> str:
        return f"--grid {ax[0]}={ax[1]:g}:{ax[2]:g}:{ax[3]}"

    for ax in axes:
        for v in (ax[1], ax[2]):
            try:
                _values(settings, **{ax[0]: v})
            except InputError as e:
                raise InputError(f"{grid(ax)}: {e}") from None
    (a, alo, ahi, _), (b, blo, bhi, _) = axes
    for av in (alo, ahi):
        for bv in (blo, bhi):
            try:
                _values(settings, **{a: av, b: bv})
            except InputError as e:
                raise InputError(f"{grid(axes[0])} with {grid(axes[1])}: at ({a} = "
                                 f"{av:g}, {b} = {bv:g}): {e}") from None


def _map_evaluate(pts: list[dict], settings: Mapping[str, Any], rngs, fast: bool
                  ) -> list[dict]:
    model = _loop()
    names = [k for k in pts[0] if k in model.parameters]
    a, b = names
    out: list[dict] = []
    for av in sorted({p[a] for p in pts}):
        line = [p for p in pts if p[a] == av]
        bs = np.array([p[b] for p in line])
        vals = _values(settings, **{a: av})
        ch = st.stability_chart(model, (a, [av]), (b, bs), vals, np.zeros(4))
        res = {float(bv): {"max_real_eig": float(m), "stable": bool(m < 0), "cycle": False}
               for bv, m in zip(bs, ch.max_real[0], strict=True)}
        lo, hi = float(bs.min()), float(bs.max())
        if hi > lo:
            hop = st.hurwitz_scan(model, b, np.zeros(4), (lo, hi), vals)
            for h in hop.points:
                if h.criticality != "supercritical":
                    continue
                stops = tuple(float(v) for v in bs if v != h.value)
                br = cn.cycle_branch_from_hopf(
                    model, h, vals, amplitude=0.05,
                    collocation=col.CollocationOptions(ntst=20 if fast else 40,
                                                       ntst_max=20 if fast else 40,
                                                       monodromy_max=np.inf),
                    options=cn.ContinuationOptions(param_scale=1.0,
                        ds=0.05, ds_max=0.2 * max(1.0, (hi - lo) / 10), p_min=lo,
                        p_max=hi, stops=stops, max_time=20.0, max_period_ratio=4.0),
                    adapt_every=5)
                for s_ in br.specials("USER"):
                    r = br.rows[s_.index]
                    key = min(res, key=lambda k: abs(k - s_.parameter))
                    if not res[key]["cycle"]:
                        res[key].update(cycle=True, period=float(r["period"]),
                                        theta1_max_deg=float(np.rad2deg(r["q1_max"])),
                                        cycle_stable=bool(r["stable"]))
        out += [res[float(p[b])] for p in line]
    return out


def _map_summary(rows: list[dict], settings) -> dict:
    ok = [r for r in rows if r["status"] == Status.SUCCESS]
    cyc = [r for r in ok if r.get("cycle")]
    per = [r["period"] for r in cyc if r.get("period") is not None]
    return {"stable_fraction": len([r for r in ok if r["stable"]]) / max(1, len(ok)),
            "cycle_fraction": len(cyc) / max(1, len(ok)),
            "cycle_stable_fraction": len([r for r in cyc if r.get("cycle_stable")])
            / max(1, len(cyc)),
            "period_range_s": [min(per), max(per)] if per else None}


def _map_figures(rows: list[dict], settings, spec) -> dict:
    (a, alo, ahi, na), (b, blo, bhi, nb) = spec.axes

    def fig():
        from ...plotting import PALETTE, figure

        A = np.array([r[a] for r in rows]).reshape(na, nb)
        B = np.array([r[b] for r in rows]).reshape(na, nb)
        M = np.array([r["max_real_eig"] if r["max_real_eig"] is not None else np.nan
                      for r in rows], dtype=float).reshape(na, nb)
        P = np.array([r["period"] if r.get("period") is not None else np.nan
                      for r in rows], dtype=float).reshape(na, nb)
        from matplotlib.colors import TwoSlopeNorm

        f, ax = figure(1, 1, "column", 2.8)
        ax = ax[0, 0]
        lo_, hi_ = np.nanmin(M), np.nanmax(M)
        norm = TwoSlopeNorm(0.0, min(lo_, -1e-9), max(hi_, 1e-9))
        pc = ax.pcolormesh(A, B, M, cmap="RdBu_r", norm=norm, shading="nearest",
                           rasterized=True)
        f.colorbar(pc, ax=ax, label=r"max Re $\lambda$ [1/s] (blue: stable)")
        if np.isfinite(P).any():
            cs = ax.contour(A, B, P, colors="k", linewidths=0.5, levels=6)
            ax.clabel(cs, fontsize=5, fmt="T = %.2g s")
        for i, c in enumerate(_hopf_curves(settings, a, b, (alo, ahi), (blo, bhi))):
            ax.plot(c[0], c[1], color=PALETTE[2], lw=1.2,
                    label="Hopf curves (continuation)" if i == 0 else None)
        ax.set_xlim(alo, ahi)
        ax.set_ylim(blo, bhi)
        ax.set_xlabel(f"${a[0]}_{{{a[1:]}}}$" if len(a) > 1 else a)
        ax.set_ylabel(f"${b[0]}_{{{b[1:]}}}$" if len(b) > 1 else b)
        if np.isfinite(P).any():
            ax.plot([], [], color="k", lw=0.5, label="period of the cycle from HB")
        if ax.get_legend_handles_labels()[0]:       # nothing to label on a bare map
            ax.legend(loc="upper left", fontsize=6)
        return f

    return {"stability_map": fig}


def _hopf_curves(settings, a, b, arange, brange) -> list[tuple[np.ndarray, np.ndarray]]:
    """The Hopf curves of the continuation in (a, b): the Hopf points in b at the middle
    of the a-range, continued in a both ways."""
    model = _loop()
    vals = _values(settings, **{a: 0.5 * (arange[0] + arange[1])})
    out = []
    for h in st.hurwitz_scan(model, b, np.zeros(4), brange, vals).points:
        xs, ys = [], []
        for d in (-1, 1):
            c = cn.hopf_curve_branch(
                model, h, a, h.parameters, bounds=(brange[0] - 1e9, brange[1] + 1e9),
                direction=d, options=cn.ContinuationOptions(param_scale=1.0,
                    ds=0.05, ds_max=(arange[1] - arange[0]) / 20,
                    p_min=arange[0], p_max=arange[1], max_time=10.0))
            part = [(r[a], r[b]) for r in c.rows]
            if d == -1:
                part = part[::-1]
            xs += [p[0] for p in part]
            ys += [p[1] for p in part]
        out.append((np.array(xs), np.array(ys)))
    return out


STABILITY_MAP = SweepDefinition(
    name="gritli-stability-map",
    description="Gritli 2017 (8): stability of the upright equilibrium and the cycle "
    "from the Hopf point over two gains",
    axes=(("k3", 1.0, 60.0, 40), ("k4", 0.5, 60.0, 40)),
    fast_axes=(("k3", 10.0, 60.0, 6), ("k4", 20.0, 40.0, 6)),
    settings=_model_settings(),
    columns=MAP_COLUMNS, evaluate=_map_evaluate, summarize=_map_summary,
    figures=_map_figures, parameter_check=_map_check, unit="line")


# ----------------------------------------------------------------------- basin
OUTCOMES = ("upright", "cycle", "diverged")
BASIN_COLUMNS = ("outcome", "final_error", "late_theta1_max_deg", "decay_ratio")


def _basin_settings() -> dict[str, Any]:
    return {"k4": 1.2, "law": "ida-pbc", "t_final": 40.0, "dt": 0.004, "epsilon": 0.1,
            **{k: v for k, v in _model_settings().items() if k != "k4"}}


def _basin_check(settings: Mapping[str, Any], axes) -> None:
    if [a[0] for a in axes] != ["theta1_deg", "dtheta1"]:
        raise bad("--grid", ",".join(a[0] for a in axes),
                  "theta1_deg and dtheta1 (initial theta1 in deg, theta1' in rad/s)")
    for k in ("t_final", "dt"):
        if not settings[k] > 0:
            raise bad(f"--set {k}", settings[k], "a positive number")
    if settings["t_final"] / settings["dt"] > 2e6:
        raise bad("--set dt", settings["dt"], "at most 2e6 steps over t_final")
    if not settings["epsilon"] > 0:
        raise bad("--set epsilon", settings["epsilon"], "a number > 0 (the dead-zone "
                  "radius of (22) the LMI gain is designed for)")
    _values(settings)


@lru_cache(maxsize=8)
def _integrator(law: str, n_steps_a: int, n_steps_b: int, n_points: int) -> ca.Function:
    """(X0 (n, m), p, h) -> (X(T) (n, m), max |theta1| over the third and over the last
    recorded part (1, m) each): RK4 with step h, n_steps_a steps then twice n_steps_b
    recorded steps, mapped over m."""
    if law == "ida-pbc":
        model = _loop()
        n = 4
    else:
        model = T.loop_model("2")
        n = 8
    F = model.vector_field()
    x, p, h = ca.SX.sym("x", n), ca.SX.sym("p", model.p.numel()), ca.SX.sym("h")
    f = ca.Function("f", [x, ca.SX.sym("u", 0), p], [F(x, p)])
    step = rk4_step(f, 1)
    u0 = ca.DM.zeros(0, 1)
    pre = ca.Function("one", [x, p, h], [step(x, u0, p, h)]).fold(n_steps_a)
    win = ca.Function("rec", [x, p, h], [step(x, u0, p, h), ca.fabs(x[0])]).mapaccum(
        "win", n_steps_b, [0], [0])
    xa, pm, hm = ca.MX.sym("x", n), ca.MX.sym("p", model.p.numel()), ca.MX.sym("h")
    X1, Q1 = win(pre(xa, pm, hm), pm, hm)            # third quarter
    X2, Q2 = win(X1[:, -1], pm, hm)                   # last quarter
    return ca.Function("run", [xa, pm, hm], [X2[:, -1], ca.mmax(Q1), ca.mmax(Q2)]).map(
        n_points, "serial")


def _basin_evaluate(pts: list[dict], settings: Mapping[str, Any], rngs, fast: bool
                    ) -> list[dict]:
    law = settings["law"]
    cl = _loop()
    vals = _values(settings)
    m = len(pts)
    th = np.array([[np.deg2rad(p["theta1_deg"]), 0.0, p["dtheta1"], 0.0] for p in pts])
    X0 = np.array([gritli.theta_to_x(t, vals) for t in th]).T          # (4, m)
    if law == "ida-pbc":
        pv = cl.p_vector(vals)
        ref = np.zeros((4, m))
    else:
        from .lmi import design

        K = design(vals, float(settings["epsilon"]), 10.0).K
        opts = T.TrackingOptions()
        pv = np.array([vals[k] for k in cl.parameters.names]
                      + T.law_vector(K, float(settings["epsilon"]), opts, feedback=True))
        ref = np.repeat(gritli.reference_ic(vals)[:, None], m, axis=1)
        X0 = np.vstack([X0, ref])
    dt, tf = float(settings["dt"]), float(settings["t_final"])
    n_all = int(round(tf / dt))
    n_b = max(1, n_all // 4)
    run = _integrator(law, n_all - 2 * n_b, n_b, m)
    XT, Q1, Q2 = (np.array(v) for v in run(X0, pv, dt))
    out = []
    for j in range(m):
        xT = XT[:, j]
        if law == "ida-pbc":
            err = float(np.linalg.norm(gritli.x_to_theta(xT, vals)[[0, 2]]))
        else:
            err = float(np.linalg.norm(gritli.x_to_theta(xT[:4], vals)[[0, 2]]
                                       - gritli.x_to_theta(xT[4:], vals)[[0, 2]]))
        late, prev = float(np.rad2deg(Q2[0, j])), float(np.rad2deg(Q1[0, j]))
        ratio = late / prev if prev > 0 else 0.0
        if not np.all(np.isfinite(xT)) or late > 360.0:
            outcome = "diverged"
        elif law == "ida-pbc":
            # converging: the last quarter's swing below the third's (a sustained
            # oscillation keeps it), or already at rest
            outcome = "upright" if (late < 0.1 or ratio < 0.95) else "cycle"
        else:
            outcome = "tracks" if err < 1e-2 else "fails"
        out.append({"outcome": outcome, "final_error": err if np.isfinite(err) else None,
                    "late_theta1_max_deg": late if np.isfinite(late) else None,
                    "decay_ratio": ratio if np.isfinite(ratio) else None})
    return out


def _basin_summary(rows: list[dict], settings) -> dict:
    ok = [r for r in rows if r["status"] == Status.SUCCESS]
    kinds = sorted({r["outcome"] for r in ok})
    return {"law": settings["law"], "k4": settings["k4"],
            "fractions": {k: sum(r["outcome"] == k for r in ok) / max(1, len(ok))
                          for k in kinds}}


def _basin_figures(rows: list[dict], settings, spec) -> dict:
    (_, alo, ahi, na), (_, blo, bhi, nb) = spec.axes

    def fig():
        from matplotlib.colors import ListedColormap

        from ...plotting import PALETTE, figure

        kinds = ["upright", "tracks", "cycle", "fails", "diverged"]
        code = np.array([kinds.index(r["outcome"]) if r.get("outcome") in kinds
                         else np.nan for r in rows], dtype=float).reshape(na, nb)
        A = np.array([r["theta1_deg"] for r in rows]).reshape(na, nb)
        B = np.array([r["dtheta1"] for r in rows]).reshape(na, nb)
        f, ax = figure(1, 1, "column", 2.8)
        ax = ax[0, 0]
        colors = ["#d6e6f4", "#d6e6f4", "#fbe3c8", "#fbe3c8", "#eeeeee"]
        ax.pcolormesh(A, B, code, cmap=ListedColormap(colors), vmin=-0.5,
                      vmax=len(kinds) - 0.5, shading="nearest", rasterized=True)
        for k, c in zip(kinds, colors, strict=True):
            if (code == kinds.index(k)).any():
                ax.plot([], [], "s", color=c, ms=6, label=k)
        cyc = _basin_cycle(settings)
        if cyc is not None:
            ax.plot(cyc[0], cyc[1], color=PALETTE[1], lw=1.0, ls="--",
                    label=cyc[2])
        ax.set_xlim(alo, ahi)
        ax.set_ylim(blo, bhi)
        ax.set_xlabel(r"$\theta_1(0)$ [deg]")
        ax.set_ylabel(r"$\dot\theta_1(0)$ [rad/s]")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper right", fontsize=6)
        return f

    return {"basin": fig}


def _basin_cycle(settings) -> tuple | None:
    """The cycle to draw on the IDA-PBC basin: the cycle at the sweep's k4 on a branch
    from a Hopf point (at k4 between HB1 and its fold, the unstable cycle born at the
    subcritical HB1, the basin's boundary), projected on (theta1, theta1')."""
    if settings["law"] != "ida-pbc":
        return None
    cl = _loop()
    vals = _values(settings)
    k4 = vals["k4"]
    hop = st.hurwitz_scan(cl, "k4", np.zeros(4), (0.05, 40.0), vals)
    for h in sorted(hop.points, key=lambda h_: h_.criticality != "subcritical"):
        br = cn.cycle_branch_from_hopf(
            cl, h, vals, amplitude=0.2 if h.criticality == "subcritical" else 0.05,
            collocation=col.CollocationOptions(ntst=40, ntst_max=40,
                                               monodromy_max=np.inf),
            options=cn.ContinuationOptions(param_scale=1.0, ds=0.05, ds_max=0.5,
                                           p_min=0.05, p_max=40.0,
                                           stops=(k4,), max_time=20.0, max_steps=300,
                                           max_period_ratio=10.0), adapt_every=5)
        user = br.specials("USER")
        if user:
            row = br.rows[user[0].index]
            th = gritli.x_to_theta(br.orbit(user[0].index).states()[1].T, vals)
            kind = "stable" if row["stable"] else "unstable"
            return (np.rad2deg(th[0]), th[2], f"{kind} cycle from HB at k4 = {h.value:.4g}")
    return None


BASIN = SweepDefinition(
    name="gritli-basin",
    description="Gritli 2017: basin of attraction of the upright equilibrium (IDA-PBC at "
    "a chosen k4) or of the tracking LMI law, over initial (theta1, theta1')",
    axes=(("theta1_deg", -180.0, 180.0, 61), ("dtheta1", -6.0, 6.0, 41)),
    fast_axes=(("theta1_deg", -150.0, 150.0, 9), ("dtheta1", -4.0, 4.0, 7)),
    settings=_basin_settings(), choices={"law": ("ida-pbc", "lmi")},
    columns=BASIN_COLUMNS, evaluate=_basin_evaluate, summarize=_basin_summary,
    figures=_basin_figures, parameter_check=_basin_check)


# --------------------------------------------------------------- Monte Carlo
CONTROLLERS = ("lmi", "lmi-dz", "lqr", "nmpc")
MC_PLANT = ("m1", "m2", "l1", "l2", "I1", "I2")
MC_COLUMNS = tuple(f"{k}_factor" for k in MC_PLANT) + ("tracking_seed",) + tuple(
    f"{c}_{m}" for c in CONTROLLERS for m in ("success", "cost", "settle_s", "peak_v",
                                              "cause"))


def _mc_settings() -> dict[str, Any]:
    return {"spread": 0.1, "friction_max": 1e-3, "rho": 5.0, "t_final": 10.0,
            "epsilon": 0.005, "controllers": ",".join(CONTROLLERS),
            **{k: v for k, v in _model_settings().items()}, "k4": 27.201}


def _mc_check(settings, axes) -> None:
    if axes:
        raise bad("--grid", ",".join(a[0] for a in axes), "none: tracking-monte-carlo "
                  "samples (--samples N --seed S)")
    cs = [c for c in str(settings["controllers"]).split(",") if c]
    wrong = [c for c in cs if c not in CONTROLLERS]
    if wrong or not cs:
        raise bad("--set controllers", settings["controllers"],
                  "a comma-separated subset of " + ",".join(CONTROLLERS))
    if not 0 <= settings["spread"] < 1:
        raise bad("--set spread", settings["spread"], "0 <= spread < 1")
    if not settings["t_final"] > 2:
        raise bad("--set t_final", settings["t_final"], "> 2 s (the disturbance is on "
                  "[2, 5) s)")
    if not settings["epsilon"] > 0:
        raise bad("--set epsilon", settings["epsilon"], "a number > 0 (the dead-zone "
                  "radius of (22) the LMI gain is designed for)")
    if not settings["friction_max"] >= 0:
        raise bad("--set friction_max", settings["friction_max"], "a number >= 0")
    _values(settings)


@lru_cache(maxsize=4)
def _designs(values_items: tuple, epsilon: float):
    from .lmi import design
    from .optimal import lqr_design

    values = dict(values_items)
    return design(values, epsilon, 10.0).K, lqr_design(values).K


def _mc_evaluate(pts: list[dict], settings: Mapping[str, Any], rngs, fast: bool
                 ) -> list[dict]:
    from .optimal import NMPC, CostWeights, tracking_cost

    nominal = _values(settings)
    cs = [c for c in str(settings["controllers"]).split(",") if c]
    K_lmi, K_lqr = _designs(tuple(sorted(nominal.items())), float(settings["epsilon"]))
    w = CostWeights()
    tf = min(7.0, float(settings["t_final"])) if fast else float(settings["t_final"])
    scn = T.Scenario("monte_carlo", (10.0, 0, 0, 0), float(settings["epsilon"]), "random",
                     "random", float(settings["friction_max"]),
                     T.Disturbance("random", float(settings["rho"])),
                     "random plant, friction and disturbance")
    out = []
    for _p, rng in zip(pts, rngs, strict=True):
        f = 1 + float(settings["spread"]) * (2 * rng.random(len(MC_PLANT)) - 1)
        plant = dict(nominal, **{k: nominal[k] * fk for k, fk in zip(MC_PLANT, f,
                                                                     strict=True)})
        seed = int(rng.integers(2 ** 31 - 1))
        row: dict[str, Any] = {f"{k}_factor": float(fk)
                               for k, fk in zip(MC_PLANT, f, strict=True)}
        row["tracking_seed"] = seed
        for c in cs:
            o = T.TrackingOptions(t_final=tf, deadzone=(c == "lmi-dz"))
            try:
                if c == "nmpc":
                    ctrl = NMPC(nominal, o.vmax, o.dt, w, None)
                    r = T.run(scn, [0.0, 0.0, 0.0], plant, seed=seed, options=o,
                              sampled=ctrl, controller=c)
                else:
                    r = T.run(scn, K_lqr if c == "lqr" else K_lmi, plant, seed=seed,
                              options=o, controller=c)
                m = r.metrics
                settled = bool(np.isfinite(m["settle_time_s"]))
                ok = r.status == Status.SUCCESS and settled
                cause = ("" if ok else (r.status if r.status != Status.SUCCESS
                                        else "not_settled"))
                row.update({f"{c}_success": ok, f"{c}_cost": float(tracking_cost(r, w)),
                            f"{c}_settle_s": m["settle_time_s"] if settled else None,
                            f"{c}_peak_v": m["peak_abs_v"], f"{c}_cause": cause})
            except Exception as e:      # one controller's failure is a cause, not a stop
                row.update({f"{c}_success": False, f"{c}_cost": None, f"{c}_settle_s": None,
                            f"{c}_peak_v": None, f"{c}_cause": type(e).__name__})
        out.append(row)
    return out


def _mc_summary(rows: list[dict], settings) -> dict:
    cs = [c for c in str(settings["controllers"]).split(",") if c]
    out = {}
    for c in cs:
        ok = [r for r in rows if r.get(f"{c}_success")]
        J = np.array([r[f"{c}_cost"] for r in rows if r.get(f"{c}_cost") is not None],
                     dtype=float)
        ts = np.array([r[f"{c}_settle_s"] for r in ok if r.get(f"{c}_settle_s") is not None],
                      dtype=float)
        causes: dict[str, int] = {}
        for r in rows:
            if not r.get(f"{c}_success"):
                k = r.get(f"{c}_cause") or r["status"]
                causes[k] = causes.get(k, 0) + 1
        out[c] = {"success_rate": len(ok) / max(1, len(rows)),
                  "cost_median": float(np.median(J)) if J.size else None,
                  "cost_p90": float(np.percentile(J, 90)) if J.size else None,
                  "settle_median_s": float(np.median(ts)) if ts.size else None,
                  "peak_v_median": float(np.median([r[f"{c}_peak_v"] for r in rows
                                                    if r.get(f"{c}_peak_v") is not None]))
                  if any(r.get(f"{c}_peak_v") is not None for r in rows) else None,
                  "failures_by_cause": causes}
    return {"controllers": out}


def _mc_figures(rows: list[dict], settings, spec) -> dict:
    cs = [c for c in str(settings["controllers"]).split(",") if c]

    def fig():
        from ...plotting import PALETTE, figure

        f, ax = figure(1, 2, "page", 2.4)
        a0, a1 = ax[0]
        data = [np.array([r[f"{c}_cost"] for r in rows if r.get(f"{c}_cost") is not None],
                         dtype=float) for c in cs]
        a0.boxplot([d if d.size else [np.nan] for d in data], tick_labels=cs)
        a0.set_ylabel("cost $J$")
        a0.set_title("(a) cost per controller")
        for c, d, color in zip(cs, data, PALETTE, strict=False):
            if d.size:
                xs = np.sort(d)
                a1.step(xs, np.arange(1, xs.size + 1) / xs.size, where="post", color=color,
                        label=c)
        a1.set_xlabel("cost $J$")
        a1.set_ylabel("empirical CDF")
        a1.set_title(f"(b) {len(rows)} realisations")
        if a1.get_legend_handles_labels()[0]:       # every run may have failed
            a1.legend(fontsize=6)
        return f

    return {"tracking_monte_carlo": fig}


TRACKING_MC = SweepDefinition(
    name="tracking-monte-carlo",
    description="Gritli 2017 tracking laws (LMI, LMI dead zone, LQR, NMPC) on sampled "
    "plants, frictions and disturbances",
    samples=16, fast_samples=2, chunk=2, settings=_mc_settings(),
    columns=MC_COLUMNS, evaluate=_mc_evaluate, summarize=_mc_summary,
    figures=_mc_figures, parameter_check=_mc_check)
