"""500 s closed-loop simulation of (8) at k4 = 27.201 from theta1(0) = -10 deg (Fig. 5),
2 ms output grid: the workbench's compiled fixed-step RK8 (``SimOptions(method='rk8')``,
one step per grid interval, C loop) and CasADi CVODES (Adams) against scipy
solve_ivp(DOP853) at rtol 1e-8 and 1e-10.

Accuracy is measured, for every method, as the largest |theta1 - theta1_ref| over the run,
with the reference DOP853 at rtol 1e-13 (atol 1e-15): the ratio is claimed only where the
workbench's error is at most scipy's at that tolerance.  The fixed-step method does not
use the tolerance (the grid sets its step); it is timed once per case against scipy at
that tolerance.  ``ratio_scipy_over_casadi`` is scipy's median over the compiled RK8's.
"""

import sys

import numpy as np
from _common import record, timed
from bench_branch import scipy_rhs
from scipy.integrate import solve_ivp

from workbench import simulation as sim
from workbench.models import gritli

FAST = "--fast" in sys.argv


def main():
    model = gritli.closed_loop()
    v = model.param_values({"k4": 27.201})
    x0 = gritli.theta_to_x([np.deg2rad(-10.0), 0, 0, 0], v)
    T = 100.0 if FAST else 500.0
    t = np.arange(0, T + 1e-9, 2e-3)
    f = scipy_rhs(v)
    ref = solve_ivp(f, (0, T), x0, args=(27.201,), method="DOP853", t_eval=t, rtol=1e-13,
                    atol=1e-15).y[0]

    def err(th):
        return float(np.max(np.abs(th - ref)))

    rk8 = sim.SimOptions(method="rk8")
    sim.simulate(model, x0, t[:3], v, options=rk8)           # compile (or load) once
    tr, all_r, rr = timed(lambda: sim.simulate(model, x0, t, v, options=rk8), 3 if FAST else 7)
    rows = {}
    for rtol, atol in ((1e-8, 1e-10), (1e-10, 1e-12)):
        opts = sim.SimOptions(rtol=rtol, atol=atol)
        tc, all_c, rc = timed(lambda: sim.simulate(model, x0, t, v, options=opts),
                              3 if FAST else 5)
        ts, all_s, rs = timed(lambda: solve_ivp(f, (0, T), x0, args=(27.201,), method="DOP853",
                                                t_eval=t, rtol=rtol, atol=atol), 1 if FAST else 3)
        e_s, e_r, e_c = err(rs.y[0]), err(rr.x[:, 0]), err(rc.x[:, 0])
        rows[f"rtol={rtol:g}"] = {
            "casadi_method": "rk8 (fixed step 2 ms, compiled C)",
            "casadi_median_s": tr, "casadi_runs_s": all_r,
            "scipy_dop853_median_s": ts, "scipy_runs_s": all_s,
            "ratio_scipy_over_casadi": ts / tr,
            "error_theta1_rad": {"casadi_rk8": e_r, "scipy_dop853": e_s, "cvodes": e_c},
            "same_or_better_accuracy": bool(e_r <= e_s),
            "cvodes_median_s": tc, "cvodes_runs_s": all_c, "ratio_scipy_over_cvodes": ts / tc,
            "max_abs_difference_theta1_rad": float(np.max(np.abs(rr.x[:, 0] - rs.y[0])))}
        print(rtol, {k: rows[f"rtol={rtol:g}"][k] for k in
                     ("casadi_median_s", "scipy_dop853_median_s", "ratio_scipy_over_casadi",
                      "error_theta1_rad", "ratio_scipy_over_cvodes")}, flush=True)
    record("simulation_500s", {"horizon_s": T, "grid_s": 2e-3, "reference": "DOP853 rtol 1e-13",
                               "rk8": rr.message, "targets": {"rtol=1e-10": 20, "rtol=1e-08": 10},
                               "cases": rows, "fast": FAST})


if __name__ == "__main__":
    main()
