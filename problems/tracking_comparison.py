"""tracking-comparison: the LMI law of Gritli et al. 2017 against optimal tracking.

On the plant, reference, saturation, scenarios and seeds of gritli-tracking:

* LMI (Theorem 2 gains, eps = 0.1 nominal, 0.005 otherwise) without and with the dead
  zone (22); LQR on (A, Bbar) of (21) with Bryson weights, saturated like the LMI law;
  NMPC on the nonlinear closed loop (8)/(15), horizon ~ one period, |v| <= vmax, the
  real-time iteration (one Gauss-Newton step on HPIPM per sample, workbench/ocp.py), at
  nmpc_Ts and at 400 Hz (nmpc-400: 240 intervals of 2.5 ms; the configuration of
  benchmarks/bench_nmpc.py that met p95 <= 2.5 ms) (workbench/papers/gritli/optimal.py);
* the open-loop optimal transfer from rest onto the cycle (minimum J, and minimum time),
  the bound the feedback designs are measured against on the nominal scenario;
* the same metrics for all (settle time, IAE, ISE, energy, peak |v|, saturated fraction,
  recovery, cost J, time per control step).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from workbench.core import bad, complex_pairs
from workbench.models import gritli
from workbench.models.base import Parameter, positive
from workbench.papers.gritli import optimal as O
from workbench.papers.gritli import tracking as T
from workbench.papers.gritli.lmi import error_matrices
from workbench.problem import ProblemResult, ProblemRun, standard_checks_message
from workbench.report import Column

NAME = "tracking-comparison"
DESCRIPTION = "LMI tracking (Gritli 2017) vs LQR, NMPC and the optimal transfer, same scenarios"
#: The paper this problem reproduces (a key of workbench.papers.REFERENCES).
REFERENCE = "gritli2017"
_W = O.CostWeights()
_N = O.NMPCOptions()
PARAMETERS = (T.reference_parameters() + [gritli.design_parameters()[0],
                                          gritli.design_parameters()[2]]
              + [Parameter("t_final", 10.0, "s", "Gritli 2017, Fig. 6-12", "simulated time",
                           lower=0.5, upper=200.0, lower_strict=False),
                 Parameter("nmpc_Ts", _N.Ts, "s", "workbench", "NMPC sampling period",
                           lower=1e-3, upper=0.1, lower_strict=False),
                 Parameter("nmpc_horizon", _N.horizon, "s", "workbench",
                           "NMPC horizon (about one period of the cycle)",
                           lower=0.01, upper=3.0, lower_strict=False),
                 positive("cost_e1_deg", _W.e1_deg, "deg", "workbench (Bryson)",
                          "scale of e1 in the cost J"),
                 positive("cost_p1", _W.p1, "N m s", "workbench (Bryson)",
                          "scale of e3 (10 % of the cycle's max |p1|)"),
                 positive("cost_p2", _W.p2, "N m s", "workbench (Bryson)",
                          "scale of e4 (10 % of the cycle's max |p2|)"),
                 positive("cost_v", _W.v, "N m", "workbench (Bryson)", "scale of v")])
DEFAULT_SEED = 2017
#: What the numbers are for on the defaults (captions name overridden inputs instead).
DEFAULTS = "Table 1 values, $k_4 = 27.201$"
SCENARIOS = tuple(s.name for s in T.paper_scenarios())
FAST_SCENARIOS = ("nominal_10deg", "friction_random", "disturbance_random_5")
#: s: the optimal transfer holds its controls over 5 ms
HOLD = 0.005


def main(params=None, *, fast=False, seed=DEFAULT_SEED, progress=None, controllers=None,
         scenarios=None) -> ProblemResult:
    run = ProblemRun(NAME, PARAMETERS, params, fast=fast, seed=seed, progress=progress)
    c = _setup(run, controllers, scenarios)
    _compute(run, c)
    _check(run, c)
    _tabulate(run, c)
    figs, captions = _figures(c.cmp_, c.scns, c.controllers, c.tr_cost, c.sim_cost)
    for name, build in figs.items():
        run.figure(name, build, captions[name])
    status, msg = standard_checks_message(run.checks)
    if not c.cmp_.success:
        status, msg = c.cmp_.status, c.cmp_.message + "; " + msg
    v, topts, nopts, rows = run.values, c.topts, c.nopts, c.cmp_.rows
    return run.result(
        _summary(c, run.seed),
        status=status, message=msg,
        params={**c.values, **{k: v[k] for k in ("sigma", "vmax", "t_final", "nmpc_Ts",
                "nmpc_horizon", "cost_e1_deg", "cost_p1",
                "cost_p2", "cost_v")}},
        settings={"tracking": topts.to_dict(), "nmpc": nopts.to_dict(),
                  "weights": c.w.to_dict(), "controllers": c.controllers,
                  "scenarios": c.names},
        conventions={"cost": "J = int (e_bar' Q e_bar + r v^2) dt, e_bar = (e1, e3, e4), Bryson "
                             "weights",
                     "lqr": "python-control lqr on (A, Bbar) of (21), w = -K_lqr e_bar, v = "
                            "sat(-k2 e2 + w)",
                     "nmpc": "nominal model (no friction, no disturbance), multiple shooting RK4, "
                             "terminal cost e_bar' P e_bar (LQR), warm start by shifting; "
                             "nmpc-400 at Ts = 2.5 ms on a 0.5 ms simulation grid",
                     "random": "scenario seed = seed + its index among the gritli-tracking "
                               "scenarios"},
        tolerances={"cvodes_rtol": topts.rtol, "nmpc_tol": nopts.tol, "riccati_residual": 1e-10},
        timings={"step_ms": {f"{r['scenario']}/{r['controller']}": {
                     "median": r["step_ms_median"], "p95": r["step_ms_p95"]} for r in rows},
                 "transfer_solve_s": {r["design"]: r["wall_s"] for r in c.transfer_rows
                                      if r["wall_s"] is not None}},
        data={"comparison": c.cmp_, "options": {"nmpc": nopts}},
    )


def _setup(run: ProblemRun, controllers, scenarios) -> SimpleNamespace:
    """The controllers, scenarios and options of the run, each refused in one line when
    it cannot be run (before any work)."""
    controllers = tuple(controllers or O.CONTROLLERS)
    names = tuple(scenarios or (FAST_SCENARIOS if run.fast else SCENARIOS))
    unknown = [n for n in names if n not in SCENARIOS]
    if unknown:
        raise bad("scenarios", ",".join(unknown), "names from " + ", ".join(SCENARIOS))
    values = run.model_values(gritli.closed_loop())
    v = run.values
    t_final = v["t_final"] if (not run.fast or "t_final" in run.overrides) else min(
        v["t_final"], 4.0)
    topts = T.TrackingOptions(t_final=t_final, vmax=v["vmax"], sigma_deg=v["sigma"])
    w = O.CostWeights(v["cost_e1_deg"], v["cost_p1"], v["cost_p2"], v["cost_v"])
    if abs(t_final / HOLD - round(t_final / HOLD)) > 1e-9 * t_final / HOLD:
        raise bad("parameter t_final", t_final, f"a multiple of {HOLD * 1e3:g} ms (the hold "
                  "of the optimal transfer's controls)")
    nopts = O.NMPCOptions(Ts=v["nmpc_Ts"], horizon=v["nmpc_horizon"])
    if nopts.intervals > 600:
        raise bad("parameter nmpc_horizon", v["nmpc_horizon"],
                  f"at most 600 NMPC intervals of {nopts.h:g} s (<= {600 * nopts.h:g} s)")
    scns = [s for s in T.paper_scenarios() if s.name in names]
    return SimpleNamespace(controllers=controllers, names=names, values=values,
                           t_final=t_final, topts=topts, w=w, nopts=nopts, scns=scns)


def _compute(run: ProblemRun, c: SimpleNamespace) -> None:
    """Every controller on every scenario, then the optimal transfers (minimum cost and
    minimum time) on the nominal scenario, re-simulated with CVODES."""
    values, topts, w, t_final = c.values, c.topts, c.w, c.t_final
    with run.stage("comparison"):
        c.cmp_ = O.compare(values, c.scns, controllers=c.controllers, seed=run.seed,
                           options=topts, nmpc=c.nopts, weights=w,
                           sigma_deg=run.values["sigma"], progress=run.say)
    c.nominal = next((s for s in c.scns if s.name == "nominal_10deg"), None)
    c.transfer_rows, c.tr_cost, c.tr_time, c.sim_cost = [], None, None, None
    if c.nominal is None:
        return
    with run.stage("transfer"):
        x0, xr0 = T.initial_state(c.nominal, values)
        z0 = np.concatenate([x0, xr0])
        run.say("optimal transfer: minimum J (one OCP)")
        c.tr_cost = O.transfer(values, z0, t_final, topts.vmax, w,
                               O.TransferOptions(kind="cost", h=HOLD))
        c.sim_cost = T.run(c.nominal, [0.0, 0.0, 0.0], values, options=topts,
                           sampled=c.tr_cost.schedule(topts.dt), controller="ocp")
        run.say("optimal transfer: minimum time")
        tr_time = c.tr_time = O.transfer(values, z0, t_final, topts.vmax, w,
                                         O.TransferOptions(kind="time"))
        c.sim_time = T.run(c.nominal, [0.0, 0.0, 0.0], values,
                           options=topts.replace(dt=tr_time.h, t_final=tr_time.T),
                           sampled=tr_time.schedule(tr_time.h), controller="ocp-time")
    c.J_ocp = O.tracking_cost(c.sim_cost, w)
    c.nom_rows = [r for r in c.cmp_.rows if r["scenario"] == "nominal_10deg"]
    c.transfer_rows = [
        {"design": "optimal transfer, min J (open loop, h = 5 ms)", "cost": c.J_ocp,
         "cost_ocp": c.tr_cost.cost, "settle_time_s": c.sim_cost.metrics["settle_time_s"],
         "T_s": None, "iterations": c.tr_cost.iterations, "wall_s": c.tr_cost.wall_time},
        {"design": "optimal transfer, min time (e_bar(T) = 0)", "cost": None,
         "cost_ocp": None, "settle_time_s": None, "T_s": tr_time.T,
         "iterations": tr_time.iterations, "wall_s": tr_time.wall_time}]
    c.transfer_rows += [{"design": r["controller"], "cost": r["cost"], "cost_ocp": None,
                         "settle_time_s": r["settle_time_s"], "T_s": None,
                         "iterations": None, "wall_s": None} for r in c.nom_rows]


def _check(run: ProblemRun, c: SimpleNamespace) -> None:
    """LQR against scipy's CARE, one realisation for all controllers, the optimal
    transfer as a bound on every cost, and the paper's nominal claim."""
    from scipy.linalg import solve_continuous_are

    lq, w = c.cmp_.lqr, c.w
    E = error_matrices(c.values)
    P2 = solve_continuous_are(E["A"], E["Bbar"].reshape(3, 1), w.Q, np.array([[w.r]]))
    K2 = -(E["Bbar"] @ P2) / w.r
    run.claim("LQR: Riccati residual |A'P + PA - PBR^-1B'P + Q| / |Q| < 1e-10",
              lq.riccati_residual < 1e-10, lq.riccati_residual, 1e-10)
    run.claim("LQR gain equals scipy's CARE solution (K = -R^-1 B' P)",
              np.allclose(lq.K, K2, rtol=1e-8), lq.K.tolist(), K2.tolist(), 1e-8)
    for scn in c.scns:
        rs = [c.cmp_.runs[(k, scn.name)] for k in c.controllers]
        tc = rs[0].t[:-1]        # nmpc-400 runs on a finer grid: compare the held signals
        same = all(np.array_equal(T.held_inputs(r, tc), T.held_inputs(rs[0], tc)) for r in rs)
        if scn.random:
            run.claim(f"{scn.name}: every controller sees the same friction and "
                      "disturbance realisation", same, rs[0].seed)
    if c.nominal is not None:
        eb = lambda e: float(np.sqrt(O.stage_cost(e, 0.0, w)))  # noqa: E731  Q-norm of e_bar
        miss = eb(c.sim_time.e[-1]) / eb(c.sim_time.e[0])
        run.claim("optimal transfer (min J) solved", c.tr_cost.success, c.tr_cost.message)
        run.claim("min-time transfer solved and reaches e_bar(T) = 0 in an independent "
                  "CVODES simulation (|e_bar(T)|_Q / |e_bar(0)|_Q < 1e-3)",
                  c.tr_time.success and miss < 1e-3, miss, 1e-3, None, c.tr_time.message)
        fb = {r["controller"]: r["cost"] for r in c.nom_rows}
        for k, J in fb.items():
            run.claim(f"nominal: optimal transfer J <= {k} J (the bound)", c.J_ocp <= J,
                      c.J_ocp, J)
        for k in ("nmpc", "nmpc-400"):
            if k in fb and "lmi" in fb:
                run.claim(f"nominal: {k} cost <= LMI cost (the NMPC optimises it)",
                          fb[k] <= fb["lmi"], fb[k], fb["lmi"])
    for r in c.cmp_.rows:
        if r["scenario"].startswith("nominal") and r["controller"] != "lmi-dz":
            # the paper's claim (Sect. 5.1) that the cycle is tracked in the nominal case
            run.claim(f"{r['scenario']}: {r['controller']} settles (|e1| < 0.1 deg)",
                      np.isfinite(r["settle_time_s"]), r["settle_time_s"], kind="paper")


def _tabulate(run: ProblemRun, c: SimpleNamespace) -> None:
    """Every controller on every scenario, the feedback designs, the optimal transfer."""
    topts, nopts, lq = c.topts, c.nopts, c.cmp_.lqr
    ct = run.table("comparison", "Tracking the limit cycle: every controller on every "
                   f"scenario (same plant, reference, $|v| \\le {topts.vmax:g}$ N m, "
                   f"signals and seeds; {run.inputs(DEFAULTS)})",
                   [Column("scenario"), Column("controller"), Column("settle", "s", ".3f"),
                    Column("IAE", "rad s", ".4g"), Column("ISE", "rad^2 s", ".3g"),
                    Column("energy", "N^2 m^2 s", ".4g"),
                    Column("peak |v|", "N m", ".3f", tex="peak $|v|$"),
                    Column("saturated", "fraction", ".3f"), Column("recovery", "s", ".3f"),
                    Column("cost J", "s", ".5g", tex="cost $J$"), Column("failed OCPs")],
                   notes=("Settle: $|e_1| < 0.1^\\circ$ from then on (--: never). "
                          "$J = \\int (\\bar e^\\top Q \\bar e + r v^2)\\,\\mathrm{d}t$ "
                          "with Bryson weights (1 deg, 10 % of the cycle's "
                          "momenta, 1 N m). LMI and LQR act in continuous time (their step is "
                          "one evaluation of the law); with the dead zone (lmi-dz) the law is "
                          f"sampled at {1 / topts.dt:g} Hz; the NMPC solves an OCP every "
                          f"{nopts.Ts * 1e3:g} ms ({_solver_phrase(nopts)}), nmpc-400 every "
                          "2.5 ms (the same OCP on 2.5 ms intervals, simulated on a 0.5 ms "
                          "grid); "
                          "failed OCPs: NMPC solves that ended in neither success nor the "
                          "iteration limit (the first control of the best iterate is then "
                          "applied). Step times are wall times: they are in the manifest "
                          "(timings_s), not here."))
    for r in c.cmp_.rows:
        ct.add(r["scenario"], r["controller"], r["settle_time_s"], r["iae"], r["ise"],
               r["energy"], r["peak_abs_v"], r["saturated_fraction"], r["recovery_s"],
               r["cost"], r.get("solver_failures"))
    dt_ = run.table("designs", "The feedback designs: gains of $w = K \\bar e$ and the "
                    "closed-loop eigenvalues of $A + \\bar B K$ (error model (21))",
                    [Column("design"), Column("K1", "", ".5g"), Column("K2", "", ".5g"),
                     Column("K3", "", ".5g"),
                     Column("slowest eig", "1/s", ".4g", tex=r"slowest $\mathrm{Re}\,\lambda$"),
                     Column("fastest eig", "1/s", ".4g", tex=r"fastest $\mathrm{Re}\,\lambda$"),
                     Column("note")])
    E = error_matrices(c.values)
    A, B = E["A"], E["Bbar"].reshape(3, 1)
    for name, K, note in ([("LQR", lq.K, f"Riccati residual {lq.riccati_residual:.1e}")]
                          + [(f"LMI $\\varepsilon = {e:g}$", K, "Theorem 2 (gritli-tracking)")
                             for e, K in c.cmp_.lmi_gains.items()]):
        ev = np.linalg.eigvals(A + B @ np.asarray(K)[None, :])
        dt_.add(name, *K, float(ev.real.max()), float(ev.real.min()), note)
    tt = run.table("transfer", "Nominal scenario from $(10^\\circ, 0, 0, 0)$: the optimal "
                   "transfer (open loop) against the feedback designs",
                   [Column("design"), Column("cost J", "s", ".6g", tex="cost $J$"),
                    Column("J of the OCP", "s", ".6g", tex="$J$ of the OCP"),
                    Column("settle", "s", ".3f"),
                    Column("T", "s", ".4f"), Column("IPOPT iterations")],
                   notes=("J of every design is measured on the same CVODES simulation (1 kHz "
                          "grid); 'J of the OCP' is the OCP's own RK4 value. The transfer "
                          "holds v over 5 ms; the LMI/LQR laws are continuous, so the bound "
                          "is for controls held over 5 ms (with 10 ms holds the OCP's J, "
                          "78.87 over 5 s, exceeds the continuous LQR's 78.85). Near "
                          "$t_{\\mathrm{final}}$ the transfer lets $e_1$ go: no terminal cost "
                          "(finite-horizon end effect). The minimum time is bang-bang at "
                          "$|v| = v_{\\max}$."))
    for r in c.transfer_rows:
        tt.add(r["design"], r["cost"], r["cost_ocp"], r["settle_time_s"], r["T_s"],
               r["iterations"])


def _summary(c: SimpleNamespace, seed) -> dict:
    """The headline numbers (``summary.json``)."""
    keys = ("controller", "scenario", "settle_time_s", "iae", "ise", "energy", "peak_abs_v",
            "saturated_fraction")
    lq = c.cmp_.lqr
    return {"rows": [{k: r[k] for k in keys}
                     | {"cost": r["cost"], "recovery_s": r["recovery_s"], "seed": r["seed"],
                        "status": r["status"]}
                     | ({"solver_failures": r["solver_failures"]}
                        if "solver_failures" in r else {})
                     for r in c.cmp_.rows],
            "lqr": {"K": lq.K, "eigenvalues": complex_pairs(lq.eigenvalues),
                    "riccati_residual": lq.riccati_residual, "Q": c.w.Q, "r": c.w.r},
            "lmi_gains": {str(e): K for e, K in c.cmp_.lmi_gains.items()},
            "transfer": [{k: v for k, v in r.items() if k != "wall_s"}
                         for r in c.transfer_rows],
            "controllers": c.controllers, "scenarios": c.names,
            "nmpc": c.nopts.to_dict(), "seed": seed}


def _solver_phrase(no) -> str:
    if no.solver == "hpipm":
        return ("real-time iteration: one Gauss-Newton step on HPIPM per sample"
                if no.max_iter == 1 else f"Gauss-Newton SQP on HPIPM, <= {no.max_iter} "
                "iterations")
    if no.solver == "sqp":
        return (f"SQP, {no.qpsol}, at most {no.max_iter} SQP iterations, each QP bounded in "
                "iterations")
    return f"{no.solver}, at most {no.max_iter} iterations"


def _figures(cmp_, scns, controllers, tr_cost, sim_cost):
    """Figure builders and their captions."""
    from matplotlib.ticker import NullFormatter
    from matplotlib.transforms import offset_copy

    from workbench.plotting import PALETTE, figure

    def envelope(t, v, window):          # min and max of v over windows of ``window`` s
        n = max(1, int(round(window / max(t[1] - t[0], 1e-12))))
        m = len(v) // n * n
        tt = t[:m].reshape(-1, n).mean(axis=1)
        vv = v[:m].reshape(-1, n)
        return tt, vv.min(axis=1), vv.max(axis=1)

    bound = "optimal transfer, min $J$ (open loop, no terminal cost)"

    def overlay(scn):
        """Small multiples: one column per controller (named above it), rows e1, |e1|
        on a log scale and v, axes shared along each row; on the nominal scenario the
        optimal transfer is drawn in every panel as the bound."""
        n = len(controllers)
        fig, ax = figure(3, n, "page", 4.2, sharex=True, sharey="row")
        ocp = sim_cost if (sim_cost is not None and scn.name == "nominal_10deg") else None
        for j, c in enumerate(controllers):
            r = cmp_.runs[(c, scn.name)]
            e1 = np.rad2deg(r.e[:, 0])
            kw = dict(color=PALETTE[j % len(PALETTE)], lw=1.4)
            ax[0, j].plot(r.t, e1, label=c, **kw)
            ax[1, j].semilogy(r.t, np.abs(e1), **kw)
            if c.endswith("-dz"):      # the sampled dead-zone law chatters: its range
                tt, lo, hi = envelope(r.t, r.v, 0.02)
                ax[2, j].fill_between(tt, lo, hi, facecolor=kw["color"], alpha=0.5,
                                      edgecolor=kw["color"], lw=0.6,
                                      label=f"{T.caption_name(c)}: range of $v$ over 20 ms "
                                      "(the law chatters)")
            else:
                ax[2, j].plot(r.t, r.v, **kw)
            if ocp is not None:
                e1o = np.rad2deg(ocp.e[:, 0])
                ko = dict(color="k", ls=(0, (1, 1.2)), lw=0.7)
                ax[0, j].plot(ocp.t, e1o, label=bound, **ko)
                ax[1, j].semilogy(ocp.t, np.abs(e1o), **ko)
                ax[2, j].plot(ocp.t, ocp.v, **ko)
            d = scn.disturbance
            if d is not None:                  # where the disturbance acts
                for a in ax[:, j]:
                    a.axvspan(d.t_on, min(d.t_off, r.t[-1]), color="0.8", alpha=0.5, lw=0,
                              zorder=0, label="disturbance interval")
            ax[0, j].text(0.5, 1, c, ha="center", va="bottom",   # the column's name
                          transform=offset_copy(ax[0, j].transAxes, fig, y=3,
                                                units="points"))
            ax[2, j].set_xlabel("$t$ [s]")
        ax[0, 0].set_ylabel("$e_1$ [deg]")
        ax[1, 0].set_ylabel("$|e_1|$ [deg]")
        ax[1, 0].set_ylim(bottom=1e-4)
        ax[2, 0].set_ylabel("$v$ [N m]")
        h, lab = [], []
        for a in ax.ravel():
            for hh, ll in zip(*a.get_legend_handles_labels(), strict=True):
                if ll not in lab and ll not in controllers:
                    h.append(hh)
                    lab.append(ll)
        if h:
            fig.legend(h, lab, loc="outside lower center", ncols=len(h))
        return fig

    def costs():
        fig, ax = figure(1, 1, "column", 0.9 + 0.22 * len(scns))
        ys = np.arange(len(scns))
        for j, (c, mk) in enumerate(zip(controllers, "osD^vP", strict=False)):
            J = [next(r["cost"] for r in cmp_.rows if r["controller"] == c
                      and r["scenario"] == s.name) for s in scns]
            ax[0, 0].plot(J, ys + (j - (len(controllers) - 1) / 2) * 0.12, mk, ls="none",
                          color=PALETTE[j % len(PALETTE)], ms=4, mfc="none", label=c)
        ax[0, 0].set_yticks(ys, [s.name for s in scns])      # display names when saved
        ax[0, 0].set_ylim(len(scns) - 0.5, -0.5)        # top to bottom, room for the markers
        ax[0, 0].set_xscale("log")
        ax[0, 0].xaxis.set_minor_formatter(NullFormatter())   # under a decade they overlap
        ax[0, 0].set_xlabel("cost $J$ [s]")
        fig.legend(loc="outside lower center", ncols=min(4, len(controllers)), fontsize=6)
        return fig

    figs = {f"overlay_{s.name}": (lambda s=s: overlay(s)) for s in scns}
    caps = {f"overlay_{s.name}": _overlay_caption(s, controllers,
                                                  sim_cost is not None
                                                  and s.name == "nominal_10deg")
            for s in scns}
    figs["costs"] = costs
    caps["costs"] = ("The cost $J = \\int (\\bar e^\\top Q \\bar e + r v^2)\\,"
                     "\\mathrm{d}t$ (Bryson weights, so $J$ is in seconds) of every "
                     "controller on every scenario, on a log axis.")
    return figs, caps


#: What the headline numbers of ``summary.json`` are, (symbol, unit, meaning) per key
#: (``workbench.notation.HEADLINES``: paths, ``[field=value]`` list entries, ``*``): the
#: report shows them so.  Read without importing the script, as ``NAME``.
HEADLINES = {
    "lqr.riccati_residual": ("", "", "relative residual of the LQR's Riccati equation"),
    "lqr.r": ("r", "", "weight of the input in the LQR's cost"),
    "nmpc.Ts": ("T_s", "s", "sample time of the NMPC at 100 Hz"),
    "nmpc.horizon": ("", "s", "prediction horizon of the NMPC"),
    "nmpc.substeps": ("", "", "integrator steps per shooting interval"),
    "nmpc.solver": ("", "", "QP solver of the NMPC"),
    "nmpc.qpsol": ("", "", "QP solver of the optimal transfer"),
    "nmpc.max_iter": ("", "", "SQP iterations per sample (real-time iteration)"),
    "nmpc.tol": ("", "", "tolerance of the NMPC's QPs"),
    "nmpc.terminal": ("", "", "the NMPC has a terminal cost"),
    "seed": ("", "", "seed of the random scenarios"),
}


def _overlay_caption(scn, controllers, bound: bool) -> str:
    """The caption of an ``overlay_*`` figure: what each column and row shows, the
    panel letters of each controller (row-major, as the figure letters them)."""
    n = len(controllers)
    letter = "abcdefghijklmnopqrstuvwxyz"
    cols = "; ".join(f"({letter[j]}, {letter[n + j]}, {letter[2 * n + j]}) "
                     f"{T.caption_name(c)}" for j, c in enumerate(controllers))
    out = (f"Every controller on the scenario {T.caption_name(scn.name)} "
           f"({scn.description}), one column "
           f"per controller: {cols}. Top row: the tracking error $e_1$; middle: $|e_1|$ "
           "on a log scale; bottom: the control $v$; the axes of a row are shared.")
    d = scn.disturbance
    if d is not None:
        out += (" Shaded grey, in every panel: the interval of the disturbance "
                f"(${d.t_on:g} \\le t < {d.t_off:g}$ s, up to the end of the run).")
    dz = [j for j, c in enumerate(controllers) if c.endswith("-dz")]
    if dz:
        out += (f" In ({letter[2 * n + dz[0]]}) the shaded band is the range of $v$ "
                "over 20 ms: the sampled dead-zone law chatters.")
    if bound:
        out += (" Dotted black, in every panel: the optimal transfer (minimum $J$, open "
                "loop), the bound on every cost; with no terminal cost it leaves the "
                "cycle near the end.")
    return out
