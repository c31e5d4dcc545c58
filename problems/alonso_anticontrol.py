"""alonso-anticontrol: Hopf anticontrol of the compensated IWP (Alonso et al., Sect. 5.3).

The feedback u = k1 q3 + k2 q3^3 on model (9).  The disk angle q2 is cyclic, so the
analysis runs on (q1, q3, q4).  The Hopf point in k1 comes from the general tools
(Hurwitz scan + Newton on the defining system) and is checked against the closed form of
the cubic: with c = sigma_a1 + sigma_v1 the characteristic polynomial has
a1 = c + p3 k1 + p2 (1 + rho), a2 = p1 + p2 rho c, a3 = p1 p2 rho, so a1 a2 = a3 gives
k1_H = (p1 p2 rho / (p1 + p2 rho c) - c - p2 (1 + rho)) / p3 and omega^2 = a2.
The cycle branch is continued from there to k1 = -10 (collocation), and the amplitude at
(k1, k2) = (-10, 0.1) is compared with the paper (~2.58 rad) and the errata (~2.568 rad),
with a simulation overlay (Fig. 10 analog).

The rolling friction sigma_a1 |cos q1| q3 of (9) has a kink at q1 = +-pi/2: the vector
field is continuous there, its Jacobian jumps.  The cycles beyond q1^max = pi/2 (k1
below about -5.7) cross it four times a period, and where a crossing falls inside a mesh
interval the collocation's Gauss points see the Jacobian on one side or the other: the
orbit keeps its accuracy (it re-integrates to ~1e-6 rad), its multipliers do not.  The
trivial multiplier, 1 in exact arithmetic, reads 0.99811 at k1 = -10 (the summary's
``floquet_multipliers``); along the branch (40 intervals) it is off by less than 1e-8
below pi/2 (9e-8 next to the Hopf point, where a second multiplier tends to 1) and by
1e-5..3.8e-3 beyond (the branch table's note gives this run's).  Measured at k1 = -10 on
uniform meshes of 60, 120, 240 and 480 intervals: |mu_1 - 1| = 3.4e-3, 3.1e-3, 1.9e-4,
3.4e-4, falling about as h, with a constant that depends on where the kinks fall, not
as the method's order; a shooting with CVODES (tolerance 1e-12) over the same orbit gives
mu_1 = 0.9999997, mu_2 = 0.72061 (collocation: 0.72197) and mu_3 = 0.0049796.  The
stability is not in doubt.  The model stays as the paper states it; what restores the
order is a mesh cut at the crossings, which the hybrid form below does (a segment ends
at cos q1 = 0: at k1 = -10 with exact compensation and no Coulomb term its trivial
multiplier is 1 to 3e-10, tests/test_alonso_hybrid.py), and doing so for (9) would
change its branch's numbers, so its multipliers are left as they are, with this note.

Beside it, the same loop on the plant with its friction and dead zone: the true dead zone
(5) (v+ = 31.8, v- = 30.4) behind the compensation (7)-(8) with the nominal v_dz = 31
of Sect. 5.1 (a residual dead zone and a jump at u = 0) and the Coulomb term sigma_c2
sgn q4 at the disk joint (sigma_c2 (1 + rho) = 40 1/s^2, identified in Sect. 5.1), as a
hybrid model (:mod:`workbench.papers.alonso.hybrid_branch`): its cycle is found by an
event-driven simulation from the smooth cycle at k1_end, continued in k1 by multi-segment
collocation through the onsets of sticking of the disk (sliding on q4 = 0: a sticking
segment of zero length inserted there) into the stick-slip cycles, up to their fold,
every orbit re-checked by an event-driven simulation that follows the sticking and by a
finite-difference Poincare map.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

import workbench as wb
from workbench import Column, Parameter, complex_pairs, drawn_styles, format_number
from workbench.models import alonso
from workbench.papers.alonso import hybrid_branch as HB
from workbench.problem import ProblemResult, ProblemRun, paper_close

NAME = "alonso-anticontrol"
DESCRIPTION = "Alonso et al. Sect. 5.3: Hopf anticontrol u = k1 q3 + k2 q3^3, cycle branch in k1"
#: The paper this problem reproduces (a key of workbench.papers.REFERENCES).
REFERENCE = "alonso"
PARAMETERS = alonso.parameters() + alonso.anticontrol_parameters() + [
    Parameter("k1_end", -10.0, "s", "Alonso et al., Sect. 5.3",
              "end of the cycle branch in k1", lower=-200.0, upper=0.0, upper_strict=True),
    Parameter("vdz", 31.0, "units", "Alonso et al., Sect. 5.1",
              "v_dz of the compensation (7)-(8) on the nonsmooth plant", lower=0.0),
    Parameter("sigma_c2_rho", 40.0, "1/s^2", "Alonso et al., Sect. 5.1 (Coulomb analysis)",
              "sigma_c2 (1 + rho) of the nonsmooth plant (Coulomb friction, disk joint)",
              lower=0.0),
    Parameter("k1_nonsmooth_max", 0.0, "s", "this problem",
              "upper end in k1 of the nonsmooth branch (from k1_end)", lower=-200.0,
              upper=0.0),
]
#: k1 is the continuation parameter: the branch runs from the Hopf point to k1_end.
SWEPT = {"k1": "k1_end (the branch runs from the Hopf point to k1_end)"}
DEFAULT_SEED = None
PAPER_AMPLITUDE = 2.58        # Sect. 5.3, "q1max ~ 2.58 rad"
ERRATA_AMPLITUDE = 2.568      # docs/papers.md


def main(params=None, *, fast=False, seed=None, progress=None) -> ProblemResult:
    run = ProblemRun(NAME, PARAMETERS, params, fast=fast, seed=seed, progress=progress)
    c = _compute(run)
    _check(run, c)
    _check_nonsmooth(run, c)
    _tabulate(run, c)
    _tabulate_nonsmooth(run, c)
    _draw(run, c)
    h, br, orb = c.h, c.br, c.orb
    summary = {"amplitude_rad": c.amp, "period": orb.period, "hopf_k1": h.value,
               "hopf_omega": h.omega, "hopf_criticality": h.criticality,
               "hopf_k1_closed_form": c.cf["k1"], "branch": c.rows,
               "special_points": [{"kind": s_.kind, "k1": s_.parameter} for s_ in
                                  br.special_points],
               "floquet_multipliers": complex_pairs(orb.multipliers), "stable": orb.stable,
               "simulated_amplitude_rad": c.sim_amp, "paper_amplitude_rad": PAPER_AMPLITUDE,
               "nonsmooth_branch": c.nb.to_summary()}
    status = msg = None
    if not br.success:
        status, msg = br.status.for_run(), f"cycle branch: {br.message}"
    return run.result(
        summary, params={**c.values, **{k: run.values[k] for k in (
            "k1_end", "vdz", "sigma_c2_rho", "k1_nonsmooth_max")}}, settings={},
        conventions={"reduced_state": "(q1, q3, q4): q2 is cyclic",
                     "amplitude": "max q1 on the cycle",
                     "nonsmooth_plant": "(6) with the dead zone (5) (vdz_plus, vdz_minus) "
                     "behind the compensation (7)-(8) with vdz, Coulomb sigma_c2 sgn q4 with "
                     "sigma_c2 = sigma_c2_rho / (1 + rho); Table 1 otherwise"},
        tolerances={"collocation": c.copts.tol, "cvodes": 1e-10},
        data={"hopf": c.res, "branch": br, "orbit": orb, "equilibria": c.eq,
              "nonsmooth_branch": c.nb}, status=status, message=msg)


def _compute(run: ProblemRun) -> SimpleNamespace:
    """The Hopf point (with its checks: a Stop without one), the cycle branch to k1_end,
    the refined orbit there and the simulation overlay."""
    c = SimpleNamespace(full=alonso.anticontrol(), k1_end=run.values["k1_end"])
    c.values = values = run.model_values(c.full)
    model = c.full.restrict(("q1", "q3", "q4"))
    if values["sigma_c2"] > 0:
        raise run.stop("nonsmooth_model", f"sigma_c2 = {values['sigma_c2']:g}: Coulomb "
                       "friction makes (9) discontinuous at q4 = 0, which the anticontrol "
                       "cycle crosses; the Hopf analysis and the collocated cycles need a "
                       "smooth vector field (set sigma_c2 = 0)")
    with run.stage("hopf", "Hopf point in k1 (general method)"):
        c.res = wb.hurwitz_scan(model, "k1", np.zeros(3), (min(c.k1_end, -5.0) * 2, 0.0),
                                values)
        c.cf = cf = alonso.hopf_closed_form(values)
    lo = min(c.k1_end, -5.0) * 2
    run.claim("Hopf points in k1: one, as the closed form says",
              len(c.res.points) == int(lo < cf["k1"] < 0), len(c.res.points),
              int(lo < cf["k1"] < 0), None, f"k1 in ({lo:g}, 0)")
    if not c.res.points:
        raise run.stop("no_hopf_point", f"no Hopf point in k1 in ({lo:g}, 0) for these "
                       f"parameters (closed form: k1 = {cf['k1']:.6g}): the oscillation "
                       "this problem studies does not arise",
                       summary={"hopf_k1_closed_form": cf["k1"]})
    c.h = h = c.res.points[0]
    run.check("Hopf k1: general method vs closed form", h.value, cf["k1"], 1e-10)
    run.check("Hopf omega: general method vs closed form", h.omega, cf["omega"], 1e-10)
    if not c.k1_end < h.value:
        raise run.stop("no_cycle", f"k1_end = {c.k1_end:g} is not beyond the Hopf point "
                       f"k1 = {h.value:.6g}: no cycle there (the equilibrium is stable); "
                       f"set k1_end below {h.value:.6g}",
                       summary={"hopf_k1": h.value, "hopf_omega": h.omega})
    with run.stage("branch", f"cycle branch from k1 = {h.value:.5g} to {c.k1_end:g}"):
        n = 40 if not run.fast else 30
        c.copts = wb.CollocationOptions(ntst=n, degree=4, ntst_max=n, monodromy_max=np.inf)
        c.br = br = wb.continue_cycles(
            model, "k1", h, (c.k1_end, 0.0), values,
            options=wb.ContinuationOptions(ds=0.05, ds_max=0.3, param_scale=1.0,
                                           stops=(c.k1_end,)),
            collocation=c.copts, dlam=-1e-4 if h.dmu > 0 else 1e-4, adapt_every=5,
            progress=run.say)
    run.claim("branch reached k1_end", abs(br.rows[-1]["k1"] - c.k1_end) < 1e-9,
              br.rows[-1]["k1"], c.k1_end)
    if not br.success:
        raise run.stop(br.status.for_run(), f"cycle branch from the Hopf point k1 = "
                       f"{h.value:.6g}: {br.message}"
                       + ("; choose k1_end above that" if br.status == "period_blowup"
                          else ""),
                       summary={"hopf_k1": h.value, "hopf_omega": h.omega,
                                "branch": [{"k1": r["k1"], "period": r["period"],
                                            "amplitude_rad": r["q1_max"]} for r in br.rows]})
    last = br.orbit(-1)
    tg, xg = last.sample(np.linspace(0, 1, 400))
    with run.stage("orbit", "the orbit at k1_end, refined"):
        c.v_end = dict(values, k1=c.k1_end)
        c.orb = wb.solve_orbit(model, (tg, xg, last.period), c.v_end,
                               options=wb.CollocationOptions(ntst=60, degree=4, adapt=2))
    c.amp = c.orb.extreme(0)[1]
    with run.stage("simulation", "simulation overlay (Fig. 10 analog)"):
        # the growth from small amplitudes is slow: from q1(0) = 1 rad, 150 s suffice
        t_end = 150.0
        t = np.arange(0, t_end + 1e-9, 2e-3)
        c.sim = wb.simulate(c.full, [1.0, 0.0, 0.0, 0.0], t, c.v_end,
                            options=wb.SimOptions(rtol=1e-10, atol=1e-12))
        c.sim_amp = float(np.max(c.sim.x[c.sim.t >= t_end - 10.0, 0]))
    with run.stage("equilibria", "the equilibrium branch (origin) in k1"):
        c.eq = wb.continue_equilibria(model, "k1", np.zeros(3), (c.k1_end, 0.0),
                                      {k: v for k, v in values.items() if k != "k1"})
    c.rows_smooth = [{"k1": r["k1"], "period": r["period"], "amplitude_rad": r["q1_max"],
                      "stable": r["stable"]} for r in br.rows]
    _nonsmooth(run, c)
    return c


def _nonsmooth(run: ProblemRun, c: SimpleNamespace) -> None:
    """The cycle of the plant with dead zone and Coulomb friction, from the smooth cycle
    at k1_end by simulation, continued in k1 to the onset of sliding; each orbit
    re-checked by simulation and by a finite-difference Poincare map."""
    hi = run.setting("k1_nonsmooth_max", fast=c.k1_end + 0.05)
    vals = {**c.v_end, **{k: run.values[k] for k in ("vdz", "sigma_c2_rho")}}
    with run.stage("nonsmooth", f"cycles with dead zone and Coulomb friction, k1 from "
                   f"{c.k1_end:g} up to {hi:g} or sliding"):
        if not c.k1_end < hi:
            c.nb = HB.NonsmoothBranch(status=wb.Status.INVALID, message=f"k1_nonsmooth_max"
                                      f" = {hi:g} is not above k1_end = {c.k1_end:g}")
            return
        _t, x0 = c.orb.sample(np.array([0.0]))
        c.nb = HB.nonsmooth_branch(vals, x0[0], k1_range=(c.k1_end, hi),
                                   t_transient=6 * c.orb.period,
                                   recheck_periods=2 if run.fast else 3,
                                   smooth_rows=c.rows_smooth, sliding=True,
                                   progress=run.say)


def _check(run: ProblemRun, c: SimpleNamespace) -> None:
    """The refined orbit and its amplitude against the errata and the simulation."""
    orb = c.orb
    # |cos q1| in the rolling friction has a kink at q1 = pi/2, which the large cycles
    # cross: collocation and CVODES both lose order there, and the closing error of the
    # re-integrated orbit is ~1e-7..1e-5 rad depending on where the kink falls in the
    # mesh (measured over parameter draws); a wrong orbit closes to O(1)
    run.claim("orbit at k1_end converged and re-integrates", orb.success and
              orb.closing_error < 2e-5, orb.closing_error, 0.0, 2e-5,
              "rad; order loss at the |cos q1| kink")
    run.add_check(paper_close("amplitude at (k1, k2) = (-10, 0.1) vs errata (2.568)", c.amp,
                              ERRATA_AMPLITUDE, 5e-4, relative=False,
                              note="errata value printed to 3 decimals"))
    run.check("simulated steady amplitude vs the collocated cycle", c.sim_amp, c.amp, 1e-5,
              note="simulation from q1(0) = 1 rad, last 10 s")


def _check_nonsmooth(run: ProblemRun, c: SimpleNamespace) -> None:
    """The equilibrium branch's Hopf point; every nonsmooth orbit by event-driven
    simulation and a finite-difference Poincare map; the onset of sliding."""
    hb = [s_ for s_ in c.eq.special_points if s_.kind == "HB"]
    run.claim("equilibrium branch: one Hopf point in k1", len(hb) == 1, len(hb), 1)
    if hb:
        run.check("equilibrium branch: its Hopf point vs the Hopf search", hb[0].parameter,
                  c.h.value, 1e-8)
    nb, rows = c.nb, c.nb.rows
    if rows and rows[0].get("smooth_amplitude_rad") is not None:
        # the smooth columns interpolate the branch (its mesh) at each k1: at k1_end
        # against the refined orbit there (the |cos q1| kink: ~1e-5)
        run.check("smooth branch interpolated at k1_end vs the refined orbit",
                  rows[0]["smooth_amplitude_rad"], c.amp, 1e-4)
    run.claim("nonsmooth cycle found by simulation and collocation at k1_end and "
              "continued", nb.status == "success" and bool(rows), nb.status, "success",
              note=nb.message)
    if not rows:
        return
    chk = [r for r in rows if "sim_switch_time_error" in r]
    same = len(chk) == len(rows) and all(r["sim_same_sequence"] for r in chk)
    for key, what, tol in (("sim_switch_time_error", "switching times", 1e-8),
                           ("sim_period_error", "period", 1e-8),
                           ("fd_multiplier_error", "multipliers vs a finite-difference "
                            "Poincare map", 1e-5)):
        # no finite differences at an onset of sticking (the map is not smooth there)
        vals = [r[key] for r in chk if r[key] is not None]
        err = max(vals, default=np.inf)
        run.claim(f"nonsmooth branch, every orbit: {what} by event-driven simulation",
                  same and err <= tol, err, 0.0, tol, f"{len(vals)} of {len(rows)} orbits; "
                  "largest error" + ("; the simulation follows the sticking" if any(
                      r["n_stick"] for r in rows) else ""))
    stick = [r for r in rows if r["n_stick"]]
    if stick:
        # entry into sticking drops a dimension (h_x S = 0): a multiplier 0
        mu0 = max(min(np.hypot(*m_) for m_ in r["multipliers"]) for r in stick)
        run.claim("stick-slip orbits: a zero multiplier (entry into sticking, h_x S = 0)",
                  mu0 < 1e-12, mu0, 0.0, 1e-12, f"{len(stick)} orbits; largest")
    for s_ in nb.special_points:
        if s_["kind"] == "SLIDING" and "k1_onset" in s_:
            # two methods: Brent on the SLIDING test of the old sequence, Newton with a
            # sticking segment of length 0 on the new one
            run.check(f"onset of sticking at k1 = {s_['k1']:.6g}: located on the old "
                      "sequence vs solved on the new one", s_["k1_onset"], s_["k1"], 1e-8)
    lpc = [s_ for s_ in nb.special_points if s_["kind"] == "LPC"]
    if lpc and stick:
        # the fold's second method: the largest multiplier passes 1 there (the two
        # orbits nearest it in k1: the stable one before it, the unstable one past it)
        mu = {r["k1"]: max(np.hypot(*m_) for m_ in r["multipliers"]) for r in stick}
        near = sorted(mu, key=lambda k: abs(k - lpc[0]["k1"]))[:2]
        vals = sorted(mu[k] for k in near)
        run.claim(f"fold of the stick-slip cycles at k1 = {lpc[0]['k1']:.6g}: a multiplier "
                  "through 1 between the two orbits nearest it",
                  len(vals) == 2 and vals[0] < 1 < vals[1], vals, 1.0, None,
                  "largest |mu| of each")
    if nb.sticks is not None:
        run.claim("onset of sliding confirmed by simulation: from the orbit located there, "
                  "no sticking 0.02 before it in k1, sticking 0.02 after it",
                  nb.sticks == (False, True), str(nb.sticks), "(False, True)",
                  note="event-driven simulation over two periods")


def _tabulate(run: ProblemRun, c: SimpleNamespace) -> None:
    """The comparison with the paper and the errata, then the branch."""
    h, cf, amp, values = c.h, c.cf, c.amp, c.values
    ct = run.table("comparison", "Hopf anticontrol: the workbench "
                   f"({run.inputs('Table 1 values')}) against the paper and the errata",
                   [Column("quantity"), Column("workbench", "", ".6g", uniform=False),
                    Column("reference", "", ".6g", uniform=False), Column("source")],
                   notes=("The paper's 2.58 rad is the amplitude of the actual system "
                          "(Sect. 5.3, Fig. 10); the errata's 2.568 rad is a simulation of "
                          "(9) with Table 1, which the workbench reproduces (0.5 % below the "
                          "measurement)."))
    ct.add("Hopf point $k_1$ [s]", h.value, cf["k1"], "closed form (cubic, module doc)")
    ct.add(r"Hopf $\omega$ [rad/s]", h.omega, cf["omega"], "closed form")
    ct.add(r"criticality ($\ell_1$ Kuznetsov)", h.l1_kuznetsov, None, h.criticality)
    at = f"({c.k1_end:g}, {values['k2']:g})"
    ct.add(f"amplitude at {at} [rad]", amp, PAPER_AMPLITUDE,
           "paper, Sect. 5.3: measured on the real system at (-10, 0.1)")
    ct.add(f"amplitude at {at} [rad]", amp, ERRATA_AMPLITUDE,
           "errata, at (-10, 0.1) with Table 1")
    ct.add("amplitude by simulation [rad]", c.sim_amp, amp, "collocation")
    ct.add(f"period at {at} [s]", c.orb.period, None, "")
    bt = run.table("branch", "Cycle branch of the anticontrolled IWP in $k_1$ "
                   f"($k_2 = {values['k2']:g}$; {run.inputs('Table 1 values')})",
                   [Column("k1", "s", ".6g"), Column("period", "s", ".6f", tex="period $T$"),
                    Column("max q1", "rad", ".6f", tex=r"$q_1^{\max}$"),
                    Column("max q4", "rad/s", ".5g", tex=r"$q_4^{\max}$"),
                    Column("stable"), Column("special")], notes=_kink_note(c))
    c.rows = []
    for r in c.br.rows:
        bt.add(r["k1"], r["period"], r["q1_max"], r["q4_max"], r["stable"],
               r.get("special", ""))
        c.rows.append({"k1": r["k1"], "period": r["period"], "amplitude_rad": r["q1_max"],
                       "stable": r["stable"], "special": r.get("special", "")})


def _kink_note(c: SimpleNamespace) -> str:
    """The branch table's note: where the |cos q1| kink costs the multipliers their
    accuracy (module notes), with this run's trivial-multiplier errors."""
    note = ("stable: by the Floquet multipliers of the collocation, whose trivial one is 1 "
            "in exact arithmetic.")
    rows = [r for r in c.br.rows if r.get("trivial_error") is not None]
    above = [r for r in rows if r["q1_max"] > np.pi / 2]
    below = [r for r in rows if r["q1_max"] <= np.pi / 2]
    if not above:
        return note
    worst = [max(rs, key=lambda r: r["trivial_error"]) for rs in (above, below) if rs]
    err = [f"{r['trivial_error']:.1e}" for r in worst]     # set as math by the table
    mu = c.orb.multipliers[np.argmin(np.abs(c.orb.multipliers - 1))].real
    return note + (
        r" The cycles with $q_1^{\max} > \pi/2$ (here $k_1$ from "
        f"{format_number(above[0]['k1'], '.3g')} to "
        f"{format_number(above[-1]['k1'], '.3g')}) cross the "
        r"kink of $|\cos q_1|$ in the rolling friction, where the Jacobian jumps (the "
        "vector field does not): inside a mesh interval that costs the multipliers the "
        f"collocation's order, not the orbit, and the trivial one is off 1 by up to {err[0]}"
        + (rf" against {err[1]} below $\pi/2$ (the largest at $k_1$ = "
           f"{format_number(worst[1]['k1'], '.3g')})" if len(err) > 1 else "")
        + f"; at $k_1$ = {format_number(c.k1_end, 'g')} the refined orbit's reads {mu:.5f}. "
        "The non-trivial ones are off by as much (module notes); the multi-segment "
        r"collocation of the nonsmooth branch ends a segment at $\cos q_1 = 0$ and keeps "
        "its order.")


def _tabulate_nonsmooth(run: ProblemRun, c: SimpleNamespace) -> None:
    """The nonsmooth branch beside the smooth one, and its special points."""
    vals = run.values
    cap = (f"Anticontrol cycles of the plant with its dead zone ($v^+ = "
           f"{vals['vdz_plus']:g}$, $v^- = {vals['vdz_minus']:g}$, compensated with "
           f"$v_{{\\mathrm{{dz}}}} = {vals['vdz']:g}$) and Coulomb friction "
           f"($\\tilde\\sigma_{{c2}}(1 + \\rho) = {vals['sigma_c2_rho']:g}$) in $k_1$, "
           f"beside the smooth model (9) ({run.inputs('Table 1 values')})")
    bt = run.table("branch_nonsmooth", cap,
                   [Column("k1", "s", ".6g"), Column("period", "s", ".6f", tex="period $T$"),
                    Column("omega", "rad/s", ".6f", tex=r"$\omega$"),
                    Column("max q1", "rad", ".6f", tex=r"$q_1^{\max}$"),
                    Column("max q1 smooth", "rad", ".6f", tex=r"$q_1^{\max}$ (9)"),
                    Column("dA", "%", ".3f", tex=r"$\Delta q_1^{\max}$"),
                    Column("dT", "%", ".3f", tex=r"$\Delta T$"),
                    Column("mu", "", ".6f", tex=r"$|\mu_2|$"),
                    Column("segments", "", "d"),
                    Column("stick", "%", ".3f", tex="stick"), Column("stable"),
                    Column("switch time error", "s", ".1e", tex="sim. error")],
                   notes=("Each orbit by multi-segment collocation (one segment per smooth "
                          "piece between crossings of $\\cos q_1 = 0$, $q_4 = 0$ and the "
                          "dead-zone edges), its multipliers with saltation, re-checked by "
                          "event-driven simulation (largest switching-time error) and a "
                          "finite-difference Poincare map. The smooth columns are the "
                          "branch of (9) interpolated (cubic) at the same $k_1$; the "
                          "differences are in per cent of the smooth value. $|\\mu_2|$: "
                          "the largest non-trivial multiplier. stick: the time the disk "
                          "sticks ($q_4 = 0$ held by the Coulomb friction: sliding "
                          "segments, Filippov's field) in per cent of the period; past "
                          "the onset of sticking one multiplier is 0."), key=1)
    for r in c.nb.rows:
        mu = max(abs(complex(*m_)) for m_ in r["multipliers"])
        bt.add(r["k1"], r["period"], r["omega"], r["amplitude_rad"],
               r.get("smooth_amplitude_rad"), r.get("amplitude_difference_pct"),
               r.get("period_difference_pct"), mu, r["n_segments"],
               100 * r["stick_fraction"], r["stable"],
               r.get("sim_switch_time_error"))
    st = run.table("branch_nonsmooth_events", "Where the segment sequence of the "
                   "nonsmooth branch changes and where it ends (" + c.nb.end + ")",
                   [Column("kind"), Column("k1", "s", ".8g"), Column("what")], key=1)
    for s_ in c.nb.special_points:
        st.add(s_["kind"], s_["k1"], s_["note"] or _EVENT.get(s_["kind"], ""))


_EVENT = {"SLIDING": "onset of sliding: the disk sticks (both fields point into q4 = 0)",
          "SEGMENT": "a segment vanishes: the segment sequence changes",
          "GRAZING": "a segment touches a switching surface",
          "BOUND": "the end of the range", "LPC": "fold of cycles", "PD": "period doubling"}


def _draw(run: ProblemRun, c: SimpleNamespace) -> None:
    k2 = c.values["k2"]
    run.figure("branch_nonsmooth", lambda: _nonsmooth_figure(c), _nonsmooth_caption(c))
    run.figure("branch", lambda: _branch(c.br, c.h, c.eq),
               "Hopf anticontrol $u = k_1 q_3 + k_2 q_3^3$: the cycle branch in $k_1$ "
               f"from the Hopf point ($k_2 = {k2:g}$), (a) the amplitude "
               "$q_1^{\\max}$ with the equilibrium at the origin from which the cycles "
               "come, and (b) the period; stable solid, unstable dashed.")
    run.figure("fig10_overlay", lambda: _overlay(c.sim, c.orb),
               f"The large oscillation at $k_1 = {c.k1_end:g}$, $k_2 = {k2:g}$ (Fig. 10): "
               "a simulation of (9) against the extremes of the collocated cycle.")


def _branch(br, h, eq):
    from workbench.plotting import figure, mark_point, plot_segments

    fig, ax = figure(1, 2, "page", 2.4)
    rows = sorted(eq.rows, key=lambda r: r["k1"])
    plot_segments(ax[0, 0], [r["k1"] for r in rows], [r["x"][0] for r in rows],
                  [r["stable"] for r in rows], "equilibrium", color="0.45")
    k1 = [r["k1"] for r in br.rows]
    plot_segments(ax[0, 0], k1, [r["q1_max"] for r in br.rows], [r["stable"] for r in br.rows],
                  "cycles")
    mark_point(ax[0, 0], h.value, 0.0, "HB", f"HB $k_1$ = {format_number(h.value, '.4f')}")
    ax[0, 0].axhline(np.pi / 2, color="0.4", lw=0.6, ls=":",
                     label=r"$q_1 = \pi/2$ (pendulum horizontal)")
    ax[0, 0].set_xlabel("$k_1$ (s)")
    ax[0, 0].set_ylabel(r"$q_1^{\max}$ (rad)")
    ax[0, 0].legend(loc="best")
    ax[0, 0].set_title("(a) amplitude")
    plot_segments(ax[0, 1], k1, [r["period"] for r in br.rows], [r["stable"] for r in br.rows])
    ax[0, 1].set_xlabel("$k_1$ (s)")
    ax[0, 1].set_ylabel("period $T$ (s)")
    ax[0, 1].set_title("(b) period")
    return fig


def _nonsmooth_caption(c) -> str:
    """The caption of ``branch_nonsmooth``, naming only what the figure draws."""
    # the styles plot_segments draws the two branches with (branch_table.drawn_styles)
    drawn = {s for rows in (c.br.rows, c.nb.rows)
             for s in drawn_styles([r["stable"] for r in rows])}
    styles = "stable solid" + (", unstable dashed" if "unstable" in drawn else "")
    marks = ["the Hopf point of (9) in (a) (circle)"]
    if any(s["kind"] != "SLIDING" and "amplitude_rad" in s for s in c.nb.special_points):
        marks.append("the changes of the segment sequence (diamonds)")
    if any(s["kind"] == "SLIDING" and "amplitude_rad" in s for s in c.nb.special_points):
        marks.append("the onset of sliding (square, SL: the disk starts to stick)")
    stick = any(r["n_stick"] for r in c.nb.rows)
    fold = any(s["kind"] == "LPC" for s in c.nb.special_points)
    return ("Anticontrol cycles in $k_1$ of the smooth model (9) and of the plant with its "
            "dead zone and Coulomb friction (nonsmooth): (a) the amplitude $q_1^{\\max}$, "
            "(b) the angular frequency $\\omega = 2\\pi / T$"
            + ("; (c) past the onset of sticking, the time the disk sticks ($q_4 = 0$, "
               "sliding) in per cent of the period (the onsets as squares"
               + (", the fold of the stick-slip cycles dotted" if fold else "") + ")"
               if stick else "")
            + f"; {styles}, the computed "
            "nonsmooth orbits (dots) on their curve; " + ", ".join(marks)
            + " marked; their values in the table of events.")


def _nonsmooth_figure(c):
    from workbench.plotting import figure, mark_point, plot_segments

    stick = [r for r in c.nb.rows if r["n_stick"]]
    fig, ax = figure(1, 3 if stick else 2, "page", 2.6)
    sm, ns = c.br.rows, c.nb.rows
    for a, key_s, key_n, f in ((ax[0, 0], "q1_max", "amplitude_rad", None),
                               (ax[0, 1], "period", "period", lambda T: 2 * np.pi / T)):
        ys = [r[key_s] if f is None else f(r[key_s]) for r in sm]
        plot_segments(a, [r["k1"] for r in sm], ys, [r["stable"] for r in sm], "smooth (9)")
        yn = [r[key_n] if f is None else f(r[key_n]) for r in ns]
        plot_segments(a, [r["k1"] for r in ns], yn, [r["stable"] for r in ns],
                      "dead zone + Coulomb", color="0.2", lw=1.6, marker=".", ms=3)
        if f is None:
            mark_point(a, c.h.value, 0.0, "HB", "HB")
        for s_ in c.nb.special_points:
            if "amplitude_rad" in s_:       # SEQUENCE, SLIDING: the orbit located there
                y = s_[key_n] if f is None else f(s_[key_n])
                a.plot(s_["k1"], y, "s" if s_["kind"] == "SLIDING" else "D", color="k",
                       ms=4, mfc="white", zorder=5)     # events of the branch, not LP/BP
        a.set_xlabel("$k_1$ (s)")
    sl = [s_ for s_ in c.nb.special_points if s_["kind"] == "SLIDING" and "period" in s_]
    if sl:
        ax[0, 0].annotate(f"SL {format_number(sl[0]['k1'])}",
                          (sl[0]["k1"], sl[0]["amplitude_rad"]),
                          textcoords="offset points", xytext=(4, -10), fontsize=7)
    ax[0, 0].set_ylabel(r"$q_1^{\max}$ (rad)")
    ax[0, 0].set_title("(a) amplitude")
    ax[0, 1].set_ylabel(r"$\omega$ (rad/s)")
    ax[0, 1].set_title("(b) frequency")
    ax[0, 0].legend(loc="upper right", fontsize=6)
    if stick:
        # (c) the stick-slip cycles: the time the disk sticks, per cent of the period
        plot_segments(ax[0, 2], [r["k1"] for r in stick],
                      [100 * r["stick_fraction"] for r in stick],
                      [r["stable"] for r in stick], "stick-slip", color="0.2", lw=1.6,
                      marker=".", ms=3)
        for s_ in c.nb.special_points:
            if s_["kind"] == "SLIDING" and "k1_onset" in s_:
                y = next((100 * r["stick_fraction"] for r in stick
                          if abs(r["k1"] - s_["k1_onset"]) < 1e-9), None)
                if y is not None:
                    ax[0, 2].plot(s_["k1_onset"], y, "s", color="k", ms=4, mfc="white",
                                  zorder=5)
            if s_["kind"] == "LPC":
                ax[0, 2].axvline(s_["k1"], color="0.4", lw=0.6, ls=":",
                                 label=f"fold {format_number(s_['k1'], '.4f')}")
        ax[0, 2].set_xlabel("$k_1$ (s)")
        ax[0, 2].set_ylabel("sticking time / $T$ (%)")
        ax[0, 2].set_title("(c) stick-slip")
        ax[0, 2].legend(loc="upper left", fontsize=6)
    return fig


def _overlay(run, orb):
    from workbench.plotting import figure

    fig, ax = figure(1, 1, "page", 2.2)
    ax[0, 0].plot(run.t, run.x[:, 0], lw=0.7, label="simulation of (9)")
    lo, hi = orb.extreme(0)
    ax[0, 0].axhline(hi, color="k", ls="--", lw=0.8,
                     label=f"extremes of the cycle ({format_number(lo, '.4f')}, "
                           f"{format_number(hi, '.4f')} rad)")
    ax[0, 0].axhline(lo, color="k", ls="--", lw=0.8)
    ax[0, 0].set_xlabel("$t$ [s]")
    ax[0, 0].set_ylabel("$q_1$ [rad]")
    ax[0, 0].margins(y=0.25)
    fig.legend(loc="outside lower center", ncols=2)
    return fig


#: What the headline numbers of ``summary.json`` are, (symbol, unit, meaning) per key
#: (``workbench.notation.HEADLINES``: paths, ``[field=value]`` list entries, ``*``): the
#: report shows them so.  Read without importing the script, as ``NAME``.
HEADLINES = {
    "hopf_k1": ("k_1", "s", "Hopf point in $k_1$ of $u = k_1 q_3 + k_2 q_3^3$ on (9)"),
    "hopf_k1_closed_form": ("k_1", "s", "the Hopf point by its closed form"),
    "hopf_omega": ("\\omega", "rad/s", "frequency at the Hopf point"),
    "hopf_criticality": ("", "", "criticality of the Hopf point"),
    "amplitude_rad": ("A", "rad", "amplitude of the cycle at $(k_1, k_2) = (-10, 0.1)$"),
    "period": ("T", "s", "period of that cycle"),
    "stable": ("", "", "that cycle is stable (Floquet multipliers)"),
    "simulated_amplitude_rad": ("A", "rad", "amplitude of a simulation at that point"),
    "paper_amplitude_rad": ("A", "rad", "amplitude printed in the paper (Sect. 5.3)"),
    "nonsmooth_branch.parameter": ("", "", "parameter of the branch of cycles of the plant "
                                   "with its dead zone and Coulomb friction"),
    "nonsmooth_branch.end": ("", "", "how that branch ends (onset of sliding or the range)"),
}
