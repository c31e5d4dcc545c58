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

from types import SimpleNamespace

import numpy as np

from workbench.models import alonso
from workbench.models.base import Parameter, nonnegative
from workbench.papers.alonso import identification as I
from workbench.problem import ProblemResult, ProblemRun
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
#: The chirps (amplitude, omega0 in rad/s, rate in rad/s^2) of Sect. 5.1 and 5.2:
#: u = A sin((omega0 + rate t) t)
CHIRP_FIXED, CHIRP_FULL = (60.0, 3.2, 1 / 75), (60.0, 3.0, 1 / 100)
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
    run = ProblemRun(NAME, PARAMETERS, params, fast=fast, seed=seed, progress=progress)
    truth = run.model_values(alonso.uncompensated())
    c = _compute(run, truth)
    _check(run, c)
    _tabulate(run, c)
    _draw(run, c)
    summary = {"true": {k: truth[k] for k in I.FULL_PARAMS + ("vdz_plus", "vdz_minus")},
               "ls": {k: r.theta | r.derived for k, r in c.ls.items()},
               "ipopt": c.oe.params, "ipopt_equation_error": c.ee.params,
               "ipopt_fixed_pendulum": c.oe_a.params,
               "se": c.oe.se, "ci95": c.oe.ci95, "dead_zone": c.dz, "fit_percent": c.fits,
               "fit_percent_full_model": c.fits_full, "coverage": c.cov,
               "ipopt_status": {"oe": c.oe.message, "ee": c.ee.message},
               "seeds": c.seeds, "paper": PAPER}
    return run.result(
        summary,
        params={**truth, **{k: run.values[k] for k in ("noise_std", "t_chirp", "belt",
                                                      "replications")}},
        settings={"experiment": c.xopts.to_dict(), "fit": I.FitOptions().to_dict()},
        conventions={"units": "SI; commands in driver units",
                     "differentiator": "Savitzky-Golay 21/3",
                     "compensation": "(7)-(8) with the dead zone identified from the static map"},
        tolerances={"ipopt_tol": I.FitOptions().tol},
        timings={"oe_fit_s": c.oe.wall_time},
        data={"ls": c.ls, "oe": c.oe, "ee": c.ee},
    )


def _compute(run: ProblemRun, truth: dict) -> SimpleNamespace:
    """The dead-zone maps and the synthetic experiments, then :func:`_fit`."""
    v = run.values
    T = run.setting("t_chirp", fast=60.0)
    opts = I.ExperimentOptions(noise_std=v["noise_std"], belt=bool(v["belt"]))
    rng = np.random.default_rng(run.seed)
    seeds = [int(s) for s in rng.integers(0, 2 ** 31, 8)]

    with run.stage("dead_zone", "static dead-zone map (Fig. 2)"):
        levels = np.arange(-100.0, 100.1, 5.0)
        smap = I.static_map(truth, levels, opts, seed=seeds[0])
        dz = I.identify_dead_zone(smap["levels"], smap["speed"])
        # the experiments use the compensation (7)-(8) built from the *identified* dead zone
        xopts = opts.replace(compensation="given", comp_plus=dz["vdz_plus"],
                             comp_minus=dz["vdz_minus"])
        smap_c = I.static_map(truth, np.arange(-60.0, 60.1, 5.0), xopts, compensated=True,
                              seed=seeds[1])

    def exp(name, kind, t_end, fn, q0=(0.0, 0.0, 0.0, 0.0), s=0):
        return I.synthesize(name, kind, t_end, fn, truth, xopts, seed=seeds[s], q0=q0)

    with run.stage("experiments",
                   "synthetic experiments: chirps, free release, validation sinusoids"):
        ea = exp("chirp_fixed", "fixed", T, lambda t: I.chirp(t, *CHIRP_FIXED), s=2)
        ef = exp("chirp_full", "full", T, lambda t: I.chirp(t, *CHIRP_FULL), s=3)
        efree = exp("free_release", "free", 60.0 if not run.fast else 30.0,
                    lambda t: np.zeros(t.size), q0=(-1.422, 0.0, 0.0, 0.0), s=4)
        vals = {A: exp(f"validation_{A}", "fixed", 30.0, lambda t, A=A: A * np.sin(5 * t), s=5)
                for A in (60, 40, 20)}

    c = SimpleNamespace(truth=truth, opts=opts, xopts=xopts, seeds=seeds, smap=smap,
                        smap_c=smap_c, dz=dz, ea=ea, ef=ef, efree=efree, vals=vals)
    _fit(run, c)
    return c


def _fit(run: ProblemRun, c: SimpleNamespace) -> None:
    """Least squares (13), the IPOPT fits, the held-out validation and the coverage of
    the intervals, one timed stage each."""
    truth, ea, ef, efree, vals, seeds = c.truth, c.ea, c.ef, c.efree, c.vals, c.seeds
    # -- least squares (13) ---------------------------------------------------------------
    with run.stage("least_squares", "least squares (13): set-ups theta, a, b, c, d"):
        sa, sf, sfree = I.signals(ea), I.signals(ef), I.signals(efree)
        ls = {"theta": I.least_squares("theta", sf),
              "theta_a": I.least_squares("theta_a", sa),
              "theta_b": I.least_squares("theta_b", sa),
              "theta_c": I.least_squares("theta_c", sfree)}
        ls["theta_d"] = I.least_squares("theta_d", sf, ls["theta_c"].theta)

    # -- IPOPT ----------------------------------------------------------------------------
    with run.stage("ipopt", "IPOPT equation-error fit (physical parameters)"):
        start = {"p1": 26.0, "sigma_a1": 0.003, "sigma_v1": 0.01, "sigma_b1": 0.0005,
                 "p2": 0.01, "p3": 0.03, "rho": 250.0}
        ee = I.fit_equation_error(sf, start)
        # the OE fit starts from the paper's sequential LS estimates (theta^c, then theta^d);
        # from the EE estimate it can end in a wrong local minimum
        seq = {**ls["theta_c"].theta, "p2": ls["theta_d"].theta["p2"],
               "p3": ls["theta_d"].theta["p3"], "rho": ls["theta_d"].derived["rho"]}
        th0 = I.start_values(seq, I.FULL_PARAMS)
        run.say(f"IPOPT output-error fit, multiple shooting ({ef.t.size} samples)")
        oe = I.fit_output_error(ef, I.FULL_PARAMS, th0, fixed=truth)
        oe_a = I.fit_output_error(ea, ("p2(1+rho)", "p3(1+rho)"), ls["theta_a"].theta)

    # -- validation: fit % on held-out data -------------------------------------------------
    with run.stage("validation", "validation on held-out sinusoids (fit %)"):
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

    # -- coverage of the intervals (noisy replications) -------------------------------------
    nrep = run.setting("replications", fast=6)
    with run.stage("coverage", f"coverage of the 95 % intervals over {nrep} replications"):
        cov = _coverage(truth, nrep, seeds[6], run.values["noise_std"] or 2e-3)
    vars(c).update(ls=ls, ee=ee, oe=oe, oe_a=oe_a, fits=fits, preds=preds,
                   free_pred=free_pred, full_pred=full_pred, fits_full=fits_full,
                   nrep=nrep, cov=cov)


def _check(run: ProblemRun, c: SimpleNamespace) -> None:
    """Dead zone, OE estimates, validation fit and coverage against the truth."""
    truth, oe = c.truth, c.oe
    for side in ("plus", "minus"):
        run.check(f"dead zone v{'+' if side == 'plus' else '-'} from the static map",
                  c.dz[f"vdz_{side}"], truth[f"vdz_{side}"], 0.3, relative=False,
                  note="command units; linear extrapolation, as in Sect. 5.1")
    for k in I.FULL_PARAMS:
        dev = abs(oe.params[k] - truth[k]) / oe.se[k]
        run.claim(f"OE estimate of {k} within 4 standard errors of the truth", dev < 4,
                  float(dev), 4.0, None,
                  f"estimate {oe.params[k]:.6g} +- {oe.se[k]:.2g}, true {truth[k]:.6g}")
    for k in ("p1", "p2", "p3", "rho"):
        run.check(f"OE {k} recovered to 0.2 %", oe.params[k], truth[k], 2e-3)
    if not c.opts.belt:
        worst = min(c.fits["IPOPT OE (full)"].values())
        run.claim("validation fit of the OE model > 99 % (rigid truth)", worst > 99,
                  worst, 99)
    if c.nrep:
        lo_ok = _binomial_lower(c.cov["oe"]["n"], 0.95)
        run.claim("OE 95 % intervals cover the truth at the stated rate",
                  c.cov["oe"]["rate"] >= lo_ok, c.cov["oe"]["rate"], lo_ok, None,
                  f"{c.cov['oe']['hits']}/{c.cov['oe']['n']} intervals; lower 99 % "
                  "binomial bound of a 95 % coverage")


def _tabulate(run: ProblemRun, c: SimpleNamespace) -> None:
    """Estimates, least-squares set-ups, validation fit and coverage tables."""
    truth, ls, oe, dz = c.truth, c.ls, c.oe, c.dz
    et = run.table("estimates", "Parameters of model (9): truth "
                   f"({run.inputs('Table 1 values')}), least squares (13), IPOPT "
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
                          f"noise {run.values['noise_std']:g} rad, 2000 counts/rev, Ts = 5 ms). "
                          "The "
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
        et.add(k, truth[k], PAPER["table1"][k], full_ls[k], reduced[k], c.ee.params[k],
               oe.params[k], lo, hi, bool(lo <= truth[k] <= hi))
    et.add("vdz_plus", truth["vdz_plus"], PAPER["vdz"], None, None, None, dz["vdz_plus"],
           None, None, None)
    et.add("vdz_minus", truth["vdz_minus"], PAPER["vdz"], None, None, None, dz["vdz_minus"],
           None, None, None)
    st = run.table("setups", "The least-squares set-ups of Sect. 4-5: estimates, truth and the "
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
    ft = run.table("fit_percent", "NRMSE fit of the disk velocity on held-out data "
                   "($u = A \\sin 5t$, pendulum fixed)",
                   [Column("model")] + [Column(f"A = {A}", "%", ".2f", tex=f"$A = {A}$")
                                        for A in (60, 40, 20)])
    for name, d in c.fits.items():
        ft.add(name, *[d[f"A={A}"] for A in (60, 40, 20)])
    ct = run.table("coverage", f"Empirical coverage of the 95 % intervals ({c.nrep} noisy "
                   "replications, short experiments)",
                   [Column("estimator"), Column("intervals"), Column("covering"),
                    Column("rate", "", ".3f")],
                   notes=("Equation-error LS regresses on smoothed numerical derivatives: its "
                          "intervals reflect the noise only, not the differentiator's ~1 % "
                          "bias, so they miss the truth; the output-error intervals have the "
                          "stated coverage."))
    for k in ("oe", "ls"):
        ct.add({"oe": "IPOPT output error", "ls": r"LS $\theta^a$"}[k], c.cov[k]["n"],
               c.cov[k]["hits"], c.cov[k]["rate"])


def _draw(run: ProblemRun, c: SimpleNamespace) -> None:
    """Fig. 2, 3, 4, 8 and 9 of the paper, each with its caption."""
    dz = c.dz
    run.figure("fig2_dead_zone", lambda: _fig2(c.smap, c.smap_c, dz),
               "Dead zone of the motor-disk subsystem (Fig. 2): the steady disk speed "
               "against the command (a) without the compensation, dashed: the lines "
               "fitted to its straight parts, which cross zero speed at "
               f"$v_{{\\mathrm{{dz}}}}^+ = {dz['vdz_plus']:.2f}$ and "
               f"$v_{{\\mathrm{{dz}}}}^- = {dz['vdz_minus']:.2f}$ (true "
               f"{c.truth['vdz_plus']:g} and {c.truth['vdz_minus']:g}); (b) with the "
               "compensation (7)-(8) built from them, dashed: the slopes of (a) through "
               "the origin, the map of an exact compensation.")
    run.figure("fig3_validation", lambda: _fig_val(c.vals, c.preds, (60, 40)),
               "Validation with the pendulum fixed (Fig. 3): disk speed $q_4$ measured and "
               "simulated with the IPOPT output-error model for $u = A \\sin 5t$; the "
               "differentiator's 10 end samples are left out.")
    run.figure("fig4_validation_20", lambda: _fig_val(c.vals, c.preds, (20,)),
               "The same validation at $A = 20$ (Fig. 4), where the dead zone matters most.")
    run.figure("fig8_free_pendulum", lambda: _fig_traj(c.efree, c.free_pred),
               "Free release of the pendulum (Fig. 8): $q_1$ measured and simulated with the "
               "IPOPT output-error model.")
    wins = _chirp_windows(c.ef, CHIRP_FULL)
    A, w0, rate = CHIRP_FULL
    run.figure("fig9_full_chirp", lambda: _fig_chirp(c.ef, c.full_pred, wins),
               f"The complete system under the chirp $u = {A:g} \\sin(({w0:g} + "
               f"t/{1 / rate:g})\\,t)$ (Fig. 9): $q_1$ measured and simulated with the "
               "IPOPT output-error model (NRMSE fit "
               f"{c.fits_full['chirp_full_q1']:.2f} per cent). (a) The measured record, with "
               "the windows of (c)-(e) shaded; (b) measured minus simulated over the record; "
               f"(c)-(e) {wins[0][1] - wins[0][0]:g} s windows at the chirp's "
               "instantaneous frequencies $\\omega = "
               + ", ".join(f"{w:.1f}" for *_, w in wins) + "$ rad/s, solid: measured, "
               "dashed: simulated.")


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
    ax[0, 0].set_xlabel("$v$ (command units)")
    ax[0, 0].set_ylabel("$q_4$ (rad/s)")
    ax[0, 0].legend(loc="upper left")
    ax[0, 1].plot(smap_c["levels"], smap_c["speed"], "o", ms=3)
    for side, sgn in (("plus", 1), ("minus", -1)):
        u = np.linspace(0.0, sgn * np.abs(smap_c["levels"]).max(), 10)
        ax[0, 1].plot(u, dz[f"slope_{side}"] * u, "k--", lw=0.7)
    ax[0, 1].set_xlabel("$u$ (command units)")
    ax[0, 1].set_ylabel("$q_4$ (rad/s)")
    return fig


def _fig_val(vals, preds, amps):
    from workbench.plotting import plot_fit

    return plot_fit([(vals[A].t, I.measured_signal(vals[A], "q4"),
                      preds[(A, "IPOPT OE (full)")][:, 1], "$q_4$", "rad/s",
                      rf"$u = {A} \sin 5t$") for A in amps],
                    "IPOPT output-error model", trim=10)


def _chirp_windows(e, chirp, width: float = 6.0) -> list[tuple[float, float, float]]:
    """Three windows (start, end, instantaneous frequency at the centre in rad/s) of a
    chirp record: near its start, around the largest |q1| (the resonance) and near its
    end; the middle one moves to the centre of the record if it would overlap another."""
    _A, w0, rate = chirp
    T = float(e.t[-1])
    width = min(width, T / 5)
    starts = [0.05 * T, float(e.t[np.argmax(np.abs(e.q1))]) - width / 2, 0.95 * T - width]
    starts[1] = float(np.clip(starts[1], 0.0, T - width))
    if abs(starts[1] - starts[0]) < width or abs(starts[2] - starts[1]) < width:
        starts[1] = (T - width) / 2
    # omega(t) = d/dt ((w0 + rate t) t) = w0 + 2 rate t
    return [(a, a + width, w0 + 2 * rate * (a + width / 2)) for a in starts]


def _fig_chirp(e, pred, windows):
    """A long chirp record: (a) the measured q1, windows shaded; (b) the error over the
    record; (c)-(e) the windows, measured against simulated."""
    from workbench.plotting import PALETTE, figure

    fig, ax = figure(3, 3, "page", 4.6, gridspec_kw={"height_ratios": [1.2, 0.8, 1.3]})
    gs = ax[0, 0].get_gridspec()
    for a in ax[:2].ravel():
        a.remove()
    top, err = fig.add_subplot(gs[0, :]), fig.add_subplot(gs[1, :])
    t, y, yhat = e.t, e.q1, pred[:, 0]
    top.plot(t, y, color=PALETTE[0], lw=0.5, label="measured")
    err.plot(t, y - yhat, color="k", lw=0.4, label="measured minus simulated")
    for a0, a1, _w in windows:
        top.axvspan(a0, a1, color=PALETTE[4], alpha=0.35, lw=0)
    top.set_ylabel("$q_1$ [rad]")
    err.set_ylabel("error [rad]")
    err.set_xlabel("$t$ [s]")
    top.sharex(err)
    top.tick_params(labelbottom=False)
    for a, (a0, a1, _w) in zip(ax[2], windows, strict=True):
        w = (t >= a0) & (t <= a1)
        a.plot(t[w], y[w], color=PALETTE[0], lw=1.4, label="measured")
        a.plot(t[w], yhat[w], color=PALETTE[1], lw=0.9, ls="--",
               label="IPOPT output-error model")
        a.set_xlabel("$t$ [s]")
    ax[2, 0].set_ylabel("$q_1$ [rad]")
    fig.legend(*ax[2, 0].get_legend_handles_labels(), loc="outside lower center", ncols=2)
    return fig


def _fig_traj(e, pred):
    from workbench.plotting import plot_fit

    return plot_fit([(e.t, e.q1, pred[:, 0], "$q_1$", "rad", "")],
                    "IPOPT output-error model")


#: What the headline numbers of ``summary.json`` are, (symbol, unit, meaning) per key
#: (``workbench.notation.HEADLINES``: paths, ``[field=value]`` list entries, ``*``): the
#: report shows them so.  Read without importing the script, as ``NAME``.
HEADLINES = {
    "true.*": ("{}", "{unit}", "value of {} that made the synthetic experiments"),
    "ipopt.*": ("{}", "{unit}", "output-error (IPOPT) estimate of {}"),
    "ipopt_equation_error.*": ("{}", "{unit}", "equation-error (IPOPT) estimate of {}"),
    "ipopt_fixed_pendulum.p2(1+rho)": ("p_2 (1 + \\rho)", "1/s", "output-error estimate "
                                       "with the pendulum fixed"),
    "ipopt_fixed_pendulum.p3(1+rho)": ("p_3 (1 + \\rho)", "1/s^2", "output-error estimate "
                                       "with the pendulum fixed"),
    "se.*": ("{}", "{unit}", "standard error of the output-error estimate of {}"),
    "dead_zone.vdz_plus": ("v_{\\mathrm{dz}}^{+}", "units", "dead zone for positive inputs, "
                           "from the static map (Fig. 2)"),
    "dead_zone.vdz_minus": ("v_{\\mathrm{dz}}^{-}", "units", "dead zone for negative inputs, "
                            "from the static map (Fig. 2)"),
    "dead_zone.slope_plus": ("", "", "slope of the static map for positive inputs"),
    "dead_zone.slope_minus": ("", "", "slope of the static map for negative inputs"),
    "fit_percent_full_model.free_release_q1": ("", "%", "fit of $q_1$ after a free release, "
                                               "full model"),
    "fit_percent_full_model.chirp_full_q1": ("", "%", "fit of $q_1$ on the chirp of the "
                                             "complete system, full model"),
    "ipopt_status.oe": ("", "", "outcome of the output-error fit"),
    "ipopt_status.ee": ("", "", "outcome of the equation-error fit"),
    "coverage.oe.rate": ("", "", "empirical coverage of the 95 % intervals, output error"),
    "coverage.ls.rate": ("", "", "empirical coverage of the 95 % intervals, least squares"),
    "paper.vdz": ("v_{\\mathrm{dz}}", "units", "dead zone printed in the paper"),
}
