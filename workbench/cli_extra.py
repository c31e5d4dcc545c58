"""Sub-commands beyond list/solve/show/export, registered by :mod:`workbench.cli`.

    workbench identify FILE.csv [--model alonso] [--validate FILE.csv ...] [--out DIR]
    workbench compare tracking [--controllers lmi,lqr,nmpc] [--scenarios a,b] [--seed N]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from .core import bad
from .report import check_target

MODELS = ("alonso",)


def cmd_identify(args) -> int:
    """LS (13) and the IPOPT output-error fit on a measured CSV (t, q1, q2, u)."""
    from . import identification as I
    from . import problem as P
    from .cli import _progress
    from .plotting import plot_identification

    if args.model not in MODELS:
        raise bad("--model", args.model, "one of " + ", ".join(MODELS))
    t0 = time.perf_counter()
    out = Path(args.out) if args.out else Path("results") / f"identify-{Path(args.file).stem}"
    check_target(out)
    window = {"t_start": args.t_start, "t_end": args.t_end, "decimate": args.decimate}
    e = I.load_csv(args.file, **window)
    vals = [I.load_csv(v, **window) for v in args.validate or []]
    say = _progress("identify", args.quiet)
    say(f"{e.name}: {e.kind} experiment, {e.t.size} samples, Ts = {e.Ts * 1e3:g} ms")
    res = I.identify(e, vals)
    say(res.message)
    warnings = I.fit_warnings(res)
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    pres = P.ProblemResult(
        res.status, res.message, res.options, name=f"identify-{e.name}",
        summary={"kind": e.kind, "ipopt": res.oe.params, "se": res.oe.se,
                 "ci95": res.oe.ci95, "ls": {k: r.theta | r.derived for k, r in res.ls.items()},
                 "fit_percent": res.fit_percent,
                 "validation_fit_percent": {v.name: f for v, _, f in res.validation},
                 "ipopt_iterations": res.oe.iterations, "residual_std": res.oe.sigma,
                 "warnings": warnings},
        tables=I.identify_tables(res), figures=plot_identification(res),
        params=res.fixed,
        settings={"file": str(args.file), "validate": list(args.validate or []),
                  "model": args.model, "samples": int(e.t.size), "Ts": e.Ts, **window},
        conventions={"units": "SI (t in s, angles in rad); u is the input of the "
                     "compensated model (9)", "differentiator": "Savitzky-Golay 21/3",
                     "parameters": "identified: see summary; others fixed at the values "
                     "recorded here (Table 1)"},
        tolerances={"ipopt_tol": res.options.tol},
        timings={"total": time.perf_counter() - t0}, data={"options": {"fit": res.options}})
    folder = P.write(pres, out, None, {}, False, sys.argv)
    print(f"identify {e.name}: {res.status} - {res.message} -> {folder}")
    return 0 if res.success else 1


def _add_identify(sub) -> None:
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


COMPARISONS = {"tracking": "tracking-comparison"}


def _names(arg: str, value: str | None, valid: tuple) -> tuple | None:
    if value is None:
        return None
    items = tuple(x.strip() for x in value.split(",") if x.strip())
    wrong = [x for x in items if x not in valid]
    if wrong or not items:
        raise bad(arg, value, "comma-separated names from " + ", ".join(valid))
    return items


def cmd_compare(args) -> int:
    """Every controller on every scenario (the problem tracking-comparison, with choices)."""
    from . import problem as P
    from .cli import _progress, _report
    from .optimal import CONTROLLERS

    if args.what not in COMPARISONS:
        raise bad("comparison", args.what, "one of " + ", ".join(COMPARISONS))
    name = COMPARISONS[args.what]
    spec = P.get(name)
    mod = spec.module
    controllers = _names("--controllers", args.controllers, CONTROLLERS)
    scenarios = _names("--scenarios", args.scenarios, mod.SCENARIOS)
    overrides = P.parse_sets(args.set, spec)
    out = Path(args.out) if args.out else Path("results") / f"compare-{args.what}"
    check_target(out)
    rep = _progress(f"compare {args.what}", args.quiet)
    res = P.solve(name, overrides, fast=args.fast, seed=args.seed, progress=rep,
                  controllers=controllers, scenarios=scenarios)
    folder = P.write(res, out, spec, overrides, args.fast, sys.argv)
    _report(res, folder)
    return 0 if res.success else 1


def _add_compare(sub) -> None:
    from .optimal import CONTROLLERS

    p = sub.add_parser("compare", help="compare controllers on the tracking scenarios")
    p.add_argument("what", help="what to compare: tracking")
    p.add_argument("--controllers", help="comma-separated, from " + ", ".join(CONTROLLERS))
    p.add_argument("--scenarios", help="comma-separated gritli-tracking scenario names "
                   "(default: all)")
    p.add_argument("--seed", type=int, help="seed of the random scenarios (recorded)")
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="override a parameter of tracking-comparison (repeatable)")
    p.add_argument("--out", help="results folder (default results/compare-WHAT)")
    p.add_argument("--fast", action="store_true", help="fast mode (shorter runs)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_compare)


COMMANDS: list = [_add_identify, _add_compare]
