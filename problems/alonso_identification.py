"""alonso-identification: friction, dead zone and parameters of the IWP benchmark (Alonso et al.).

Synthetic experiments from model (6) (truth: Table 1, asymmetric dead zone v+ = 31.8,
v- = 30.4), 2000 counts/rev, Ts = 5 ms, small seeded noise:

* the static dead-zone map (Fig. 2) -> v+, v- by linear extrapolation, and the map with
  the compensation (7)-(8) built from them;
* the chirps u = 60 sin((3.2 + t/75) t) (pendulum fixed) and 60 sin((3 + t/100) t)
  (complete system), the free-pendulum release at q1 = -1.422 rad;
* the least-squares set-ups (10)-(13), a, b (Coulomb), c (free pendulum), d (reduced), with
  rho both ways; IPOPT equation-error and output-error (multiple shooting) fits with
  standard errors and 95 % intervals;
* held-out validation: u = A sin 5t, A = 60, 40, 20 (pendulum fixed), NRMSE fit % of the
  disk velocity (and the flexible-belt truth (15) as an option), and the empirical
  coverage of the intervals over seeded replications.
"""

from __future__ import annotations

import numpy as np

from workbench.models import alonso
from workbench.models.base import Parameter, nonnegative
from workbench.papers.alonso import identification as I
from workbench.problem import (
    Check,
    ProblemResult,
    Timer,
    close,
    inputs_phrase,
    new_table,
    problem_values,
    standard_checks_message,
)
from workbench.report import Column

NAME = "alonso-identification"
DESCRIPTION = "Alonso et al.: dead zone, LS set-ups (10)-(13), IPOPT output-error fit, validation"
#: The paper this problem reproduces (a key of workbench.papers.REFERENCES).
REFERENCE = "alonso"
PARAMETERS = alonso.parameters() + [
    nonnegative("noise_std", 2e-3, "rad", "workbench", "position noise before quantisation"),
    Parameter("t_chirp", 300.0, "s", "Alonso et al., Sect. 5.1-5.2", "length of the chirps",
              lower=20.0, upper=3600.0, lower_strict=False),
    Parameter("belt", 0, "-", "Alonso et al., eq. (15)",
              "1: flexible belt as truth for the pendulum-fixed experiments", kind="flag"),
    Parameter("replications", 20, "-", "workbench", "noisy replications for the coverage",
              lower=0, upper=1000, lower_strict=False, kind="int", role="numerics"),
]
DEFAULT_SEED = 7
#: Numbers printed by the paper (measured on the real benchmark, not a target here).
PAPER = {"theta_a": {"p2(1+rho)": 2.930, "p3(1+rho)": 7.759},
         "theta_b": {"p2(1+rho)": 2.190, "p3(1+rho)": 7.794, "sigma_c2(1+rho)": 40.0},
         "theta": dict(zip(alonso.THETA_NAMES, (26.7594, -2.7905, 0.7620, 0.0578, 0.0054,
                                                0.0284, 2.6060, 7.1394), strict=False)),
         "theta_c": {"p1": 26.095, "sigma_a1": 0.003, "sigma_v1": 0.01, "sigma_b1": 0.00047},
         "theta_d": {"p2": 0.0106, "p3": 0.0286, "p2(1+rho)": 2.6111, "p3(1+rho)": 7.1395},
         "rho": {"rho1": 246.33, "rho2": 249.63, "rho": 247.24},
         "table1": {"p1": 26.0950, "p2": 0.0106, "p3": 0.0286, "rho": 247.24,
                    "sigma_a1": 0.0030, "sigma_b1": 0.0005, "sigma_v1": 0.01},
         "vdz": 31.0}


def main(params=None, *, fast=False, seed=DEFAULT_SEED, progress=None) -> ProblemResult:
    say = progress or (lambda msg: None)
    timer = Timer()
    model = alonso.uncompensated()
    allv, truth = problem_values(PARAMETERS, params, model)
    T = allv["t_chirp"] if not fast or "t_chirp" in (params or {}) else 60.0
    opts = I.ExperimentOptions(noise_std=allv["noise_std"], belt=bool(allv["belt"]))
    rng = np.random.default_rng(seed)
    seeds = [int(s) for s in rng.integers(0, 2 ** 31, 8)]
    checks: list[Check] = []

    # -- dead zone from the static map (Fig. 2) -------------------------------------------
    with timer("dead_zone"):
        say("static dead-zone map (Fig. 2)")
        levels = np.arange(-100.0, 100.1, 5.0)
        smap = I.static_map(truth, levels, opts, seed=seeds[0])
        dz = I.identify_dead_zone(smap["levels"], smap["speed"])
        # the experiments use the compensation (7)-(8) built from the *identified* dead zone
        xopts = opts.replace(compensation="given", comp_plus=dz["vdz_plus"],
                             comp_minus=dz["vdz_minus"])
        smap_c = I.static_map(truth, np.arange(-60.0, 60.1, 5.0), xopts, compensated=True,
                              seed=seeds[1])
    for side in ("plus", "minus"):
        checks.append(close(f"dead zone v{'+' if side == 'plus' else '-'} from the static map",
                            dz[f"vdz_{side}"], truth[f"vdz_{side}"], 0.3, relative=False,
                            note="command units; linear extrapolation, as in Sect. 5.1"))

    def exp(name, kind, t_end, fn, q0=(0.0, 0.0, 0.0, 0.0), s=0):
        return I.synthesize(name, kind, t_end, fn, truth, xopts, seed=seeds[s], q0=q0)

    with timer("experiments"):
        say("synthetic experiments: chirps, free release, validation sinusoids")
        ea = exp("chirp_fixed", "fixed", T, lambda t: I.chirp(t, 60, 3.2, 1 / 75), s=2)
        ef = exp("chirp_full", "full", T, lambda t: I.chirp(t, 60, 3.0, 1 / 100), s=3)
        efree = exp("free_release", "free", 60.0 if not fast else 30.0,
                    lambda t: np.zeros(t.size), q0=(-1.422, 0.0, 0.0, 0.0), s=4)
        vals = {A: exp(f"validation_{A}", "fixed", 30.0, lambda t, A=A: A * np.sin(5 * t), s=5)
                for A in (60, 40, 20)}

    # -- least squares (13) ---------------------------------------------------------------
    with timer("least_squares"):
        say("least squares (13): set-ups theta, a, b, c, d")
        sa, sf, sfree = I.signals(ea), I.signals(ef), I.signals(efree)
        ls = {"theta": I.least_squares("theta", sf),
              "theta_a": I.least_squares("theta_a", sa),
              "theta_b": I.least_squares("theta_b", sa),
              "theta_c": I.least_squares("theta_c", sfree)}
        ls["theta_d"] = I.least_squares("theta_d", sf, ls["theta_c"].theta)

    # -- IPOPT ----------------------------------------------------------------------------
    with timer("ipopt"):
        say("IPOPT equation-error fit (physical parameters)")
        start = {"p1": 26.0, "sigma_a1": 0.003, "sigma_v1": 0.01, "sigma_b1": 0.0005,
                 "p2": 0.01, "p3": 0.03, "rho": 250.0}
        ee = I.fit_equation_error(sf, start)
        # the OE fit starts from the paper's sequential LS estimates (theta^c, then theta^d);
        # from the EE estimate it can end in a wrong local minimum
        seq = {**ls["theta_c"].theta, "p2": ls["theta_d"].theta["p2"],
               "p3": ls["theta_d"].theta["p3"], "rho": ls["theta_d"].derived["rho"]}
        th0 = I.start_values(seq, I.FULL_PARAMS)
        say(f"IPOPT output-error fit, multiple shooting ({ef.t.size} samples)")
        oe = I.fit_output_error(ef, I.FULL_PARAMS, th0, fixed=truth)
        oe_a = I.fit_output_error(ea, ("p2(1+rho)", "p3(1+rho)"), ls["theta_a"].theta)
    for k in I.FULL_PARAMS:
        dev = abs(oe.params[k] - truth[k]) / oe.se[k]
        checks.append(Check(f"OE estimate of {k} within 4 standard errors of the truth",
                            bool(dev < 4), float(dev), 4.0, None,
                            f"estimate {oe.params[k]:.6g} +- {oe.se[k]:.2g}, true {truth[k]:.6g}"))
    for k in ("p1", "p2", "p3", "rho"):
        checks.append(close(f"OE {k} recovered to 0.2 %", oe.params[k], truth[k], 2e-3))

    # -- validation: fit % on held-out data -------------------------------------------------
    with timer("validation"):
        say("validation on held-out sinusoids (fit %)")
        cands = {"LS theta^a": ls["theta_a"].theta,
                 "LS theta^d": {"p2(1+rho)": ls["theta_d"].theta["p2(1+rho)"],
                                "p3(1+rho)": ls["theta_d"].theta["p3(1+rho)"]},
                 "IPOPT OE (fixed)": oe_a.params,
                 "IPOPT OE (full)": {"p2(1+rho)": oe.params["p2"] * (1 + oe.params["rho"]),
                                     "p3(1+rho)": oe.params["p3"] * (1 + oe.params["rho"])}}
        fits, preds = {}, {}
        for A, ev in vals.items():
            meas = I.measured_signal(ev, "q4")
            for name, pp in cands.items():
                pr = I.predict(ev, pp)
                preds[(A, name)] = pr
                fits.setdefault(name, {})[f"A={A}"] = I.nrmse_fit(meas, pr[:, 1])
        free_pred = I.predict(efree, {**truth, **oe.params})
        full_pred = I.predict(ef, {**truth, **oe.params}, x0=oe.x0)
        fits_full = {"free_release_q1": I.nrmse_fit(efree.q1, free_pred[:, 0]),
                     "chirp_full_q1": I.nrmse_fit(ef.q1, full_pred[:, 0])}
    if not opts.belt:
        worst = min(fits["IPOPT OE (full)"].values())
        checks.append(Check("validation fit of the OE model > 99 % (rigid truth)", worst > 99,
                            worst, 99))

    # -- coverage of the intervals (noisy replications) -------------------------------------
    nrep = allv["replications"] if not fast or "replications" in (params or {}) else 6
    with timer("coverage"):
        say(f"coverage of the 95 % intervals over {nrep} replications")
        cov = _coverage(truth, nrep, seeds[6], allv["noise_std"] or 2e-3)
    if nrep:
        lo_ok = _binomial_lower(cov["oe"]["n"], 0.95)
        checks.append(Check("OE 95 % intervals cover the truth at the stated rate",
                            cov["oe"]["rate"] >= lo_ok, cov["oe"]["rate"], lo_ok, None,
                            f"{cov['oe']['hits']}/{cov['oe']['n']} intervals; lower 99 % "
                            "binomial bound of a 95 % coverage"))

    # -- tables -------------------------------------------------------------------------
    et = new_table("estimates", "Parameters of model (9): truth "
                   f"({inputs_phrase(params, 'Table 1 values')}), least squares (13), IPOPT "
                   "(95 % intervals) and the paper's Table 1",
                   [Column("parameter", symbols=True), Column("true", "", ".6g", uniform=False),
                    Column("Table 1", "", ".6g", uniform=False),
                    Column("LS theta", "", ".5g", uniform=False, tex=r"LS $\theta$"),
                    Column("LS theta^c / theta^d", "", ".5g", uniform=False,
                           tex=r"LS $\theta^c$ / $\theta^d$"),
                    Column("IPOPT EE", "", ".5g", uniform=False),
                    Column("IPOPT OE", "", ".6g", uniform=False),
                    Column("OE 95 % low", "", ".6g", uniform=False),
                    Column("OE 95 % high", "", ".6g", uniform=False),
                    Column("true in CI")],
                   notes=("Synthetic data from Table 1 (asymmetric dead zone 31.8 / 30.4, "
                          f"noise {allv['noise_std']:g} rad, 2000 counts/rev, Ts = 5 ms). The "
                          "LS (equation-error) estimates carry the differentiator's bias (about "
                          "-1 % on $p_2(1+\\rho)$, $p_3(1+\\rho)$; the friction of the pendulum is "
                          "barely excited by the chirp); the output-error fit is consistent. "
                          "The rolling/viscous friction pair is nearly collinear for small "
                          "swings ($|\\cos q_1| \\approx 1$), hence their wide intervals."))
    lsf, lsc, lsd = ls["theta"].theta, ls["theta_c"].theta, ls["theta_d"]
    reduced = {**lsc, "p2": lsd.theta["p2"], "p3": lsd.theta["p3"], "rho": lsd.derived["rho"]}
    full_ls = {**{k: lsf[k] for k in ("p1", "sigma_a1", "sigma_v1", "sigma_b1", "p2", "p3")},
               "rho": ls["theta"].derived["rho"]}
    for k in I.FULL_PARAMS:
        lo, hi = oe.ci95[k]
        et.add(k, truth[k], PAPER["table1"][k], full_ls[k], reduced[k], ee.params[k],
               oe.params[k], lo, hi, bool(lo <= truth[k] <= hi))
    et.add("vdz_plus", truth["vdz_plus"], PAPER["vdz"], None, None, None, dz["vdz_plus"],
           None, None, None)
    et.add("vdz_minus", truth["vdz_minus"], PAPER["vdz"], None, None, None, dz["vdz_minus"],
           None, None, None)
    st = new_table("setups", "The least-squares set-ups of Sect. 4-5: estimates, truth and the "
                   "paper's (measured) values",
                   [Column("set-up", symbols=True), Column("parameter", symbols=True),
                    Column("LS", "", ".5g", uniform=False),
                    Column("std error", "", ".2g", uniform=False),
                    Column("true", "", ".5g", uniform=False),
                    Column("paper", "", ".5g", uniform=False)], key=2)
    th_true = alonso.theta_true(truth)
    th_true["sigma_c2(1+rho)"] = truth["sigma_c2"] * (1 + truth["rho"])
    for name, r in ls.items():
        for k, v in r.theta.items():
            st.add(name, k, v, r.se[k], th_true.get(k), PAPER.get(name, {}).get(k))
        for k, v in r.derived.items():
            st.add(name, k, v, None, truth["rho"], PAPER["rho"].get(k) if name == "theta_d"
                   else None)
    ft = new_table("fit_percent", "NRMSE fit of the disk velocity on held-out data "
                   "($u = A \\sin 5t$, pendulum fixed)",
                   [Column("model")] + [Column(f"A = {A}", "%", ".2f", tex=f"$A = {A}$")
                                        for A in (60, 40, 20)])
    for name, d in fits.items():
        ft.add(name, *[d[f"A={A}"] for A in (60, 40, 20)])
    ct = new_table("coverage", f"Empirical coverage of the 95 % intervals ({nrep} noisy "
                   "replications, short experiments)",
                   [Column("estimator"), Column("intervals"), Column("covering"),
                    Column("rate", "", ".3f")],
                   notes=("Equation-error LS regresses on smoothed numerical derivatives: its "
                          "intervals reflect the noise only, not the differentiator's ~1 % "
                          "bias, so they miss the truth; the output-error intervals have the "
                          "stated coverage."))
    for k in ("oe", "ls"):
        ct.add({"oe": "IPOPT output error", "ls": r"LS $\theta^a$"}[k], cov[k]["n"],
               cov[k]["hits"], cov[k]["rate"])

    summary = {"true": {k: truth[k] for k in I.FULL_PARAMS + ("vdz_plus", "vdz_minus")},
               "ls": {k: r.theta | r.derived for k, r in ls.items()},
               "ipopt": oe.params, "ipopt_equation_error": ee.params,
               "ipopt_fixed_pendulum": oe_a.params,
               "se": oe.se, "ci95": oe.ci95, "dead_zone": dz, "fit_percent": fits,
               "fit_percent_full_model": fits_full, "coverage": cov,
               "ipopt_status": {"oe": oe.message, "ee": ee.message},
               "seeds": seeds, "paper": PAPER}
    status, msg = standard_checks_message(checks)
    figures = {"fig2_dead_zone": lambda: _fig2(smap, smap_c, dz),
               "fig3_validation": lambda: _fig_val(vals, preds, (60, 40)),
               "fig4_validation_20": lambda: _fig_val(vals, preds, (20,)),
               "fig8_free_pendulum": lambda: _fig_traj(efree, free_pred),
               "fig9_full_chirp": lambda: _fig_traj(ef, full_pred)}
    captions = {
        "fig2_dead_zone": ("Dead zone of the motor-disk subsystem (Fig. 2): the steady disk "
                           "speed against the command (a) without and (b) with the "
                           "compensation (7)-(8); dashed: the fitted slopes."),
        "fig3_validation": ("Validation with the pendulum fixed (Fig. 3): disk speed $q_4$ "
                            "measured and simulated with the IPOPT output-error model for "
                            "$u = A \\sin 5t$; the differentiator's 10 end samples are "
                            "left out."),
        "fig4_validation_20": ("The same validation at $A = 20$ (Fig. 4), where the dead "
                               "zone matters most."),
        "fig8_free_pendulum": ("Free release of the pendulum (Fig. 8): $q_1$ measured and "
                               "simulated with the IPOPT output-error model."),
        "fig9_full_chirp": ("The complete system under the chirp (Fig. 9): $q_1$ measured "
                            "and simulated with the IPOPT output-error model.")}
    return ProblemResult(
        status=status,
        message=msg,
        options=None,
        name=NAME,
        summary=summary,
        tables=[et, st, ft, ct],
        figures=figures,
        captions=captions,
        checks=checks,
        params={**truth, **{k: allv[k] for k in ("noise_std", "t_chirp", "belt", "replications")}},
        settings={"experiment": xopts.to_dict(), "fit": I.FitOptions().to_dict()},
        conventions={"units": "SI; commands in driver units",
                     "differentiator": "Savitzky-Golay 21/3",
                     "compensation": "(7)-(8) with the dead zone identified from the static map"},
        tolerances={"ipopt_tol": I.FitOptions().tol},
        timings=timer.total() | {"oe_fit_s": oe.wall_time},
        seed=seed,
        data={"ls": ls, "oe": oe, "ee": ee},
    )


def _binomial_lower(n: int, p: float) -> float:
    from scipy.stats import binom

    return float(binom.ppf(0.01, n, p) / n) if n else 0.0


def _coverage(truth, nrep: int, seed: int, noise: float) -> dict:
    """Empirical coverage of the OE and LS intervals on short noisy experiments (no
    quantisation: white measurement noise)."""
    rng = np.random.default_rng(seed)
    hits = {"oe": [0, 0], "ls": [0, 0]}
    opts = I.ExperimentOptions(noise_std=noise, counts=0)
    true = {"p2(1+rho)": truth["p2"] * (1 + truth["rho"]),
            "p3(1+rho)": truth["p3"] * (1 + truth["rho"])}
    for _ in range(nrep):
        e = I.synthesize("cov", "fixed", 20.0, lambda t: I.chirp(t, 60, 3.2, 1 / 75), truth,
                         opts, seed=int(rng.integers(2 ** 31)))
        s = I.signals(e)
        lsr = I.least_squares("theta_a", s)
        oe = I.fit_output_error(e, ("p2(1+rho)", "p3(1+rho)"), lsr.theta)
        for key, r in (("oe", oe), ("ls", lsr)):
            for k, (lo, hi) in r.ci95.items():
                hits[key][0] += int(lo <= true[k] <= hi)
                hits[key][1] += 1
    return {k: {"hits": h, "n": n, "rate": (h / n if n else float("nan"))}
            for k, (h, n) in hits.items()}


def _fig2(smap, smap_c, dz):
    from workbench.plotting import figure

    fig, ax = figure(1, 2, "page", 2.4)
    ax[0, 0].plot(smap["levels"], smap["speed"], "o", ms=3, label="steady disk speed")
    for side, sgn in (("plus", 1), ("minus", -1)):
        v = np.linspace(sgn * dz[f"vdz_{side}"], sgn * 100, 10)
        ax[0, 0].plot(v, dz[f"slope_{side}"] * (v - sgn * dz[f"vdz_{side}"]), "k--", lw=0.7,
                      label="fitted slope" if sgn > 0 else None)
    ax[0, 0].set_xlabel("$v$ [command units]")
    ax[0, 0].set_ylabel("$q_4$ [rad/s]")
    ax[0, 0].set_title(rf"(a) uncompensated: $v_{{\mathrm{{dz}}}}^+ = {dz['vdz_plus']:.2f}$, "
                       rf"$v_{{\mathrm{{dz}}}}^- = {dz['vdz_minus']:.2f}$")
    ax[0, 0].legend(loc="upper left")
    ax[0, 1].plot(smap_c["levels"], smap_c["speed"], "o", ms=3)
    ax[0, 1].set_xlabel("$u$ [command units]")
    ax[0, 1].set_ylabel("$q_4$ [rad/s]")
    ax[0, 1].set_title("(b) with the compensation (7)-(8)")
    return fig


def _fig_val(vals, preds, amps):
    from workbench.plotting import plot_fit

    return plot_fit([(vals[A].t, I.measured_signal(vals[A], "q4"),
                      preds[(A, "IPOPT OE (full)")][:, 1], "$q_4$", "rad/s",
                      rf"$u = {A} \sin 5t$") for A in amps],
                    "IPOPT output-error model", trim=10)


def _fig_traj(e, pred):
    from workbench.plotting import plot_fit

    return plot_fit([(e.t, e.q1, pred[:, 0], "$q_1$", "rad", "")],
                    "IPOPT output-error model")
