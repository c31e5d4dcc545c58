"""Sweeps on Dask: points per second against a plain serial loop, 1 vs 2 workers, and
the times the issue asks for (a 200 x 200 stability map, 1000 Monte-Carlo realisations
per controller).

* batching: gritli-basin on a grid, chunks of 64 points integrated together (one mapped
  CasADi RK4), on the local cluster with 2 workers, against a serial Python loop over the
  same points in this process (one point at a time, the same integrator mapped over 1);
* workers: the same sweep, and gritli-stability-map on a 60 x 60 grid, with 1 and with
  2 worker processes (the cluster's start-up included: it is part of a run);
* gritli-stability-map on 200 x 200 (40 000 points) with 2 workers;
* tracking-monte-carlo: 8 and 16 realisations per controller (2 workers); their
  difference gives the time per realisation without the cluster's start-up, projected
  to 1000 (the realisations are independent).
"""

import shutil
import sys
import tempfile
import time
from pathlib import Path

from _common import record

from workbench import sweeps as S

FAST = "--fast" in sys.argv


def timed_sweep(spec, workers):
    out = Path(tempfile.mkdtemp()) / "s"
    t0 = time.perf_counter()
    res = S.run_sweep(spec, out, workers=workers, quiet=True, make_figures=False)
    dt = time.perf_counter() - t0
    shutil.rmtree(out.parent, ignore_errors=True)
    assert res.summary["points_failed"] == 0, res.message
    return dt, res


def main():
    out = {"fast": FAST}
    n = 24 if FAST else 64
    basin = S.make_spec("gritli-basin", [("theta1_deg", -150, 150, n), ("dtheta1", -4, 4, n)],
                        settings={"t_final": 20.0}, chunk=64)
    pts = S.points(basin)
    d = S.definition("gritli-basin")
    settings = dict(basin.settings)
    t0 = time.perf_counter()
    serial = [d.evaluate([p], settings, None, False)[0] for p in pts]
    t_serial = time.perf_counter() - t0
    t1, _ = timed_sweep(basin, 1)
    t2, res2 = timed_sweep(basin, 2)
    same = all(a["outcome"] == b["outcome"] for a, b in zip(serial, res2.rows, strict=True))
    out["basin"] = {"points": len(pts), "serial_loop_s": t_serial, "one_worker_s": t1,
                    "two_workers_s": t2, "points_per_s_serial": len(pts) / t_serial,
                    "points_per_s_two_workers": len(pts) / t2,
                    "ratio_serial_over_two_workers": t_serial / t2,
                    "speedup_1_to_2_workers": t1 / t2, "same_outcomes_as_serial": same}
    print("basin:", out["basin"], flush=True)
    m = 20 if FAST else 60
    smap = S.make_spec("gritli-stability-map", [("k3", 1.0, 60.0, m), ("k4", 0.5, 60.0, m)])
    s1, _ = timed_sweep(smap, 1)
    s2, _ = timed_sweep(smap, 2)
    out["stability_map_workers"] = {"grid": f"{m} x {m}", "one_worker_s": s1,
                                    "two_workers_s": s2, "speedup_1_to_2_workers": s1 / s2}
    print("map workers:", out["stability_map_workers"], flush=True)
    big = 50 if FAST else 200
    sbig = S.make_spec("gritli-stability-map", [("k3", 1.0, 60.0, big),
                                                 ("k4", 0.5, 60.0, big)])
    tb, _ = timed_sweep(sbig, 2)
    out["stability_map_200"] = {"grid": f"{big} x {big}", "two_workers_s": tb,
                                "points_per_s": big * big / tb}
    print("map big:", out["stability_map_200"], flush=True)
    k = 2 if FAST else 8
    mc = {}
    for c in ("lmi", "lmi-dz", "lqr", "nmpc"):
        times = []
        for kk in (k, 2 * k):
            spec = S.make_spec("tracking-monte-carlo", samples=kk, seed=1,
                               settings={"controllers": c}, chunk=1)
            tc, res = timed_sweep(spec, 2)
            times.append(tc)
        per = (times[1] - times[0]) / k            # per realisation, start-up removed
        mc[c] = {"realisations": [k, 2 * k], "two_workers_s": times,
                 "per_realisation_s": per, "projected_1000_s": times[0] + per * (1000 - k),
                 "success_rate": res.summary["controllers"][c]["success_rate"]}
    out["monte_carlo"] = mc
    print("monte carlo:", mc, flush=True)
    record("sweep", out)


if __name__ == "__main__":
    main()
