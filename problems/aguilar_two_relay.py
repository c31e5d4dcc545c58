"""aguilar-two-relay: two-relay oscillations of the Quanser IWP (Aguilar et al.).

* DF design (13)-(16) with quadrant identification and the stability condition (17)/(23),
  cross-checked by python-control's ``describing_function_response``;
* the exact periodic orbit of the relay loop (switching-time BVP, matrix exponentials),
  its Floquet multipliers (saltation matrices) and a sliding check, which make the DF
  error a measured number;
* the nonlinear pendulum (1) under (3), (5) and the relays from q(0) = (3.1, 0.1),
  event-driven and at the experiment's 400 Hz, with the pendulum amplitude estimate A^r;
* the branch of relay orbits of the pendulum in the design frequency Omega (issue 26):
  the relays redesigned by (13)-(16) at each Omega for the fixed A1, each orbit by
  multi-segment collocation (workbench.hybrid), beside the linear plant's exact orbit and
  the describing-function prediction, and where the prediction's error passes 1, 5, 10 %.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from workbench.continuation import ContinuationOptions
from workbench.core import complex_pairs
from workbench.models import aguilar
from workbench.models.base import Parameter
from workbench.papers.aguilar import nmpc as AN
from workbench.papers.aguilar import relay as R
from workbench.papers.aguilar import relay_branch as RB
from workbench.problem import Check, ProblemResult, ProblemRun
from workbench.report import Column

NAME = "aguilar-two-relay"
DESCRIPTION = "Aguilar et al.: two-relay DF design, exact relay orbits, nonlinear IWP loop"
#: The paper this problem reproduces (a key of workbench.papers.REFERENCES).
REFERENCE = "aguilar"
PARAMETERS = aguilar.parameters() + [
    Parameter("Omega", 12.0, "rad/s", "Aguilar et al., Sect. IV-B", "experiment frequency",
              lower=0.0, upper=1000.0),
    Parameter("A1", 0.005, "rad", "Aguilar et al., Sect. IV-B", "experiment amplitude of y",
              lower=0.0, upper=1.0),
    Parameter("t_final", 10.0, "s", "Aguilar et al., Fig. 5-6", "simulated time",
              lower=0.5, upper=200.0, lower_strict=False),
]
DEFAULT_SEED = None
#: What the numbers are for on the defaults (captions name overridden inputs instead).
SECT4 = "the plant and gains of Sect. IV"
GRID = [(w, a) for w in (5.0, 8.0, 12.0, 15.0, 20.0) for a in (0.002, 0.005, 0.01)]
#: Table I as printed (Omega, A1, quadrant, c1, c2, measured Omega^r, A1^r).
PAPER_TABLE1 = [(1.0, 0.3, "Q3", -0.333, 0.333, 1.04, 0.28),
                (2.0, 0.2, "Q2", 0.0444, 0.3110, 1.79, 0.04),
                (2.5, 0.1, "Q1", 0.211, -0.741, 2.2, 0.1)]
#: Checked values for Omega = 12, A1 = 0.005 (docs/papers.md).
ERRATA = {"xi": -0.0468, "c1": 11.07, "c2": -0.518, "slope": -1.28, "omega": 11.83,
          "amplitude": 0.00512}
PAPER_PRINTED = {"slope": -0.1070, "rhs": 0.0039}
IC = [3.1, 0.1, 0.0, 0.0]
#: The relay branch in Omega (issue 26): its range and largest arclength step, full and
#: fast; each orbit re-checked by simulation over this many periods.  Down to 4 with
#: ds_max 0.1 the branch took 53 orbits and about 3 min (CPU 110 s with the re-checks at
#: ds_max 0.25: 172 s of this problem's 263 s) and ends at a grazing at Omega = 4.61
#: (tests/test_hybrid.py): from 5 and with ds_max 0.5 the full run of every problem
#: stays under 10 min (the crossings of 1, 5, 10 % are interpolated between orbits).
BRANCH = {"range": (5.0, 40.0), "ds_max": 0.5, "note": "the branch goes on below 5 to "
          "a grazing at about 4.61 rad/s, left out for time"}
BRANCH_FAST = {"range": (10.0, 14.0), "ds_max": 0.25, "note": "fast mode"}
RECHECK_PERIODS = 2
#: The errata's frequency of the exact relay orbit at Omega = 12, A1 = 0.005 (rad/s),
#: to its printed digits.
ERRATA_OMEGA_ORBIT = 11.8299


def _row(values, omega, A1, t_final, fast):
    d = R.design(values, omega, A1)
    o = R.exact_orbit(values, d.c1, d.c2, omega, A1)
    nl = R.simulate(values, d.c1, d.c2, IC, nonlinear=True, t_final=t_final)
    cc = R.df_crosscheck(values, d)
    return {"design": d, "orbit": o, "sim": nl, "crosscheck": cc}


def main(params=None, *, fast=False, seed=None, progress=None) -> ProblemResult:
    run = ProblemRun(NAME, PARAMETERS, params, fast=fast, seed=seed, progress=progress)
    values = run.model_values(aguilar.linearised_loop())
    c = _compute(run, values)
    c.rb = _relay_branch(run, c)
    _check(run, c)
    _check_branch(run, c)
    _tabulate(run, c)
    _tabulate_branch(run, c)
    _draw(run, c)
    _draw_branch(run, c)
    return run.result(
        _summary(c) | {"relay_branch": c.rb.to_summary()},
        params={**values, "Omega": c.Om, "A1": c.A1, "t_final": c.tf},
        settings={"grid": c.grid, "ic": IC, "relay_branch": c.branch_settings},
        conventions={"W": "C (sI - A)^-1 B of (6)", "N": "4 (c1 + j c2) / (pi A1), (9)",
                     "quadrants": "Sect. III-A (Re > 0, Im >= 0 is Q1, ...)",
                     "stability": "(23): d arg W / d ln omega < -xi / (xi^2 + 1)",
                     "normal_form": "eta', eta'', R, H derived from (1) (see "
                                    "workbench/papers/aguilar/model.py)",
                     "amplitudes": "half the peak-to-peak over the second half of the run"},
        tolerances={"orbit_newton": R.RelayOrbitOptions().tol, "cvodes": 1e-10},
        data={"rows": c.rows, "sampled": c.s400, "relay_branch": c.rb},
    )


def _compute(run: ProblemRun, values: dict) -> SimpleNamespace:
    """The designs of the grid (DF design, exact orbit, nonlinear loop), the linear loop
    on the exact orbit, the 400 Hz experiment and the NMPC beside the relays."""
    v = run.values
    Om, A1, tf_ = v["Omega"], v["A1"], v["t_final"]
    grid = GRID if not run.fast else [(12.0, 0.005), (5.0, 0.01), (20.0, 0.002)]
    if (Om, A1) not in grid:
        grid = [(Om, A1)] + grid
    points = [(w, a) for w, a, *_ in PAPER_TABLE1] + grid
    rows = {}
    with run.stage("designs"):
        for w, a in points:
            run.say(f"Omega = {w:g}, A1 = {a:g}: DF design, exact orbit, nonlinear loop")
            rows[(w, a)] = _row(values, w, a, tf_, run.fast)
    e = rows[(12.0, 0.005)]
    d, o = e["design"], e["orbit"]
    with run.stage("linear_check", "exact orbit vs event-driven simulation of the linear "
                   "loop"):
        lin = R.simulate(values, d.c1, d.c2, o.x0, nonlinear=False, t_final=6.0,
                         t_from=3.0)
    with run.stage("experiment", "experiment: 400 Hz sampled relays, pendulum amplitude"):
        s400 = R.simulate(values, d.c1, d.c2, IC, nonlinear=True, t_final=tf_, sampled_hz=400)
        outside = R.simulate(values, d.c1, d.c2, [np.pi + 0.35, 0.0, 0.0, 0.0],
                             nonlinear=True, t_final=tf_)
    # -- the same oscillation by NMPC at 400 Hz on (1) (issue 15) ------------------------
    t_nm = min(tf_, 4.0) if run.fast else tf_
    with run.stage("nmpc_vs_relay", "NMPC at 400 Hz tracking the design's oscillation, "
                   "beside the relay loop"):
        d_ex = rows[(Om, A1)]["design"]        # the relays designed for (Omega, A1)
        cmp_nm = AN.compare_with_relay(values, Om, A1, d_ex.c1, d_ex.c2, IC, t_final=t_nm)
    return SimpleNamespace(
        values=values, Om=Om, A1=A1, tf=tf_, grid=grid, rows=rows, d=d, o=o, nl=e["sim"],
        lin=lin, s400=s400, outside=outside, t_nm=t_nm, cmp_nm=cmp_nm,
        Ar_printed=aguilar.pendulum_amplitude_printed(Om, A1, values),
        Ar_fh=aguilar.pendulum_amplitude_first_harmonic(Om, A1, values),
        Ar_exact=aguilar.pendulum_amplitude_first_harmonic(o.omega, o.amplitude, values))


def _check(run: ProblemRun, c: SimpleNamespace) -> None:
    """The design against harmonic balance, python-control and the errata; the exact
    orbit against the simulations; the NMPC against the prescribed oscillation."""
    rows, d, o, nl = c.rows, c.d, c.o, c.nl
    hb = max(r["design"].hb_residual for r in rows.values())
    run.claim("DF design satisfies the harmonic balance (10) at every point", hb < 1e-12,
              hb, 0.0, 1e-12, "|1 + W(j Omega) N(A1)|")
    worst_cc = max(max(r["crosscheck"].get("rel_error_A", 1), r["crosscheck"].get(
        "rel_error_omega", 1)) for r in rows.values())
    run.claim("python-control describing_function_response finds the design point",
              worst_cc < 1e-4, worst_cc, 0.0, 1e-4,
              "relative distance of the nearest intersection (grid estimate)")
    # the errata's numbers are for the printed plant at (Omega, A1) = (12, 0.005), which
    # is always in the grid: they depend on the model parameters only
    MI = {"kind": "paper", "inputs": tuple(c.values)}
    run.claim("Omega = 12 lies in Q3 (errata)", d.quadrant == "Q3", d.quadrant, "Q3", **MI)
    for name, value, key, tol in (
            ("xi at Omega = 12 (errata -0.0468)", d.xi, "xi", 2e-3),
            ("c1 (errata 11.07)", d.c1, "c1", 0.01), ("c2 (errata -0.518)", d.c2, "c2", 1e-3),
            ("d arg W / d ln omega at 12 (errata -1.28)", d.stability_lhs, "slope", 0.005),
            ("exact orbit frequency (errata 11.83)", o.omega, "omega", 0.005),
            ("exact orbit amplitude (errata 0.00512)", o.amplitude, "amplitude", 5e-6)):
        run.check(name, value, ERRATA[key], tol, relative=False, **MI)
    run.check("exact orbit vs event-driven linear loop: frequency", c.lin.omega, o.omega,
              1e-6)
    # the simulated amplitude is read off a 1 ms output grid: a peak sampled off its
    # instant is low by at most (omega dt)^2 / 8 of the amplitude (cosine expansion)
    grid_tol = max(1e-5, (o.omega * 1e-3) ** 2 / 8)
    run.check("exact orbit vs event-driven linear loop: amplitude", c.lin.amplitude,
              o.amplitude, grid_tol, note="1 ms output grid: (omega dt)^2/8")
    run.check("nonlinear pendulum: y oscillates on the exact orbit (exact linearisation)",
              nl.omega, o.omega, 1e-6)
    run.claim("exact orbit stable (multipliers) and DF condition (23) agree",
              o.stable == d.df_stable, f"{o.stable}/{d.df_stable}")
    run.claim("no sliding on the design orbit (transversal switches)", not o.sliding,
              o.transversality)
    q1 = rows[(1.0, 0.3)]["design"].quadrant
    run.claim("Table I's Omega = 1 lies in Q4 for this W (errata; the paper says Q3)",
              q1 == "Q4", q1, "Q4", **MI)
    s400 = c.s400
    run.claim("400 Hz sampled loop oscillates within 5 % of the exact orbit",
              abs(s400.omega / o.omega - 1) < 0.05 and s400.success, s400.omega, o.omega,
              0.05)
    _check_nmpc(run, c)


def _check_nmpc(run: ProblemRun, c: SimpleNamespace) -> None:
    """The NMPC at 400 Hz reaches the prescribed frequency and amplitude within its
    torque bound (not applicable where the inputs leave the design point of Sect. IV)."""
    Om, A1 = c.Om, c.A1
    nm = c.cmp_nm["rows"][1]
    nopt = AN.OscillationNMPCOptions()
    # the oscillation is measured over the run's second half: with fewer than two periods
    # there the checks cannot be evaluated (not applicable, because of t_final)
    short = ("t_final",) if c.t_nm / 2 * Om / (2 * np.pi) < 2 else ()
    # how closely the NMPC reaches the oscillation is a property of the workbench's tuning
    # (weights, |tau| bound) at the design point of Sect. IV, not a method check: with
    # other inputs it is reported in the table and these two checks are not applicable
    off = tuple(sorted(set(run.overrides) - {"t_final"})) + short
    why = ("fewer than two periods of Omega in the second half of the run" if short else
           f"Omega Ts = {Om * nopt.Ts:.3g} rad: too few samples per period"
           if Om * nopt.Ts > 0.5 else
           "the torque bound is active: raise tau_max or lower A1"
           if nm["tau_peak"] >= 0.999 * nopt.tau_max else "")
    run.add_check(Check("NMPC on (1) at 400 Hz reaches the prescribed frequency (within "
                        "1 %)", nm["status"] == "success" and abs(nm["omega"] / Om - 1) < 0.01,
                        nm["omega"], Om, 0.01, note=why, overridden=off))
    run.add_check(Check("NMPC on (1) at 400 Hz reaches the prescribed amplitude of y "
                        "(within 5 %)", abs(nm["amplitude"] / A1 - 1) < 0.05,
                        nm["amplitude"], A1, 0.05, note=why, overridden=off))
    run.claim("NMPC torque within its bound", nm["tau_peak"] <= nopt.tau_max + 1e-9,
              nm["tau_peak"], nopt.tau_max)


def _tabulate(run: ProblemRun, c: SimpleNamespace) -> None:
    """The designs of Table I and the grid, Table I as printed, the experiment, and the
    NMPC beside the relays (in that order in the results)."""
    rows = c.rows
    dt = run.table("designs", "The designs of Table I: describing-function design, exact "
                   "relay orbit and nonlinear loop from $q(0) = (3.1, 0.1)$, event-driven "
                   f"({run.inputs(SECT4)})",
                   [Column("Omega", "rad/s", ".4g"), Column("A1", "rad", ".4g"),
                    Column("quadrant"), Column("c1", "", ".5g"), Column("c2", "", ".5g"),
                    Column("dargW/dlnw", "", ".4f",
                           tex=r"$\frac{\mathrm{d}\arg W}{\mathrm{d}\ln\omega}$"),
                    Column("-xi/(xi^2+1)", "", ".4f", tex=r"$\frac{-\xi}{\xi^2+1}$"),
                    Column("DF stable"), Column("orbit Omega", "rad/s", ".6g",
                                                tex=r"orbit $\Omega$"),
                    Column("orbit A", "rad", ".5g", tex="orbit $A$"),
                    Column("max |mu| nontrivial", "", ".4f", tex=r"$\max|\mu|$ nontrivial"),
                    Column("orbit stable"),
                    Column("sim Omega", "rad/s", ".6g", tex=r"sim.\ $\Omega$"),
                    Column("sim A", "rad", ".5g", tex=r"sim.\ $A$"),
                    Column("DF error Omega", "%", ".2f", tex=r"DF error $\Omega$"),
                    Column("DF error A", "%", ".2f", tex="DF error $A$"),
                    Column("orbit status")],
                   notes=("DF error = (orbit - design) / design. The first three rows are the "
                          "$(\\Omega, A_1)$ of the paper's Table I; for this $W$ they lie in "
                          "Q4 ($c_1 < 0$) and no symmetric four-switch orbit exists there "
                          "(status). The simulated $y$ of the nonlinear loop equals the orbit "
                          "of the linear loop (6): (3), (5) linearise exactly."), key=2)
    for (w, a), r in rows.items():
        d_, o_, s_ = r["design"], r["orbit"], r["sim"]
        nt = np.delete(o_.multipliers, int(np.argmin(np.abs(o_.multipliers - 1)))) \
            if o_.multipliers.size else np.array([np.nan])
        ok = o_.success
        dt.add(w, a, d_.quadrant, d_.c1, d_.c2, d_.stability_lhs, d_.stability_rhs,
               d_.df_stable, o_.omega if ok else None, o_.amplitude if ok else None,
               float(np.max(np.abs(nt))) if ok else None, o_.stable if ok else None,
               s_.omega, s_.amplitude, 100 * (o_.omega / w - 1) if ok else None,
               100 * (o_.amplitude / a - 1) if ok else None, o_.status)
    pt = run.table("paper_table1", "Table I of Aguilar et al. as printed, beside the design "
                   f"rules applied to the stated $W(s)$ ({run.inputs(SECT4)})",
                   [Column("Omega", "rad/s", ".3g"), Column("A1", "rad", ".3g"),
                    Column("paper quadrant"), Column("paper c1", "", ".4g", tex="paper $c_1$"),
                    Column("paper c2", "", ".4g", tex="paper $c_2$"),
                    Column("paper Omega^r", "rad/s", ".3g", tex=r"paper $\Omega^r$"),
                    Column("paper A1^r", "rad", ".3g", tex="paper $A_1^r$"),
                    Column("our quadrant"), Column("our c1", "", ".4g", tex="our $c_1$"),
                    Column("our c2", "", ".4g", tex="our $c_2$")],
                   notes=("Table I was made with a plant or gains the paper does not state "
                          "(errata): $W(j1)$ lies in Q4, not Q3."), key=2)
    for w, a, q, c1p, c2p, wr, ar in PAPER_TABLE1:
        d_ = rows[(w, a)]["design"]
        pt.add(w, a, q, c1p, c2p, wr, ar, d_.quadrant, d_.c1, d_.c2)
    _tabulate_experiment(run, c)


def _tabulate_experiment(run: ProblemRun, c: SimpleNamespace) -> None:
    """The experiment at (Omega, A1) and the NMPC beside the relays."""
    Om, A1 = c.Om, c.A1
    xt = run.table("experiment", f"The experiment $\\Omega = {Om:g}$ rad/s, $A_1 = {A1:g}$ "
                   f"({run.inputs(SECT4)}): design, exact orbit, "
                   "simulations and the pendulum amplitude",
                   [Column("quantity"), Column("value", "", ".6g", uniform=False),
                    Column("paper", "", ".4g", uniform=False), Column("note")])
    d, o, nl, s400 = c.d, c.o, c.nl, c.s400
    for q, v_, pv_, note in (
            ("quadrant", d.quadrant, None, ""),
            (r"$\xi$", d.xi, None, "errata -0.0468"),
            ("$c_1$", d.c1, None, "errata 11.07"), ("$c_2$", d.c2, None, "errata -0.518"),
            (r"$\mathrm{d}\arg W / \mathrm{d}\ln\omega$", d.stability_lhs,
             PAPER_PRINTED["slope"], "(23); the printed -0.1070 does not follow from $W$"),
            (r"$-\xi / (\xi^2 + 1)$", d.stability_rhs, PAPER_PRINTED["rhs"],
             "(23); the printed 0.0039 does not follow from $W$"),
            (r"exact orbit $\Omega$ [rad/s]", o.omega, None, "errata 11.83"),
            ("exact orbit amplitude of $y$ [rad]", o.amplitude, None, "errata 0.00512"),
            (r"Floquet multipliers $|\mu|$", ", ".join(f"{abs(m):.5f}" for m in o.multipliers),
             None, r"one is 1 (trivial); 0.988 is the slow $p_1$ mode $e^{-KT/J_1}$"),
            (r"event-driven nonlinear loop $\Omega$ [rad/s]", nl.omega, None,
             "same $y$ as the linear loop"),
            (r"400 Hz sampled loop $\Omega$ [rad/s]", s400.omega, None,
             r"sampling delay lowers $\Omega$"),
            ("400 Hz sampled loop amplitude of $y$ [rad]", s400.amplitude, None, ""),
            ("pendulum amplitude, simulated (event-driven) [rad]", nl.pendulum_amplitude,
             None, "(max - min of $q_1$) / 2, steady state"),
            ("pendulum amplitude, simulated (400 Hz) [rad]", s400.pendulum_amplitude, None, ""),
            ("$A^r$ as printed (end of Sect. IV)", c.Ar_printed, None,
             "dimensionally inconsistent: the $K$ of $K p_1'$ is missing"),
            (r"$A^r$ first harmonic, design $(\Omega, A_1)$", c.Ar_fh, None,
             r"$(\Omega A_1 / h) J_1 \Omega / \sqrt{J_1^2 \Omega^2 + K^2}$"),
            ("$A^r$ first harmonic, exact orbit", c.Ar_exact, None,
             r"the gap to the simulation: harmonics of the relay orbit, "
             r"$\sin q_1 \approx q_1$")):
        xt.add(q, v_, pv_, note)
    mt = run.table("nmpc_vs_relay", f"The oscillation $\\Omega = {Om:g}$ rad/s, $A_1 = {A1:g}$ "
                   "by the two-relay loop and by NMPC on the pendulum (1), both at 400 Hz "
                   f"from $q(0) = (3.1, 0.1)$ ({run.inputs(SECT4)})",
                   [Column("loop"), Column("Omega reached", "rad/s", ".4f",
                                           tex="$\\Omega$ reached"),
                    Column("amplitude of y", "rad", ".5f", tex="amplitude of $y$"),
                    Column("RMS tau", "N m", ".4f", tex="RMS $\\tau$"),
                    Column("peak tau", "N m", ".4f", tex="peak $|\\tau|$"),
                    Column("chattering", "N m/s", ".4g")],
                   notes=("Over the second half of the run. Chattering: total variation of "
                          "the wheel torque per second. The NMPC prescribes "
                          "$y_r = A_1 \\sin \\Omega t$ and computes $\\tau$ of (1) "
                          "directly (real-time iteration on HPIPM, horizon one period, "
                          f"$|\\tau| \\le {AN.OscillationNMPCOptions().tau_max:g}$ N m); "
                          "the relay loop reaches its own orbit's frequency and amplitude."))
    for r in c.cmp_nm["rows"]:
        mt.add(r["loop"], r["omega"], r["amplitude"], r["tau_rms"], r["tau_peak"],
               r["total_variation_per_s"])


def _design_row(w: float, a: float, r: dict) -> dict:
    """One design of the grid as recorded in ``summary.json``."""
    d_, o_, s_ = r["design"], r["orbit"], r["sim"]
    ok = o_.success
    return {"omega": w, "A1": a, "quadrant": d_.quadrant, "c1": d_.c1,
            "c2": d_.c2, "stability_lhs": d_.stability_lhs,
            "stability_rhs": d_.stability_rhs, "df_stable": d_.df_stable,
            "orbit_status": o_.status,
            "orbit_omega": o_.omega if ok else None,
            "orbit_amplitude": o_.amplitude if ok else None,
            "orbit_multipliers": complex_pairs(o_.multipliers) if ok else None,
            "orbit_sliding": len(o_.sliding) if ok else None,
            "sim_status": s_.status, "sim_omega": s_.omega,
            "sim_amplitude": s_.amplitude,
            "sim_pendulum_amplitude": s_.pendulum_amplitude,
            "python_control": {k: v for k, v in r["crosscheck"].items()
                               if k != "intersections"}}


def _summary(c: SimpleNamespace) -> dict:
    """The headline numbers (``summary.json``)."""
    designs = [_design_row(w, a, r) for (w, a), r in c.rows.items()]
    s400 = c.s400
    return {"designs": designs,
            "experiment": next(dd for dd in designs if dd["omega"] == c.Om
                               and dd["A1"] == c.A1)
            | {"sampled_400hz": {"omega": s400.omega, "amplitude": s400.amplitude,
                                 "pendulum_amplitude": s400.pendulum_amplitude,
                                 "status": s400.status},
               "pendulum_amplitude_sim": c.nl.pendulum_amplitude,
               "Ar_printed": c.Ar_printed, "Ar_first_harmonic": c.Ar_fh,
               "Ar_first_harmonic_exact_orbit": c.Ar_exact},
            "nmpc_vs_relay": {"rows": [{k: v for k, v in r.items() if k != "step_ms_p95"}
                                       for r in c.cmp_nm["rows"]]},
            "paper_table1": [dict(zip(("omega", "A1", "quadrant", "c1", "c2", "omega_r",
                                       "A1_r"), r, strict=False)) for r in PAPER_TABLE1]}


# -- the relay branch in Omega (issue 26) ------------------------------------------------
def _relay_branch(run: ProblemRun, c: SimpleNamespace):
    """The pendulum's relay orbits continued in Omega from the design (Omega, A1), each
    re-checked by event-driven simulation (:func:`relay_branch.relay_branch`)."""
    b = BRANCH_FAST if run.fast else BRANCH
    lo, hi = b["range"]
    # the design frequency starts the branch: an Omega outside the range widens it
    lo, hi = min(lo, 0.9 * c.Om), max(hi, 1.1 * c.Om)
    with run.stage("relay_branch", f"relay orbits of the pendulum (1) in Omega in "
                   f"[{lo:g}, {hi:g}], the relays redesigned at each Omega") as st:
        opts = ContinuationOptions(p_min=lo, p_max=hi, ds=0.02, ds_max=b["ds_max"],
                                   max_time=st.cap(600.0))
        rb = RB.relay_branch(c.values, A1=c.A1, omega0=c.Om, omega_range=(lo, hi),
                             options=opts, recheck_periods=RECHECK_PERIODS)
    c.branch_settings = {"range": [lo, hi], "ds": opts.ds, "ds_max": opts.ds_max,
                         "note": b["note"],
                         "recheck_periods": RECHECK_PERIODS,
                         "thresholds_pct": list(RB.THRESHOLDS)}
    run.say(f"relay branch: {rb.message}")
    return rb


def _check_branch(run: ProblemRun, c: SimpleNamespace) -> None:
    """Every orbit of the branch by simulation, against the linear plant's exact orbit
    and the design rule; the design point against the errata."""
    rb, rows = c.rb, c.rb.rows
    run.claim("relay branch in Omega computed (both directions end at the range or at a "
              "located end of the segment sequence)", rb.status == "success" and
              bool(rows), rb.status, "success", note=rb.message)
    if not rows:
        return
    same = all(r.get("sim_same_sequence", False) for r in rows)
    t_err = max(r.get("sim_switch_time_error", np.inf) for r in rows)
    p_err = max(r.get("sim_period_error", np.inf) for r in rows)
    run.claim(f"relay branch: every orbit re-checked by event-driven simulation over "
              f"{RECHECK_PERIODS} periods (same switching sequence, switching times)",
              same and t_err <= 1e-8, t_err, 0.0, 1e-8,
              f"{len(rows)} orbits; largest switching-time error (s)")
    run.claim("relay branch: period by simulation", same and p_err <= 1e-8, p_err, 0.0,
              1e-8, "largest |T_sim - T| (s)")
    lin = [r for r in rows if r["omega_linear"] is not None]
    gap_w = max((abs(r["omega_orbit"] / r["omega_linear"] - 1) for r in lin),
                default=np.inf)
    gap_a = max((abs(r["A_orbit"] / r["A_linear"] - 1) for r in lin), default=np.inf)
    run.claim("relay branch: pendulum orbit = linear-plant orbit (6) in frequency "
              "((3), (5) linearise (1) exactly)", len(lin) == len(rows) and gap_w <= 1e-8,
              gap_w, 0.0, 1e-8, "largest relative difference; matrix exponentials")
    run.claim("relay branch: pendulum orbit = linear-plant orbit (6) in amplitude",
              len(lin) == len(rows) and gap_a <= 1e-8, gap_a, 0.0, 1e-8,
              "largest relative difference")
    path = max(max(abs(r["c1"] / d.c1 - 1), abs(r["c2"] / d.c2 - 1)) for r, d in (
        (r, R.design(c.values, r["Omega"], c.A1)) for r in rows))
    run.claim("relay branch: the relays are the design (13)-(16) at each Omega",
              path <= 1e-9, path, 0.0, 1e-9, "largest relative difference of c1, c2")
    start = min(rows, key=lambda r: abs(r["Omega"] - c.Om))
    run.check(f"relay branch: orbit frequency at the design Omega = {c.Om:g} (errata "
              f"{ERRATA_OMEGA_ORBIT})", start["omega_orbit"], ERRATA_OMEGA_ORBIT, 5e-5,
              "half a unit of the printed last digit", relative=False, kind="paper",
              inputs=tuple(c.values) + ("Omega", "A1"))


def _crossings(c: SimpleNamespace) -> list[dict]:
    """The DF-error crossings of the branch, each with the rows on both sides."""
    rows = c.rb.rows
    out = []
    for s in c.rb.special_points:
        if not s["kind"].startswith("DF_ERROR_"):
            continue
        k = next(i for i in range(1, len(rows)) if rows[i]["Omega"] >= s["Omega"])
        out.append(s | {"threshold": float(s["kind"][9:-1]), "before": rows[k - 1],
                        "after": rows[k], "row": k})
    return out


def _tabulate_branch(run: ProblemRun, c: SimpleNamespace) -> None:
    """The branch (one row per orbit) and where the DF error passes 1, 5, 10 %."""
    rows, rb = c.rb.rows, c.rb
    lo, hi = c.branch_settings["range"]
    cross = _crossings(c)
    marks: dict[int, list[str]] = {}
    for x in cross:
        marks.setdefault(x["row"], []).append(f"{x['threshold']:g} % at {x['Omega']:.4g}")
    bt = run.table("relay_branch", "Relay orbits of the pendulum (1) in the design "
                   f"frequency $\\Omega$ over [{lo:g}, {hi:g}] rad/s, the relays redesigned "
                   f"by (13)-(16) at each $\\Omega$ for $A_1 = {c.A1:g}$ rad, beside the "
                   "exact orbit of the linear plant (6) and the describing-function "
                   f"prediction ({run.inputs(SECT4)})",
                   [Column("Omega", "rad/s", ".6g", tex=r"$\Omega$"), Column("c1", "", ".6g"),
                    Column("c2", "", ".6g"),
                    Column("omega_orbit", "rad/s", ".6g", tex=r"$\omega_{\mathrm{orbit}}$"),
                    Column("A_orbit", "rad", ".6g", tex=r"$A_{\mathrm{orbit}}$"),
                    Column("omega_linear", "rad/s", ".6g", tex=r"$\omega_{\mathrm{lin}}$"),
                    Column("omega_df", "rad/s", ".6g", tex=r"$\omega_{\mathrm{DF}}$"),
                    Column("A_df", "rad", ".6g", tex=r"$A_{\mathrm{DF}}$"),
                    Column("df_error_pct", "%", ".4g", tex=r"DF error $\omega$"),
                    Column("df_amplitude_error_pct", "%", ".4g", tex="DF error $A$"),
                    Column("stable"), Column("DF error passes")],
                   notes=("Each orbit by multi-segment collocation (four segments, "
                          "saltation multipliers) and re-checked by event-driven "
                          f"simulation over {RECHECK_PERIODS} periods. DF error = "
                          "|orbit - prediction| / prediction; the DF predicts "
                          "$\\omega = \\Omega$, $A = A_1$. Last column: the threshold "
                          "passed between this row and the one above, at the interpolated "
                          "$\\Omega$."), key=1)
    for i, r in enumerate(rows):
        bt.add(r["Omega"], r["c1"], r["c2"], r["omega_orbit"], r["A_orbit"],
               r["omega_linear"], r["omega_df"], r["A_df"], r["df_error_pct"],
               r["df_amplitude_error_pct"], r["stable"], "; ".join(marks.get(i, [])))
    ct = run.table("relay_branch_crossings", "Where the describing-function frequency "
                   f"error passes 1, 5 and 10 % along the relay branch ($A_1 = {c.A1:g}$ "
                   f"rad, $\\Omega$ in [{lo:g}, {hi:g}] rad/s; {run.inputs(SECT4)})",
                   [Column("threshold", "%", ".3g"),
                    Column("Omega", "rad/s", ".5g", tex=r"$\Omega$ (interpolated)"),
                    Column("Omega below", "rad/s", ".6g", tex=r"$\Omega$ before"),
                    Column("error below", "%", ".4g", tex="error before"),
                    Column("Omega above", "rad/s", ".6g", tex=r"$\Omega$ after"),
                    Column("error above", "%", ".4g", tex="error after"),
                    Column("stable")],
                   notes=("Linear interpolation of the DF frequency error between the two "
                          "orbits of the branch around each crossing. A threshold the "
                          "branch never passes in this range has no row; the range of "
                          "the error: "
                          f"{min(r['df_error_pct'] for r in rows):.3g} to "
                          f"{max(r['df_error_pct'] for r in rows):.3g} %." if rows else
                          "No orbit: " + rb.message), key=1)
    for x in cross:
        ct.add(x["threshold"], x["Omega"], x["before"]["Omega"], x["before"]["df_error_pct"],
               x["after"]["Omega"], x["after"]["df_error_pct"], x["after"]["stable"])


def _draw_branch(run: ProblemRun, c: SimpleNamespace) -> None:
    """The DF error along the relay branch."""
    if not c.rb.rows:
        return
    lo, hi = c.branch_settings["range"]
    run.figure("fig10_relay_branch", lambda: _branch_figure(c),
               "The describing function's error along the branch of relay orbits of the "
               "pendulum (1) in the design frequency $\\Omega$ (relays redesigned by "
               f"(13)-(16) at each $\\Omega$, $A_1 = {c.A1:g}$ rad; $\\Omega$ from {lo:g} "
               f"to {hi:g} rad/s with arclength steps up to {c.branch_settings['ds_max']:g}, "
               f"{c.branch_settings['note']}): (a) the frequency error "
               "$|\\omega_{\\mathrm{orbit}} - \\Omega| / \\Omega$, (b) the amplitude error "
               "$|A_{\\mathrm{orbit}} - A_1| / A_1$, in per cent; stable orbits solid, "
               + ("unstable dashed, " if any(r["stable"] is False for r in c.rb.rows)
                  else "(no unstable orbit on this range), ")
               + "the levels of 1, 5 and 10 per cent that the errors reach "
               "dotted, the design "
               "point and the points where the frequency error passes them marked (stars; their "
               "values in the table of crossings).")


def _branch_figure(c: SimpleNamespace):
    from workbench.plotting import figure, mark_point, place_labels, plot_segments

    rows = c.rb.rows
    om = [r["Omega"] for r in rows]
    stable = [r["stable"] for r in rows]
    fig, ax = figure(1, 2, "page", 2.6)
    for a, key, what in ((ax[0, 0], "df_error_pct", "frequency"),
                         (ax[0, 1], "df_amplitude_error_pct", "amplitude")):
        plot_segments(a, om, [r[key] for r in rows], stable, label="relay orbits")
        vals = [r[key] for r in rows]
        for thr in RB.THRESHOLDS:
            if not min(vals) <= thr <= max(vals):   # a level the errors never reach
                continue
            a.axhline(thr, color="0.5", lw=0.6, ls=":")
            a.annotate(f"{thr:g} %", (1.0, thr), xycoords=("axes fraction", "data"),
                       xytext=(-2, 2), textcoords="offset points", ha="right",
                       fontsize=6, color="0.4")
        if max(vals) > 20 * min(vals):
            a.set_yscale("log")
        a.set_xlabel(r"$\Omega$ (rad/s)")
        a.set_ylabel(f"DF {what} error (%)")
    d = min(rows, key=lambda r: abs(r["Omega"] - c.Om))
    mark_point(ax[0, 0], d["Omega"], d["df_error_pct"], "design", "")
    items = [(d["Omega"], d["df_error_pct"], f"design {d['Omega']:g}")]
    for x in _crossings(c):        # their values: the table relay_branch_crossings
        mark_point(ax[0, 0], x["Omega"], x["threshold"], "UZ", "")
    place_labels(ax[0, 0], items)
    ax[0, 0].legend(loc="lower right", fontsize=6)
    return fig


def _draw(run: ProblemRun, c: SimpleNamespace) -> None:
    """Fig. 4-9 of the paper, each with its caption."""
    values, d, o, nl, s400, Om, A1 = c.values, c.d, c.o, c.nl, c.s400, c.Om, c.A1
    design = f"$\\Omega = {Om:g}$ rad/s, $A_1 = {A1:g}$ rad"
    run.figure("fig4_nyquist", lambda: _nyquist(values, d),
               "Nyquist plot of $W(j\\omega)$ with the quadrants of Sect. III-A and the line "
               f"$-1/N(A)$ of (12) through the design point ({design}; Fig. 4): (a) the "
               "whole curve, (b) near the design point, with $\\omega$ marked in rad/s.")
    run.figure("fig5_output", lambda: _output(nl, s400, o),
               "The output $y = \\eta$ of the two-relay loop (Fig. 5): (a) the event-driven "
               "and 400 Hz sampled loops from $q(0) = (3.1, 0.1)$, (b) the exact relay "
               f"orbit against two late periods of the simulation ({design}).")
    run.figure("fig6_joints", lambda: _joints(nl, s400),
               "Joint positions $q_1$, $q_2$ of the two-relay loop (Fig. 6), event-driven "
               "and sampled at 400 Hz.")
    ph = _phase_facts(nl, c.outside, o.period)
    run.figure("fig7_phase_pendulum", lambda: _phase(nl, c.outside, ph),
               "Phase portrait of the pendulum (Fig. 7, $\\dot q_1$ against $q_1$) from "
               f"$q(0) = (3.1, 0.1)$, {ph['where'][0]} the limit cycle, and from "
               f"$q_1(0) = \\pi + 0.35$, {ph['where'][1]} it: {ph['outcome']} (pendulum "
               f"amplitudes over the last period {ph['amp'][0]:.4f} and {ph['amp'][1]:.4f} "
               f"rad after {nl.t[-1]:g} s).")
    run.figure("fig8_q1_q2", lambda: _q1q2(nl),
               "The wheel angle $q_2$ against the pendulum angle $q_1$ (Fig. 8 of the paper, "
               "$q_1$ vs $q_2$), event-driven loop from $q(0) = (3.1, 0.1)$.")
    run.figure("fig9_nmpc_vs_relay", lambda: _nmpc_vs_relay(c.cmp_nm, Om, A1),
               "The same oscillation by the two-relay loop and by NMPC on (1), both at "
               f"400 Hz ({design}): (a) the output $y = \\eta$ over the last two periods "
               "with the prescribed $A_1 \\sin \\Omega t$, (b) the wheel torque $\\tau$.")


def _nyquist(values, d):
    from workbench.plotting import PALETTE, figure

    _, tf = R.plant(values)
    w = np.logspace(-1, 2.5, 3000)
    # W is of order 1e-3: drawn in units of 1e-3, so no axis carries an offset text
    W = 1e3 * np.array([complex(tf(1j * x)) for x in w])
    dW = 1e3 * complex(d.W)
    fig, ax = figure(1, 2, "page", 3.0)
    for j, (a, lim) in enumerate(zip(ax[0], (np.abs(W).max() * 1.1, 3 * abs(dW)),
                                     strict=True)):
        a.plot(W.real, W.imag, color=PALETTE[0], label=r"$W(j\omega)$, $\omega > 0$")
        a.axhline(0, color="k", lw=0.6)
        a.axvline(0, color="k", lw=0.6)
        for (x, y), q in zip(((0.75, 0.85), (-0.75, 0.85), (-0.75, -0.85), (0.75, -0.85)),
                             ("Q1", "Q2", "Q3", "Q4"), strict=True):
            a.text(x * lim, y * lim, q, ha="center", va="center", color="0.4")
        amps = np.linspace(0, 3 * d.A1, 50)
        line = -1e3 * np.pi * amps / (4 * (d.c1 + 1j * d.c2))              # (12)
        a.plot(line.real, line.imag, color=PALETTE[1], ls="--", label="$-1/N(A)$, (12)")
        a.plot(dW.real, dW.imag, "o", color="k", mfc="white", ms=5, zorder=5,
               label=rf"design $\Omega = {d.omega:g}$, $A_1 = {d.A1:g}$")
        # omega labels on the curve, placed away from each other and from the design point
        shown = [dW]
        for wm in (5, 8, 12, 15, 20, 30):
            Wm = 1e3 * complex(tf(1j * wm))
            if abs(Wm) < lim and all(abs(Wm - q) > 0.12 * lim for q in shown):
                shown.append(Wm)
                a.plot(Wm.real, Wm.imag, ".", color=PALETTE[0], ms=3)
                a.annotate(f"{wm}", (Wm.real, Wm.imag), xytext=(3, -8),
                           textcoords="offset points", fontsize=6, color=PALETTE[0])
        a.set_xlim(-lim, lim)
        a.set_ylim(-lim, lim)
        a.locator_params(nbins=5)
        a.set_xlabel(r"$10^{3}\,\mathrm{Re}\,W$")
        a.set_ylabel(r"$10^{3}\,\mathrm{Im}\,W$")
        a.set_title("(a) Nyquist plot and quadrants" if j == 0 else
                    r"(b) near the design point ($\omega$ in rad/s)")
    fig.legend(*ax[0, 1].get_legend_handles_labels(), loc="outside lower center", ncols=3)
    return fig


def _output(nl, s400, o):
    from workbench.plotting import figure, figure_legend

    fig, ax = figure(1, 2, "page", 2.4)
    ax[0, 0].plot(nl.t, nl.y[:, 0], label="event-driven")
    ax[0, 0].plot(s400.t, s400.y[:, 0], label="sampled at 400 Hz")
    ax[0, 0].set_xlabel("$t$ (s)")
    ax[0, 0].set_ylabel(r"$y = \eta$ (rad)")
    ax[0, 0].margins(y=0.3)
    t, x = o.states()
    m = nl.t >= nl.t[-1] - 3 * o.period
    tt, yy = nl.t[m], nl.y[m, 0]
    up = np.nonzero((yy[:-1] < 0) & (yy[1:] >= 0))[0][0]     # start at an upward crossing
    sel = (tt >= tt[up]) & (tt <= tt[up] + 2 * o.period)
    # the event-driven run in its colour of (a), the exact orbit dashed on top of it
    ax[0, 1].plot(tt[sel] - tt[up], yy[sel], color=ax[0, 0].lines[0].get_color(),
                  label="event-driven")
    ax[0, 1].plot(t, x[:, 0], "k--", label="exact relay orbit", zorder=3)
    ax[0, 1].set_xlabel("$t$ from an upward zero crossing (s)")
    ax[0, 1].set_ylabel(r"$y = \eta$ (rad)")
    ax[0, 1].margins(y=0.3)
    figure_legend(fig)
    return fig


def _nmpc_vs_relay(cmp_nm, Om, A1):
    from workbench.plotting import figure, figure_legend

    fig, ax = figure(1, 2, "page", 2.4)
    rel, nm = cmp_nm["relay"], cmp_nm["nmpc"]
    t0 = nm.t[-1] - 2 * 2 * np.pi / Om
    for t, y, tau, label in ((rel.t, rel.y[:, 0], cmp_nm["relay_tau"], "two relays"),
                             (nm.t, nm.eta, np.append(nm.tau, np.nan), "NMPC on (1)")):
        m = t >= t0
        ax[0, 0].plot(t[m], y[m], label=label)
        ax[0, 1].step(t[m], tau[m], where="post", label=label)
    tt = np.linspace(t0, nm.t[-1], 400)
    ax[0, 0].plot(tt, A1 * np.sin(Om * tt), "k:", label=r"$A_1 \sin \Omega t$")
    for a, ylabel in ((ax[0, 0], r"$y = \eta$ (rad)"), (ax[0, 1], r"$\tau$ (N m)")):
        a.set_xlabel("$t$ (s)")
        a.set_ylabel(ylabel)
    figure_legend(fig)
    return fig


def _joints(nl, s400):
    from workbench.plotting import figure

    fig, ax = figure(2, 1, "column", 3.0, sharex=True)
    ax[0, 0].plot(nl.t, nl.x[:, 0], label="event-driven")
    ax[0, 0].plot(s400.t, s400.x[:, 0], label="400 Hz")
    ax[0, 0].axhline(np.pi, color="k", lw=0.6, ls=":", label=r"$q_1 = \pi$ (upright)")
    ax[0, 0].set_ylabel("$q_1$ [rad]")
    ax[0, 0].legend(loc="lower right", ncols=3, fontsize=6)
    ax[0, 0].margins(y=0.35)
    ax[1, 0].plot(nl.t, nl.x[:, 1])
    ax[1, 0].plot(s400.t, s400.x[:, 1])
    ax[1, 0].set_ylabel("$q_2$ [rad]")
    ax[1, 0].set_xlabel("$t$ [s]")
    return fig


def _phase_facts(nl, outside, period: float) -> dict:
    """What Fig. 7 shows, from the data: whether each start lies inside the limit cycle
    (the last period of the run from inside, in the (q1, q1') plane: ray casting) and
    whether the two runs end on the same oscillation (their pendulum amplitudes over
    the last period within 1 %)."""
    m = nl.t >= nl.t[-1] - period
    cx, cy = nl.x[m, 0], nl.x[m, 2]

    def inside(px: float, py: float) -> bool:
        x0, y0, x1, y1 = cx, cy, np.roll(cx, 1), np.roll(cy, 1)
        up = (y0 > py) != (y1 > py)
        xc = x0 + (py - y0) * (x1 - x0) / np.where(y1 == y0, 1.0, y1 - y0)
        return bool(np.count_nonzero(up & (px < xc)) % 2)

    amp = []
    for r_ in (nl, outside):
        q = r_.x[r_.t >= r_.t[-1] - period, 0]
        amp.append(0.5 * float(q.max() - q.min()))
    same = abs(amp[0] - amp[1]) <= 0.01 * max(amp)
    return {"where": ["inside" if inside(r_.x[0, 0], r_.x[0, 2]) else "outside"
                      for r_ in (nl, outside)],
            "amp": amp, "outcome": "both runs converge to the same oscillation" if same
            else "the two runs end on different oscillations"}


def _phase(nl, outside, ph):
    from workbench.plotting import figure

    fig, ax = figure(1, 1, "column", 2.6)
    ax[0, 0].plot(nl.x[:, 0], nl.x[:, 2], lw=0.7,
                  label=f"$q(0) = (3.1, 0.1)$, {ph['where'][0]}")
    ax[0, 0].plot(outside.x[:, 0], outside.x[:, 2], lw=0.7,
                  label=rf"$q_1(0) = \pi + 0.35$, {ph['where'][1]}")
    ax[0, 0].set_xlabel("$q_1$ (rad)")
    ax[0, 0].set_ylabel(r"$\dot q_1$ (rad/s)")
    ax[0, 0].legend(loc="best")
    return fig


def _q1q2(nl):
    from workbench.plotting import figure

    fig, ax = figure(1, 1, "column", 2.6)
    ax[0, 0].plot(nl.x[:, 0], nl.x[:, 1], lw=0.7)
    ax[0, 0].set_xlabel("$q_1$ (rad)")
    ax[0, 0].set_ylabel("$q_2$ (rad)")
    return fig


#: What the headline numbers of ``summary.json`` are, (symbol, unit, meaning) per key
#: (``workbench.notation.HEADLINES``: paths, ``[field=value]`` list entries, ``*``): the
#: report shows them so.  Read without importing the script, as ``NAME``.
HEADLINES = {
    "experiment.omega": ("\\Omega", "rad/s", "design frequency of the experiment"),
    "experiment.A1": ("A_1", "rad", "design amplitude of the output"),
    "experiment.quadrant": ("", "", "quadrant of the design point, Sect. III-A"),
    "experiment.c1": ("c_1", "", "relay gain on the output, design (13)-(16)"),
    "experiment.c2": ("c_2", "", "relay gain on its derivative, design (13)-(16)"),
    "experiment.stability_lhs": ("", "", "left-hand side of the orbital-stability "
                                 "condition (23)"),
    "experiment.stability_rhs": ("", "", "right-hand side of the orbital-stability "
                                 "condition (23)"),
    "experiment.df_stable": ("", "", "the describing function predicts a stable orbit (23)"),
    "experiment.orbit_status": ("", "", "outcome of the exact relay orbit's solve"),
    "experiment.orbit_omega": ("\\omega", "rad/s", "frequency of the exact relay orbit"),
    "experiment.orbit_amplitude": ("A", "rad", "output amplitude of the exact relay orbit"),
    "experiment.orbit_sliding": ("", "", "sliding segments on the exact relay orbit"),
    "experiment.sim_status": ("", "", "outcome of the nonlinear loop's simulation"),
    "experiment.sim_omega": ("\\omega", "rad/s", "frequency of the nonlinear loop "
                             "(event-driven)"),
    "experiment.sim_amplitude": ("A", "rad", "output amplitude of the nonlinear loop"),
    "experiment.sim_pendulum_amplitude": ("A_r", "rad", "pendulum amplitude of the "
                                          "nonlinear loop"),
    "experiment.pendulum_amplitude_sim": ("A_r", "rad", "pendulum amplitude of the "
                                          "nonlinear loop (the value the checks use)"),
    "experiment.Ar_printed": ("A_r", "rad", "pendulum amplitude by the paper's printed "
                              "formula"),
    "experiment.Ar_first_harmonic": ("A_r", "rad", "pendulum amplitude by the first "
                                     "harmonic at the design point"),
    "experiment.Ar_first_harmonic_exact_orbit": ("A_r", "rad", "pendulum amplitude by the "
                                                 "first harmonic of the exact orbit"),
    "relay_branch.parameter": ("", "", "parameter along the branch of relay orbits"),
    "relay_branch.A1": ("A_1", "rad", "design amplitude kept along the branch"),
}
