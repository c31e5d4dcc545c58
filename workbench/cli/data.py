"""``workbench identify``: the Alonso identification pipeline on a measured CSV."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ..core import bad
from ..report import check_target, safe_name
from .common import progress

MODELS = ("alonso",)


def cmd_identify(args) -> int:
    """LS (13) and the IPOPT output-error fit on a measured CSV (t, q1, q2, u)."""
    from .. import problem as P
    from ..papers.alonso import identification as I
    from ..plotting import identification_captions, plot_identification

    if args.model not in MODELS:
        raise bad("--model", args.model, "one of " + ", ".join(MODELS))
    t0 = time.perf_counter()
    out = Path(args.out) if args.out else Path("results") / safe_name(
        f"identify-{Path(args.file).stem}")
    check_target(out)
    window = {"t_start": args.t_start, "t_end": args.t_end, "decimate": args.decimate}
    e = I.load_csv(args.file, **window)
    vals = [I.load_csv(v, **window) for v in args.validate or []]
    say = progress("identify", args.quiet)
    say(f"{e.name}: {e.kind} experiment, {e.t.size} samples, Ts = {e.Ts * 1e3:g} ms")
    res = I.identify(e, vals)
    say(res.message)
    warnings = I.fit_warnings(res)
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    pres = P.ProblemResult(
        status=res.status, message=res.message, options=res.options, name=f"identify-{e.name}",
        summary={"kind": e.kind, "ipopt": res.oe.params, "se": res.oe.se,
                 "ci95": res.oe.ci95, "ls": {k: r.theta | r.derived for k, r in res.ls.items()},
                 "fit_percent": res.fit_percent,
                 "validation_fit_percent": {v.name: f for v, _, f in res.validation},
                 "ipopt_iterations": res.oe.iterations, "residual_std": res.oe.sigma,
                 "warnings": warnings},
        tables=I.identify_tables(res), figures=plot_identification(res),
        captions=identification_captions(res),
        params=res.fixed,
        settings={"reference": "alonso", "file": str(args.file),
                  "validate": list(args.validate or []), "model": args.model,
                  "samples": int(e.t.size), "Ts": e.Ts, **window},
        conventions={"units": "SI (t in s, angles in rad); u is the input of the "
                     "compensated model (9)", "differentiator": "Savitzky-Golay 21/3",
                     "parameters": "identified: see summary; others fixed at the values "
                     "recorded here (Table 1)"},
        tolerances={"ipopt_tol": res.options.tol},
        timings={"total": time.perf_counter() - t0}, data={"options": {"fit": res.options}})
    folder = P.write(pres, out, None, {}, False, sys.argv)
    print(f"identify {e.name}: {res.status} - {res.message} -> {folder}")
    return 0 if res.success else 1


def add(sub) -> None:
    p = sub.add_parser("identify", help="identify model parameters from a measured CSV "
                       "(columns t, q1, q2, u)")
    p.add_argument("file", help="CSV with columns t, q1, q2, u (SI units)")
    p.add_argument("--model", default="alonso", help="model family (alonso)")
    p.add_argument("--validate", action="append", metavar="FILE.csv",
                   help="held-out record of the same kind (repeatable)")
    p.add_argument("--out", help="results folder (default results/identify-STEM)")
    p.add_argument("--t-start", type=float, help="fit only samples with t >= this (s)")
    p.add_argument("--t-end", type=float, help="fit only samples with t <= this (s)")
    p.add_argument("--decimate", type=int, default=1, metavar="N",
                   help="keep every N-th sample (long records)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_identify)


