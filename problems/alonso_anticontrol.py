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

from types import SimpleNamespace

import numpy as np

import workbench as wb
from workbench import Column, Parameter, complex_pairs
from workbench.models import alonso
from workbench.problem import ProblemResult, ProblemRun, paper_close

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
    run = ProblemRun(NAME, PARAMETERS, params, fast=fast, seed=seed, progress=progress)
    c = _compute(run)
    _check(run, c)
    _tabulate(run, c)
    _draw(run, c)
    h, br, orb = c.h, c.br, c.orb
    summary = {"amplitude_rad": c.amp, "period": orb.period, "hopf_k1": h.value,
               "hopf_omega": h.omega, "hopf_criticality": h.criticality,
               "hopf_k1_closed_form": c.cf["k1"], "branch": c.rows,
               "special_points": [{"kind": s_.kind, "k1": s_.parameter} for s_ in
                                  br.special_points],
               "floquet_multipliers": complex_pairs(orb.multipliers), "stable": orb.stable,
               "simulated_amplitude_rad": c.sim_amp, "paper_amplitude_rad": PAPER_AMPLITUDE}
    status = msg = None
    if not br.success:
        status, msg = br.status.for_run(), f"cycle branch: {br.message}"
    return run.result(
        summary, params={**c.values, "k1_end": c.k1_end}, settings={},
        conventions={"reduced_state": "(q1, q3, q4): q2 is cyclic",
                     "amplitude": "max q1 on the cycle"},
        tolerances={"collocation": c.copts.tol, "cvodes": 1e-10},
        data={"hopf": c.res, "branch": br, "orbit": orb}, status=status, message=msg)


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
    return c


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
                    Column("stable"), Column("special")])
    c.rows = []
    for r in c.br.rows:
        bt.add(r["k1"], r["period"], r["q1_max"], r["q4_max"], r["stable"],
               r.get("special", ""))
        c.rows.append({"k1": r["k1"], "period": r["period"], "amplitude_rad": r["q1_max"],
                       "stable": r["stable"], "special": r.get("special", "")})


def _draw(run: ProblemRun, c: SimpleNamespace) -> None:
    k2 = c.values["k2"]
    run.figure("branch", lambda: _branch(c.br, c.h),
               "Hopf anticontrol $u = k_1 q_3 + k_2 q_3^3$: the cycle branch in $k_1$ "
               f"from the Hopf point ($k_2 = {k2:g}$), (a) the amplitude "
               "$q_1^{\\max}$ and (b) the period.")
    run.figure("fig10_overlay", lambda: _overlay(c.sim, c.orb),
               f"The large oscillation at $k_1 = {c.k1_end:g}$, $k_2 = {k2:g}$ (Fig. 10): "
               "a simulation of (9) against the extremes of the collocated cycle.")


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
}
