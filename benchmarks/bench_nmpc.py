"""NMPC step time (one OCP solve per sample) in closed loop on the nominal scenario of
tracking-comparison, against IPOPT on the same OCP as the in-run baseline.

Configurations: 100 Hz with a one-period horizon (the default: SQP + qrqp, and IPOPT),
and the 400 Hz of the Aguilar experiment, with the same one-period horizon (4x the
intervals) and with the same 60 intervals (a 0.15 s horizon), plus the real-time
iteration (one SQP step per sample).  The target is p95 <= 10 ms at 100 Hz; at 400 Hz the
budget is 2.5 ms.  The closed-loop cost J is recorded beside the times.
"""

import sys

import numpy as np
from _common import record

from workbench.models import gritli
from workbench.papers.gritli import optimal as O
from workbench.papers.gritli import tracking as T

FAST = "--fast" in sys.argv

CONFIGS = {
    "100Hz_N60_sqp": O.NMPCOptions(),
    "100Hz_N60_ipopt": O.NMPCOptions(solver="ipopt", max_iter=50),
    "400Hz_N240_sqp": O.NMPCOptions(Ts=0.0025, horizon=0.6),
    "400Hz_N60_sqp": O.NMPCOptions(Ts=0.0025, horizon=0.15),
    "400Hz_N60_rti": O.NMPCOptions(Ts=0.0025, horizon=0.15, max_iter=1),
}


def main():
    values = gritli.closed_loop().param_values({})
    scn = next(s for s in T.paper_scenarios() if s.name == "nominal_10deg")
    opts = T.TrackingOptions(t_final=1.0 if FAST else 5.0)
    out = {}
    for name, no in CONFIGS.items():
        if FAST and "N240" in name:
            continue
        o = opts.replace(dt=0.001 if no.Ts >= 0.01 else 0.0005)     # grid divides Ts
        ctrl = O.NMPC(values, o.vmax, o.dt, options=no)
        r = T.run(scn, [0.0, 0.0, 0.0], values, options=o, sampled=ctrl,
                  controller="nmpc")
        st = ctrl.step_times_ms()
        out[name] = {"Ts_ms": 1e3 * no.Ts, "intervals": ctrl.N, "solves": int(st.size),
                     "median_ms": float(np.median(st)), "p95_ms": float(np.percentile(st, 95)),
                     "max_ms": float(st.max()), "p95_within_Ts": bool(np.percentile(st, 95)
                                                                       <= 1e3 * no.Ts),
                     "cost_J": O.tracking_cost(r, O.CostWeights()),
                     "iterations_median": float(np.median([i for *_, i in ctrl.log]))}
        print(name, {k: round(v, 4) if isinstance(v, float) else v
                     for k, v in out[name].items()}, flush=True)
    base, ipo = out["100Hz_N60_sqp"], out["100Hz_N60_ipopt"]
    record("nmpc", {"configs": out, "target": "p95 <= 10 ms at 100 Hz",
                    "ratio_ipopt_over_sqp_p95": ipo["p95_ms"] / base["p95_ms"],
                    "ratio_ipopt_over_sqp_median": ipo["median_ms"] / base["median_ms"],
                    "fast": FAST})


if __name__ == "__main__":
    main()
