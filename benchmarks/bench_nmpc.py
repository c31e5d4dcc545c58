"""NMPC compute time per sample in closed loop on the nominal scenario of
tracking-comparison (5 s), each configuration against IPOPT fully converged on the same
OCP (same horizon, intervals, cost, saturation) as the in-run baseline.

Configurations (``O.NMPCOptions``):

* 100 Hz, one-period horizon (0.6 s, 60 intervals): the real-time iteration on HPIPM
  (the default), CasADi's SQP with qrqp (the previous default), IPOPT converged;
* 400 Hz (Aguilar's experiment), the same horizon in 240 intervals of 2.5 ms: the
  real-time iteration on HPIPM, the Gauss-Newton SQP on HPIPM converged (tol 1e-10),
  FATROP, CasADi's SQP with qrqp, IPOPT converged (the baseline);
* 400 Hz with 60 intervals of 10 ms over the same horizon (``interval_ms`` 10; the
  default of ``NMPCOptions`` at 400 Hz, ``O.RT400``): RTI on HPIPM and IPOPT converged.

Each configuration's J is compared with IPOPT on its own OCP (``cost_rel_to_ipopt``) and
with IPOPT on the finest OCP, 240 intervals of 2.5 ms (``cost_rel_to_ipopt_N240``).

Times are the controller's compute per sample (for the real-time iteration: the feedback
QP plus the preparation of the next sample; ``feedback_*`` alone), including the first
sample's cold start.  Target at 400 Hz: p95 <= 2.5 ms with the closed-loop cost J within
0.5 % of IPOPT's on the same OCP.
"""

import sys

import numpy as np
from _common import record

from workbench.models import gritli
from workbench.papers.gritli import optimal as O
from workbench.papers.gritli import tracking as T

FAST = "--fast" in sys.argv
CONV = dict(max_iter=200, tol=1e-10)

CONFIGS = {
    "100Hz_N60_hpipm_rti": O.NMPCOptions(),                     # the default
    "100Hz_N60_sqp_qrqp": O.NMPCOptions(solver="sqp", max_iter=10),
    "100Hz_N60_ipopt": O.NMPCOptions(solver="ipopt", **CONV),
    "400Hz_N240_hpipm_rti": O.NMPCOptions(**{**O.RT400, "interval": 0.0025}),
    "400Hz_N240_hpipm_converged": O.NMPCOptions(**{**O.RT400, "interval": 0.0025,
                                                   "max_iter": 30, "tol": 1e-10}),
    "400Hz_N240_fatrop": O.NMPCOptions(Ts=0.0025, interval=0.0025, solver="fatrop", **CONV),
    "400Hz_N240_sqp_qrqp": O.NMPCOptions(Ts=0.0025, interval=0.0025, solver="sqp",
                                         max_iter=10),
    "400Hz_N240_ipopt": O.NMPCOptions(Ts=0.0025, interval=0.0025, solver="ipopt", **CONV),
    "400Hz_N60_i10ms_hpipm_rti": O.NMPCOptions(**O.RT400),      # the default at 400 Hz
    "400Hz_N60_i10ms_ipopt": O.NMPCOptions(**{**O.RT400, "solver": "ipopt", **CONV}),
}
BASELINE = {"100Hz_N60": "100Hz_N60_ipopt", "400Hz_N240": "400Hz_N240_ipopt",
            "400Hz_N60_i10ms": "400Hz_N60_i10ms_ipopt"}


def _summary(ms):
    return {"median_ms": float(np.median(ms)), "p95_ms": float(np.percentile(ms, 95)),
            "max_ms": float(ms.max())}


def main():
    values = gritli.closed_loop().param_values({})
    scn = next(s for s in T.paper_scenarios() if s.name == "nominal_10deg")
    opts = T.TrackingOptions(t_final=1.0 if FAST else 5.0)
    out = {}
    for name, no in CONFIGS.items():
        if FAST and ("ipopt" in name or "sqp" in name or "fatrop" in name) and "100Hz" not in name:
            continue
        o = opts.replace(dt=0.001 if no.Ts >= 0.01 else 0.0005)     # grid divides Ts
        ctrl = O.NMPC(values, o.vmax, o.dt, options=no)
        r = T.run(scn, [0.0, 0.0, 0.0], values, options=o, sampled=ctrl, controller="nmpc")
        st = ctrl.step_times_ms()
        fb = 1e3 * np.array(ctrl.feedback_log)
        row = {"Ts_ms": 1e3 * no.Ts, "intervals": ctrl.N, "solver": no.solver,
               "max_iter": no.max_iter, "solves": int(st.size), **_summary(st),
               "feedback": _summary(fb), "p95_within_Ts": bool(np.percentile(st, 95)
                                                                <= 1e3 * no.Ts),
               "cost_J": O.tracking_cost(r, O.CostWeights()), "status": r.status,
               "solver_statuses": sorted({s for _, s, _ in ctrl.log}),
               "iterations_median": float(np.median([i for *_, i in ctrl.log]))}
        if no.h > no.Ts:
            row["interval_ms"] = 1e3 * no.h
        out[name] = row
        print(name, {k: round(v, 4) if isinstance(v, float) else v for k, v in row.items()
                     if k not in ("feedback",)}, flush=True)
    for name, row in out.items():
        base = next((out.get(b) for k, b in BASELINE.items() if name.startswith(k + "_")), None)
        if base is not None and base is not row:
            row["cost_rel_to_ipopt"] = row["cost_J"] / base["cost_J"] - 1
            row["ratio_ipopt_over_this_p95"] = base["p95_ms"] / row["p95_ms"]
            row["ratio_ipopt_over_this_median"] = base["median_ms"] / row["median_ms"]
        if "400Hz_N240_ipopt" in out and row["Ts_ms"] == 2.5:
            row["cost_rel_to_ipopt_N240"] = row["cost_J"] / out["400Hz_N240_ipopt"]["cost_J"] - 1
    met = {n: r for n, r in out.items() if r["Ts_ms"] == 2.5 and r["p95_ms"] <= 2.5
           and abs(r.get("cost_rel_to_ipopt", np.inf)) <= 0.005
           and abs(r.get("cost_rel_to_ipopt_N240", 0.0)) <= 0.005}
    best = min(met, key=lambda n: out[n]["p95_ms"]) if met else None
    record("nmpc", {"configs": out, "target": "400 Hz: p95 <= 2.5 ms, |J / J_ipopt - 1| <= 0.5 %",
                    "met_by": sorted(met), "fastest_meeting_target": best,
                    "t_final_s": opts.t_final, "fast": FAST})


if __name__ == "__main__":
    main()
