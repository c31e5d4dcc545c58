"""gritli-hopf: equilibrium stability and Hopf analysis of Gritli et al. 2017, Appendix 1.

Reproduces (74)-(91) and the first Lyapunov coefficients of Appendix 1.3:

* the characteristic polynomial of the Jacobian (10), symbolic in the gains, against (74);
* Routh arrays and the conditions (75)/(77), cross-checked with eigenvalues;
* the Hopf points in k4 by a general method (Hurwitz-determinant scan + Newton on the
  defining system) and by the closed form (81)-(84), with (83) and (85)-(86);
* omega, the period (91), the transversality (88) and l1 in both conventions;
* the comparison with the paper's printed numbers, with Table 1 and with the inertia
  I = 0.04373 that reproduces them (``docs/papers.md``).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

import workbench as wb
from workbench import Column, complex_pairs, positive, setting
from workbench.models import gritli
from workbench.problem import (
    Check,
    ProblemResult,
    ProblemRun,
    Stop,
    close,
    inputs_phrase,
    new_table,
    paper_check,
    paper_close,
)

NAME = "gritli-hopf"
DESCRIPTION = "Gritli 2017 App. 1: Routh-Hurwitz, Hopf points in k4, first Lyapunov coefficient"
#: The paper this problem reproduces (a key of workbench.papers.REFERENCES).
REFERENCE = "gritli2017"
PARAMETERS = gritli.physical_parameters() + gritli.gain_parameters() + [
    setting("k4_min", 0.05, "1/s", "search interval", "lower end of the k4 search",
            -1e3, 1e3),
    setting("k4_max", 60.0, "1/s", "search interval", "upper end of the k4 search",
            -1e3, 1e3),
    positive("paper_I", gritli.PAPER["I_reproducing"], "kg m^2",
             "docs/papers.md (errata)", "inertia I that reproduces the paper"),
]
#: k4 is the parameter searched for Hopf points: an override of it has no meaning here.
SWEPT = {"k4": "k4_min and k4_max (the interval searched for Hopf points)"}
DEFAULT_SEED = 0
#: The paper-I checks recompute at I = paper_I: they do not depend on I1 (see main).
PAPER_I_INPUTS = ("m1", "m2", "l1", "l2", "I2", "g", "delta1", "delta2", "gamma", "k1",
                  "k2", "k3", "paper_I")

#: Columns compared with the paper or the closed form (84) to 1e-10 keep 10 digits.
TEN = dict(digits=10, why="compared with the paper or (84) to 1e-10")


#: What the tables' numbers are for on the defaults, and the inputs that phrase names.
DEFAULTS = "Table 1 values, Appendix 1.2 gains"
MODEL_NAMES = tuple(p.name for p in gritli.physical_parameters() + gritli.gain_parameters())

#: The interval in which the paper's two Hopf points are recomputed at I = paper_I.
PAPER_INTERVAL = (0.05, 60.0)


def _hopf_rows(model, values, interval):
    res = wb.hurwitz_scan(model, "k4", np.zeros(4), interval, values)
    return res, gritli.hopf_closed_form(values)


def main(params=None, *, fast=False, seed=DEFAULT_SEED, progress=None) -> ProblemResult:
    run = ProblemRun(NAME, PARAMETERS, params, fast=fast, seed=seed, progress=progress)
    model = gritli.closed_loop()
    allv = run.values
    ns = SimpleNamespace(model=model, allv=allv, values=run.model_values(model),
                         interval=(allv["k4_min"], allv["k4_max"]), params=params, fast=fast,
                         rng=np.random.default_rng(seed))
    # compute and check, stage by stage; then tabulate and draw
    _charpoly(run, ns)
    _routh(run, ns)
    _hopf(run, ns)
    _paper(run, ns)
    _hopf_table(run, ns)
    _chart(run, ns)
    run.tables.extend([ns.hopf_tab, ns.cmp_tab, ns.routh_tab])
    _draw(run, ns)
    res, values, P = ns.res, ns.values, gritli.PAPER
    summary = {
        "hopf_points": [{"k4": h.value, "omega": h.omega, "period": h.period,
                         "l1_kuznetsov": h.l1_kuznetsov, "l1_matcont": h.l1_matcont,
                         "criticality": h.criticality, "transversality": h.dmu,
                         "eigenvalues": complex_pairs(h.eigenvalues)} for h in res.points],
        "closed_form": ns.cf,
        "paper_override": {"I": allv["paper_I"], "I1": ns.I1_paper,
                           "hopf_points": [h.summary() for h in ns.res_p.points]},
        "paper": P,
        "derived": gritli.derived(values),
    }
    return run.result(
        summary,
        params={**values, **{k: allv[k] for k in ("k4_min", "k4_max", "paper_I")}},
        settings={"chart_grid": ns.chart["n"]},
        conventions={"l1_kuznetsov": "Re[...]/(2 omega), |q| = 1, <p, q> = 1 (Kuznetsov 2004)",
                     "l1_matcont": "omega * l1_kuznetsov (MATCONT, as printed by the paper)",
                     "coordinates": "x = (q1, q2, p1, p2), (4)-(6)",
                     "b": "the paper's Appendix writes b for b g; the workbench writes bg"},
        tolerances={"newton_tol": 1e-12, "charpoly_check": 1e-12, "closed_form_vs_numeric": 1e-11},
        data={"hopf": res, "hopf_paper_I": ns.res_p, "closed_form": ns.cf})


def _draw(run: ProblemRun, ns: SimpleNamespace) -> None:
    chart, res, values, model = ns.chart, ns.res, ns.values, ns.model
    run.figure("stability_chart", lambda: _plot_chart(chart, res, values),
               "Stability chart of the upright equilibrium of (8) in "
               "$(k_3, k_4)$ (Routh-Hurwitz (77) and the eigenvalues of (10)): "
               "the two Hopf curves of (80)-(84), the Hopf points found by the "
               "eigenvalue method, and the two at the chosen $k_3$ (HB1 and HB2); $k_4$ "
               "on a log axis.")
    run.figure("eigenvalue_loci", lambda: _plot_loci(model, values, res),
               "Real parts of the eigenvalues of the Jacobian (10) along $k_4$, the "
               "largest solid and the others grey, with the Hopf points HB1 and HB2 where "
               "the largest crosses zero (sub.: subcritical, sup.: supercritical).")


def _charpoly(run: ProblemRun, ns: SimpleNamespace) -> None:
    """The characteristic polynomial (symbolic Faddeev-LeVerrier) against (74) on random gains."""
    say, timer, checks = run.say, run.timer, run.checks
    model, values, rng, fast = ns.model, ns.values, ns.rng, ns.fast
    with timer("charpoly"):
        say("characteristic polynomial (symbolic) vs (74)")
        cp = wb.charpoly_function(model, np.zeros(4))
        worst = 0.0
        for _ in range(50 if not fast else 10):
            draw = dict(values, delta1=0.0, delta2=0.0)    # (74) is friction-free
            for k, (lo, hi) in {"gamma": (3, 10), "k1": (0.1, 5), "k2": (1e-4, 0.1),
                                "k3": (1, 60), "k4": (0.1, 60), "I1": (0.01, 0.1)}.items():
                draw[k] = rng.uniform(lo, hi)
            num = np.array(cp(model.p_vector(draw))).ravel()
            ref = gritli.charpoly_74(draw)
            worst = max(worst, float(np.max(np.abs(num - ref) / np.maximum(1, np.abs(ref)))))
        checks.append(Check("charpoly_matches_74", worst < 1e-12, worst, 0.0, 1e-12,
                            "max scaled coefficient difference over random gain draws"))

    ns.__dict__.update(cp=cp)


def _routh(run: ProblemRun, ns: SimpleNamespace) -> None:
    """Routh arrays at two k4 values against the eigenvalues and (77)."""
    timer, checks = run.timer, run.checks
    model, values, params, cp = ns.model, ns.values, ns.params, ns.cp
    with timer("routh"):
        routh_tab = new_table("routh",
                              "Routh arrays of (74) (first column) and eigenvalues of (10) "
                              f"({inputs_phrase(params, DEFAULTS, MODEL_NAMES)})",
                              [Column("k4", "1/s", ".6g"), Column("row", "", "s"),
                               Column("first column", "", ".6e"),
                               Column("max Re eig", "1/s", ".4e",
                                      tex=r"$\max\,\mathrm{Re}\,\lambda$"),
                               Column("stable (RH)", ""), Column("stable (eig)", ""),
                               Column("C1 (77a)", "", ".4g", tex="$C_1$ (77a)"),
                               Column("C2 (77b)", "", ".4g", tex="$C_2$ (77b)")])
        agree = True
        for k4 in (10.0, values["k4"]):
            v = dict(values, k4=k4)
            coeffs = np.array(cp(model.p_vector(v))).ravel()
            ra = wb.routh_array(coeffs)
            eig = np.linalg.eigvals(wb.jacobian(model, np.zeros(4), v))
            c77 = gritli.routh_hurwitz_77(v)
            stable77 = c77["C1"] > 0 and c77["C2"] > 0
            if abs(eig.real.max()) > 1e-9:        # off the stability boundary
                agree &= ra.stable == bool(eig.real.max() < 0)
                if min(v["k2"], v["k3"], k4) > 0 and gritli.frictionless(v):
                    # (77) is stated for k_i > 0 without friction
                    agree &= ra.stable == stable77
            for i, fc in enumerate(ra.first_column):
                routh_tab.add(k4, f"s^{4 - i}", float(fc), float(eig.real.max()) if i == 0
                              else None, ra.stable if i == 0 else None,
                              bool(eig.real.max() < 0) if i == 0 else None,
                              c77["C1"] if i == 0 else None, c77["C2"] if i == 0 else None)
        checks.append(Check("routh_agrees_with_eigenvalues_and_77", bool(agree)))

    ns.__dict__.update(routh_tab=routh_tab)


def _hopf(run: ProblemRun, ns: SimpleNamespace) -> None:
    """The Hopf points in k4 (Hurwitz scan) against the closed form (81)-(84) and (88);
    a Stop without one."""
    say, timer, checks = run.say, run.timer, run.checks
    model, values, interval, routh_tab = ns.model, ns.values, ns.interval, ns.routh_tab
    with timer("hopf"):
        say("Hopf points in k4: general method and closed form (81)-(84)")
        if not interval[0] < interval[1]:
            raise Stop(wb.Status.BAD_INTERVAL, f"k4_min = {interval[0]:g} is not below k4_max = "
                       f"{interval[1]:g}: no interval to search", checks=checks,
                       tables=[routh_tab])
        res, cf = _hopf_rows(model, values, interval)
        pts = res.points
        # the closed-form points (84) inside the searched interval, in increasing k4
        expected = [(i, cf[f"k4_{i}"], cf[f"omega{i}"]) for i in (1, 2)
                    if f"k4_{i}" in cf and interval[0] <= cf[f"k4_{i}"] <= interval[1]]
        frictionless = gritli.frictionless(values)
        if frictionless:     # (74)-(88) are derived for delta1 = delta2 = 0
            checks.append(Check("Hopf points: general method finds those of (83)-(84)",
                                len(pts) == len(expected), len(pts), len(expected), None,
                                f"in k4 in [{interval[0]:g}, {interval[1]:g}]"))
        if not pts:
            at = [f"{cf[k]:.6g}" for k in ("k4_1", "k4_2") if k in cf]
            cause = ("(82) has no positive root omega^2 for these gains (condition (83)): "
                     "the equilibrium has no Hopf point for any k4" if not at else
                     f"the Hopf point(s) of (84), k4 = {' and '.join(at)}, lie outside the "
                     "interval; widen k4_min/k4_max")
            raise Stop(wb.Status.NO_HOPF_POINT, f"no Hopf point in k4 in [{interval[0]:g}, "
                       f"{interval[1]:g}]: {cause}", checks=checks, tables=[routh_tab],
                       summary={"hopf_points": [], "closed_form": cf})
        for n, h in enumerate(pts, start=1):
            i, k4_cf, w_cf = min(expected, key=lambda e: abs(e[1] - h.value),
                                 default=(n, np.nan, np.nan))
            if frictionless:
                checks.append(close(f"k4_{i}: general vs closed form (84)", h.value, k4_cf,
                                    1e-11))
                checks.append(close(f"omega_{i}: general vs closed form (81)", h.omega,
                                    w_cf, 1e-11))
            else:   # with friction: the defining system's residual, checked directly
                lam = np.linalg.eigvals(wb.jacobian(model, np.zeros(4),
                                                    dict(values, k4=h.value)))
                gap = float(np.min(np.abs(lam - 1j * h.omega)))
                checks.append(Check(f"k4_{i}: eigenvalue i omega of (10) at the Hopf point "
                                    "(friction: (74)-(88) do not apply)", gap < 1e-9, gap,
                                    0.0, 1e-9))
            checks.append(close(f"k4_{i}: Hurwitz root vs Newton", h.value_hurwitz,
                                h.value, 1e-11))
            tr = gritli.transversality_88(values, h.value, h.omega)
            if frictionless and h.criticality == "degenerate":
                # k2 = 0: a zero eigenvalue beside +-i omega (zero-Hopf); l1 and the
                # equilibrium's derivative in k4 are undefined, (88) does not apply
                lam0 = float(np.min(np.abs(h.eigenvalues)))
                checks.append(Check(f"k4_{i}: zero eigenvalue beside +-i omega (zero-Hopf, "
                                    "l1 undefined)", lam0 < 1e-8, lam0, 0.0, 1e-8))
            elif frictionless:
                checks.append(close(f"transversality_{i}: numeric vs (88) corrected",
                                    h.dmu, tr["corrected"], 1e-8))
        if len(pts) == 2:
            checks.append(paper_check("criticality: sub at k4_1, super at k4_2 (paper)",
                                      pts[0].criticality == "subcritical"
                                      and pts[1].criticality == "supercritical"))
            mid = dict(values, k4=0.5 * (pts[0].value + pts[1].value))
            checks.append(paper_check(
                "stable between the Hopf points (paper, Sect. 2.4)",
                np.linalg.eigvals(wb.jacobian(model, np.zeros(4), mid)).real.max() < 0))

    ns.__dict__.update(res=res, cf=cf, pts=pts)


def _paper(run: ProblemRun, ns: SimpleNamespace) -> None:
    """The Hopf points at the paper's inertia and their comparison with the paper's
    digits (table and checks)."""
    say, timer, checks = run.say, run.timer, run.checks
    model, allv, values, params = ns.model, ns.allv, ns.values, ns.params
    res = ns.res
    with timer("paper_override"):
        say("paper comparison with I = %.5g" % allv["paper_I"])
        d = gritli.derived(values)
        I1_paper = allv["paper_I"] - (d["I"] - values["I1"])
        vpaper = model.param_values({**values, "I1": I1_paper})
        res_p, cf_p = _hopf_rows(model, vpaper, PAPER_INTERVAL)

    P = gritli.PAPER
    cmp_tab = new_table(
        "paper_comparison",
        "Hopf points of Gritli 2017 App. 1: the paper, the workbench "
        f"({inputs_phrase(params, DEFAULTS, MODEL_NAMES)}) and the workbench at the paper's "
        "inertia $I = %.5g$" % allv["paper_I"],
        [Column("quantity", symbols=True), Column("paper", "", ".10g", uniform=False, **TEN),
         Column("workbench", "", ".10g", uniform=False, **TEN),
         Column("at paper I", "", ".10g", uniform=False, tex="at paper $I$", **TEN),
         Column("gap workbench", "rel", ".2e"), Column("gap at paper I", "rel", ".2e",
                                                       tex="gap at paper $I$")],
        notes=("The parameters used give $I = %.8f$ kg m$^2$ (Table 1: 0.04366125); the "
               "paper's digits follow from $I \\approx 0.04373$ with everything else kept "
               "(errata). $\\ell_1$ is in MATCONT's convention ($\\omega$ times "
               "Kuznetsov's $\\ell_1$), as the paper prints it. The printed (87)-(88) lack "
               "a minus sign: the workbench's $\\mathrm{Re}\\,\\mathrm{d}\\lambda/"
               "\\mathrm{d}k_4$ is negative at $k_{4,1}$ and positive at $k_{4,2}$, the "
               "opposite of (90a)-(90b) but what the paper's own stability statement "
               "requires." % d["I"]))

    def q(r, i, attr):
        return getattr(r.points[i], attr) if len(r.points) > i else None

    rows = [("k4_1", P["k4_1"], q(res, 0, "value"), q(res_p, 0, "value")),
            ("k4_2", P["k4_2"], q(res, 1, "value"), q(res_p, 1, "value")),
            ("omega_1", P["omega1"], q(res, 0, "omega"), q(res_p, 0, "omega")),
            ("omega_2", P["omega2"], q(res, 1, "omega"), q(res_p, 1, "omega")),
            ("$T_2$ (91)", P["T2"], q(res, 1, "period"), q(res_p, 1, "period")),
            (r"$\ell_{1,1}$ (MATCONT)", P["l1_matcont_1"], q(res, 0, "l1_matcont"),
             q(res_p, 0, "l1_matcont")),
            (r"$\ell_{1,2}$ (MATCONT)", P["l1_matcont_2"], q(res, 1, "l1_matcont"),
             q(res_p, 1, "l1_matcont"))]
    for name, paper, ours, over in rows:
        cmp_tab.add(name, paper, ours, over,
                    None if ours is None else abs(ours - paper) / abs(paper),
                    None if over is None else abs(over - paper) / abs(paper))
    # The paper's I is printed to 4 significant digits (0.04373); that alone moves k4 and
    # omega by ~1e-6 relative and l1 by ~1e-4 (the tolerances below).
    # recomputed at the paper's inertia I = paper_I with every other input as given: they
    # apply unless one of those inputs (not I1, which paper_I replaces) is overridden
    pc = dict(inputs=PAPER_I_INPUTS)
    for i, (key, tol) in enumerate((("k4_1", 2e-5), ("k4_2", 5e-6))):
        checks.append(paper_close(f"paper {key} reproduced at I = paper_I",
                                  q(res_p, i, "value") or np.nan, P[key], tol,
                                  note="I = 0.04373 is given to 4 digits", **pc))
    checks.append(paper_close("paper T_2 reproduced at I = paper_I",
                              q(res_p, 1, "period") or np.nan, P["T2"], 1e-5, **pc))
    checks.append(paper_close("paper l1_1 (MATCONT) reproduced at I = paper_I",
                              q(res_p, 0, "l1_matcont") or np.nan, P["l1_matcont_1"], 1e-3,
                              note="four digits, as in the errata", **pc))
    checks.append(paper_close("paper l1_2 (MATCONT) reproduced at I = paper_I",
                              q(res_p, 1, "l1_matcont") or np.nan, P["l1_matcont_2"], 1e-3,
                              note="four digits, as in the errata", **pc))

    ns.__dict__.update(res_p=res_p, cf_p=cf_p, I1_paper=I1_paper, cmp_tab=cmp_tab)


def _hopf_table(run: ProblemRun, ns: SimpleNamespace) -> None:
    """The Hopf points as a table."""
    values, params, res, cf = ns.values, ns.params, ns.res, ns.cf
    hopf_tab = new_table(
        "hopf_points", "Hopf points of (8) in $k_4$ "
        f"({inputs_phrase(params, DEFAULTS, MODEL_NAMES)})",
        [Column("k4", "1/s", ".10g", **TEN),
         Column("k4 closed form (84)", "1/s", ".10g", tex="$k_4$ closed form (84)", **TEN),
         Column("omega", "rad/s", ".10g"), Column("period (91)", "s", ".8g"),
         Column("Re dlambda/dk4", "", ".6g",
                tex=r"$\mathrm{Re}\,\mathrm{d}\lambda/\mathrm{d}k_4$"),
         Column("(88) printed", "", ".6g"),
         Column("l1 Kuznetsov", "", ".6e", tex=r"$\ell_1$ Kuznetsov"),
         Column("l1 MATCONT", "", ".6e", tex=r"$\ell_1$ MATCONT"),
         Column("criticality")])
    for h in res.points:
        tr = gritli.transversality_88(values, h.value, h.omega)
        k4_cf = min((cf[k] for k in ("k4_1", "k4_2") if k in cf),
                    key=lambda v: abs(v - h.value), default=None)
        hopf_tab.add(h.value, k4_cf, h.omega, h.period, h.dmu,
                     tr["printed"], h.l1_kuznetsov, h.l1_matcont, h.criticality)

    ns.__dict__.update(hopf_tab=hopf_tab)


def _chart(run: ProblemRun, ns: SimpleNamespace) -> None:
    """The stability chart in (k3, k4) against (77)."""
    say, timer, checks = run.say, run.timer, run.checks
    model, values, fast = ns.model, ns.values, ns.fast
    with timer("chart"):
        say("stability chart in (k3, k4)")
        chart = _stability_chart(model, values, n=60 if fast else 160)
        checks.append(Check("chart: eigenvalues agree with (77) off the boundary",
                            chart["agreement"] >= 0.999, chart["agreement"], 1.0, 1e-3,
                            "fraction of grid points (boundary cells excluded)"))

    ns.__dict__.update(chart=chart)


def _stability_chart(model, values, n: int) -> dict:
    k3 = np.linspace(1.0, 60.0, n)
    k4 = np.geomspace(0.05, 60.0, n)     # even on the chart's log axis
    K3, K4 = np.meshgrid(k3, k4, indexing="ij")
    ch = wb.stability_chart(model, ("k3", k3), ("k4", k4), values, np.zeros(4))
    J, maxre = ch.jacobians, ch.max_real
    c77 = np.empty_like(K3, dtype=bool)
    use77 = values["k2"] > 0 and gritli.frictionless(values)
    for i in range(n):
        for j in range(n):
            if use77:     # (77) is stated for k_i > 0 without friction; else Routh
                c = gritli.routh_hurwitz_77(dict(values, k3=K3[i, j], k4=K4[i, j]))
                c77[i, j] = c["C1"] > 0 and c["C2"] > 0
            else:
                c77[i, j] = wb.routh_array(np.poly(J[i, j])).stable
    stable = maxre < 0
    # exclude cells adjacent to the boundary (grid resolution)
    edge = np.zeros_like(stable)
    edge[1:, :] |= stable[1:, :] != stable[:-1, :]
    edge[:-1, :] |= stable[1:, :] != stable[:-1, :]
    edge[:, 1:] |= stable[:, 1:] != stable[:, :-1]
    edge[:, :-1] |= stable[:, 1:] != stable[:, :-1]
    agreement = float(np.mean((stable == c77)[~edge]))
    lines = {}
    cf = gritli.hopf_closed_form(values)
    for key in ("k4_1", "k4_2"):
        if key in cf and use77:
            lines[key] = k3 * cf[key] / values["k3"]   # (80): k4 linear in k3
    numeric = []
    for k3v in k3[:: max(1, n // 12)]:
        r = wb.hurwitz_scan(model, "k4", np.zeros(4), (0.05, 60.0), dict(values, k3=k3v),
                            options=wb.HurwitzOptions(n_scan=801))
        numeric += [(k3v, h.value) for h in r.points]
    return {"k3": k3, "k4": k4, "stable": stable, "rh77": c77, "agreement": agreement,
            "lines": lines, "numeric": numeric, "n": n}


def _plot_chart(chart, res, values):
    from matplotlib.patches import Patch

    from workbench.plotting import PALETTE, figure, figure_legend

    fig, ax = figure(1, 1, "column", 2.6)
    ax = ax[0, 0]
    ax.contourf(chart["k3"], chart["k4"], chart["stable"].T.astype(float), levels=[0.5, 1.5],
                colors=["#d6e6f4"])
    tops = [float(np.max(ln)) for ln in chart["lines"].values()]
    for (name, ln), c in zip(chart["lines"].items(), PALETTE, strict=False):
        sub = name.split("_")[1]
        ax.plot(chart["k3"], ln, color=c, label=f"$k_{{4,{sub}}}(k_3)$, (80)-(84)")
    if chart["numeric"]:
        a = np.array(chart["numeric"])
        ax.plot(a[:, 0], a[:, 1], "k.", ms=3, label="Hopf points, eigenvalue method")
        tops.append(float(a[:, 1].max()))
    # the Hopf points of the chosen k3 with the Hopf marker of every diagram
    ax.plot([values["k3"]] * len(res.points), [h.value for h in res.points], "o",
            mfc="white", mec="k", mew=0.8, ms=5, color="k", zorder=6,
            label=f"HB1, HB2 at $k_3 = {values['k3']:g}$")
    ax.set_yscale("log")       # k4,1 is about 1/30 of k4,2: a linear axis hides it
    ax.set_xlabel("$k_3$ (1/s)")
    ax.set_ylabel("$k_4$ (1/s)")
    ax.set_ylim(chart["k4"][0], 1.5 * max(tops + [float(h.value) for h in res.points] + [1.0]))
    ax.set_xlim(chart["k3"][0], chart["k3"][-1])
    figure_legend(fig, extra={"upright equilibrium stable": Patch(color="#d6e6f4")},
                  ncols=2)
    return fig


def _plot_loci(model, values, res):
    from workbench.plotting import PALETTE, figure, figure_legend, mark_point

    k4 = np.linspace(0.05, 40, 800)
    re = np.array([np.sort(np.linalg.eigvals(wb.jacobian(model, np.zeros(4),
                                                         dict(values, k4=k)))).real
                   for k in k4])
    fig, ax = figure(1, 1, "column", 2.4)
    ax = ax[0, 0]
    for i in range(re.shape[1] - 1):        # the others thin and grey, the largest on top
        ax.plot(k4, re[:, i], color="0.6", lw=0.7, ls="-",
                label=r"the other $\mathrm{Re}\,\lambda$" if i == 0 else None)
    ax.plot(k4, re[:, -1], color=PALETTE[0], lw=1.2, ls="-",
            label=r"$\max\,\mathrm{Re}\,\lambda$")
    ax.axhline(0, color="k", lw=0.6)
    for i, h in enumerate(res.points, start=1):
        mark_point(ax, h.value, 0.0, "HB", f"HB{i} {h.criticality[:3]}., $k_4$ = "
                   f"{h.value:.4f}", xytext=(4, 8 if i % 2 else -14))
    ax.set_ylim(-5, 5)
    ax.set_xlabel("$k_4$ (1/s)")
    ax.set_ylabel(r"$\mathrm{Re}\,\lambda$ (1/s)")
    figure_legend(fig, ncols=2)
    return fig


#: What the headline numbers of ``summary.json`` are, (symbol, unit, meaning) per key
#: (``workbench.notation.HEADLINES``: paths, ``[field=value]`` list entries, ``*``): the
#: report shows them so.  Read without importing the script, as ``NAME``.
HEADLINES = {
    "hopf_points.0.k4": ("k_{4,1}", "1/s", "Hopf point HB1 of the upright equilibrium "
                         "(eigenvalues of (10))"),
    "hopf_points.0.omega": ("\\omega_1", "rad/s", "frequency of the imaginary pair at HB1"),
    "hopf_points.0.l1_matcont": ("\\ell_1", "", "first Lyapunov coefficient at HB1, "
                                 "MATCONT's convention (its sign: the criticality)"),
    "hopf_points.0.criticality": ("", "", "criticality of HB1"),
    "hopf_points.1.k4": ("k_{4,2}", "1/s", "Hopf point HB2 of the upright equilibrium "
                         "(eigenvalues of (10))"),
    "hopf_points.1.omega": ("\\omega_2", "rad/s", "frequency of the imaginary pair at HB2"),
    "hopf_points.1.period": ("T_2", "s", "period of the cycles born at HB2"),
    "hopf_points.1.l1_matcont": ("\\ell_1", "", "first Lyapunov coefficient at HB2, "
                                 "MATCONT's convention"),
    "hopf_points.1.criticality": ("", "", "criticality of HB2"),
    "closed_form.disc": ("\\Delta", "", "discriminant (82a) of the frequency equation (82)"),
    "closed_form.k1_threshold": ("k_1^{*}", "N m", "right-hand side of (83): two Hopf "
                                 "points for $k_1$ above it"),
    "closed_form.collision": ("", "", "the two Hopf points coincide, (85)"),
    "closed_form.exists": ("", "", "condition (83) holds: two Hopf points"),
    "closed_form.omega_star": ("\\omega^{*}", "rad/s", "frequency where the two Hopf points "
                               "meet, (85)-(86)"),
    "closed_form.k4_star": ("k_4^{*}", "1/s", "$k_4$ where the two Hopf points meet, (86)"),
    "closed_form.omega1": ("\\omega_1", "rad/s", "frequency at HB1 by the closed form (81a)"),
    "closed_form.k4_1": ("k_{4,1}", "1/s", "HB1 by the closed form (84a)"),
    "closed_form.omega2": ("\\omega_2", "rad/s", "frequency at HB2 by the closed form (81b)"),
    "closed_form.k4_2": ("k_{4,2}", "1/s", "HB2 by the closed form (84b)"),
    "closed_form.count": ("", "", "number of Hopf points by the closed form"),
    "paper_override.I": ("I", "kg m^2", "inertia with which the paper's printed Hopf values "
                         "are reproduced (errata)"),
    "paper_override.I1": ("I_1", "kg m^2", "pendulum inertia that gives that $I$, the other "
                          "Table 1 values kept"),
    "paper.k4_1": ("k_{4,1}", "1/s", "HB1 as printed in the paper"),
    "paper.k4_2": ("k_{4,2}", "1/s", "HB2 as printed in the paper"),
    "paper.omega1": ("\\omega_1", "rad/s", "frequency at HB1 as printed in the paper"),
    "paper.omega2": ("\\omega_2", "rad/s", "frequency at HB2 as printed in the paper"),
    "paper.T2": ("T_2", "s", "period at HB2 as printed in the paper"),
    "paper.l1_matcont_1": ("\\ell_1", "", "first Lyapunov coefficient at HB1 as printed "
                           "(MATCONT's convention)"),
    "paper.l1_matcont_2": ("\\ell_1", "", "first Lyapunov coefficient at HB2 as printed "
                           "(MATCONT's convention)"),
    "paper.I_reproducing": ("I", "kg m^2", "inertia that reproduces the printed values "
                            "(errata)"),
    "derived.I": ("I", "kg m^2", "$I = m_1 l_1^2 + m_2 l_2^2 + I_1$ of (2), from Table 1"),
    "derived.b": ("b", "kg m", "$b = m_1 l_1 + m_2 l_2$ of (2), from Table 1"),
    "derived.bg": ("b g", "N m", "gravity term $b g$ of (2)"),
}
