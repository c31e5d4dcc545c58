"""gritli-hopf: equilibrium stability and Hopf analysis of Gritli et al. 2017, Appendix 1.

Reproduces (74)-(91) and the first Lyapunov coefficients of Appendix 1.3:

* the characteristic polynomial of the Jacobian (10), symbolic in the gains, against (74);
* Routh arrays and the conditions (75)/(77), cross-checked with eigenvalues;
* the Hopf points in k4 by a general method (Hurwitz-determinant scan + Newton on the
  defining system) and by the closed form (81)-(84), with (83) and (85)-(86);
* omega, the period (91), the transversality (88) and l1 in both conventions;
* the comparison with the paper's printed numbers, with Table 1 and with the inertia
  I = 0.04373 that reproduces them (``../shared/seeds/README.md``).
"""

from __future__ import annotations

import numpy as np

from workbench import stability as st
from workbench.core import complex_pairs
from workbench.models import gritli
from workbench.models.base import Parameter, positive
from workbench.problem import (
    Check,
    ProblemResult,
    Timer,
    close,
    new_table,
    problem_values,
    standard_checks_message,
)
from workbench.report import Column

NAME = "gritli-hopf"
DESCRIPTION = "Gritli 2017 App. 1: Routh-Hurwitz, Hopf points in k4, first Lyapunov coefficient"
PARAMETERS = gritli.physical_parameters() + gritli.gain_parameters() + [
    Parameter("k4_min", 0.05, "1/s", "search interval", "lower end of the k4 search",
              lower=None),
    positive("k4_max", 60.0, "1/s", "search interval", "upper end of the k4 search"),
    positive("paper_I", gritli.PAPER["I_reproducing"], "kg m^2",
             "../shared/seeds/README.md (errata)", "inertia I that reproduces the paper"),
]
DEFAULT_SEED = 0


def _hopf_rows(model, values, interval):
    res = st.hopf_points(model, "k4", interval, values, np.zeros(4))
    return res, gritli.hopf_closed_form(values)


def main(params=None, *, fast=False, seed=DEFAULT_SEED, progress=None) -> ProblemResult:
    say = progress or (lambda msg: None)
    timer = Timer()
    model = gritli.closed_loop()
    allv, values = problem_values(PARAMETERS, params, model)
    interval = (allv["k4_min"], allv["k4_max"])
    rng = np.random.default_rng(seed)
    checks: list[Check] = []

    # -- characteristic polynomial: symbolic Faddeev-LeVerrier vs (74) --------------
    with timer("charpoly"):
        say("characteristic polynomial (symbolic) vs (74)")
        cp = st.charpoly_function(model, np.zeros(4))
        worst = 0.0
        for _ in range(50 if not fast else 10):
            draw = dict(values)
            for k, (lo, hi) in {"gamma": (3, 10), "k1": (0.1, 5), "k2": (1e-4, 0.1),
                                "k3": (1, 60), "k4": (0.1, 60), "I1": (0.01, 0.1)}.items():
                draw[k] = rng.uniform(lo, hi)
            num = np.array(cp(model.p_vector(draw))).ravel()
            ref = gritli.charpoly_74(draw)
            worst = max(worst, float(np.max(np.abs(num - ref) / np.maximum(1, np.abs(ref)))))
        checks.append(Check("charpoly_matches_74", worst < 1e-12, worst, 0.0, 1e-12,
                            "max scaled coefficient difference over random gain draws"))

    # -- Routh arrays at two k4 values, against eigenvalues ----------------------------
    with timer("routh"):
        routh_tab = new_table("routh",
                              "Routh arrays of (74) (first column) and eigenvalues of (10)",
                              [Column("k4", "1/s", ".6g"), Column("row", "", "s"),
                               Column("first column", "", ".6e"),
                               Column("max Re eig", "1/s", ".4e"), Column("stable (RH)", ""),
                               Column("stable (eig)", ""), Column("C1 (77a)", "", ".4g"),
                               Column("C2 (77b)", "", ".4g")])
        agree = True
        for k4 in (10.0, values["k4"]):
            v = dict(values, k4=k4)
            coeffs = np.array(cp(model.p_vector(v))).ravel()
            ra = st.routh_array(coeffs)
            eig = np.linalg.eigvals(st.jacobian(model, np.zeros(4), v))
            c77 = gritli.routh_hurwitz_77(v)
            stable77 = c77["C1"] > 0 and c77["C2"] > 0
            agree &= (ra.stable == bool(eig.real.max() < 0) == stable77)
            for i, fc in enumerate(ra.first_column):
                routh_tab.add(k4, f"s^{4 - i}", float(fc), float(eig.real.max()) if i == 0
                              else None, ra.stable if i == 0 else None,
                              bool(eig.real.max() < 0) if i == 0 else None,
                              c77["C1"] if i == 0 else None, c77["C2"] if i == 0 else None)
        checks.append(Check("routh_agrees_with_eigenvalues_and_77", bool(agree)))

    # -- Hopf points: general method vs closed form ------------------------------------
    with timer("hopf"):
        say("Hopf points in k4: general method and closed form (81)-(84)")
        res, cf = _hopf_rows(model, values, interval)
        pts = res.points
        checks.append(Check("two_hopf_points_found", len(pts) == 2 and cf["exists"],
                            len(pts), 2, None, "condition (83) holds"))
        for i, h in enumerate(pts[:2], start=1):
            checks.append(close(f"k4_{i}: general vs closed form (84)", h.value,
                                cf[f"k4_{i}"], 1e-11))
            checks.append(close(f"omega_{i}: general vs closed form (81)", h.omega,
                                cf[f"omega{i}"], 1e-11))
            checks.append(close(f"k4_{i}: Hurwitz root vs Newton", h.value_hurwitz,
                                h.value, 1e-11))
            tr = gritli.transversality_88(values, h.value, h.omega)
            checks.append(close(f"transversality_{i}: numeric vs (88) corrected", h.dmu,
                                tr["corrected"], 1e-8))
        if len(pts) >= 2:
            checks.append(Check("criticality: sub at k4_1, super at k4_2 (paper)",
                                pts[0].criticality == "subcritical"
                                and pts[1].criticality == "supercritical"))
            checks.append(Check("stable between the Hopf points (paper, Sect. 2.4)",
                                bool(np.linalg.eigvals(st.jacobian(
                                    model, np.zeros(4),
                                    dict(values, k4=0.5 * (pts[0].value + pts[1].value))
                                )).real.max() < 0)))

    # -- the override that reproduces the paper's numbers ------------------------------
    with timer("paper_override"):
        say("paper comparison with I = %.5g" % allv["paper_I"])
        d = gritli.derived(values)
        I1_paper = allv["paper_I"] - (d["I"] - values["I1"])
        vpaper = model.param_values({**values, "I1": I1_paper})
        res_p, cf_p = _hopf_rows(model, vpaper, interval)

    P = gritli.PAPER
    cmp_tab = new_table(
        "paper_comparison",
        "Hopf points of Gritli 2017 App. 1: paper, workbench (Table 1), workbench (I = 0.04373)",
        [Column("quantity"), Column("paper", "", ".10g"), Column("Table 1", "", ".10g"),
         Column("I = %.5g" % allv["paper_I"], "", ".10g"),
         Column("gap Table 1", "rel", ".2e"), Column("gap I-override", "rel", ".2e")],
        notes=("Table 1 gives I = %.8f kg m^2; the paper's digits follow from I ~ 0.04373 "
               "with everything else kept (errata). l1 is in MATCONT's convention "
               "(w * Kuznetsov's l1), as the paper prints it. The printed (87)-(88) lack a "
               "minus sign: the workbench's Re dlambda/dk4 is negative at k4_1 and positive "
               "at k4_2, the opposite of (90a)-(90b) but what the paper's own stability "
               "statement requires." % d["I"]))

    def q(r, i, attr):
        return getattr(r.points[i], attr) if len(r.points) > i else None

    rows = [("k4_1", P["k4_1"], q(res, 0, "value"), q(res_p, 0, "value")),
            ("k4_2", P["k4_2"], q(res, 1, "value"), q(res_p, 1, "value")),
            ("omega_1", P["omega1"], q(res, 0, "omega"), q(res_p, 0, "omega")),
            ("omega_2", P["omega2"], q(res, 1, "omega"), q(res_p, 1, "omega")),
            ("T_2 (91)", P["T2"], q(res, 1, "period"), q(res_p, 1, "period")),
            ("l1_1 (MATCONT)", P["l1_matcont_1"], q(res, 0, "l1_matcont"),
             q(res_p, 0, "l1_matcont")),
            ("l1_2 (MATCONT)", P["l1_matcont_2"], q(res, 1, "l1_matcont"),
             q(res_p, 1, "l1_matcont"))]
    for name, paper, ours, over in rows:
        cmp_tab.add(name, paper, ours, over,
                    None if ours is None else abs(ours - paper) / abs(paper),
                    None if over is None else abs(over - paper) / abs(paper))
    # The paper's I is printed to 4 significant digits (0.04373); that alone moves k4 and
    # omega by ~1e-6 relative and l1 by ~1e-4 (the tolerances below).
    if len(res_p.points) == 2:
        for i, (key, tol) in enumerate((("k4_1", 2e-5), ("k4_2", 5e-6))):
            checks.append(close(f"paper {key} reproduced with I override",
                                res_p.points[i].value, P[key], tol,
                                note="I = 0.04373 is given to 4 digits"))
        checks.append(close("paper T_2 reproduced with I override", res_p.points[1].period,
                            P["T2"], 1e-5))
        checks.append(close("paper l1_1 (MATCONT) reproduced", res_p.points[0].l1_matcont,
                            P["l1_matcont_1"], 1e-3, note="four digits, as in the errata"))
        checks.append(close("paper l1_2 (MATCONT) reproduced", res_p.points[1].l1_matcont,
                            P["l1_matcont_2"], 1e-3, note="four digits, as in the errata"))

    hopf_tab = new_table(
        "hopf_points", "Hopf points of (8) in k4 (Table 1 values, Appendix 1.2 gains)",
        [Column("k4", "1/s", ".10g"), Column("k4 closed form (84)", "1/s", ".10g"),
         Column("omega", "rad/s", ".10g"), Column("period (91)", "s", ".8g"),
         Column("Re dlambda/dk4", "", ".6g"), Column("(88) printed", "", ".6g"),
         Column("l1 Kuznetsov", "", ".6e"), Column("l1 MATCONT", "", ".6e"),
         Column("criticality")])
    for i, h in enumerate(res.points):
        tr = gritli.transversality_88(values, h.value, h.omega)
        hopf_tab.add(h.value, cf.get(f"k4_{i + 1}"), h.omega, h.period, h.dmu,
                     tr["printed"], h.l1_kuznetsov, h.l1_matcont, h.criticality)

    # -- stability chart in (k3, k4) -----------------------------------------------------
    with timer("chart"):
        say("stability chart in (k3, k4)")
        chart = _stability_chart(model, values, n=60 if fast else 160)
        checks.append(Check("chart: eigenvalues agree with (77) off the boundary",
                            chart["agreement"] >= 0.999, chart["agreement"], 1.0, 1e-3,
                            "fraction of grid points (boundary cells excluded)"))

    summary = {
        "hopf_points": [{"k4": h.value, "omega": h.omega, "period": h.period,
                         "l1_kuznetsov": h.l1_kuznetsov, "l1_matcont": h.l1_matcont,
                         "criticality": h.criticality, "transversality": h.dmu,
                         "eigenvalues": complex_pairs(h.eigenvalues)} for h in res.points],
        "closed_form": cf,
        "paper_override": {"I": allv["paper_I"], "I1": I1_paper,
                           "hopf_points": [h.summary() for h in res_p.points]},
        "paper": P,
        "derived": gritli.derived(values),
    }
    status, msg = standard_checks_message(checks)
    figures = {"stability_chart": lambda: _plot_chart(chart, res, values),
               "eigenvalue_loci": lambda: _plot_loci(model, values, res)}
    return ProblemResult(
        status, msg, None, NAME, summary, [hopf_tab, cmp_tab, routh_tab], figures, checks,
        {**values, **{k: allv[k] for k in ("k4_min", "k4_max", "paper_I")}},
        {"chart_grid": chart["n"]},
        {"l1_kuznetsov": "Re[...]/(2 omega), |q| = 1, <p, q> = 1 (Kuznetsov 2004)",
         "l1_matcont": "omega * l1_kuznetsov (MATCONT, as printed by the paper)",
         "coordinates": "x = (q1, q2, p1, p2), (4)-(6)",
         "b": "the paper's Appendix writes b for b g; the workbench writes bg"},
        {"newton_tol": 1e-12, "charpoly_check": 1e-12, "closed_form_vs_numeric": 1e-11},
        timer.total(), seed, {"hopf": res, "hopf_paper_I": res_p, "closed_form": cf})


def _stability_chart(model, values, n: int) -> dict:
    k3 = np.linspace(1.0, 60.0, n)
    k4 = np.linspace(0.05, 60.0, n)
    K3, K4 = np.meshgrid(k3, k4, indexing="ij")
    mats = gritli.matrices(values)["J"]
    J = np.broadcast_to(mats, (n, n, 4, 4)).copy()
    J[..., 2, 2], J[..., 2, 3] = -K3, -K4
    J[..., 3, 2], J[..., 3, 3] = K3, K4
    maxre = np.linalg.eigvals(J).real.max(axis=-1)
    c77 = np.empty_like(K3, dtype=bool)
    for i in range(n):
        for j in range(n):
            c = gritli.routh_hurwitz_77(dict(values, k3=K3[i, j], k4=K4[i, j]))
            c77[i, j] = c["C1"] > 0 and c["C2"] > 0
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
    if cf["exists"]:
        for i in (1, 2):
            lines[f"k4_{i}"] = k3 * cf[f"k4_{i}"] / values["k3"]   # (80): k4 linear in k3
    numeric = []
    for k3v in k3[:: max(1, n // 12)]:
        r = st.hopf_points(model, "k4", (0.05, 60.0), dict(values, k3=k3v), np.zeros(4),
                           options=st.HopfOptions(n_scan=801))
        numeric += [(k3v, h.value) for h in r.points]
    return {"k3": k3, "k4": k4, "stable": stable, "rh77": c77, "agreement": agreement,
            "lines": lines, "numeric": numeric, "n": n}


def _plot_chart(chart, res, values):
    from workbench.plotting import figure

    fig, ax = figure(1, 1, 5.2, 4.0)
    ax = ax[0, 0]
    ax.contourf(chart["k3"], chart["k4"], chart["stable"].T.astype(float), levels=[0.5, 1.5],
                colors=["#cfe3f5"])
    for name, ln in chart["lines"].items():
        ax.plot(chart["k3"], ln, lw=1.4, label=f"Hopf curve {name} (80)-(84)")
    if chart["numeric"]:
        a = np.array(chart["numeric"])
        ax.plot(a[:, 0], a[:, 1], "k.", ms=4, label="Hopf points (general method)")
    ax.plot([values["k3"]] * len(res.points), [h.value for h in res.points], "r*", ms=9,
            label=f"Hopf points at k3 = {values['k3']:g}")
    ax.set_xlabel("k3 [1/s]")
    ax.set_ylabel("k4 [1/s]")
    ax.set_ylim(0, 60)
    ax.set_title("Stability region of the upright equilibrium (shaded)")
    ax.legend(loc="upper left")
    return fig


def _plot_loci(model, values, res):
    from workbench.plotting import figure

    k4 = np.linspace(0.05, 40, 800)
    re = np.array([np.sort(np.linalg.eigvals(st.jacobian(model, np.zeros(4),
                                                         dict(values, k4=k)))).real
                   for k in k4])
    fig, ax = figure(1, 1, 5.6, 3.4)
    ax = ax[0, 0]
    ax.plot(k4, re, color="tab:blue", lw=1)
    ax.axhline(0, color="k", lw=0.8)
    for h in res.points:
        ax.axvline(h.value, color="tab:red", ls="--", lw=0.8)
        ax.annotate(f"HB {h.criticality[:3]}.\nk4={h.value:.5f}", (h.value, 0),
                    xytext=(5, 12), textcoords="offset points", fontsize=7)
    ax.set_ylim(-5, 5)
    ax.set_xlabel("k4 [1/s]")
    ax.set_ylabel("Re(lambda) [1/s]")
    ax.set_title("Real parts of the eigenvalues of (10)")
    return fig
