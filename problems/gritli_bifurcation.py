"""gritli-bifurcation: the self-generated limit cycle of Gritli et al. 2017, Fig. 3-5.

* Fig. 3: the cycle branch born at the supercritical Hopf point k4,2 ~ 27.198, continued
  by pseudo-arclength (collocation, multipliers at every point) up to k4 = 30, with the
  equilibrium branch and its Hopf points (located by a test function).
* Fig. 4: the cycles at k4 = 27.201, 27.21, 27.22, 27.25 (pendulum and wheel).
* Fig. 5: the simulation from theta1(0) = -10 deg against the reference, first and last
  seconds of 500 s, with the time constant -T / ln|mu| of the slowest Floquet multiplier
  beside the convergence observed in the simulation.
* Table: period and max theta1 by collocation and by Poincare shooting (11), the
  simulation route, and the paper's values, with the gaps explained (errata README).

Each stage (timed in the manifest's ``timings_s``) has a budget of ``stage_time`` CPU
seconds (:class:`workbench.problem.Stage`), passed down to the continuations' and the
shooting's own wall-time limits; a stage that hits it keeps what it computed and the run
ends in ``time_limit``, naming the stage and what was cut.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

import workbench as wb
from workbench import Column, Parameter, complex_pairs, setting
from workbench.models import gritli
from workbench.problem import (
    Check,
    ProblemResult,
    ProblemRun,
    Stage,
    Stop,
    close,
    inputs_phrase,
    new_table,
    paper_check,
    paper_close,
    standard_checks_message,
)

NAME = "gritli-bifurcation"
DESCRIPTION = "Gritli 2017 Fig. 3-5: limit-cycle branch in k4 by collocation, shooting, Floquet"
#: The paper this problem reproduces (a key of workbench.papers.REFERENCES).
REFERENCE = "gritli2017"
CYCLE_K4 = (27.201, 27.21, 27.22, 27.25)
#: User point on the asymmetric branch beyond the BPC.
ASYM_K4 = (30.0,)
PAPER = {27.201: {"period": 0.5900, "theta1_max_deg": 9.0},      # Sect. 2.4 "about"
         27.25: {"period": 0.5989, "theta1_max_deg": 30.0}}
#: Independent reference values from docs/papers.md (Newton shooting, Table 1).
ERRATA = {27.201: {"period": 0.58999, "theta1_max_deg": 7.24},
          27.25: {"period": 0.59832, "theta1_max_deg": 30.73, "period_I04373": 0.59888}}
PARAMETERS = gritli.physical_parameters() + gritli.gain_parameters() + [
    Parameter("k4_end", 30.0, "1/s", "Gritli 2017, Fig. 3", "end of the cycle branch",
              lower=0.0, upper=200.0),
    setting("ntst", 40, "-", "workbench", "mesh intervals (branch and table orbits)",
            4, 400, kind="int"),
    setting("degree", 4, "-", "workbench", "collocation degree", 1, 7, kind="int"),
    setting("adapt_every", 5, "-", "workbench",
            "mesh adaptation every N branch steps (0: never)", 0, 1000, kind="int"),
    Parameter("t_fig5", 500.0, "s", "Gritli 2017, Fig. 5", "length of the Fig. 5 simulation",
              lower=10.0, upper=5000.0, lower_strict=False),
    setting("t_transient", 100.0, "s", "workbench",
            "transient of the simulation-based diagram (the paper's route)", 1.0, 5000.0),
    Parameter("paper_I", gritli.PAPER["I_reproducing"], "kg m^2",
              "docs/papers.md (errata)", "inertia I that reproduces the paper", lower=0.0),
    setting("stage_time", 600.0, "s", "workbench",
            "time budget of each stage, CPU seconds of the run (the wall time on an idle "
            "machine; fast mode: 60 s); a stage that hits it keeps what it computed and "
            "the run ends with status time_limit", 1.0, 86400.0),
]
#: k4 is the continuation parameter: an override of it has no meaning here.
#: Every continuation of this problem measures k4 (and k3) in its own unit: the setting
#: its published numbers were computed with (the toolkit's default scales the parameter
#: of a range wider than 20 units, ContinuationOptions.scale; k4 runs over (0.05, 30)).
OWN_UNITS = {"param_scale": 1.0}

SWEPT = {"k4": "k4_end (the branch runs from the Hopf point to k4_end)"}
#: Width in k4 of the zoom on the Hopf point (Fig. 3(b)).
NEAR_HOPF = 0.062
#: What the numbers are for on the defaults; the model inputs a caption names if set.
DEFAULTS = "Table 1 values, Appendix 1.2 gains"
MODEL_NAMES = tuple(p.name for p in gritli.physical_parameters() + gritli.gain_parameters())
DEFAULT_SEED = 0
#: Fast mode's shorter simulations and stage budgets, used unless the user sets them.
FAST = {"t_fig5": 150.0, "t_transient": 30.0, "stage_time": 60.0}
SECTION = wb.Section((0.0, 0.0, 1.0, 0.0), 0.0, -1)   # (11): x3 = p1 = 0, x3' < 0
SHOOT = wb.ShootingOptions(tol=3e-13, integrator_tol=1e-14)
#: Largest norm of the monodromy matrix for which a point is re-checked by single
#: shooting.  The Newton matrix of shooting is M - I: an orbit that passes close to a
#: saddle (the hanging position, or a homoclinic orbit) has |M| far above its largest
#: multiplier, and Newton from the collocated orbit no longer converges (it drifts to
#: the hanging equilibrium).  On the defaults |M| <= 3.2e3; at k3 = 30, shooting
#: converges (in up to 20 steps) for |M| <= 2.1e4 and fails for |M| >= 1e6.
SHOOT_NORM_MAX = 1e5


#: theta1's extremes over a cycle in degrees, from a branch row's q1_max and q1_min (the
#: rows and special points of the summary's branches and curves)
DEGREES = {"theta1_max_deg": lambda r: float(np.rad2deg(r["q1_max"])),
           "theta1_min_deg": lambda r: float(np.rad2deg(r["q1_min"]))}


def _theta1_max_deg(x) -> float:
    return float(np.rad2deg(np.max(x[:, 0])))


def main(params=None, *, fast=False, seed=DEFAULT_SEED, progress=None) -> ProblemResult:
    # every stage has a time budget (CPU seconds, setting stage_time), passed down to the
    # solvers' bounds
    run = ProblemRun(NAME, PARAMETERS, params, fast=fast, seed=seed, progress=progress,
                     fast_defaults=FAST, budget="stage_time")
    model = gritli.closed_loop()
    allv = run.values
    ns = SimpleNamespace(model=model, values=run.model_values(model), allv=allv,
                         params=params, fast=fast, ntst=allv["ntst"], deg=allv["degree"],
                         t_fig5=allv["t_fig5"], t_trans=allv["t_transient"],
                         unchecked=[])            # special points not re-checked by shooting
    ns.model_inputs = tuple(ns.values)     # the paper's numbers depend on these only
    # compute, each stage checking what it computed against a second method
    _equilibria(run, ns)
    _cycle_branch(run, ns)
    _cycles(run, ns)
    _bpc(run, ns)
    _other_branches(run, ns)
    _curves(run, ns)
    _simulations(run, ns)
    # tabulate, draw
    _tabulate(run, ns)
    _draw(run, ns)
    return _result(run, ns)


def _equilibria(run: ProblemRun, ns: SimpleNamespace) -> None:
    """The Hopf points (Hurwitz scan) and the equilibrium branch, against the closed form (84); a
    Stop without a supercritical Hopf point."""
    say, timer, checks = run.say, run.timer, run.checks
    model, values, allv = ns.model, ns.values, ns.allv
    with timer("equilibria") as stage:
        say("Hopf points and the equilibrium branch")
        hopf = wb.hurwitz_scan(model, "k4", np.zeros(4), (0.05, allv["k4_end"]), values)
        cf = gritli.hopf_closed_form(values)
        eq = _bounded(stage, "the equilibrium branch", 120.0, lambda t: wb.continue_equilibria(
            model, "k4", np.zeros(4), (0.05, allv["k4_end"]), values,
            options=wb.ContinuationOptions(**OWN_UNITS, ds=0.5, ds_max=2.0, max_time=t)))
        hs = eq.specials("HB")
        in_range = [cf[k] for k in ("k4_1", "k4_2")
                    if k in cf and 0.05 < cf[k] < allv["k4_end"]]
        checks.append(Check("equilibrium branch: the Hopf points of (84) detected by test "
                            "function", len(hs) == len(in_range), len(hs), len(in_range)))
        for i, sp_ in enumerate(hs, start=1):
            ref = min(in_range, key=lambda v: abs(v - sp_.parameter), default=np.nan)
            checks.append(close(f"located H{i} vs closed form (84)", sp_.parameter, ref,
                                1e-8))
    supers = [h for h in hopf.points if h.criticality == "supercritical"]
    if not supers:
        found = ", ".join(f"k4 = {h.value:.6g} ({h.criticality})" for h in hopf.points)
        raise Stop(wb.Status.NO_HOPF_POINT, "no supercritical Hopf point in k4 in (0.05, "
                   f"{allv['k4_end']:g}) for these parameters"
                   + (f" (found {found})" if found else "") + "; the stable cycle this "
                   "problem continues does not exist: raise k4_end or change the gains",
                   checks=checks, summary={"hopf_points": [h.summary() for h in
                                                           hopf.points]},
                   timings=timer.total())
    h2 = supers[-1]
    ns.__dict__.update(hopf=hopf, cf=cf, eq=eq, h2=h2)


def _cycle_branch(run: ProblemRun, ns: SimpleNamespace) -> None:
    """The cycle branch from HB2 and the zoom on it (Fig. 3(b)); a Stop when it has no orbit."""
    say, timer, checks = run.say, run.timer, run.checks
    model, values, allv = ns.model, ns.values, ns.allv
    ntst, deg = ns.ntst, ns.deg
    cf, h2 = ns.cf, ns.h2
    with timer("branch") as stage:
        say("cycle branch from the Hopf point (pseudo-arclength collocation)")
        # the settings before default adaptation: a fixed mesh size, no bound on |M|
        copts = wb.CollocationOptions(ntst=ntst, degree=deg, ntst_max=ntst,
                                      monodromy_max=np.inf)
        branch = _bounded(stage, "the cycle branch from HB2", 60.0,
                          lambda t: wb.continue_cycles(
                              model, "k4", h2, (0.05, allv["k4_end"]), values,
                              options=wb.ContinuationOptions(**OWN_UNITS, ds=0.05, ds_max=0.2,
                                                             stops=CYCLE_K4, max_time=t),
                              collocation=copts, amplitude=0.05,
                              adapt_every=allv["adapt_every"], progress=say))
        # Fig. 3(b) zooms on the square-root rise: a short branch with small steps
        near_hopf = _bounded(stage, "the zoom on HB2 (Fig. 3(b))", 20.0,
                             lambda t: wb.continue_cycles(
                                 model, "k4", h2,
                                 (0.05, min(h2.value + NEAR_HOPF, allv["k4_end"])), values,
                                 options=wb.ContinuationOptions(**OWN_UNITS, ds=0.05, ds_max=0.05,
                                                                max_time=t),
                                 collocation=copts, amplitude=0.05, adapt_every=0))
    rows = [r for r in branch.rows]
    if len(rows) < 2:
        raise Stop(branch.status.for_run(), f"cycle branch from the Hopf point k4 = "
                   f"{h2.value:.8g}: {branch.message}"
                   + (f"; {timer.limit_message()}" if timer.cuts else ""), checks=checks,
                   timings=timer.total())
    users = {s_.parameter: s_ for s_ in branch.special_points if s_.kind == "USER"}
    on_branch = [k4 for k4 in CYCLE_K4 if any(abs(k4 - u) < 1e-9 for u in users)]
    missing = [k4 for k4 in CYCLE_K4 if k4 not in on_branch]
    checks.append(Check("branch reached k4_end", branch.success and
                        abs(rows[-1]["k4"] - allv["k4_end"]) < 1e-9, rows[-1]["k4"],
                        allv["k4_end"]))
    # a resolution target for Fig. 3's range (Hopf point to k4 = 30): a shorter range the
    # user asks for (k4_end) legitimately has fewer points
    checks.append(paper_check("Fig. 3 branch has >= 50 orbits with multipliers",
                              len(rows) >= 51, len(rows) - 1, 50))
    checks.append(close("branch starts at the Hopf point of gritli-hopf (84)", rows[0]["k4"],
                        cf["k4_2"], 1e-11))
    checks.append(close("first orbit: period -> 2 pi / omega at the Hopf point",
                        rows[1]["period"], 2 * np.pi / h2.omega, 1e-6))
    triv = max(r["trivial_error"] for r in rows[1:])
    checks.append(Check("trivial multiplier within 1e-6 of 1 on the whole branch",
                        triv < 1e-6, triv, 0.0, 1e-6))
    ns.__dict__.update(copts=copts, branch=branch, near_hopf=near_hopf, rows=rows,
                       on_branch=on_branch, missing=missing)


def _cycles(run: ProblemRun, ns: SimpleNamespace) -> None:
    """The four cycles of Fig. 4: collocation (fine mesh, adapted) against Poincare shooting and
    the errata."""
    say, timer, checks = run.say, run.timer, run.checks
    model, values = ns.model, ns.values
    model_inputs, ntst, deg = ns.model_inputs, ns.ntst, ns.deg
    branch = ns.branch
    on_branch = ns.on_branch
    with timer("cycles") as stage:
        say("cycles at k4 = 27.201 ... 27.25: collocation and Poincare shooting")
        cycles, orbits, shots = [], {}, {}
        fine = wb.CollocationOptions(ntst=ntst, degree=deg, adapt=2)
        for k4 in on_branch:
            if stage.expired:
                stage.cut(f"the cycle at k4 = {k4:g} not computed")
                continue
            sp_ = [s for s in branch.special_points if s.kind == "USER" and
                   abs(s.parameter - k4) < 1e-9][0]
            coarse = branch.orbit(sp_.index)
            tg, xg = coarse.sample(np.linspace(0, 1, 400))
            v = dict(values, k4=k4)
            o = wb.solve_orbit(model, (tg, xg, coarse.period), v, options=fine)
            # near the Hopf point the shooting Newton matrix M - I has condition ~ 1/(1-|mu|)
            # ~ 1e3: CVODES error is amplified by that much, hence the tight tolerance
            s_ = _shoot(model, coarse, v, SHOOT.replace(max_time=stage.cap(SHOOT.max_time)))
            orbits[k4], shots[k4] = o, s_
            mu = wb.nontrivial(o.multipliers)
            mu_slow = mu[np.argmax(np.abs(mu))]
            cycles.append({"k4": k4, "period": o.period,
                           "theta1_max_deg": float(np.rad2deg(o.extreme(0, 32)[1])),
                           "floquet_multipliers": complex_pairs(o.multipliers),
                           "stable": o.stable, "slowest_multiplier": abs(mu_slow),
                           "time_constant_s": float(-o.period / np.log(abs(mu_slow))),
                           "closing_error": o.closing_error,
                           "shooting_period": s_.period,
                           # the section (11), p1 = 0 crossed downwards, is where theta1
                           # peaks: the fixed point's q1 is max theta1 exactly
                           "shooting_theta1_max_deg": float(np.rad2deg(s_.x0[0])),
                           "shooting_sampled_max_deg": _theta1_max_deg(s_.x),
                           "shooting_multipliers": complex_pairs(s_.multipliers)})
            c = cycles[-1]
            checks.append(Check(f"k4={k4}: collocation and shooting converged",
                                o.success and s_.success, f"{o.status}/{s_.status}"))
            checks.append(close(f"k4={k4}: period, collocation vs shooting", o.period,
                                s_.period, 1e-8))
            checks.append(close(f"k4={k4}: max theta1, collocation vs shooting",
                                c["theta1_max_deg"], c["shooting_theta1_max_deg"], 1e-6,
                                relative=False, note="deg; shooting limited by CVODES error "
                                "times 1/(1-|mu|) near the Hopf point"))
            checks.append(close(f"k4={k4}: slowest multiplier, collocation vs shooting",
                                abs(mu_slow), np.sort(np.abs(wb.nontrivial(
                                    s_.multipliers)))[-1], 1e-6, relative=False))
            checks.append(Check(f"k4={k4}: closing error of the re-integrated orbit < 1e-8",
                                o.closing_error < 1e-8, o.closing_error, 0.0, 1e-8))
            checks.append(paper_check(f"k4={k4}: cycle is stable (paper)", o.stable,
                                      inputs=model_inputs))
        for k4, ref in ERRATA.items():
            c = [c for c in cycles if c["k4"] == k4]
            if not c:
                continue
            checks.append(paper_close(f"k4={k4}: period vs errata reference", c[0]["period"],
                                      ref["period"], 1e-5, relative=False,
                                      note="s, 5 digits", inputs=model_inputs))
            checks.append(paper_close(f"k4={k4}: max theta1 vs errata reference",
                                      c[0]["theta1_max_deg"], ref["theta1_max_deg"], 0.006,
                                      relative=False, note="deg, as printed to 2 decimals",
                                      inputs=model_inputs))
    ns.__dict__.update(cycles=cycles, orbits=orbits, shots=shots, fine=fine)


def _bpc(run: ProblemRun, ns: SimpleNamespace) -> None:
    """Loss of stability near k4 = 30: the located BPC, confirmed by shooting on both sides."""
    timer = run.timer
    model, values = ns.model, ns.values
    unchecked = ns.unchecked
    branch = ns.branch
    h2 = ns.h2
    with timer("bpc") as stage:
        run.checks.extend(_crossings_by_shooting(model, values, branch, 3 * h2.period, stage=stage,
                                         unchecked=unchecked))


def _other_branches(run: ProblemRun, ns: SimpleNamespace) -> None:
    """The unstable cycles from the subcritical HB1 (up to their fold) and the branch switched onto
    at the BPC."""
    say, timer, checks = run.say, run.timer, run.checks
    model, values, allv = ns.model, ns.values, ns.allv
    fast, unchecked = ns.fast, ns.unchecked
    model_inputs = ns.model_inputs
    hopf = ns.hopf
    branch, h2, copts = ns.branch, ns.h2, ns.copts
    with timer("branch_hb1") as stage:
        subs = [h_ for h_ in hopf.points if h_.criticality == "subcritical"]
        hb1 = lpc = None
        if subs:
            say("unstable cycles from the subcritical Hopf point")
            # l1 is tiny (3e-9): the amplitude rises steeply, so the first orbit is placed
            # by amplitude, and the steps adapt
            hb1 = _bounded(stage, "the cycle branch from HB1", 10.0 if fast else 60.0,
                           lambda t: wb.continue_cycles(
                               model, "k4", subs[0], (0.05, allv["k4_end"]), values,
                               options=wb.ContinuationOptions(**OWN_UNITS,
                                   ds=0.05, ds_max=1.0 if fast else 0.5,
                                   max_steps=150 if fast else 300, max_time=t,
                                   max_period_ratio=10.0),
                               collocation=copts, amplitude=0.2,
                               adapt_every=allv["adapt_every"], progress=say))
            if len(hb1.rows) > 1:
                checks.append(close("HB1 branch: first orbit period -> 2 pi / omega_1",
                                    hb1.rows[1]["period"], 2 * np.pi / subs[0].omega, 1e-6))
                near1 = [r for r in hb1.rows[1:6] if r["stable"] is not None]
                checks.append(paper_check("HB1 is subcritical: the cycles born there are "
                                          "unstable", bool(near1) and not any(
                                              r["stable"] for r in near1),
                                          inputs=model_inputs))
                # near a homoclinic orbit (period far above the Hopf period) shooting is
                # ill-conditioned and slow: the first fold is re-checked, if not there
                lpc = next((s_ for s_ in hb1.special_points if s_.kind == "LPC"), None)
                if lpc is not None and hb1.rows[lpc.index]["period"] < 3 * subs[0].period:
                    what = f"LPC at k4 = {lpc.parameter:.6f}"
                    if stage.expired:
                        stage.cut(f"{what} not re-checked by shooting")
                    else:
                        checks.append(_one_by_shooting(
                            model, dict(values, k4=lpc.parameter), lpc.point.orbit(), what,
                            SHOOT.replace(max_time=stage.cap(SHOOT.max_time))))
    with timer("branch_bpc") as stage:
        first_bpc = next((s_ for s_ in branch.special_points if s_.kind == "BPC"), None)
        asym = None
        if first_bpc is not None:
            say(f"branch switching at the BPC k4 = {first_bpc.parameter:.6f}")
            asym = _bounded(stage, "the branch switched onto at BPC1",
                            10.0 if fast else 60.0, lambda t: wb.switch_branch(
                                model, "k4", first_bpc, (0.05, allv["k4_end"] + 1.0), values,
                                options=wb.ContinuationOptions(**OWN_UNITS,
                                    ds=0.02, ds_max=0.5 if fast else 0.2, stops=ASYM_K4,
                                    max_steps=100 if fast else 200, max_time=t,
                                    max_period_ratio=4.0 if fast else 10.0),
                                adapt_every=allv["adapt_every"], progress=say))
            run.checks.extend(_asymmetric_checks(model, values, asym, stage))
            run.checks.extend(_crossings_by_shooting(model, values, asym, 3 * h2.period, skip=(0,),
                                             stage=stage, unchecked=unchecked))
    ns.__dict__.update(hb1=hb1, lpc=lpc, first_bpc=first_bpc, asym=asym)


def _curves(run: ProblemRun, ns: SimpleNamespace) -> None:
    """The two-parameter curves: the Hopf points in (k3, k4) and (k1, k4), the BPC and LPC curves
    of cycles, the stability charts."""
    say, timer = run.say, run.timer
    model, values = ns.model, ns.values
    fast = ns.fast
    hopf = ns.hopf
    hb1, lpc, first_bpc = ns.hb1, ns.lpc, ns.first_bpc
    with timer("curves") as stage:
        say("Hopf curves in (k3, k4) and (k1, k4)")
        curves, curve_checks = _hopf_curves(model, values, hopf, say, fast, stage)
        run.checks.extend(curve_checks)
        say("BPC and LPC curves of cycles in (k3, k4)")
        sources = [("BPC", first_bpc)] + ([("LPC", lpc)] if hb1 is not None and lpc else [])
        cyc_curves, cyc_checks = _cycle_curves(model, values, sources, fast, stage)
        curves += cyc_curves
        run.checks.extend(cyc_checks)
        k4_grid = np.geomspace(0.05, 100.0, 40 if fast else 80)
        charts = {o: wb.stability_chart(model, (o, np.linspace(lo, hi, 30 if fast else 60)),
                                        ("k4", k4_grid),
                                        values, np.zeros(4)) for o, (lo, hi) in CURVES.items()}
    ns.__dict__.update(curves=curves, charts=charts)


def _simulations(run: ProblemRun, ns: SimpleNamespace) -> None:
    """The cycle at the paper's inertia, the simulation route (the paper's) and Fig. 5."""
    say, timer, checks = run.say, run.timer, run.checks
    model, values, allv = ns.model, ns.values, ns.allv
    fast = ns.fast
    model_inputs, t_fig5 = ns.model_inputs, ns.t_fig5
    t_trans, orbits = ns.t_trans, ns.orbits
    fine, cycles = ns.fine, ns.cycles
    oI = None
    if 27.25 in orbits:
        with timer("paper_override"):
            d = gritli.derived(values)
            vI = model.param_values({**values, "k4": 27.25,
                                     "I1": allv["paper_I"] - (d["I"] - values["I1"])})
            o = orbits[27.25]
            tg, xg = o.states()
            oI = wb.solve_orbit(model, (tg, xg, o.period), vI, options=fine)
            # recomputed at I = paper_I: I1 is replaced, every other input counts
            checks.append(paper_close(
                "k4=27.25, I = paper_I: period vs errata (0.59888)", oI.period,
                ERRATA[27.25]["period_I04373"], 1e-5, relative=False,
                inputs=tuple(n for n in model_inputs if n != "I1") + ("paper_I",)))

    # -- the simulation route (the paper's): long simulation, max theta1 ----------------
    with timer("simulation_diagram"):
        say(f"simulation-based diagram ({t_trans:g} s transients)")
        k4s = list(CYCLE_K4) + ([] if fast else [27.5, 28.0, 29.0, 30.0])
        diag = wb.simulation_diagram(model, "k4", k4s, gritli.reference_ic(values), values, 0,
                                     t_transient=t_trans, t_record=2.0)

    # -- Fig. 5: 500 s from theta1(0) = -10 deg -----------------------------------------
    f5 = None
    if 27.201 in orbits:
        with timer("fig5"):
            say(f"Fig. 5: {t_fig5:g} s simulation from theta1(0) = -10 deg")
            f5 = _fig5_study(model, values, orbits[27.201],
                             [c for c in cycles if c["k4"] == 27.201][0], t_fig5)
            if np.isfinite(f5["tau_lin"]):
                checks.append(close("Fig. 5: time constant of a run 1 % off the cycle vs "
                                    "-T/ln|mu|", f5["tau_lin"],
                                    f5["c201"]["time_constant_s"], 0.03,
                                    note="linear regime; envelope fit over the last 80 % "
                                    "of the run"))
            else:   # no decaying oscillation to fit: said in the summary, not a failure
                f5["note"] = ("the run started 1 % off the cycle at k4 = 27.201 has fewer "
                              "than three peaks in the fit window (it left the cycle; the "
                              f"cycle is {'stable' if f5['c201']['stable'] else 'unstable'} "
                              "for these parameters), so the envelope time constant is not "
                              "measured")
    ns.__dict__.update(oI=oI, diag=diag, f5=f5)


def _tabulate(run: ProblemRun, ns: SimpleNamespace) -> None:
    """The cycles, the branch, Fig. 5, the special points and the curve points as tables; the
    summary."""
    params = ns.params
    unchecked = ns.unchecked
    t_fig5, t_trans, cycles = ns.t_fig5, ns.t_trans, ns.cycles
    diag, f5, oI, orbits = ns.diag, ns.f5, ns.oI, ns.orbits
    missing, rows, eq, hopf = ns.missing, ns.rows, ns.eq, ns.hopf
    h2, branch, hb1, first_bpc = ns.h2, ns.branch, ns.hb1, ns.first_bpc
    asym, curves = ns.asym, ns.curves
    cyc_tab = new_table(
        "cycles", "Limit cycles of (8) at the $k_4$ values of Fig. 4 "
        f"({inputs_phrase(params, DEFAULTS, MODEL_NAMES)}): "
        "collocation and shooting, beside the values the paper prints",
        [Column("k4", "1/s", ".6g"), Column("T collocation", "s", ".9f",
                                            tex="$T$ collocation"),
         Column("T shooting", "s", ".9f", tex="$T$ shooting"),
         Column("T paper", "s", ".4f", tex="$T$ paper"),
         Column("max theta1 collocation", "deg", ".5f", tex=r"$\theta_1^{\max}$ collocation"),
         Column("max theta1 shooting", "deg", ".5f", tex=r"$\theta_1^{\max}$ shooting"),
         Column("max theta1 paper", "deg", ".1f", tex=r"$\theta_1^{\max}$ paper"),
         Column(f"max theta1 simulation ({t_trans:g} s)", "deg", ".3f",
                tex=rf"$\theta_1^{{\max}}$ simulation ({t_trans:g} s)"),
         Column("|mu| slowest", "", ".6f", tex=r"slowest $|\mu|$"),
         Column("-T/ln|mu|", "s", ".4g", tex=r"$-T/\ln|\mu|$"),
         Column("stable")],
        notes=_cycles_note(f5, oI, orbits, t_trans, missing))
    for c in cycles:
        k4 = c["k4"]
        simmax = float(np.rad2deg(diag.maxima[list(diag.values).index(k4)]))
        cyc_tab.add(k4, c["period"], c["shooting_period"], PAPER.get(k4, {}).get("period"),
                    c["theta1_max_deg"], c["shooting_theta1_max_deg"],
                    PAPER.get(k4, {}).get("theta1_max_deg"), simmax, c["slowest_multiplier"],
                    c["time_constant_s"], c["stable"])
    br_tab = new_table("branch", "Cycle branch from the Hopf point $k_{4,2}$, every "
                       "continuation step ("
                       f"{inputs_phrase(params, DEFAULTS, MODEL_NAMES)})",
                       [Column("k4", "1/s", ".8f"), Column("period", "s", ".8f",
                                                           tex="period $T$"),
                        Column("max theta1", "deg", ".5f", tex=r"$\theta_1^{\max}$"),
                        Column("|mu| slowest", "", ".6f", tex=r"slowest $|\mu|$"),
                        Column("stable"), Column("special")])
    branch_rows = []
    for r in rows:
        mu = wb.nontrivial(r["multipliers"]) if r.get("stable") is not None else None
        slow = float(np.max(np.abs(mu))) if mu is not None and mu.size else None
        br_tab.add(r["k4"], r["period"], np.rad2deg(r["q1_max"]), slow, r["stable"],
                   r.get("special", ""))
        branch_rows.append({"k4": r["k4"], "period": r["period"],
                            "theta1_max_deg": float(np.rad2deg(r["q1_max"])),
                            "stable": r["stable"], "special": r.get("special", "")})
    tables = [cyc_tab, br_tab] + ([_fig5_table(f5, t_fig5)] if f5 else [])
    branches, specials = _label_branches(eq, hopf, h2, branch, hb1, first_bpc, asym)
    for c in curves:       # a cycle curve is "from" the label of its special point
        if "start_k4" in c:
            c["from"] = next((d_["label"] for d_ in specials if d_["kind"] == c["kind"]
                              and d_["k4"] == c["start_k4"]), c["from"])
    sp_tab = new_table("special_points", "Special points of every branch (HB: Hopf, LPC: "
                       "fold of cycles, BPC: branch point of cycles, PD: period doubling, "
                       f"USER: a requested $k_4$; {inputs_phrase(params, DEFAULTS, MODEL_NAMES)})",
                       [Column("label"), Column("kind"), Column("branch"),
                        Column("k4", "1/s", ".8f"), Column("period", "s", ".6g",
                                                           uniform=False, tex="period $T$"),
                        Column("max theta1", "deg", ".6g", uniform=False,
                               tex=r"$\theta_1^{\max}$"),
                        Column("min theta1", "deg", ".6g", uniform=False,
                               tex=r"$\theta_1^{\min}$"), Column("note")])
    for d_ in specials:
        sp_tab.add(d_["label"], d_["kind"], d_["branch"], d_["k4"], d_.get("period"),
                   d_.get("theta1_max_deg"), d_.get("theta1_min_deg"), d_.get("note", ""))
    tables.append(sp_tab)
    tables.append(_curve_points_table(curves, params))
    run.tables.extend(tables)
    summary = {"cycles": cycles, "branch": branch_rows, "special_points": specials,
               "branches": branches, "curves": curves,
               "hopf_points": [h.summary() for h in hopf.points],
               "fig5": None if f5 is None else {
                   "tau_predicted_s": f5["c201"]["time_constant_s"],
                   "tau_observed_s": f5["tau_obs"], "tau_observed_near_cycle_s": f5["tau_lin"],
                   **({"note": f5["note"]} if "note" in f5 else {})},
               "missing_user_points": missing,
               "simulation_diagram": {"k4": diag.values, "theta1_max_deg":
                                      np.rad2deg(diag.maxima), "t_transient_s": t_trans}}
    if unchecked:
        summary["not_rechecked_by_shooting"] = unchecked
    ns.__dict__.update(summary=summary, specials=specials)


def _draw(run: ProblemRun, ns: SimpleNamespace) -> None:
    """Fig. 3 (the diagram), the two-parameter curves, Fig. 4 and Fig. 5."""
    h2, t_trans, orbits, f5 = ns.h2, ns.t_trans, ns.orbits, ns.f5
    tau_max = max((c["time_constant_s"] for c in ns.cycles), default=None)
    lo = [h.value for h in ns.hopf.points if h.value < h2.value]
    stable = [k for k, st in zip(ns.eq.column("k4"), ns.eq.column("stable"), strict=True)
              if st]
    eq_note = (" (stable only between HB1 and HB2)" if lo and stable
               and min(stable) > lo[0] and max(stable) < h2.value else "")
    run.figure("fig3_bifurcation", lambda: _fig3(
        ns.rows, ns.eq, ns.diag, ns.hopf, ns.branch, ns.near_hopf, h2, tau_max, t_trans,
        ns.hb1, ns.asym, ns.specials), _fig3_caption(h2, ns.hb1, ns.asym, t_trans, eq_note))
    run.figure("hopf_curves", lambda: _fig_curves(ns.curves, ns.charts, ns.values),
               _curves_caption(ns.curves, ns.charts))
    if orbits:
        run.figure("fig4_cycles", lambda: _fig4(orbits, ns.values),
                   "The limit cycles at the $k_4$ values of Fig. 4 in the planes of (a) the "
                   "pendulum (in degrees) and (b) the inertia wheel (in radians: it turns "
                   "several times per period).")
    if f5:
        run.figure("fig5_convergence", lambda: _fig5(**f5), (
            r"Convergence to the cycle at $k_4 = 27.201$ from $\theta_1(0) = -10^\circ$ "
            "(Fig. 5): (a) the first and (b) the last 3 s against the paper's reference "
            "run; (c) the distance of the peaks of this run and of a run from 1 per cent off "
            "the cycle from the cycle's maximum, with the time constant fitted to each, against "
            r"the decay $e^{-t/\tau}$ that the slowest Floquet multiplier predicts (dashed)."))


def _result(run: ProblemRun, ns: SimpleNamespace) -> ProblemResult:
    """The run's status (the checks; a branch that stopped early; user points the branch
    did not reach; a stage budget) and its ProblemResult."""
    branch, missing, allv = ns.branch, ns.missing, ns.allv
    status = msg = None
    if not branch.success:
        status, msg = branch.status.for_run(), f"cycle branch: {branch.message}" + (
            f"; not reached: k4 = {', '.join(f'{k:g}' for k in missing)}" if missing else "")
    elif missing:
        status = wb.Status.USER_POINTS_MISSING
        msg = (f"k4 = {', '.join(f'{k:g}' for k in missing)} not on the cycle branch, which "
               f"runs from the Hopf point k4 = {ns.h2.value:.6g} to {ns.rows[-1]['k4']:.6g}; "
               "those cycles" + (" and Fig. 5" if ns.f5 is None else "") + " are missing")
    if status is None:
        status, msg = standard_checks_message(run.checks)
    return run.result(
        ns.summary,
        params={**ns.values, **{k: allv[k] for k in (
            "k4_end", "ntst", "degree", "adapt_every", "t_fig5", "t_transient", "paper_I",
            "stage_time")}},
        settings={"ntst_used": ns.ntst, "t_fig5_used": ns.t_fig5,
                  "t_transient_used": ns.t_trans, "stage_time_used": allv["stage_time"],
                  "stage_cpu_s": dict(run.timer.cpu)},
        conventions={"section": "(11): x3 = p1 = 0 crossed with x3' < 0",
                     "theta1_max": "max of q1 = theta1 over one period (32 samples per interval)",
                     "multipliers": "eigenvalues of the monodromy matrix, sorted by modulus",
                     "time_constant": "-T / ln|mu| of the non-trivial multiplier closest to the "
                                      "circle"},
        tolerances={"collocation_newton": ns.copts.tol, "shooting_newton": SHOOT.tol,
                    "shooting_cvodes": SHOOT.integrator_tol, "cvodes": 1e-12,
                    "fig5_rk8_step_s": 2e-3,
                    "continuation_corrector": 1e-10},
        data={"branch": branch, "equilibria": ns.eq, "orbits": ns.orbits,
              "shooting": ns.shots, "diagram": ns.diag,
              "options": {"collocation": ns.copts, "collocation_fine": ns.fine}},
        status=status, message=msg)


def _bounded(stage: Stage, what: str, own: float, run):
    """``run(max_time)`` with the solver's own wall-time limit ``own`` lowered to what is
    left of the stage budget; a result that ended on the lowered limit is recorded as
    cut by the budget (its points are kept)."""
    capped = stage.capped(own)
    res = run(stage.cap(own))
    if capped and res.status == wb.Status.TIME_LIMIT:
        stage.cut(f"{what} stopped at {res.parameter} = {res.rows[-1][res.parameter]:.6g}"
                  if res.rows else f"{what} stopped")
    return res


def _monodromy_norm(orbit) -> float:
    """|M|_2 of a collocated orbit's monodromy matrix (the conditioning of single
    shooting from it, see SHOOT_NORM_MAX)."""
    return float(np.linalg.norm(orbit.system.monodromy(orbit.w, orbit.parameters,
                                                       np.diff(orbit.mesh)), 2))


def _shoot(model, orbit, v, options=SHOOT):
    """The independent re-check of a collocated orbit: Poincare shooting on the section
    (11) at the parameter values ``v``, started from two periods of the orbit."""
    tg, xg = orbit.sample(np.linspace(0, 1, 400))
    g0, T0 = wb.guess_from_trajectory(np.r_[tg, tg[1:] + orbit.period],
                                      np.vstack([xg, xg[1:]]), SECTION)
    return wb.poincare_orbit(model, g0, T0, v, SECTION, options=options)


def _crossings_by_shooting(model, values, br, period_max: float, skip=(),
                           stage: Stage | None = None,
                           unchecked: list | None = None) -> list[Check]:
    """The BPC, LPC, PD and NS points of a cycle branch re-checked by Poincare shooting:
    the number of non-trivial multipliers outside the unit circle changes between
    k4 - 0.002 and k4 + 0.002 (the check's value is the largest |mu| on each side: on a
    branch that loses stability there, inside on one side and outside on the other).
    At a fold (LPC) the branch turns, so there are cycles on one side of it only: the
    branch's neighbouring points, each at its own k4, are shot instead.  Near a homoclinic
    orbit (period above ``period_max``) or a saddle passage (|M| above SHOOT_NORM_MAX)
    single shooting is ill-conditioned: such a point is listed in ``unchecked`` with the
    reason, not re-checked.  Each shot is capped by what is left of the ``stage``
    budget; a point the budget leaves out is recorded as cut."""
    stage = stage or Stage("re-checks", None)
    out = []
    for s_ in br.special_points:
        if s_.kind not in ("BPC", "LPC", "PD", "NS") or s_.index in skip:
            continue
        what = f"{s_.kind} at k4 = {s_.parameter:.6f}"
        near = br.orbit(s_.index)
        if near.period > period_max:
            continue
        norm = _monodromy_norm(near)
        if norm > SHOOT_NORM_MAX:
            if unchecked is not None:
                unchecked.append({"kind": s_.kind, "k4": s_.parameter,
                                  "period": near.period, "monodromy_norm": norm,
                                  "reason": f"|M| = {norm:.3g} > {SHOOT_NORM_MAX:g}: single "
                                            "shooting is ill-conditioned there"})
            continue
        if stage.expired:
            stage.cut(f"{what} not re-checked by shooting")
            continue

        def largest(orbit, k4, opts=SHOOT):
            r_ = _shoot(model, orbit, dict(values, k4=k4),
                        opts.replace(max_time=stage.cap(opts.max_time)))
            if not r_.success:
                return np.nan, -1
            mu = np.abs(wb.nontrivial(r_.multipliers))
            return float(np.max(mu)), int(np.sum(mu > 1.0))

        steep = 0 < s_.index < len(br.rows) - 1
        sides, how = [(np.nan, -1)] * 2, ""
        if s_.kind != "LPC" or not steep:
            sides = [largest(near, s_.parameter + dk) for dk in (-2e-3, 2e-3)]
            how = "max |mu| at k4 -/+ 0.002 by shooting"
        if not np.all(np.isfinite([m for m, _ in sides])) and steep and not stage.expired:
            # where the branch is steep (or folds) the located orbit is no guess 0.002
            # away: the neighbouring points of the branch, each at its own k4
            ks = [br.rows[s_.index + j][br.parameter] for j in (-1, 1)]
            # (shooting converges slowly there: up to 60 Newton steps)
            sides = [largest(br.orbit(s_.index + j), k, SHOOT.replace(max_iter=60))
                     for j, k in zip((-1, 1), ks, strict=True)]
            how = (f"max |mu| by shooting at the branch's neighbouring points, k4 = "
                   f"{ks[0]:.6f} and {ks[1]:.6f}")
        if stage.expired:              # the budget ended a shot: not a result of the check
            stage.cut(f"{what}: re-check by shooting cut short")
            continue
        (m0, n0), (m1, n1) = sides
        if np.isfinite(m0) and m0 >= 1.0:      # already unstable: say how many cross
            how += f"; multipliers outside the circle: {n0} -> {n1}"
        out.append(Check(f"{what}: shooting multipliers cross the unit circle",
                         bool(n0 >= 0 and n1 >= 0 and n0 != n1), [m0, m1], [1, 1], None,
                         how))
    return out


def _one_by_shooting(model, v, orbit, what: str, options=SHOOT) -> Check:
    """An LPC re-checked by Poincare shooting at the parameters ``v``: the orbit's
    non-trivial multiplier nearest 1 is 1 (the fold's double multiplier)."""
    r_ = _shoot(model, orbit, v, options)
    mu = wb.nontrivial(r_.multipliers) if r_.success else np.array([np.nan])
    gap = float(np.min(np.abs(mu - 1)))
    return Check(f"{what}: a shooting multiplier is 1", gap < 1e-3, gap, 0.0, 1e-3,
                 "|mu - 1| of the non-trivial shooting multiplier nearest 1")


def _fold_by_one_parameter_branch(model, v, orbit, what: str,
                                  stage: Stage | None = None) -> Check:
    """A point of a fold curve re-located by a second method: the one-parameter cycle
    branch in k4 through its orbit (:func:`workbench.recheck_fold`: pseudo-arclength,
    regular at a fold), on which the fold is located by its test function (the
    tangent's k4 component) instead of the extended system.  (Fixed-k4 solves, as on a
    finer mesh, are singular at a fold.)"""
    k4 = v["k4"]
    stage = stage or Stage("re-check", None)
    br = wb.recheck_fold(model, "k4", orbit, (0.9 * k4, 1.1 * k4), v,
                         options=wb.ContinuationOptions(**OWN_UNITS, ds=0.01, ds_max=0.02,
                                                        max_steps=60,
                                                        max_time=stage.cap(120.0)))
    found = [s_.parameter for s_ in br.specials("LPC")]
    near = min(found, key=lambda a: abs(a - k4), default=np.nan)
    err = abs(near - k4) / abs(k4)
    return Check(f"{what}: re-located at k4 = {near:.9g} on the one-parameter branch",
                 bool(err < 1e-7), float(err), 0.0, 1e-7,
                 "relative k4 difference; LPC located by the tangent test")


def _relocated_on_finer_mesh(model, v, orbit, kind: str, what: str,
                             stage: Stage | None = None) -> Check:
    """A point of an LPC or BPC curve re-located by a second method: one-parameter
    continuation in k4 at the same other gains on a mesh twice as fine (the orbit's
    intervals halved, then adapted), from orbits at k4 (1 -+ 1e-3), with the fold or
    branch point located by its test function; the nearest one is compared with the
    curve's k4."""
    k4 = v["k4"]
    stage = stage or Stage("re-check", None)
    found, ntst = [], 2 * (len(orbit.mesh) - 1)
    for side in (-1, 1):
        o = wb.refine_orbit(orbit, dict(v, k4=k4 * (1 + side * 1e-3)), 2, adapt_passes=1)
        if not o.success:
            continue                  # at a fold, one side has no cycle
        fine = o.options.replace(ntst=len(o.mesh) - 1)
        br = wb.continue_cycles(model, "k4", o, (k4 * 0.99, k4 * 1.01), v,
                                options=wb.ContinuationOptions(**OWN_UNITS, ds=0.02, ds_max=0.05,
                                                               max_steps=80,
                                                               max_time=stage.cap(120.0)),
                                collocation=fine, direction="both", adapt_every=0)
        found += [s_.parameter for s_ in br.specials(kind)]
    near = min(found, key=lambda a: abs(a - k4), default=np.nan)
    err = abs(near - k4) / abs(k4)
    return Check(f"{what}: re-located at k4 = {near:.9g} on a twice finer mesh",
                 bool(err < 1e-5), float(err), 0.0, 1e-5,
                 f"relative k4 difference; ntst {ntst}, one-parameter {kind} location")


def _asymmetric_checks(model, values, asym, stage: Stage | None = None) -> list[Check]:
    """The branch switched onto at the BPC: it starts, its cycles are asymmetric, and the
    cycle at k4 = 30 agrees with Poincare shooting (capped by the ``stage`` budget)."""
    stage = stage or Stage("re-check", None)
    out = [Check("BPC branch switching: the new branch leaves the BPC", len(asym.rows) > 2,
                 len(asym.rows), None, None, asym.message[:200])]
    for u in asym.specials("USER"):
        r = asym.rows[u.index]
        lo, hi = np.rad2deg(r["q1_min"]), np.rad2deg(r["q1_max"])
        out.append(Check(f"k4 = {u.parameter:g} on the switched branch: the cycle is "
                         "asymmetric (max theta1 != -min theta1)", abs(hi + lo) > 1.0,
                         float(hi + lo), 0.0, None, "deg; symmetric cycles have 0"))
        if stage.expired:
            stage.cut(f"the cycle at k4 = {u.parameter:g} on the switched branch not "
                      "re-checked by shooting")
            continue
        r_ = _shoot(model, u.point.orbit(), dict(values, k4=u.parameter),
                    SHOOT.replace(max_time=stage.cap(SHOOT.max_time)))
        out.append(close(f"k4 = {u.parameter:g} on the switched branch: period, collocation "
                         "vs shooting", r["period"], r_.period if r_.success else np.nan,
                         1e-8))
    return out


#: The other parameter of each two-parameter curve and its range.
CURVES = {"k3": (1.0, 60.0), "k1": (0.05, 5.0)}


def _hopf_curves(model, values, hopf, say, fast=False, stage=None):
    """Each Hopf point continued in (k3, k4) and (k1, k4), both ways, with GH, BT and ZH
    points; checks: the (k3, k4) curves are the lines (80) of the closed form, and every
    GH point is re-checked by the criticality of the Hopf points on either side.  Each
    curve's wall time is capped by what is left of the ``stage`` budget."""
    stage = stage or Stage("curves", None)
    curves, checks = [], []
    opts = dict(ds=0.1, ds_max=4.0 if fast else 2.0, max_steps=200 if fast else 400)
    own = 5.0 if fast else 30.0
    for i, h in enumerate(sorted(hopf.points, key=lambda h_: h_.value), start=1):
        for other, (lo, hi) in CURVES.items():
            what = f"the Hopf curve of HB{i} in ({other}, k4)"
            if stage.expired:
                stage.cut(f"{what} not computed")
                continue
            c = _bounded(stage, what, own, lambda t, h=h, o=other, lo=lo, hi=hi:
                         wb.hopf_curve(model, o, h, {o: (lo, hi), "k4": (0.0, 200.0)},
                                       values, direction="both",
                                       options=wb.ContinuationOptions(max_time=t, **OWN_UNITS,
                                                                      **opts)))
            if not c.rows:
                continue
            cols = wb.branch_schema("hopf_curve", "k4", model.states, other)
            specials = wb.special_rows(c, ("GH", "BT", "ZH"), ["k4", other, "omega"],
                                       columns=cols)
            out = wb.select_rows(c.rows, ["k4", other, "omega", "l1_kuznetsov"],
                                 columns=cols)
            curves.append({"kind": "HB", "from": f"HB{i}", "parameters": [other, "k4"],
                           "rows": out, "special_points": specials})
            if other == "k3" and gritli.frictionless(values) and values["k2"] > 0:
                err = max(abs(r["k4"] - r["k3"] * h.value / values["k3"]) for r in out)
                checks.append(Check(f"HB{i} curve in (k3, k4) is the line (80) of the closed "
                                    "form", err < 1e-9 * max(1.0, h.value), err, 0.0, 1e-9))
            for sp_ in specials:
                if sp_["kind"] == "GH":
                    checks.append(_gh_by_criticality(model, values, other, sp_))
    return curves, checks


def _cycle_curves(model, values, sources, fast=False, stage=None):
    """The BPC and LPC points of the cycle branches continued in (k3, k4), both ways
    (:func:`workbench.cycle_curve`), with the cusps of cycles on the fold curve and the
    reason each end ends; checks at a point half way along each half, by a second
    method: a BPC point re-located on a twice finer mesh, an LPC point on the
    one-parameter branch.  (Poincare shooting re-checks the points on the branches;
    along the BPC curve, near its turn in k3, several symmetric cycles lie close
    together and shooting from the curve's orbit converges to another one.)  Each curve
    and each re-check is capped by what is left of the ``stage`` budget."""
    stage = stage or Stage("curves", None)
    lo, hi = CURVES["k3"]
    opts = wb.ContinuationOptions(**OWN_UNITS, ds=0.05, ds_max=1.0 if fast else 0.5,
                                  max_steps=60 if fast else 300,
                                  max_time=10.0 if fast else 60.0, max_period_ratio=4.0)
    curves, checks, count = [], [], {}
    for kind, sp_ in sources:
        if sp_ is None:
            continue
        count[kind] = count.get(kind, 0) + 1
        label = f"{kind}{count[kind]}"
        what = f"the {label} curve in (k3, k4)"
        if stage.expired:
            stage.cut(f"{what} not computed")
            curves.append({"kind": kind, "from": label, "parameters": ["k3", "k4"],
                           "start_k4": sp_.parameter, "rows": [], "special_points": [],
                           "ends": [{"status": wb.Status.TIME_LIMIT, "message": "not computed: "
                                     "the stage budget was used up"}] * 2})
            continue
        c = _bounded(stage, what, opts.max_time, lambda t, sp_=sp_: wb.cycle_curve(
            model, "k3", sp_, {"k3": (lo, hi), "k4": (0.0, 200.0)}, values,
            options=opts.replace(max_time=t), direction="both"))
        cols = wb.branch_schema("cycle_curve", "k4", model.states, "k3")
        rows = wb.select_rows(c.rows, ["k3", "k4", "period"]
                              + (["normal_form_b"] if kind == "LPC" else []), DEGREES,
                              columns=cols)
        specials = wb.special_rows(c, ("CPC",), ["k3", "k4", "period"], columns=cols)
        ends = [{"status": half.status, "message": half.message} if not half.rows else
                {"k3": half.rows[-1]["k3"], "k4": half.rows[-1]["k4"],
                 "status": half.status, "message": half.message} for half in c.halves]
        for half in c.halves:
            if len(half.rows) <= 3:
                continue
            i = len(half.rows) // 2             # the re-check point: half way
            r = half.rows[i]
            vi, oi = dict(values, k3=r["k3"], k4=r["k4"]), half.orbit(i)
            what = f"{label} curve at k3 = {r['k3']:.4f}, k4 = {r['k4']:.6f}"
            if stage.expired:
                stage.cut(f"{what} not re-checked")
                continue
            if kind == "BPC":
                check = _relocated_on_finer_mesh(model, vi, oi, kind, what, stage)
            else:
                check = _fold_by_one_parameter_branch(model, vi, oi, what, stage)
            if stage.expired:         # the budget ended it: not a result of the check
                stage.cut(f"{what}: re-check cut short")
            else:
                checks.append(check)
        curves.append({"kind": kind, "from": label, "parameters": ["k3", "k4"],
                       "start_k4": sp_.parameter, "rows": rows, "special_points": specials,
                       "ends": ends})
    return curves, checks


def _curve_points_table(curves, params):
    """The codimension-two points of the two-parameter curves and where each curve of
    cycles ends."""
    tab = new_table("curve_points", "Two-parameter curves: their codimension-two points "
                    "(GH: generalised Hopf, BT: Bogdanov-Takens, ZH: zero-Hopf, CPC: cusp "
                    "of cycles) and the ends of the curves of cycle bifurcations ("
                    f"{inputs_phrase(params, DEFAULTS, MODEL_NAMES)})",
                    [Column("curve"), Column("plane"), Column("point"),
                     Column("other gain", "", ".6g", uniform=False),
                     Column("k4", "1/s", ".6g", uniform=False), Column("note")])
    for c in curves:
        other = c["parameters"][0]
        plane = f"({other}, k4)"
        name = f"{c['kind']} curve of {c['from']}"
        for sp_ in c["special_points"]:
            tab.add(name, plane, sp_["kind"], sp_[other], sp_["k4"], "")
        for e in c.get("ends", []):
            tab.add(name, plane, "end", e.get(other), e.get("k4"), e["message"])
    return tab


def _gh_by_criticality(model, values, other, gh) -> Check:
    """A GH point re-checked independently: the Hopf points in k4 just beside it (in the
    other parameter) have opposite criticality."""
    crit = []
    for dv in (-0.02, 0.02):
        v = dict(values, **{other: gh[other] * (1 + dv)})
        r = wb.hurwitz_scan(model, "k4", np.zeros(4),
                            (max(0.05, gh["k4"] * 0.8), gh["k4"] * 1.2), v)
        near = min(r.points, key=lambda h: abs(h.value - gh["k4"]), default=None)
        crit.append(near.criticality if near is not None else "none")
    return Check(f"GH on the HB curve at {other} = {gh[other]:.6g}, k4 = {gh['k4']:.6g}: "
                 "the criticality changes across it", crit[0] != crit[1] and "none" not in
                 crit, " / ".join(crit), "sub/super", None,
                 f"Hopf points in k4 at {other} -/+ 2 %")


def _label_branches(eq, hopf, h2, branch, hb1, bpc, asym):
    """Branches and special points labelled as ``workbench continue`` labels them: a
    kind and a number in the order found (HB1, HB2, BPC1, LPC1, ...); a branch's
    ``from`` is the label of the point it starts at."""
    count: dict[str, int] = {}
    specials: list[dict] = []

    def label(kind: str) -> str:
        count[kind] = count.get(kind, 0) + 1
        return f"{kind}{count[kind]}"

    hb = {}
    for h_ in sorted(hopf.points, key=lambda h: h.value):
        hb[h_.value] = label("HB")
        specials.append({"label": hb[h_.value], "kind": "HB", "branch": "EQ1",
                         "k4": h_.value, "period": h_.period, "theta1_max_deg": 0.0,
                         "theta1_min_deg": 0.0, "note": f"{h_.criticality}; l1 (MATCONT) = "
                         f"{h_.l1_matcont:.6g}"})
    eq_rows = [{"k4": r["k4"], "stable": r["stable"],
                "eigenvalues": complex_pairs(r["eigenvalues"])} for r in eq.rows]
    out = [{"label": "EQ1", "kind": "equilibrium", "from": "", "rows": eq_rows}]
    bpc_label = None
    for name, frm, br in (("CY1", hb.get(h2.value, "HB"), branch),
                          ("CY2", next((hb[v] for v in hb if v != h2.value), ""), hb1),
                          ("CY3", "BPC1", asym)):
        if br is None:
            continue
        if name == "CY3":
            frm = bpc_label or frm
        for s_ in br.special_points:
            if s_.kind in ("HB", "BOUND") or s_.index == 0:
                continue
            r = br.rows[s_.index]
            lab = label(s_.kind)
            if s_ is bpc:
                bpc_label = lab
            specials.append({"label": lab, "kind": s_.kind, "branch": name,
                             "k4": s_.parameter, "period": r.get("period"),
                             **{k: f(r) for k, f in DEGREES.items()}, "note": s_.note})
        out.append({"label": name, "kind": "cycle", "from": frm, "status": br.status,
                    "message": br.message, "rows": _branch_rows(br)})
    return out, specials


def _branch_rows(br) -> list[dict]:
    """A branch's rows in the format of ``workbench continue`` (degrees for theta1)."""
    out = []
    for r in br.rows:
        out.append({"k4": r["k4"], "period": r.get("period"),
                    **{k: f(r) for k, f in DEGREES.items()}, "stable": r.get("stable"),
                    "multipliers": complex_pairs(r["multipliers"])
                    if r.get("multipliers") is not None else None,
                    "special": r.get("special", "")})
    return out


def _fig5_study(model, values, orbit, c201, t_fig5) -> dict:
    """Fig. 5: runs from theta1(0) = -10 deg, from the paper's IC and 1 % off the cycle."""
    v5 = dict(values, k4=27.201)
    dt = 2e-3
    t = np.arange(0, t_fig5 + dt / 2, dt)
    # the compiled fixed-step RK8, one step per 2 ms: within 4e-12 rad of DOP853 at rtol
    # 1e-13 over the 500 s (benchmarks/bench_simulation.py), CVODES at 1e-10 within 3e-8
    so = wb.SimOptions(method="rk8")
    x_ic = gritli.theta_to_x([np.deg2rad(-10.0), 0, 0, 0], v5)
    run = wb.simulate(model, x_ic, t, v5, options=so)
    ref = wb.simulate(model, gritli.reference_ic(v5), t, v5, options=so)
    qmax = np.deg2rad(c201["theta1_max_deg"])
    tau_obs, peaks = wb.envelope_time_constant(run.t, run.x[:, 0], qmax,
                                             window=(0.2 * t_fig5, t_fig5))
    # The run from -10 deg stays ~10 % above the cycle's amplitude for the whole 500 s,
    # where the amplitude dynamics are nonlinear; -T/ln|mu| is the *linear* rate.  A run
    # started 1 % off the cycle isolates it:
    near = wb.simulate(model, orbit.x0() * 1.01, t, v5, options=so)
    tau_lin, _ = wb.envelope_time_constant(near.t, near.x[:, 0], qmax,
                                         window=(0.2 * t_fig5, t_fig5))
    return {"run": run, "ref": ref, "near": near, "c201": c201, "peaks": peaks,
            "tau_obs": tau_obs, "tau_lin": tau_lin}


def _fig5_table(f5, t_fig5):
    c201, peaks = f5["c201"], f5["peaks"]
    tab = new_table("fig5_convergence",
                    "Fig. 5: convergence to the cycle at $k_4 = 27.201$ from "
                    r"$\theta_1(0) = -10^\circ$",
                    [Column("quantity"), Column("value", "", ".5g", uniform=False),
                     Column("unit")],
                    notes=(r"$-T/\ln|\mu|$ is the linear rate. The run from "
                           r"$-10^\circ$ is still "
                           "about 10 % above the cycle's amplitude after 500 s; there the "
                           "amplitude equation is nonlinear and the envelope decays "
                           "faster. A run started 1 % off the cycle shows the linear "
                           "rate."))
    tab.add(r"slowest non-trivial multiplier $|\mu|$", c201["slowest_multiplier"], "-")
    tab.add(r"predicted time constant $-T/\ln|\mu|$", c201["time_constant_s"], "s")
    tab.add(r"observed, run from $\theta_1(0) = -10^\circ$ (nonlinear regime)",
            f5["tau_obs"], "s")
    tab.add("observed, run started 1 % off the cycle (linear regime)", f5["tau_lin"], "s")
    tab.add(r"$\theta_1^{\max}$ of the exact cycle", c201["theta1_max_deg"], "deg")
    tab.add(r"last peak of $\theta_1$ in the simulation",
            float(np.rad2deg(peaks[1][-1])) if len(peaks[1]) else None, "deg")
    tab.add("simulated time", t_fig5, "s")
    return tab


def _cycles_note(f5, oI, orbits, t_trans, missing) -> str:
    note = ""
    if f5:
        note += ("The paper's 'about 9 deg' at 27.201 comes from a simulation that had not "
                 "converged: the slowest Floquet multiplier is close to 1 (time constant "
                 f"~{f5['c201']['time_constant_s']:.0f} s), which is the effect of Fig. 5; "
                 f"the simulation column shows the same bias after {t_trans:g} s. ")
    if oI is not None:
        note += ("The paper's 0.5989 s at 27.25 corresponds to I ~ 0.04373 (workbench with "
                 f"that I: {oI.period:.5f} s; with the parameters used here: "
                 f"{orbits[27.25].period:.5f} s).")
    if missing:
        note += (" Not on the branch for these parameters: k4 = "
                 + ", ".join(f"{k:g}" for k in missing) + ".")
    return note.strip()


#: Fig. 3's curves: one colour per branch in every panel (stable solid, unstable dashed).
FIG3_COLORS = {"eq": 6, "hb2": 0, "hb1": 1, "asym": 3, "simulation": 2}


def _fig3(rows, eq, diag, hopf, branch, near_hopf, h2, tau_max, t_trans, hb1=None,
          asym=None, specials=()):
    """Fig. 3 in four panels: (a) both Hopf branches, (b) the cycles from HB1 up to and
    beyond their fold, (c) near HB2, (d) beyond BPC1; colours name the branches, line
    styles the stability (the legend's last two entries)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from workbench.plotting import PALETTE, figure, mark_point, place_labels, plot_segments

    col = {k: PALETTE[i] for k, i in FIG3_COLORS.items()}
    fig, ax = figure(2, 2, "page", 4.6)
    a0, aL, a1, a2 = ax.flat
    k4 = np.array([r["k4"] for r in rows])

    def seg(a, br_rows, color, key="q1_max", sign=1.0):
        # at a located LPC/BPC/PD a multiplier is on the circle: stability is neither
        plot_segments(a, [r["k4"] for r in br_rows],
                      sign * np.rad2deg([r[key] for r in br_rows]),
                      [None if r.get("special") in ("LPC", "BPC", "PD", "NS") else
                       r["stable"] for r in br_rows], "", color=color)

    for a in ax.flat:
        seg(a, rows if a is not a1 else near_hopf.rows, col["hb2"])
        if hb1 is not None and a in (a0, aL):
            seg(a, hb1.rows, col["hb1"])
        if asym is not None and a in (a0, a2):
            seg(a, asym.rows, col["asym"])
            seg(a, asym.rows, col["asym"], "q1_min", -1.0)
        # the equilibrium on top of the cycles' start, in its own colour
        plot_segments(a, eq.column("k4"), np.zeros(len(eq.rows)), eq.column("stable"), "",
                      color=col["eq"], zorder=3)
        if a is not aL:
            a.plot(diag.values, np.rad2deg(diag.maxima), "x", color=col["simulation"],
                   ms=3.5, mew=0.8, zorder=2)
        a.set_xlabel("$k_4$ (1/s)")
        a.set_ylabel(r"$\theta_1^{\max}$ (deg)")
    a0.set_xlim(0, k4[-1] + 0.5)
    a1.set_xlim(h2.value - 0.004, h2.value + NEAR_HOPF)
    top = max([np.rad2deg(r["q1_max"]) for r in near_hopf.rows] + [1.0])
    a1.set_ylim(-0.05 * top, 1.1 * top)
    if hb1 is not None and hb1.rows:
        ks = [r["k4"] for r in hb1.rows]
        aL.set_xlim(max(0.0, min(ks) - 0.05), max(ks) + 0.05)
    if asym is not None and len(asym.rows) > 1:
        ks = [r["k4"] for r in asym.rows]
        a2.set_xlim(min(ks) - 0.05, max(ks) + 0.02)
        ys = np.rad2deg([r["q1_max"] for r in asym.rows] + [-r["q1_min"] for r in asym.rows])
        a2.set_ylim(ys.min() - 10, ys.max() + 10)
        for key, sign, text in (("q1_max", 1.0, r"$\theta_1^{\max}$"),
                                ("q1_min", -1.0, r"$-\theta_1^{\min}$")):
            end = asym.rows[-1]
            a2.annotate(text, (end["k4"], sign * np.rad2deg(end[key])), xytext=(-4, 4),
                        textcoords="offset points", ha="right", color=col["asym"])
    else:
        a2.set_xlim(k4[-1] - 0.5, k4[-1] + 0.1)
    items: dict = {a: [] for a in ax.flat}
    for d_ in specials:                   # every special point, marked and labelled
        kind = "UZ" if d_["kind"] == "USER" else d_["kind"]
        y = d_["theta1_max_deg"] if kind != "HB" else 0.0
        text = f"{d_['label'].replace('USER', 'UZ')} $k_4$ = {d_['k4']:.4f}"
        if kind == "HB":
            where = [a0, aL if d_["k4"] < h2.value else a1]
        elif kind in ("LPC", "BPC", "PD"):
            where = [a2 if d_["k4"] > 29.5 else aL]
        elif kind == "UZ" and d_["branch"] == "CY3":
            where = [a2]
        else:
            continue
        for a in where:
            mark_point(a, d_["k4"], y, kind, "")
            items[a].append((d_["k4"], y, text))
    legend = {"equilibrium": col["eq"], "cycles from HB2": col["hb2"]}
    if hb1 is not None:
        legend["cycles from HB1"] = col["hb1"]
    if asym is not None:
        legend["asymmetric cycles from BPC1 and their mirror image"] = col["asym"]
    # colour swatches name the branches, the grey line styles their stability
    handles: list = [Patch(color=c_, label=k) for k, c_ in legend.items()]
    handles += [Line2D([], [], color=col["simulation"], marker="x", ls="none", ms=3.5,
                       mew=0.8, label=f"simulation, {t_trans:g} s transient"
                       + (f" ($\\tau$ up to {tau_max:.0f} s)" if tau_max else "")),
                Line2D([], [], color="0.5", lw=1.0, ls="-", label="stable"),
                Line2D([], [], color="0.5", lw=1.0, ls="--", label="unstable")]
    fig.legend(handles=handles, loc="outside lower center", ncols=3)
    for a in ax.flat:
        place_labels(a, items[a])
    return fig


def _fig3_caption(h2, hb1, asym, t_trans, eq_note: str) -> str:
    """The caption of Fig. 3, naming the branches that were drawn."""
    what = [f"the cycle branch from the Hopf point $k_{{4,2}} = {h2.value:.4f}$ (HB2)"]
    if hb1 is not None:
        what.append("the cycles from the subcritical HB1, unstable up to their fold LPC1, "
                    "and on beyond it")
    if asym is not None:
        what.append("the asymmetric cycles switched onto at the branch point BPC1 (an "
                    r"asymmetric cycle and its mirror image: $\theta_1^{\max}$ and "
                    r"$-\theta_1^{\min}$)")
    panels = ["(a) both Hopf branches"]
    if hb1 is not None:
        panels.append("(b) the cycles from HB1")
    panels.append(f"({'bc'[hb1 is not None]}) the square-root rise near HB2")
    if asym is not None:
        panels.append(f"({'cd'[hb1 is not None]}) the symmetry-breaking pitchfork at BPC1")
    # the simulation route is drawn in every panel but (b), the cycles from HB1
    crosses = (f"in ({', '.join(['a', 'c', 'd'][:2 + (asym is not None)])}) "
               if hb1 is not None else "")
    return ("Bifurcation diagram of (8) in $k_4$ (Fig. 3 of Gritli et al.): "
            r"$\theta_1^{\max}$ of the equilibrium" + eq_note + ", of "
            + ", of ".join(what) + "; stable solid, unstable dashed, special points marked "
            f"and labelled; {crosses}crosses: the simulation route (maxima after {t_trans:g} "
            "s transients). " + ", ".join(panels) + ".")


#: What each kind of curve and point of the two-parameter figure is: the legend's and
#: the caption's words come from here, for what was drawn only.
CURVE_NAMES = {"HB": "Hopf curve", "BPC": "branch-point-of-cycles curve",
               "LPC": "fold-of-cycles curve"}
CURVE_CLAUSES = {
    "HB": "the curves of the Hopf points {} of (8)",
    "BPC": "the curve of the symmetry-breaking branch point of cycles {} (where the "
           "symmetric cycles lose stability)",
    "LPC": "the curve of the fold of the unstable cycles {}"}
POINT_CLAUSES = {
    "GH": "GH: a generalised Hopf point ($\\ell_1 = 0$), where the Hopf bifurcation "
          "changes criticality",
    "BT": "BT: a Bogdanov-Takens point (a double zero eigenvalue)",
    "ZH": "ZH: a zero-Hopf point (a zero and an imaginary pair)",
    "CPC": "CPC: a cusp of cycles"}


def _curve_styles(curves) -> dict:
    """One colour and line style per curve (kind, source) in every panel."""
    from workbench.plotting import LINESTYLES, PALETTE

    ids = list(dict.fromkeys((c["kind"], c["from"]) for c in curves))
    return {i: (PALETTE[j % len(PALETTE)], LINESTYLES[j % len(LINESTYLES)])
            for j, i in enumerate(ids)}


def _curves_caption(curves, charts) -> str:
    """The caption of the two-parameter figure, naming the curves and the kinds of
    point drawn in each panel and nothing else."""
    panels = []
    for j, other in enumerate(charts):
        mine = [c for c in curves if c["parameters"][0] == other]
        clauses = []
        for kind, clause in CURVE_CLAUSES.items():
            src = list(dict.fromkeys(c["from"] for c in mine if c["kind"] == kind))
            if src:
                clauses.append(clause.format(" and ".join(src)))
        panels.append(f"({'ab'[j]}) in $({other[0]}_{other[1:]}, k_4)$: "
                      + ("; ".join(clauses) or "no curve computed"))
    kinds = {sp["kind"] for c in curves for sp in c["special_points"]}
    points = [POINT_CLAUSES[k] for k in POINT_CLAUSES if k in kinds]
    return ("Two-parameter continuation of (8) over the region where the upright "
            "equilibrium is stable (shaded, eigenvalues of (10) on a grid): "
            + "; ".join(panels) + ". " + ("; ".join(points) + "; " if points else "")
            + "the dot is the paper's gain.")


def _fig_curves(curves, charts, values):
    from matplotlib.patches import Patch

    from workbench.plotting import figure, figure_legend, mark_point

    styles = _curve_styles(curves)
    units = {"k1": "N m", "k3": "1/s"}
    fig, ax = figure(1, 2, "page", 2.6)
    for a, (other, ch) in zip(ax[0], charts.items(), strict=True):
        ga, gb = ch.grids
        a.contourf(ga, gb, ch.stable.T.astype(float), levels=[0.5, 1.5], colors=["#d6e6f4"])
        for c in (c for c in curves if c["parameters"][0] == other):
            color, ls = styles[(c["kind"], c["from"])]
            a.plot([r[other] for r in c["rows"]], [r["k4"] for r in c["rows"]], color=color,
                   ls=ls, label=f"{CURVE_NAMES[c['kind']]} of {c['from']}")
            for sp_ in c["special_points"]:
                mark_point(a, sp_[other], sp_["k4"], sp_["kind"],    # its kind's marker
                           f"{sp_['kind']} (${other[0]}_{other[1:]}$ = {sp_[other]:.4f}, "
                           f"$k_4$ = {sp_['k4']:.3f})", xytext=(6, -12))
        a.plot(values[other], values["k4"], "o", color="k", ms=3, zorder=5,
               label="the paper's gains")
        a.set_yscale("log")
        a.set_xlabel(f"${other[0]}_{other[1:]}$ ({units.get(other, '-')})")
        a.set_ylabel("$k_4$ (1/s)")
        a.set_xlim(ga[0], ga[-1])
    figure_legend(fig, extra={"equilibrium stable": Patch(color="#d6e6f4")}, ncols=4)
    return fig


def _fig4(orbits, values):
    from workbench.plotting import figure, figure_legend

    fig, ax = figure(1, 2, "page", 2.8)
    for k4, o in orbits.items():
        _, x = o.states(16)
        th = gritli.x_to_theta(x.T, values | {"k4": k4})
        ax[0, 0].plot(np.rad2deg(th[0]), np.rad2deg(th[2]), label=f"$k_4$ = {k4}")
        ax[0, 1].plot(th[1], th[3])
    ax[0, 0].set_xlabel(r"$\theta_1$ (deg)")
    ax[0, 0].set_ylabel(r"$\dot\theta_1$ (deg/s)")
    ax[0, 1].set_xlabel(r"$\theta_2$ (rad)")
    ax[0, 1].set_ylabel(r"$\dot\theta_2$ (rad/s)")
    figure_legend(fig, ncols=4)
    return fig


def _fig5(run, ref, near, c201, peaks, tau_obs, tau_lin):
    from workbench.plotting import PALETTE, figure, figure_legend

    # one colour per run in every panel: the reference, the run from -10 deg, the run
    # from 1 % off the cycle (panel (c) only)
    runs = {"ref": ("reference run (paper's initial state)", PALETTE[0]),
            "run": (r"from $\theta_1(0) = -10^\circ$", PALETTE[1]),
            "near": ("from 1 % off the cycle", PALETTE[2])}
    fig, ax = figure(1, 3, "page", 2.4)
    T = run.t[-1]
    for a, (lo, hi) in zip(ax[0, :2], ((0, 3), (T - 3, T)), strict=True):
        for key, r_ in (("ref", ref), ("run", run)):
            m = (r_.t >= lo) & (r_.t <= hi)
            a.plot(r_.t[m], np.rad2deg(r_.x[m, 0]), label=runs[key][0], color=runs[key][1])
        a.axhline(c201["theta1_max_deg"], color="k", lw=0.7, ls=":",
                  label=r"$\theta_1^{\max}$ of the cycle")
        a.set_xlabel("$t$ (s)")
        a.set_ylabel(r"$\theta_1$ (deg)")
    tau = c201["time_constant_s"]
    near_peaks = wb.envelope_time_constant(near.t, near.x[:, 0],
                                           np.deg2rad(c201["theta1_max_deg"]),
                                           (0, near.t[-1]))[1]
    for (tp, yp), key, fit, mk in ((peaks, "run", tau_obs, "."),
                                   (near_peaks, "near", tau_lin, "+")):
        if not len(tp):
            continue
        dev = np.abs(np.rad2deg(yp) - c201["theta1_max_deg"])
        ax[0, 2].semilogy(tp, dev, mk, ms=3, color=runs[key][1], label=runs[key][0])
        ax[0, 2].annotate(f"fit {fit:.0f} s", (tp[len(tp) // 4], dev[len(tp) // 4]),
                          textcoords="offset points", xytext=(4, 4), color=runs[key][1])
        k = len(tp) // 2
        ax[0, 2].semilogy(tp, dev[k] * np.exp(-(tp - tp[k]) / tau), "k--", lw=0.7)
    ax[0, 2].plot([], [], "k--", lw=0.7, label=rf"$e^{{-t/\tau}}$, $\tau = -T/\ln|\mu|$ = "
                  f"{tau:.0f} s")
    ax[0, 2].set_xlabel("$t$ (s)")
    ax[0, 2].set_ylabel(r"$|\theta_1^{\mathrm{peak}} - \theta_1^{\max}|$ (deg)")
    figure_legend(fig)
    return fig


#: What the headline numbers of ``summary.json`` are, (symbol, unit, meaning) per key
#: (``workbench.notation.HEADLINES``: paths, ``[field=value]`` list entries, ``*``): the
#: report shows them so.  Read without importing the script, as ``NAME``.
HEADLINES = {
    "special_points[label=HB1].k4": ("k_4", "1/s", "Hopf point HB1 of the upright "
                                     "equilibrium"),
    "special_points[label=HB2].k4": ("k_4", "1/s", "Hopf point HB2 of the upright "
                                     "equilibrium"),
    "special_points[label=HB2].period": ("T", "s", "period of the cycles born at HB2"),
    "special_points[label=BPC1].k4": ("k_4", "1/s", "symmetry-breaking branch point of "
                                      "cycles BPC1 on the cycles from HB2"),
    "special_points[label=BPC1].period": ("T", "s", "period of the cycle at BPC1"),
    "special_points[label=LPC1].k4": ("k_4", "1/s", "fold LPC1 of the cycles from HB1"),
    "special_points[label=BPC2].k4": ("k_4", "1/s", "branch point of cycles BPC2 on the "
                                      "cycles from HB1"),
    "special_points[label=PD1].k4": ("k_4", "1/s", "period doubling PD1 on the asymmetric "
                                     "cycles"),
    "special_points[label=PD1].period": ("T", "s", "period of the cycle at PD1"),
    "cycles[k4=27.201].period": ("T", "s", "period of the cycle at $k_4 = 27.201$ (Fig. 5)"),
    "cycles[k4=27.201].theta1_max_deg": ("\\theta_1^{\\max}", "deg", "amplitude of the "
                                         "cycle at $k_4 = 27.201$"),
    "fig5.tau_predicted_s": ("\\tau", "s", "time constant of the slowest Floquet multiplier "
                             "at $k_4 = 27.201$"),
    "fig5.tau_observed_s": ("\\tau", "s", "time constant fitted to the peaks of the run "
                            "from $\\theta_1(0) = -10^\\circ$ (Fig. 5)"),
    "fig5.tau_observed_near_cycle_s": ("\\tau", "s", "time constant fitted to the peaks of "
                                       "a run from 1 % off the cycle"),
    "simulation_diagram.t_transient_s": ("", "s", "transient left out before the maxima of "
                                         "the simulation route"),
}
