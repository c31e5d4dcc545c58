"""500 s closed-loop simulation of (8) at k4 = 27.201 from theta1(0) = -10 deg (Fig. 5):
CasADi CVODES against scipy solve_ivp(DOP853) at the same tolerances and output grid."""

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
    rows = {}
    for rtol, atol in ((1e-8, 1e-10), (1e-10, 1e-12)):
        opts = sim.SimOptions(rtol=rtol, atol=atol)
        tc, all_c, rc = timed(lambda: sim.simulate(model, x0, t, v, options=opts),
                              3 if FAST else 5)
        f = scipy_rhs(v)
        ts, all_s, rs = timed(lambda: solve_ivp(f, (0, T), x0, args=(27.201,), method="DOP853",
                                                t_eval=t, rtol=rtol, atol=atol), 1 if FAST else 3)
        dev = float(np.max(np.abs(rc.x[:, 0] - rs.y[0])))
        rows[f"rtol={rtol:g}"] = {"casadi_median_s": tc, "casadi_runs_s": all_c,
                                  "scipy_dop853_median_s": ts, "scipy_runs_s": all_s,
                                  "ratio_scipy_over_casadi": ts / tc,
                                  "max_abs_difference_theta1_rad": dev}
        print(rtol, tc, ts, ts / tc, dev, flush=True)
    record("simulation_500s", {"horizon_s": T, "grid_s": 2e-3, "cases": rows, "fast": FAST})


if __name__ == "__main__":
    main()
