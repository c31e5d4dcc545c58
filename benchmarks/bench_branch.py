"""The limit-cycle branch of Gritli 2017 from the Hopf point to k4 = 30.

Workbench: pseudo-arclength collocation (ntst 40, degree 4, mesh adaptation every 5
steps), Floquet multipliers at every point.  Baselines, run in the same process at the
same k4 values:

* the simulation route of the paper: simulate t_transient + 2 s from the reference IC,
  read max theta1 (no stability information, and biased near the Hopf point);
* per-point scipy shooting: Newton (scipy.optimize.root, finite-difference Jacobian) on the
  Poincare-section equations with solve_ivp(DOP853), warm-started along the branch, plus the
  finite-difference monodromy matrix for the multipliers.

Accuracy is measured against the collocation values (which agree with CVODES-sensitivity
shooting to 1e-9 in period, see gritli-bifurcation).
"""

import sys
import time

import numpy as np
from _common import record, timed
from scipy.integrate import solve_ivp
from scipy.optimize import root

from workbench import collocation as col
from workbench import continuation as cn
from workbench import simulation as sim
from workbench import stability as st
from workbench.models import gritli

FAST = "--fast" in sys.argv


def branch(model, h, values):
    return cn.cycle_branch_from_hopf(
        model, h, values, amplitude=0.05,
        collocation=col.CollocationOptions(ntst=40, degree=4, ntst_max=40),
        options=cn.ContinuationOptions(ds=0.05, ds_max=0.2, p_max=30.0), adapt_every=5)


def scipy_rhs(values):
    v = dict(values)
    I, b = gritli.inertia(v)
    I2, g = v["I2"], v["g"]
    gam, k1, k2, k3 = v["gamma"], v["k1"], v["k2"], v["k3"]

    def f(t, x, k4):
        u = gam * np.sin(x[0]) + k1 * x[0] + k2 * x[1] + k3 * x[2] + k4 * x[3]
        return [x[2] / I, x[3] / I2, b * g * np.sin(x[0]) - u, u]

    return f


def scipy_shooting(values, k4s, guesses, tol=1e-10):
    """Per-point shooting on the section x3 = 0 with scipy, each point started from the
    collocation orbit's section point and period (the most favourable guess)."""
    f = scipy_rhs(values)
    out = []

    def flow(xs, T, k4):
        return solve_ivp(f, (0, T), xs, args=(k4,), method="DOP853", rtol=tol,
                         atol=tol * 1e-2).y[:, -1]

    for k4, (x0, T0) in zip(k4s, guesses, strict=False):
        def res(yy):
            xs = np.insert(yy[:3], 2, 0.0)
            xT = flow(xs, yy[3], k4)  # noqa: B023 (res is used inside this iteration)
            return np.r_[np.delete(xT - xs, 2), xT[2]]
        sol = root(res, np.r_[np.delete(x0, 2), T0], method="hybr", options={"xtol": 1e-12})
        xs, T = np.insert(sol.x[:3], 2, 0.0), sol.x[3]
        M = np.zeros((4, 4))            # finite-difference monodromy
        base = flow(xs, T, k4)
        for j in range(4):
            e = np.zeros(4)
            e[j] = 1e-6 * max(1.0, abs(xs[j]))
            M[:, j] = (flow(xs + e, T, k4) - base) / e[j]
        out.append({"k4": k4, "period": T, "theta1_max": xs[0], "success": bool(sol.success),
                    "multipliers": np.linalg.eigvals(M)})
    return out


def main():
    model = gritli.closed_loop()
    values = model.param_values()
    h = st.hurwitz_scan(model, "k4", np.zeros(4), (10, 40), values).points[0]
    t0 = time.perf_counter()
    br = branch(model, h, values)                       # cold: includes the CasADi build
    cold = time.perf_counter() - t0
    warm, warm_all, br = timed(lambda: branch(model, h, values), 3 if FAST else 7)
    rows = br.rows[1:]
    k4s = np.array([r["k4"] for r in rows])
    ref_max = np.array([r["q1_max"] for r in rows])
    ref_T = np.array([r["period"] for r in rows])
    print(f"branch: {len(rows)} orbits with multipliers, warm median {warm:.3f} s, "
          f"cold {cold:.3f} s", flush=True)

    sel = slice(None) if not FAST else slice(None, None, 6)
    ic = gritli.reference_ic(values)
    out = {"orbits": len(rows), "branch_warm_median_s": warm, "branch_warm_runs_s": warm_all,
           "branch_cold_s": cold, "fast": FAST}
    for t_trans, every in ((100.0, 1), (500.0, 5)):
        pick = slice(None, None, every if not FAST else 12)
        t_sim, _, diag = timed(lambda: sim.simulation_diagram(  # noqa: B023 (called at once)
            model, "k4", k4s[pick], ic, values, 0, t_transient=t_trans, t_record=2.0), 1)
        per_point = t_sim / len(k4s[pick])
        err = np.rad2deg(np.abs(diag.maxima - ref_max[pick]))
        key = f"simulation_route_{int(t_trans)}s"
        out[key] = {"s_whole_branch": per_point * len(k4s), "points_timed": len(k4s[pick]),
                    "max_error_deg": float(err.max()), "median_error_deg": float(np.median(err)),
                    "ratio_over_branch_warm": per_point * len(k4s) / warm,
                    "ratio_over_branch_cold": per_point * len(k4s) / cold}
        print(f"simulation route {t_trans:g} s: {per_point * len(k4s):.2f} s for the branch, "
              f"max error {err.max():.3f} deg", flush=True)
    # Projected cost at equal accuracy: time to come within 1 % of the exact amplitude,
    # t_req = tau ln(dev0 / (0.01 A)), tau = -T / ln|mu| from the branch's multipliers,
    # dev0 from the first period of the simulation; capped at 1e5 s per point.
    cost_per_s = out["simulation_route_100s"]["s_whole_branch"] / len(k4s) / 102.0
    tau = np.array([-r["period"] / np.log(np.max(np.abs(col.nontrivial(r["multipliers"]))))
                    for r in rows])
    first = sim.simulation_diagram(model, "k4", k4s, ic, values, 0, t_transient=0.0,
                                   t_record=float(ref_T.max()) * 1.01)
    dev0 = np.abs(first.maxima - ref_max)
    t_req = np.clip(tau * np.log(np.maximum(dev0 / (0.01 * ref_max), 1.0)), 0, 1e5)
    out["simulation_route_equal_accuracy_projected"] = {
        "criterion": "within 1 % of the exact max theta1", "cap_per_point_s": 1e5,
        "simulated_time_s": float(t_req.sum()), "cost_per_simulated_s": cost_per_s,
        "projected_s": float(t_req.sum() * cost_per_s),
        "ratio_over_branch_warm": float(t_req.sum() * cost_per_s / warm),
        "points_at_cap": int(np.sum(t_req >= 1e5))}
    print("projected equal-accuracy simulation route:",
          out["simulation_route_equal_accuracy_projected"], flush=True)

    guesses = []
    tau_s = np.linspace(0, 1, 4001)
    for i in range(1, len(br.rows)):
        o = br.orbit(i)
        xs = o.sample(tau_s)[1]
        x0 = xs[np.argmax(xs[:, 0])].copy()
        x0[2] = 0.0
        guesses.append((x0, o.period))
    t_sh, _, shots = timed(lambda: scipy_shooting(values, k4s[sel], guesses[sel]), 1)
    err_T = np.abs(np.array([s_["period"] for s_ in shots]) - ref_T[sel])
    n_sh = len(shots)
    out["scipy_shooting"] = {"s_whole_branch": t_sh * len(k4s) / n_sh, "points_timed": n_sh,
                             "max_period_error_s": float(err_T.max()),
                             "all_converged": all(s_["success"] for s_ in shots),
                             "ratio_over_branch_warm": t_sh * len(k4s) / n_sh / warm,
                             "ratio_over_branch_cold": t_sh * len(k4s) / n_sh / cold}
    print(f"scipy shooting: {t_sh * len(k4s) / n_sh:.2f} s, max period error "
          f"{err_T.max():.2e} s", flush=True)
    record("branch", out)


if __name__ == "__main__":
    main()
