"""Time per LMI design (Theorem 2, Gritli 2017) for each epsilon of Table 2, compile
included (cvxpy canonicalisation + solve + a-posteriori verification), Clarabel against
SCS on the same problems."""

import sys

import numpy as np
from _common import record, timed

from workbench.models import gritli
from workbench.papers.gritli import lmi

FAST = "--fast" in sys.argv


def main():
    v = gritli.closed_loop().param_values()
    rows = {}
    for eps in (0.1, 0.05, 0.01, 0.005, 0.001, 0.0005):
        row = {}
        for solver in ("CLARABEL", "SCS"):
            opts = lmi.LMIOptions(solver=solver)
            med, runs, r = timed(lambda: lmi.design(v, eps, 10.0, options=opts),  # noqa: B023
                                 3 if FAST else 7)
            row[solver] = {"median_s": med, "runs_s": runs, "verified": r.verified,
                           "solver_status": r.solver_status}
        row["ratio_scs_over_clarabel"] = row["SCS"]["median_s"] / row["CLARABEL"]["median_s"]
        rows[f"{eps:g}"] = row
        print(eps, {k: (x["median_s"], x["verified"]) if isinstance(x, dict) else x
                    for k, x in row.items()}, flush=True)
    med_all = float(np.median([r["CLARABEL"]["median_s"] for r in rows.values()]))
    record("lmi", {"per_epsilon": rows, "clarabel_median_over_epsilons_s": med_all,
                   "target_s": 0.1, "fast": FAST})


if __name__ == "__main__":
    main()
