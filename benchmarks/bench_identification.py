"""IPOPT output-error fit (multiple shooting, structured Gauss-Newton) of the complete
model (9) on the 300 s chirp of alonso-identification (60 001 samples), against a scipy
``least_squares`` simulation-error baseline (single shooting: the parameters and the
initial state are the unknowns, the residual is a full simulation, the Jacobian is
finite differences).  The baseline simulates with the same one-step-per-sample RK4,
compiled by CasADi (``mapaccum``), so the ratio measures the method, not Python loops.

Both start from the same point (truth perturbed by a few %) and must reach the same
estimate; the record holds the median of three runs of each, their ratio, iteration counts
and the agreement.
"""

import sys

import casadi as ca
import numpy as np
from _common import record, timed
from scipy.optimize import least_squares

from workbench.models import alonso
from workbench.papers.alonso import identification as I

FAST = "--fast" in sys.argv


def baseline(e, names, theta0, fixed):
    """scipy least_squares on the simulation error, single shooting, FD Jacobian."""
    x, u, th, rhs, meas = I.models._model_rhs("full", names, fixed)
    step = I.fits._rk4(x, u, th, rhs, e.Ts, 1)
    n = e.t.size
    sim = step.mapaccum("sim", n - 1)
    U = ca.DM(e.u[:-1][None, :])
    scale = np.array([theta0[k] for k in names])
    Y = np.concatenate([e.q1[1:], e.q2[1:]])
    q30 = I.differentiate(e.q1, e.Ts)[0][0]
    q40 = I.differentiate(e.q2, e.Ts)[0][0]

    def res(z):
        X = np.array(sim(z[len(names):], U, z[:len(names)] * scale))
        return np.concatenate([X[0], X[1]]) - Y

    z0 = np.concatenate([np.ones(len(names)), [e.q1[0], e.q2[0], q30, q40]])
    out = least_squares(res, z0, method="trf", x_scale="jac", xtol=1e-10, ftol=1e-10)
    return out, dict(zip(names, out.x[:len(names)] * scale, strict=False))


def main():
    truth = alonso.uncompensated().param_values({})
    T = 60.0 if FAST else 300.0
    opts = I.ExperimentOptions(noise_std=2e-3, compensation="true")
    e = I.synthesize("chirp_full", "full", T, lambda t: I.chirp(t, 60, 3.0, 1 / 100), truth,
                     opts, seed=3)
    names = I.FULL_PARAMS
    pert = dict(zip(names, (1.02, 1.5, 0.7, 1.2, 0.97, 1.03, 0.98), strict=False))
    theta0 = {k: truth[k] * pert[k] for k in names}

    repeat = 1 if FAST else 3
    t_oe, runs_oe, oe = timed(lambda: I.fit_output_error(e, names, theta0, fixed=truth),
                              repeat)
    t_bl, runs_bl, (out, est_bl) = timed(lambda: baseline(e, names, theta0, truth), repeat)
    agree = {k: abs(est_bl[k] - oe.params[k]) / oe.se[k] for k in names}
    record("identification", {
        "samples": int(e.t.size), "parameters": len(names),
        "ipopt_oe_s": t_oe, "ipopt_oe_runs_s": runs_oe, "ipopt_status": oe.message,
        "ipopt_iterations": oe.iterations,
        "scipy_single_shooting_s": t_bl, "scipy_runs_s": runs_bl, "scipy_status": out.message,
        "scipy_nfev": int(out.nfev), "ratio_scipy_over_ipopt": t_bl / t_oe,
        "estimates_differ_in_oe_standard_errors": agree,
        "target": "under 10 s and at least 5x faster", "fast": FAST})


if __name__ == "__main__":
    main()
