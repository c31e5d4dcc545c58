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
"""

from __future__ import annotations

import numpy as np

import workbench as wb
from workbench import Column, Parameter, complex_pairs
from workbench.models import alonso
from workbench.problem import (
    Check,
    ProblemResult,
    Stop,
    Timer,
    close,
    inputs_phrase,
    new_table,
    paper_close,
    problem_values,
    standard_checks_message,
)

NAME = "alonso-anticontrol"
DESCRIPTION = "Alonso et al. Sect. 5.3: Hopf anticontrol u = k1 q3 + k2 q3^3, cycle branch in k1"
#: The paper this problem reproduces (a key of workbench.papers.REFERENCES).
REFERENCE = "alonso"
PARAMETERS = alonso.parameters() + alonso.anticontrol_parameters() + [
    Parameter("k1_end", -10.0, "s", "Alonso et al., Sect. 5.3",
              "end of the cycle branch in k1", lower=-200.0, upper=0.0, upper_strict=True),
]
#: k1 is the continuation parameter: the branch runs from the Hopf point to k1_end.
SWEPT = {"k1": "k1_end (the branch runs from the Hopf point to k1_end)"}
DEFAULT_SEED = None
PAPER_AMPLITUDE = 2.58        # Sect. 5.3, "q1max ~ 2.58 rad"
ERRATA_AMPLITUDE = 2.568      # docs/papers.md


def main(params=None, *, fast=False, seed=None, progress=None) -> ProblemResult:
    say = progress or (lambda msg: None)
    timer = Timer()
    full = alonso.anticontrol()
    allv, values = problem_values(PARAMETERS, params, full)
    model = full.restrict(("q1", "q3", "q4"))
    k1_end = allv["k1_end"]
    checks: list[Check] = []
    if values["sigma_c2"] > 0:
        raise Stop("nonsmooth_model", f"sigma_c2 = {values['sigma_c2']:g}: Coulomb friction "
                   "makes (9) discontinuous at q4 = 0, which the anticontrol cycle crosses; "
                   "the Hopf analysis and the collocated cycles need a smooth vector field "
                   "(set sigma_c2 = 0)")

    with timer("hopf"):
        say("Hopf point in k1 (general method)")
        res = wb.hurwitz_scan(model, "k1", np.zeros(3), (min(k1_end, -5.0) * 2, 0.0), values)
        cf = alonso.hopf_closed_form(values)
    lo = min(k1_end, -5.0) * 2
    checks.append(Check("Hopf points in k1: one, as the closed form says",
                        len(res.points) == int(lo < cf["k1"] < 0), len(res.points),
                        int(lo < cf["k1"] < 0), None, f"k1 in ({lo:g}, 0)"))
    if not res.points:
        raise Stop("no_hopf_point", f"no Hopf point in k1 in ({lo:g}, 0) for these "
                   f"parameters (closed form: k1 = {cf['k1']:.6g}): the oscillation this "
                   "problem studies does not arise", checks=checks,
                   summary={"hopf_k1_closed_form": cf["k1"]})
    h = res.points[0]
    checks.append(close("Hopf k1: general method vs closed form", h.value, cf["k1"], 1e-10))
    checks.append(close("Hopf omega: general method vs closed form", h.omega, cf["omega"],
                        1e-10))
    if not k1_end < h.value:
        raise Stop("no_cycle", f"k1_end = {k1_end:g} is not beyond the Hopf point k1 = "
                   f"{h.value:.6g}: no cycle there (the equilibrium is stable); set k1_end "
                   f"below {h.value:.6g}", checks=checks,
                   summary={"hopf_k1": h.value, "hopf_omega": h.omega})

    with timer("branch"):
        say(f"cycle branch from k1 = {h.value:.5g} to {k1_end:g}")
        copts = wb.CollocationOptions(ntst=40 if not fast else 30, degree=4,
                                       ntst_max=40 if not fast else 30,
                                       monodromy_max=np.inf)
        br = wb.continue_cycles(
            model, "k1", h, (k1_end, 0.0), values,
            options=wb.ContinuationOptions(ds=0.05, ds_max=0.3, param_scale=1.0,
                                           stops=(k1_end,)),
            collocation=copts, dlam=-1e-4 if h.dmu > 0 else 1e-4, adapt_every=5,
            progress=say)
    checks.append(Check("branch reached k1_end", abs(br.rows[-1]["k1"] - k1_end) < 1e-9,
                        br.rows[-1]["k1"], k1_end))
    if not br.success:
        raise Stop(f"branch_{br.status}", f"cycle branch from the Hopf point k1 = "
                   f"{h.value:.6g}: {br.message}"
                   + ("; choose k1_end above that" if br.status == "period_blowup" else ""),
                   checks=checks,
                   summary={"hopf_k1": h.value, "hopf_omega": h.omega,
                            "branch": [{"k1": r["k1"], "period": r["period"],
                                        "amplitude_rad": r["q1_max"]} for r in br.rows]})
    last = br.orbit(-1)
    tg, xg = last.sample(np.linspace(0, 1, 400))
    with timer("orbit"):
        say("the orbit at k1_end, refined")
        v_end = dict(values, k1=k1_end)
        orb = wb.solve_orbit(model, (tg, xg, last.period), v_end,
                              options=wb.CollocationOptions(ntst=60, degree=4, adapt=2))
    amp = orb.extreme(0)[1]
    # |cos q1| in the rolling friction has a kink at q1 = pi/2, which the large cycles
    # cross: collocation and CVODES both lose order there, and the closing error of the
    # re-integrated orbit is ~1e-7..1e-5 rad depending on where the kink falls in the
    # mesh (measured over parameter draws); a wrong orbit closes to O(1)
    checks.append(Check("orbit at k1_end converged and re-integrates", orb.success and
                        orb.closing_error < 2e-5, orb.closing_error, 0.0, 2e-5,
                        "rad; order loss at the |cos q1| kink"))
    checks.append(paper_close("amplitude at (k1, k2) = (-10, 0.1) vs errata (2.568)", amp,
                              ERRATA_AMPLITUDE, 5e-4, relative=False,
                              note="errata value printed to 3 decimals"))

    with timer("simulation"):
        say("simulation overlay (Fig. 10 analog)")
        # the growth from small amplitudes is slow: from q1(0) = 1 rad, 150 s suffice
        t_end = 150.0
        t = np.arange(0, t_end + 1e-9, 2e-3)
        run = wb.simulate(full, [1.0, 0.0, 0.0, 0.0], t, v_end,
                          options=wb.SimOptions(rtol=1e-10, atol=1e-12))
        late = run.t >= t_end - 10.0
        sim_amp = float(np.max(run.x[late, 0]))
    checks.append(close("simulated steady amplitude vs the collocated cycle", sim_amp, amp,
                        1e-5, note="simulation from q1(0) = 1 rad, last 10 s"))

    rows = []
    bt = new_table("branch", "Cycle branch of the anticontrolled IWP in $k_1$ "
                   f"($k_2 = {values['k2']:g}$; {inputs_phrase(params, 'Table 1 values')})",
                   [Column("k1", "s", ".6g"), Column("period", "s", ".6f", tex="period $T$"),
                    Column("max q1", "rad", ".6f", tex=r"$q_1^{\max}$"),
                    Column("max q4", "rad/s", ".5g", tex=r"$q_4^{\max}$"),
                    Column("stable"), Column("special")])
    for r in br.rows:
        bt.add(r["k1"], r["period"], r["q1_max"], r["q4_max"], r["stable"],
               r.get("special", ""))
        rows.append({"k1": r["k1"], "period": r["period"], "amplitude_rad": r["q1_max"],
                     "stable": r["stable"], "special": r.get("special", "")})
    ct = new_table("comparison", "Hopf anticontrol: the workbench "
                   f"({inputs_phrase(params, 'Table 1 values')}) against the paper and the "
                   "errata",
                   [Column("quantity"), Column("workbench", "", ".6g", uniform=False),
                    Column("reference", "", ".6g", uniform=False), Column("source")],
                   notes=("The paper's 2.58 rad is the amplitude of the actual system "
                          "(Sect. 5.3, Fig. 10); the errata's 2.568 rad is a simulation of "
                          "(9) with Table 1, which the workbench reproduces (0.5 % below the "
                          "measurement)."))
    ct.add("Hopf point $k_1$ [s]", h.value, cf["k1"], "closed form (cubic, module doc)")
    ct.add(r"Hopf $\omega$ [rad/s]", h.omega, cf["omega"], "closed form")
    ct.add(r"criticality ($\ell_1$ Kuznetsov)", h.l1_kuznetsov, None, h.criticality)
    at = f"({k1_end:g}, {values['k2']:g})"
    ct.add(f"amplitude at {at} [rad]", amp, PAPER_AMPLITUDE,
           "paper, Sect. 5.3: measured on the real system at (-10, 0.1)")
    ct.add(f"amplitude at {at} [rad]", amp, ERRATA_AMPLITUDE,
           "errata, at (-10, 0.1) with Table 1")
    ct.add("amplitude by simulation [rad]", sim_amp, amp, "collocation")
    ct.add(f"period at {at} [s]", orb.period, None, "")
    summary = {"amplitude_rad": amp, "period": orb.period, "hopf_k1": h.value,
               "hopf_omega": h.omega, "hopf_criticality": h.criticality,
               "hopf_k1_closed_form": cf["k1"], "branch": rows,
               "special_points": [{"kind": s_.kind, "k1": s_.parameter} for s_ in
                                  br.special_points],
               "floquet_multipliers": complex_pairs(orb.multipliers), "stable": orb.stable,
               "simulated_amplitude_rad": sim_amp, "paper_amplitude_rad": PAPER_AMPLITUDE}
    status, msg = standard_checks_message(checks)
    if not br.success:
        status, msg = f"branch_{br.status}", f"cycle branch: {br.message}"
    figures = {"branch": lambda: _branch(br, h),
               "fig10_overlay": lambda: _overlay(run, orb)}
    captions = {
        "branch": ("Hopf anticontrol $u = k_1 q_3 + k_2 q_3^3$: the cycle branch in $k_1$ "
                   f"from the Hopf point ($k_2 = {values['k2']:g}$), (a) the amplitude "
                   "$q_1^{\\max}$ and (b) the period."),
        "fig10_overlay": (f"The large oscillation at $k_1 = {k1_end:g}$, "
                          f"$k_2 = {values['k2']:g}$ (Fig. 10): a simulation of (9) against "
                          "the extremes of the collocated cycle.")}
    return ProblemResult(
        status=status,
        message=msg,
        options=None,
        name=NAME,
        summary=summary,
        tables=[ct, bt],
        figures=figures,
        captions=captions,
        checks=checks,
        params={**values, "k1_end": k1_end},
        settings={},
        conventions={"reduced_state": "(q1, q3, q4): q2 is cyclic",
                     "amplitude": "max q1 on the cycle"},
        tolerances={"collocation": copts.tol, "cvodes": 1e-10},
        timings=timer.total(),
        seed=seed,
        data={"hopf": res, "branch": br, "orbit": orb},
    )


def _branch(br, h):
    from workbench.plotting import figure, mark_point, plot_segments

    fig, ax = figure(1, 2, "page", 2.4)
    k1 = [r["k1"] for r in br.rows]
    plot_segments(ax[0, 0], k1, [r["q1_max"] for r in br.rows], [r["stable"] for r in br.rows],
                  "cycles")
    mark_point(ax[0, 0], h.value, 0.0, "HB", f"HB $k_1$ = {h.value:.4f}")
    ax[0, 0].axhline(np.pi / 2, color="0.4", lw=0.6, ls=":",
                     label=r"$q_1 = \pi/2$ (pendulum horizontal)")
    ax[0, 0].set_xlabel("$k_1$ [s]")
    ax[0, 0].set_ylabel(r"$q_1^{\max}$ [rad]")
    ax[0, 0].legend(loc="best")
    ax[0, 0].set_title("(a) amplitude")
    plot_segments(ax[0, 1], k1, [r["period"] for r in br.rows], [r["stable"] for r in br.rows])
    ax[0, 1].set_xlabel("$k_1$ [s]")
    ax[0, 1].set_ylabel("period $T$ [s]")
    ax[0, 1].set_title("(b) period")
    return fig


def _overlay(run, orb):
    from workbench.plotting import figure

    fig, ax = figure(1, 1, "page", 2.2)
    ax[0, 0].plot(run.t, run.x[:, 0], lw=0.7, label="simulation of (9)")
    lo, hi = orb.extreme(0)
    ax[0, 0].axhline(hi, color="k", ls="--", lw=0.8,
                     label=f"extremes of the cycle ({lo:.4f}, {hi:.4f} rad)")
    ax[0, 0].axhline(lo, color="k", ls="--", lw=0.8)
    ax[0, 0].set_xlabel("$t$ [s]")
    ax[0, 0].set_ylabel("$q_1$ [rad]")
    ax[0, 0].margins(y=0.25)
    fig.legend(loc="outside lower center", ncols=2)
    return fig
