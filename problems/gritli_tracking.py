"""gritli-tracking: LMI tracking of the self-generated limit cycle (Gritli 2017, Sect. 3-5).

* Table 2 analog: Theorem 2 (71a)-(71d), corrected (errata), for eps in Table 2, solved
  with cvxpy and verified a posteriori (every block, Theorem 1's (29a)/(29b), Hurwitz);
  beside each gain the paper's K with its own closed-loop eigenvalues.
* LMI modes (feasibility with margin, feasp, normalised) and the robust variant of
  Appendix 2 (95), linearised like Sect. 4.3 (see workbench/papers/gritli/lmi.py), with the largest
  disturbance bound it certifies.
* The scenarios of Sect. 5 and Remark 6 (Fig. 6-12) with the saturated law (72)-(73),
  the dead zone (22) on and off, random friction and disturbances (seeded), the largest
  recoverable constant disturbance, and the mechanical stops the paper ignores.
* The periodic orbits that hit the stops (workbench/papers/gritli/impacts.py): none on the
  defaults (evidence: runs from random states), and the family of symmetric impacting
  orbits below the reference's amplitude, continued in the stop angle.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from workbench.core import Status, complex_pairs
from workbench.models import gritli
from workbench.models.base import Parameter
from workbench.papers.gritli import impacts as IMP
from workbench.papers.gritli import lmi
from workbench.papers.gritli import reference as paper
from workbench.papers.gritli import tracking as T
from workbench.problem import ProblemResult, ProblemRun
from workbench.report import Column

NAME = "gritli-tracking"
DESCRIPTION = "Gritli 2017 Sect. 4-5: LMI tracking gains (Table 2), robust LMI, Fig. 6-12"
#: The paper this problem reproduces (a key of workbench.papers.REFERENCES).
REFERENCE = "gritli2017"
EPSILONS = (0.1, 0.05, 0.01, 0.005, 0.001, 0.0005)
PARAMETERS = (T.reference_parameters() + gritli.design_parameters()[:1]
              + [gritli.design_parameters()[2],
                 Parameter("t_final", 10.0, "s", "Gritli 2017, Fig. 6-12", "simulated time",
                           lower=0.5, upper=200.0, lower_strict=False),
                 Parameter("friction_bound", 1e-3, "N m s", "Gritli 2017, Sect. 5.2",
                           "bound on delta1, delta2 (random friction, robust LMI)",
                           lower=0.0, upper=1.0)])
DEFAULT_SEED = 2017
#: What the numbers are for on the defaults (captions name overridden inputs instead).
DEFAULTS = "Table 1 values, $k_4 = 27.201$"
SLOWEST = r"slowest $\mathrm{Re}\,\lambda(A + \bar BK)$"
FASTEST = r"fastest $\mathrm{Re}\,\lambda(A + \bar BK)$"


def _max_real(ev, lowest: bool = False) -> float | None:
    """The largest (or, with ``lowest``, the smallest) real part of some eigenvalues;
    None when there are none (a design that failed has no closed loop to report)."""
    ev = np.asarray(ev)
    if not ev.size:
        return None
    return float(ev.real.min() if lowest else ev.real.max())


def main(params=None, *, fast=False, seed=DEFAULT_SEED, progress=None) -> ProblemResult:
    run = ProblemRun(NAME, PARAMETERS, params, fast=fast, seed=seed, progress=progress)
    v = run.values
    values = run.model_values(gritli.closed_loop())
    topts = T.TrackingOptions(t_final=v["t_final"], vmax=v["vmax"], sigma_deg=v["sigma"])
    c = SimpleNamespace(values=values, sigma=v["sigma"], topts=topts)
    _design(run, c)
    _simulate(run, c)
    _check(run, c)
    _tabulate(run, c)
    _draw(run, c)
    _stop_orbits(run, c)
    lmi_solve_s = {f"{e:g}/{m}": d.solve_time for e in EPSILONS
                   for m, d in (("feasible", c.designs[e]), *c.modes[e].items())}
    return run.result(
        {**_summary(c, seed), "stop_orbits": c.stop_orbits},
        params={**values, **{k: v[k] for k in ("sigma", "vmax", "t_final", "friction_bound")}},
        settings={"epsilons": EPSILONS, "tracking": topts.to_dict()},
        conventions={"error_state": "e_bar = (e1, e3, e4) = (q1, p1, p2) errors, (21) corrected",
                     "law": "v = sat(-k2 e2 + K e_bar) = sat(K_hat e), (20), (72), (73)",
                     "gamma_lmi": "2 (sigma - sin sigma), the second gamma of (29b)",
                     "reference": "model (16) from the reference IC of Sect. 3 (theta coordinates)",
                     "deadzone": "(22), norm 2, law sampled at 1/dt when on",
                     "stops": "impact p1 -> -e p1 (e = 0.5), sticking below 0.01 rad/s",
                     "random": "uniform draws held for random_dt = 0.01 s; scenario seed = seed "
                               "+ index"},
        tolerances={"lmi_verify_rel": lmi.LMIOptions().verify_tol, "cvodes_rtol": topts.rtol,
                    "settle_threshold_deg": topts.settle_tol_deg},
        timings={"lmi_solve_s": lmi_solve_s},
        data={"designs": c.designs, "runs": c.runs, "frontier": c.frontier,
              "options": {"tracking": topts, "lmi": lmi.LMIOptions()}},
    )


def _design(run: ProblemRun, c: SimpleNamespace) -> None:
    """Theorem 2's LMI gains for Table 2's epsilons in three modes, a destabilising gain
    for the a-posteriori verification to reject, and the robust LMI (95) with its
    largest certified disturbance bound."""
    values, sigma = c.values, c.sigma
    with run.stage("lmi", "LMI designs (Theorem 2) for Table 2's epsilons"):
        c.designs = {e: lmi.design(values, e, sigma) for e in EPSILONS}
        c.modes = {e: {m: lmi.design(values, e, sigma, options=lmi.LMIOptions(mode=m))
                       for m in ("feasp", "normalized")} for e in EPSILONS}
    # A itself is Hurwitz at k4 = 27.201 (v = -k2 e2 + w removes the k2 coupling that makes
    # the 4-D origin unstable), so K = 0 passes; a destabilising gain must be rejected:
    c.bad_v = lmi.verify(values, 0.1, sigma, {"K": -c.designs[0.1].K})
    # the paper's gains (Table 2) through the same a-posteriori verification
    c.paper_eigs = {e: lmi.verify(values, e, sigma, {"K": paper.PAPER_TABLE2[e]}
                                  ).closed_loop_eigenvalues for e in EPSILONS}

    with run.stage("robust", "robust LMI (95), linearised; largest certified disturbance "
                   "bound"):
        ref = T.run(T.Scenario("reference"), [0, 0, 0], values, options=c.topts)
        fb = run.values["friction_bound"]
        c.bounds = lmi.RobustBounds(d1=fb, d2=fb,
                                    x3=1.1 * float(np.max(np.abs(ref.xr[:, 2]))),
                                    x4=1.1 * float(np.max(np.abs(ref.xr[:, 3]))), rho=0.0)
        c.frontier = {e: lmi.robust_frontier(values, e, sigma, c.bounds, rho_hi=5.0,
                                             tol=0.05 if run.fast else 0.01)
                      for e in (0.1, 0.005)}
        c.rob = c.frontier[0.1]["design"]
        c.too_big = lmi.design(values, 0.005, sigma, robust=lmi.RobustBounds(
            **{**c.bounds.__dict__, "rho": 2 * (c.frontier[0.005]["rho_max"] or 0.1) + 0.5}),
            options=lmi.LMIOptions(mode="normalized"))


def _simulate(run: ProblemRun, c: SimpleNamespace) -> None:
    """The scenarios of Sect. 5 with the LMI gains, the dead zone (22) on, the paper's
    gain, the robust gain, the mechanical stops, and the largest recoverable constant
    disturbance (bisection)."""
    values, topts, designs, seed = c.values, c.topts, c.designs, run.seed
    scns = T.paper_scenarios()
    if run.fast:
        scns = [s for s in scns if s.name not in ("nominal_90deg", "nominal_180deg",
                                                  "disturbance_sin", "disturbance_exp")]
    runs = []
    with run.stage("scenarios"):
        for scn in scns:
            run.say(f"scenario {scn.name}")
            s_seed = T.scenario_seed(seed, scn)
            runs.append(("lmi", T.run(scn, designs[scn.epsilon].K, values, seed=s_seed,
                                      options=topts)))
        run.say("dead zone (22) on")
        for scn in (s for s in scns if s.name in ("nominal_10deg", "friction_const")):
            runs.append(("lmi", T.run(scn, designs[scn.epsilon].K, values,
                                      options=topts.replace(deadzone=True))))
        run.say("the paper's gain (Table 2, eps = 0.1) in the nominal case")
        c.paper_nom = T.run(scns[0], paper.PAPER_TABLE2[0.1], values, options=topts)
        c.paper_nom_dz = T.run(scns[0], paper.PAPER_TABLE2[0.1], values,
                               options=topts.replace(deadzone=True))
        run.say("robust gain under a constant disturbance")
        c.robust_run = T.run(T.Scenario("disturbance_const_robust_gain", epsilon=0.1,
                                        disturbance=T.Disturbance("constant", 0.5)),
                             c.rob.K, values, options=topts)
        run.say("mechanical stops at +-sigma (the paper ignores them)")
        c.stops = [T.run(s, designs[s.epsilon].K, values, options=topts.replace(stops=True))
                   for s in scns if s.name in ("nominal_10deg", "disturbance_const_1.5")]
    with run.stage("rho_search", "largest recoverable constant disturbance (bisection)"):
        c.rho_ours, c.rho_paper = (
            T.largest_recoverable_rho(K, values, options=topts.replace(t_final=12.0),
                                      tol=0.2 if run.fast else 0.05)
            for K in (designs[0.005].K, paper.PAPER_TABLE2[0.005]))
    c.runs = runs
    c.byname = {r.scenario.name + ("_deadzone" if r.options.deadzone else ""): r
                for _, r in runs}
    period = paper.REFERENCE_PERIOD_S
    c.after4 = c.paper_nom.t >= 4 * period
    c.e1p = np.rad2deg(np.abs(c.paper_nom.e[:, 0]))
    c.e1dz = np.rad2deg(np.abs(c.paper_nom_dz.e[:, 0]))


def _check(run: ProblemRun, c: SimpleNamespace) -> None:
    """The LMIs verified a posteriori (and a bad gain rejected), the robust frontier, and
    the paper's and the errata's claims about the runs."""
    for e, d in c.designs.items():
        run.claim(f"eps={e:g}: LMI solution verified a posteriori", d.verified,
                  min(d.relative_margins.values()) if d.relative_margins else None, 0.0,
                  None, d.message)
    norms = [np.linalg.norm(c.designs[e].K) for e in EPSILONS]
    run.claim("gain grows as eps shrinks (Table 2's trend)", np.all(np.diff(norms) > 0),
              norms, kind="paper")
    bad_eig = _max_real(c.bad_v.closed_loop_eigenvalues)
    run.claim("destabilising gain (-K) rejected: A + Bbar K not Hurwitz",
              not c.bad_v.verified and (bad_eig or 0.0) > 0, bad_eig, 0.0)
    run.claim("robust LMI verified against (95) at its largest certified rho",
              c.rob.verified, c.frontier[0.1]["rho_max"])
    run.claim("robust LMI beyond its frontier is rejected (not verified)",
              not c.too_big.verified, c.too_big.status, "rejected", None,
              c.too_big.message[:200])
    e1p, e1dz, after4 = c.e1p, c.e1dz, c.after4
    run.claim("paper's K, no dead zone: |e1| < 0.02 deg after four periods (errata)",
              e1p[after4].max() < 0.02, float(e1p[after4].max()), 0.02, kind="paper")
    run.check("paper's K, no dead zone: final v ~ -0.060 (errata; paper -0.0614)",
              c.paper_nom.v[-1], -0.060, 0.02, note="relative", kind="paper")
    run.claim("dead zone on: |e1| stays at degrees after four periods (errata)",
              e1dz[after4].max() > 1.0, float(e1dz[after4].max()), 1.0, kind="paper")
    period = paper.REFERENCE_PERIOD_S
    m = c.byname["nominal_10deg"].metrics
    run.claim("our K tracks in the nominal case (settles, |v| <= vmax)",
              np.isfinite(m["settle_time_s"]) and m["settle_time_s"] < 5 * period
              and m["peak_abs_v"] <= run.values["vmax"] + 1e-9,
              m["settle_time_s"], 5 * period, kind="paper")
    for nm in ("disturbance_const_0.5", "disturbance_const_1.5", "disturbance_random_5",
               "friction_const", "friction_random"):
        if nm in c.byname:
            settle = c.byname[nm].metrics["settle_time_s"]
            run.claim(f"{nm}: tracking recovered (paper, Sect. 5.2-5.3)",
                      np.isfinite(settle), settle, kind="paper")
    if c.rho_ours["rho_max"] is not None:
        run.check("largest recoverable rho ~ 2 (paper: 'for rho > 2 diverges')",
                  c.rho_ours["rho_max"], 2.0, 0.25,
                  note="the paper gives 'about 2' for its own gain", kind="paper")


def _tabulate(run: ProblemRun, c: SimpleNamespace) -> None:
    """Table 2 with the paper's gains, the LMI modes, the robust LMI, the scenarios, and
    the numbers compared with the paper and the errata."""
    sigma, designs = c.sigma, c.designs
    t2 = run.table("table2", "LMI gains $K$ of (22) for each $\\varepsilon$ of Table 2 "
                   f"($\\sigma = {sigma:g}^\\circ$; {run.inputs(DEFAULTS)}), "
                   "verified a posteriori, beside the paper's $K$",
                   [Column("epsilon", "", ".4g"), Column("K1", "", ".4f"), Column("K2", "", ".4f"),
                    Column("K3", "", ".4f"),
                    Column("slowest eig A+BK", "1/s", ".4g", tex=SLOWEST),
                    Column("fastest eig A+BK", "1/s", ".4g", tex=FASTEST),
                    Column("min rel. margin", "", ".2e"), Column("verified"),
                    Column("paper K1", "", ".4f", tex="paper $K_1$"),
                    Column("paper K2", "", ".4f", tex="paper $K_2$"),
                    Column("paper K3", "", ".4f", tex="paper $K_3$"),
                    Column("paper slowest eig", "1/s", ".4g", tex="paper " + SLOWEST)],
                   notes=("K is not unique: the paper's feasp minimises a margin, cvxpy/Clarabel "
                          "returns another interior point; the trend, not the digits, is the "
                          "target (errata). Table 2's text is garbled (two vectors in the 0.01 "
                          "row, a '0.000' row); they are read in order as 0.01, 0.005, 0.001. "
                          "Solve times are wall times: they are in the manifest (timings_s)."))
    for e in EPSILONS:
        d, ev = designs[e], designs[e].closed_loop_eigenvalues
        t2.add(e, *d.K, _max_real(ev), _max_real(ev, lowest=True),
               min(d.relative_margins.values(), default=None), d.verified,
               *paper.PAPER_TABLE2[e], _max_real(c.paper_eigs[e]))
    mt = run.table("lmi_modes", "The same LMIs in three modes: $K$ depends on the mode",
                   [Column("epsilon", "", ".4g"), Column("mode")]
                   + [Column(f"K{i}", "", ".4g") for i in (1, 2, 3)]
                   + [Column("verified")])
    for e in EPSILONS:
        for m, d in (("feasible", designs[e]), *c.modes[e].items()):
            mt.add(e, m, *d.K, d.verified)
    b = c.bounds
    rt = run.table("robust", "Robust LMI of Appendix 2 against the nominal design: the largest "
                   "certified constant disturbance bound $\\rho$",
                   [Column("epsilon", "", ".4g"), Column("design"),
                    Column("rho certified", tex=r"certified $\rho$"),
                    Column("K1", "", ".4g"), Column("K2", "", ".4g"), Column("K3", "", ".4g"),
                    Column("slowest eig A+BK", "1/s", ".4g", tex=SLOWEST), Column("verified")],
                   notes=(f"Bounds: $|\\delta_i| \\le {b.d1:g}$, "
                          f"$|x_3| < {b.x3:.4g}$, $|x_4| < {b.x4:.4g}$ (1.1 times "
                          "the reference cycle). The nominal Theorem 2 certifies nothing "
                          "about disturbances ($\\rho = 0$)."))
    for e, f in c.frontier.items():
        for name, d, rho in (("nominal (71)", designs[e], 0.0),
                             ("robust (95)", f["design"], f["rho_max"])):
            rt.add(e, name, rho, *d.K, _max_real(d.closed_loop_eigenvalues), d.verified)
    _tabulate_runs(run, c)


def _tabulate_runs(run: ProblemRun, c: SimpleNamespace) -> None:
    """The scenarios table and the comparison with the paper and the errata."""
    st = run.table("scenarios", "Tracking scenarios of Sect. 5 "
                   f"({run.inputs(DEFAULTS)}; LMI gain: $\\varepsilon = 0.1$ "
                   "nominal, 0.005 otherwise; $v$ saturated at $v_{\\max}$ = "
                   f"{run.values['vmax']:g} N m)",
                   [Column("scenario"), Column("dead zone"), Column("stops"),
                    Column("settle time", "s", ".3f"),
                    Column("max |e1| after", "deg", ".4f", tex=r"$\max|e_1|$ after"),
                    Column("max |e4| after", "N m s", ".3g", tex=r"$\max|e_4|$ after"),
                    Column("max |dq2 error| after", "rad/s", ".3g",
                           tex=r"$\max|\dot q_2 - \dot q_2^r|$ after"),
                    Column("peak |v|", "N m", ".3f", tex=r"peak $|v|$"),
                    Column("final v", "N m", ".4f", tex="final $v$"),
                    Column("saturated", "fraction", ".3f"), Column("seed"), Column("status")],
                   notes=("Settle time: $|e_1| < 0.1^\\circ$ from then on (--: not recovered "
                          "within $t_{\\mathrm{final}}$). $e_4$ is the wheel-momentum error; "
                          "$\\dot q_2 - \\dot q_2^r = e_4 / I_2$ is the wheel-speed error "
                          "the paper plots. With the dead zone (22) the law is evaluated at "
                          "1 kHz (the discontinuity makes a continuous-time integration "
                          "chatter)."))
    I2 = c.values["I2"]
    for r in _all_runs(c):
        m = r.metrics
        dq2 = m["max_abs_e4_after"] / I2 if np.isfinite(m["max_abs_e4_after"]) else None
        st.add(r.scenario.name, r.options.deadzone, r.options.stops, m["settle_time_s"],
               m["max_abs_e1_deg_after"], m["max_abs_e4_after"], dq2, m["peak_abs_v"],
               m["final_v"], m["saturated_fraction"], r.seed, r.status)
    e1p, e1dz, after4 = c.e1p, c.e1dz, c.after4
    pt = run.table("paper_checks", "Against the paper and the errata (the paper's own gain; "
                   f"{run.inputs(DEFAULTS)})",
                   [Column("quantity"), Column("workbench", "", ".4g", uniform=False),
                    Column("paper", "", ".4g", uniform=False), Column("note")])
    pt.add("final $v$, nominal, paper's $K$, no dead zone [N m]", float(c.paper_nom.v[-1]),
           -0.0614, "errata: -0.060 (paper prints -0.0614)")
    pt.add(r"$\max|e_1|$ after 4 periods, no dead zone [deg]", float(e1p[after4].max()),
           0.02, "errata: below 0.02 deg within four periods")
    pt.add(r"$\max|e_1|$ after 4 periods, dead zone on [deg]", float(e1dz[after4].max()),
           None, "errata: several degrees (the dead zone admits $e_1$ up to 0.1 rad)")
    pt.add(r"largest recoverable $\rho$, our $K$", c.rho_ours["rho_max"], 2.0,
           "paper: 'for $\\rho > 2$ the motion diverges'")
    pt.add(r"largest recoverable $\rho$, paper's $K$ (0.005 row)", c.rho_paper["rho_max"],
           2.0, "")
    fr = c.byname.get("friction_const")
    if fr is not None:
        tail = fr.t >= fr.t[-1] - 2.0
        pt.add(r"$\max|e_1|$ in the last 2 s, friction $10^{-3}$ [deg]",
               float(np.rad2deg(np.abs(fr.e[tail, 0]).max())), 0.04,
               "paper's gain differs; Fig. 10: $|e_1| < 0.04^\\circ$")
        pt.add(r"$\max|\dot q_2 - \dot q_2^r|$ in the last 2 s, friction $10^{-3}$ [rad/s]",
               float(np.abs(fr.e[tail, 3]).max() / I2), 2.0,
               "Fig. 10 plots it below 2 rad/s")
    stop_msg = "; ".join(f"{r.scenario.name}: {r.status} ({r.message})" for r in c.stops)
    pt.add("mechanical stops enforced", None, None, stop_msg[:300])


def _all_runs(c: SimpleNamespace) -> list:
    """Every tracking run in the order of the scenarios table."""
    return [r for _, r in c.runs] + [c.robust_run] + c.stops


def _summary(c: SimpleNamespace, seed) -> dict:
    """The headline numbers (``summary.json``)."""
    lmi_rows = [{"epsilon": e, "K": d.K,
                 "closed_loop_eigenvalues": complex_pairs(d.closed_loop_eigenvalues),
                 "verified": d.verified, "margin": min(d.margins.values(), default=None),
                 "relative_margin": min(d.relative_margins.values(), default=None),
                 "paper_K": paper.PAPER_TABLE2[e],
                 "paper_closed_loop_eigenvalues": complex_pairs(c.paper_eigs[e])}
                for e, d in c.designs.items()]
    robust_rows = [{"epsilon": e, "rho_max": f["rho_max"], "K": f["design"].K,
                    "verified": f["design"].verified, "bounds": c.bounds.__dict__}
                   for e, f in c.frontier.items()]
    keys = ("settle_time_s", "max_abs_e1_deg_after", "max_abs_e4_after", "peak_abs_v",
            "final_v", "saturated_fraction", "iae", "ise", "energy", "recovery_s", "impacts")
    scen_rows = [{"name": r.scenario.name, "deadzone": r.options.deadzone,
                  "stops": r.options.stops, "seed": r.seed, "status": r.status,
                  "message": r.message, **{k: r.metrics[k] for k in keys},
                  "gain": "robust" if r is c.robust_run else "lmi",
                  "description": r.scenario.description} for r in _all_runs(c)]
    e1p, after4 = c.e1p, c.after4
    return {"lmi": lmi_rows, "scenarios": scen_rows, "robust": robust_rows,
            "rho_search": {"ours": c.rho_ours, "paper_K": c.rho_paper},
            "paper_gain_nominal": {"final_v": float(c.paper_nom.v[-1]),
                                   "max_e1_deg_after_4_periods": float(e1p[after4].max()),
                                   "deadzone_max_e1_deg_after_4_periods":
                                       float(c.e1dz[after4].max())},
            "seed": seed}


def _disturbance_phrase(r) -> str:
    """A run's disturbance $\\zeta$ in words and math, from the run's own scenario and
    options (a caption in LaTeX and in the notation of the report)."""
    d = r.scenario.disturbance
    on = f"for ${d.t_on:g} \\le t < {d.t_off:g}$ s"
    if d.kind == "constant":
        return f"the constant disturbance $\\zeta = {d.rho:g}$ N m {on}"
    if d.kind == "random":
        return (f"the random disturbance $\\zeta = {d.rho:g}\\,(2U - 1)$ N m {on}, $U$ "
                f"uniform on $[0, 1]$ and redrawn every {r.options.random_dt:g} s")
    if d.kind == "sin":
        return f"the disturbance $\\zeta = {d.rho:g} \\sin({d.omega:g} t)$ N m {on}"
    return (f"the disturbance $\\zeta = {d.rho:g}\\, e^{{-{d.lam:g}(t - {d.t_on:g})}}$ "
            f"N m {on}")


def _draw(run: ProblemRun, c: SimpleNamespace) -> None:
    """Fig. 6-12 of the paper, the dead zone on and off, and the mechanical stops, each
    with its caption."""
    byname, paper_nom, stops = c.byname, c.paper_nom, c.stops
    values, I2 = c.values, c.values["I2"]
    ref = "the reference cycle (16) at $k_4 = 27.201$"
    if "nominal_10deg" in byname:
        run.figure("fig6_nominal_10deg", lambda: _states_fig(byname["nominal_10deg"], values),
                   f"Tracking {ref} from $(10^\\circ, 0, 0, 0)$ with the LMI gain (Fig. 6): "
                   "states and the pendulum's phase plane.")
        run.figure("fig7_control",
                   lambda: _control_fig([("our $K$", byname["nominal_10deg"]),
                                         ("paper's $K$", paper_nom)]),
                   "The tracking law $v$ in the nominal run (Fig. 7) with our LMI gain and "
                   "the paper's, (b) its first 0.3 s.")
    if "nominal_0deg" in byname:
        run.figure("fig8_nominal_0deg", lambda: _states_fig(byname["nominal_0deg"], values),
                   f"Tracking {ref} from the upright equilibrium $(0, 0, 0, 0)$ (Fig. 8).")
    for nm, f, ic in (("nominal_90deg", "fig9_nominal_90deg", "90"),
                      ("nominal_180deg", "fig9_nominal_180deg", "180")):
        if nm in byname:
            run.figure(f, lambda nm=nm: _states_fig(byname[nm], values),
                       f"Tracking {ref} from $\\theta_1(0) = {ic}^\\circ$ (Fig. 9).")
    fr = [(n, byname[n]) for n in ("friction_const", "friction_random")   # display names
          if n in byname]
    if fr:
        run.figure("fig10_friction", lambda: _errors_fig(fr, I2),
                   "Tracking errors and control under uncertain friction (Fig. 10), constant "
                   "and random.")
    for nm, f in (("disturbance_const_0.5", "fig11_disturbance_0.5"),
                  ("disturbance_const_1.5", "fig11_disturbance_1.5"),
                  ("disturbance_random_5", "fig12_disturbance_random")):
        if nm in byname:
            run.figure(f, lambda nm=nm: _states_fig(byname[nm], values),
                       f"Tracking {ref} under {_disturbance_phrase(byname[nm])} "
                       f"({'Fig. 12' if 'random' in nm else 'Fig. 11'}).")
    dz = [("paper's $K$, no dead zone", paper_nom),
          ("paper's $K$, dead zone (22)", c.paper_nom_dz)] + (
        [("our $K$, dead zone (22)", byname["nominal_10deg_deadzone"])]
        if "nominal_10deg_deadzone" in byname else [])
    run.figure("deadzone_on_off", lambda: _errors_fig(dz, I2),
               "The dead zone (22) on and off, nominal run from $(10^\\circ, 0, 0, 0)$: with "
               "it the error stays inside the dead zone instead of converging.")
    if stops:
        run.figure("stops", lambda: _stops_fig(stops, values), _stops_caption(stops, values))


def _states_fig(r, values):
    """The states against the reference and the pendulum's phase plane of one run."""
    from workbench.plotting import PALETTE, figure

    deg = np.rad2deg
    fig, ax = figure(2, 2, "page", 4.0)
    th = gritli.x_to_theta(r.x.T, values)
    thr = gritli.x_to_theta(r.xr.T, values)
    panels = ((deg(th[0]), deg(thr[0]), r"$\theta_1$ [deg]"),
              (th[2], thr[2], r"$\dot\theta_1$ [rad/s]"),
              (th[3], thr[3], r"$\dot\theta_2$ [rad/s]"))
    for a, (y, yr, lab) in zip(ax.ravel()[:3], panels, strict=True):
        # the response wide and light, the reference thin and dashed on top of it
        a.plot(r.t, y, color=PALETTE[5], lw=2.0, ls="-", label="IWIP")
        a.plot(r.t, yr, color=PALETTE[6], lw=0.8, ls="--", label="reference (on top)")
        a.set_xlabel("$t$ [s]")
        a.set_ylabel(lab)
    ax[1, 1].plot(deg(th[0]), th[2], color=PALETTE[5], lw=2.0, ls="-", label="IWIP")
    ax[1, 1].plot(deg(thr[0]), thr[2], color=PALETTE[6], lw=0.8, ls="--",
                  label="reference (on top)")
    ax[1, 1].set_xlabel(r"$\theta_1$ [deg]")
    ax[1, 1].set_ylabel(r"$\dot\theta_1$ [rad/s]")
    ax[1, 1].legend(loc="upper right", fontsize=6)
    fig.legend(*ax[0, 0].get_legend_handles_labels(), loc="outside lower center",
               ncols=2)
    return fig


def _control_fig(runs):
    """The tracking law v of labelled runs: the whole run and its first 0.3 s."""
    from workbench.plotting import figure

    fig, ax = figure(1, 2, "page", 2.3)
    for lab, r in runs:
        for a in ax[0]:
            a.plot(r.t, r.v, label=lab)
    ax[0, 1].set_xlim(0, 0.3)
    for a, title in zip(ax[0], ("(a) the whole run", "(b) the first 0.3 s"),
                        strict=True):
        a.set_xlabel("$t$ [s]")
        a.set_ylabel("$v$ [N m]")
        a.set_title(title)
    ax[0, 0].legend(loc="upper right")
    return fig


def _errors_fig(runs, I2):
    """Tracking errors e1, the wheel-speed error and v of labelled runs (runs that end
    early are drawn by :func:`_stops_fig`, which says why)."""
    from workbench.plotting import figure

    deg = np.rad2deg
    wheel = r"$\dot q_2 - \dot q_2^r = e_4/I_2$ [rad/s]"
    fig, ax = figure(1, 3, "page", 2.3)
    for (lab, r), lw in zip(runs, (1.8, 1.1, 0.7), strict=False):
        for a, y in zip(ax[0], (deg(r.e[:, 0]), r.e[:, 3] / I2, r.v), strict=True):
            a.plot(r.t, y, lw=lw, label=lab)
    for a, yl in zip(ax[0], ("$e_1$ [deg]", wheel, "$v$ [N m]"), strict=True):
        a.set_xlabel("$t$ [s]")
        a.set_ylabel(yl)
    fig.legend(*ax[0, 2].get_legend_handles_labels(), loc="outside lower center",
               ncols=min(4, len(runs)))
    return fig


def _stop_facts(r, values) -> dict:
    """What happened at the stops in one run, from its events (impact, sticking, the
    terminal wheel-speed event) and its states."""
    o = r.options
    impacts = [ev for ev in r.events if ev[1] == "impact"]
    ok = np.isfinite(r.x).all(axis=1)
    th = gritli.x_to_theta(r.x[ok].T, values)
    end = next((ev for ev in r.events if ev[1] == "wheel_runaway"), None)
    stuck = next((ev for ev in impacts if ev[3][8] != 0), None)
    te = r.t[ok][-1]
    during = (r.t[ok] >= stuck[0]) if stuck is not None else np.zeros(ok.sum(), bool)
    return {"impacts": [ev[0] for ev in impacts],
            "side": np.sign(impacts[0][2][0]) if impacts else 0.0,
            "stuck": stuck[0] if stuck is not None else None,
            "end": end[0] if end is not None else (None if ok.all() else te),
            "t_last": te, "th1": np.rad2deg(th[0]), "th2dot": th[3],
            "v_at_bound": (float(np.mean(np.abs(r.v[ok][during]) >= o.vmax * (1 - 1e-9)))
                           if during.any() else None)}


def _stops_caption(stops, values) -> str:
    """The caption of ``stops``: the stop model and, for each run, why its curve ends
    where it ends (its impacts, sticking and terminal event, from the run's data)."""
    o = stops[0].options
    facts = [_stop_facts(r, values) for r in stops]
    ended = any(f["end"] is not None for f in facts)
    zoom = any(f["impacts"] for f in facts) or ended
    parts = [f"Mechanical stops at $\\theta_1 = \\pm{o.sigma_deg:g}^\\circ$ enforced (the "
             f"paper ignores them): an impact maps $p_1 \\to -{o.restitution:g}\\,p_1$, "
             f"below a rebound speed of {o.stick_speed:g} rad/s the pendulum sticks, and a "
             f"run ends{' (cross)' if ended else ''} when $|\\dot\\theta_2|$ reaches "
             f"{o.wheel_speed_limit:g} rad/s."
             + (" Left: the whole run; right: the interval of the impacts." if zoom else "")]
    for r, f in zip(stops, facts, strict=True):
        scn = r.scenario
        s = f"{T.caption_name(scn.name)} (gain of $\\varepsilon = {scn.epsilon:g}$): "
        if abs(scn.theta0[0]) >= o.sigma_deg:
            s += f"it starts on the stop at {scn.theta0[0]:g}$^\\circ$ and leaves it; "
        if not f["impacts"]:
            s += (f"no impact ($\\theta_1$ from {f['th1'].min():.3g} to "
                  f"{f['th1'].max():.3g}$^\\circ$)")
        else:
            n = len(f["impacts"])
            s += (f"it hits the stop at {f['side'] * o.sigma_deg:g}$^\\circ$ at "
                  f"$t = {f['impacts'][0]:.3f}$ s, {n} impact{'s' if n > 1 else ''} "
                  f"within {1e3 * (f['impacts'][-1] - f['impacts'][0]):.2g} ms")
            if f["stuck"] is not None:
                s += ", then sticks"
                if f["v_at_bound"] is not None:
                    s += (f" ($v$ at its bound {o.vmax:g} N m for "
                          f"{100 * f['v_at_bound']:.0f} per cent of the time stuck)")
        if f["end"] is None:
            s += f"; it runs to $t = {r.t[-1]:g}$ s."
        elif r.status == Status.TERMINATED:
            s += (f"; pressed on the stop, the wheel speeds up to {o.wheel_speed_limit:g} "
                  f"rad/s at $t = {f['end']:.3f}$ s, where the run ends")
            d = scn.disturbance
            if d is not None and f["end"] < d.t_on:
                s += (f", before its disturbance starts at $t = {d.t_on:g}$ s (until then "
                      "this run differs from a nominal one only in its gain")
                s += ")." if scn.delta1 == 0 and scn.delta2 == 0 else ", and its friction)."
            else:
                s += "."
        else:
            s += f"; the run ends at $t = {f['end']:.3f}$ s ({r.status})."
        parts.append(s)
    return " ".join(parts)


def _stops_fig(stops, values):
    """theta1 against the stops and the reference, the wheel speed against its limit and
    v, for the whole run (left) and the interval of the impacts (right); impacts and the
    end of a run that ended are marked."""
    from workbench.plotting import PALETTE, figure

    o = stops[0].options
    facts = [_stop_facts(r, values) for r in stops]
    times = [t for f in facts for t in f["impacts"] + ([f["end"]] if f["end"] else [])]
    ncol = 2 if times else 1
    fig, ax = figure(3, ncol, "page", 4.6, sharex="col")
    if times:
        t0, t1 = min(times), max(times)
        pad = max(0.3 * (t1 - t0), 0.01)
        ax[0, 1].set_xlim(t0 - pad, t1 + 0.5 * pad)
    ref = stops[0]
    thr = np.rad2deg(gritli.x_to_theta(ref.xr.T, values)[0])
    for j in range(ncol):
        a1, a2, a3 = ax[:, j]
        okr = np.isfinite(thr)
        a1.plot(ref.t[okr], thr[okr], color="0.45", lw=0.7, ls=(0, (1, 1.5)),
                label="reference $\\theta_1^r$")
        for sgn in (1, -1):
            a1.axhline(sgn * o.sigma_deg, color="k", lw=0.6,
                       label="stops $\\pm\\sigma$" if sgn > 0 else None)
            a2.axhline(sgn * o.wheel_speed_limit, color="k", lw=0.6, ls=(0, (4, 2)),
                       label="wheel-speed limit" if sgn > 0 else None)
        for k, (r, f) in enumerate(zip(stops, facts, strict=True)):
            ok = np.isfinite(r.x).all(axis=1)
            kw = dict(color=PALETTE[k], ls=("-", "--", "-.")[k % 3], lw=1.4 - 0.4 * k)
            t = r.t[ok]
            for a, y in ((a1, f["th1"]), (a2, f["th2dot"]), (a3, r.v[ok])):
                a.plot(t, y, label=f"{r.scenario.name} (stops)", **kw)
                if f["end"] is not None:
                    a.plot(t[-1], y[-1], "X", color="k", ms=6, mec="k", mew=0.5,
                           ls="none", label="run ended", zorder=5)     # black: one meaning
            if f["impacts"]:
                a1.plot(f["impacts"], [f["side"] * o.sigma_deg] * len(f["impacts"]), "o",
                        ms=4, color="k", mfc="white", mec="k", ls="none", zorder=6,
                        label="impacts")
            d = r.scenario.disturbance
            if d is not None and j == 0:
                for a in (a1, a2, a3):
                    a.axvspan(d.t_on, min(d.t_off, r.t[-1]), color="0.85", lw=0, zorder=0,
                              label=f"disturbance window, {d.t_on:g} to {d.t_off:g} s")
        if j == 1:          # the zoom: theta1 near the stop that was hit
            lo, hi = ax[0, 1].get_xlim()
            ys = [f["th1"][(r.t[:f["th1"].size] >= lo) & (r.t[:f["th1"].size] <= hi)]
                  for r, f in zip(stops, facts, strict=True)]
            ys = np.concatenate([y for y in ys if y.size])
            span = max(np.ptp(ys), 0.5)
            a1.set_ylim(ys.min() - 0.25 * span, ys.max() + 0.25 * span)
        a1.set_ylabel("$\\theta_1$ [deg]")
        a2.set_ylabel("$\\dot\\theta_2$ [rad/s]")
        a3.set_ylabel("$v$ [N m]")
        a3.set_xlabel("$t$ [s]")
    h, lab = [], []
    for a in ax[:, 0].tolist() + ([ax[0, 1]] if ncol > 1 else []):
        for hh, ll in zip(*a.get_legend_handles_labels(), strict=True):
            if ll not in lab:
                h.append(hh)
                lab.append(ll)
    order = sorted(range(len(lab)), key=lambda i: "(stops)" not in lab[i])   # runs first
    fig.legend([h[i] for i in order], [lab[i] for i in order], loc="outside lower center",
               ncols=3)
    return fig


#: What the headline numbers of ``summary.json`` are, (symbol, unit, meaning) per key
#: (``workbench.notation.HEADLINES``: paths, ``[field=value]`` list entries, ``*``): the
#: report shows them so.  Read without importing the script, as ``NAME``.
HEADLINES = {
    "paper_gain_nominal.final_v": ("v", "N m", "tracking control at the end of the "
                                   "nominal run with the paper's gain"),
    "paper_gain_nominal.max_e1_deg_after_4_periods": (
        "|e_1|^{\\max}", "deg", "largest tracking error after four periods, paper's gain"),
    "paper_gain_nominal.deadzone_max_e1_deg_after_4_periods": (
        "|e_1|^{\\max}", "deg", "the same with the dead zone in the loop"),
    "rho_search.ours.rho_max": ("\\rho^{\\max}", "", "largest uncertainty the robust gain "
                                "recovers from (bisection)"),
    "rho_search.paper_K.rho_max": ("\\rho^{\\max}", "", "largest uncertainty the paper's "
                                   "gain recovers from (bisection)"),
    "seed": ("", "", "seed of the random scenarios"),
    "stop_orbits.reference_max_theta1_deg": (
        "\\theta_1^{\\max}", "deg", "largest pendulum angle of the reference cycle (16): "
        "a periodic orbit hits the stops only where they are closer"),
    "stop_orbits.reference_period": ("T", "s", "period of the reference cycle (16)"),
    "stop_orbits.status": ("", "", "status of the branch of impacting orbits in the stop "
                           "angle"),
    "stop_orbits.message": ("", "", "how that branch ended"),
}


def _stop_orbits(run: ProblemRun, c: SimpleNamespace) -> None:
    """The periodic orbits that hit the stops: none on the defaults (runs from random
    states with the stops), the impacting family in the stop angle below the reference's
    amplitude (hybrid collocation), each orbit re-simulated; table, checks, figure."""
    K, values, sig = c.designs[0.1].K, c.values, run.values["sigma"]
    with run.stage("stop_orbits", "periodic orbits that hit the stops (hybrid)"):
        ev = IMP.defaults_evidence(values, K, n_runs=2 if run.fast else 8, seed=run.seed,
                                   t_final=4.0 if run.fast else 6.0,
                                   options=c.topts.replace(sigma_deg=sig))
        b = IMP.impact_branch(values, K, vmax=run.values["vmax"], options=IMP.ImpactOptions(
            directions=(-1,) if run.fast else (-1, 1), max_time=60.0))
    amp, rows = b.amplitude_deg, b.rows
    run.claim(f"no periodic orbit hits the stops at sigma = {sig:g} deg: reference "
              "max theta1 below sigma, no impact in the last 2 s of any run",
              amp < sig and ev["late_impacts"] == 0, ev["late_impacts"], 0, None,
              f"{len(ev['runs'])} runs, {ev['impacts']} impacts in their transients")
    inner = [r for r in rows if r["special"] not in IMP.ENDS]
    run.claim("impacting orbits re-simulated (2 periods, |mu| < 100): impact times and "
              "period to 1e-8", b.status == "success" and all(
                  r["same_sequence"] and r["impact_time_error"] < 1e-8
                  and r["period_error"] < 1e-8 for r in inner if r["mu_max"] < 100),
              max((r["impact_time_error"] for r in inner if r["mu_max"] < 100),
                  default=None), 1e-8, None, b.message[:300])
    run.claim("impacting orbits: saturation (73) inactive, rebound above the sticking "
              "speed, all unstable", all(not r["saturated"] and not r["sticks"]
                                         and not r["stable"] for r in inner),
              len(inner), note="interior rows (without the two ends)")
    end = [e for e in b.ends if e["kind"] == "TRANSVERSAL"]
    if end:
        # the located end still has an impact speed of about 5e-5 rad/s (the location
        # resolves no further at |mu| ~ 1e8); the speed falls by about 0.66 rad/s per deg of
        # sigma_s there, so the end sits ~7e-5 deg below the reference's max theta1
        run.check("family ends at the grazing of the reference cycle (sigma_s = max "
                  "theta1 of (16))", end[0]["sigma_s_deg"], amp, 2e-4, "deg",
                  relative=False)
    c.stop_orbits = {"reference_max_theta1_deg": amp, "reference_period": b.period,
                     "defaults_runs": ev["runs"], "rows": rows, "ends": b.ends,
                     "status": b.status, "message": b.message}
    t = run.table("stop_orbits", "Periodic orbits hitting the stops $\\pm\\sigma_s$ "
                  "(restitution 0.5, LMI gain $\\varepsilon = 0.1$; "
                  f"{run.inputs(DEFAULTS)}): one impact on each stop per reference period",
                  [Column("sigma_s", "deg", ".5f", tex=r"$\sigma_s$"),
                   Column("period", "s", ".8f"),
                   Column("impact speed", "rad/s", ".4g", tex=r"impact $|\dot\theta_1|$"),
                   Column("max |mu|", "", ".4g", tex=r"$\max|\mu|$"),
                   Column("peak |v|", "N m", ".3f", tex=r"peak $|v|$"),
                   Column("impact time error", "s", ".1e"), Column("end")],
                  notes=(f"No such orbit at $\\sigma = {sig:g}^\\circ$: the reference "
                         f"cycle reaches {amp:.5f} deg. Below that the family lives between "
                         "an interior grazing (GRAZING: after an impact the pendulum touches "
                         "the same stop again; below, it chatters) and the grazing of the "
                         "reference (TRANSVERSAL: impact speed 0). Impact time error: "
                         "event-driven re-simulation over 2 periods (the orbits are "
                         "unstable: it grows like $|\\mu|^2$; -- where the run left the "
                         "sequence)."))
    for r in rows:
        err = r["impact_time_error"] if np.isfinite(r["impact_time_error"]) else None
        t.add(r["sigma_s_deg"], r["period"], r["impact_speed"], r["mu_max"], r["peak_v"],
              err, r["special"])
    if len(rows) > 1:
        run.figure("stop_orbits", lambda: _stop_orbits_fig(b),
                   "Periodic orbits of the tracking loop hitting the stops $\\pm\\sigma_s$: "
                   "(a) impact speed, (b) largest multiplier modulus against the stop "
                   "angle (the family ends at an interior grazing and, at the dotted line "
                   "$\\sigma_s = \\max\\theta_1$ of the reference, at its grazing), "
                   "(c) orbits near the upper "
                   "stop in the pendulum's phase plane: the rebound "
                   "$\\dot\\theta_1 \\to -0.5\\,\\dot\\theta_1$ at $\\theta_1 = "
                   "\\sigma_s$, and the reference cycle.")


def _stop_orbits_fig(b):
    """Impact speed and max |mu| along the impacting family, and orbits near the upper
    stop in the pendulum's phase plane with the reference cycle."""
    from workbench.plotting import PALETTE, figure

    fig, ax = figure(1, 3, "page", 2.3)
    s = np.array([r["sigma_s_deg"] for r in b.rows])
    mu = np.array([r["mu_max"] for r in b.rows])
    for a, y, lab in ((ax[0, 0], [r["impact_speed"] for r in b.rows],
                       r"impact $|\dot\theta_1|$ (rad/s)"), (ax[0, 1], mu, r"$\max|\mu|$")):
        a.plot(s, y, marker="o", ms=3, color=PALETTE[0])
        a.axvline(b.amplitude_deg, color="k", lw=0.6, ls=":")
        a.set_xlabel(r"$\sigma_s$ (deg)")
        a.set_ylabel(lab)
    if mu.max() > 20 * mu.min():
        ax[0, 1].set_yscale("log")
    picks = sorted({0, len(b.orbits) // 2, max(len(b.orbits) - 2, 0)})
    I = b.inertia
    for k, ls in zip(picks, ("-", "--", "-."), strict=False):
        _t, X = b.orbits[k].states()
        ax[0, 2].plot(np.rad2deg(X[:, 0]), X[:, 2] / I, ls=ls, lw=1.0,
                      label=f"$\\sigma_s$ = {b.rows[k]['sigma_s_deg']:.3f} deg")
    ax[0, 2].plot(np.rad2deg(X[:, 4]), X[:, 6] / I, color="k", lw=0.6, ls=":",
                  label="reference (16)")
    ax[0, 2].set_xlim(min(s) - 1.0, b.amplitude_deg + 0.3)
    ax[0, 2].set_ylim(-1.0, 1.0)
    ax[0, 2].set_xlabel(r"$\theta_1$ (deg)")
    ax[0, 2].set_ylabel(r"$\dot\theta_1$ (rad/s)")
    fig.legend(*ax[0, 2].get_legend_handles_labels(), loc="outside lower center",
               ncols=len(picks) + 1)
    return fig
