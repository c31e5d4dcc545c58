"""``workbench identify``: a registered identification pipeline on a measured CSV.

The pipelines are registered by applications (:mod:`workbench.plugins`, ``identifiers``):
a callable ``(file, validate, window, model, say) -> (name, ProblemResult)``.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..core import bad
from ..report import check_target, safe_name
from .common import progress


def cmd_identify(args) -> int:
    """Fit the registered model family ``--model`` to a measured CSV (t, q1, q2, u)."""
    from .. import problem as P
    from ..plugins import registry, resolve

    models = registry().identifiers
    model = args.model
    if model is None and len(models) == 1:
        model = next(iter(models))
    if model not in models:
        raise bad("--model", args.model, "one of " + ", ".join(models) if models else
                  "a registered identification pipeline; none is installed")
    out = Path(args.out) if args.out else Path("results") / safe_name(
        f"identify-{Path(args.file).stem}")
    check_target(out)
    window = {"t_start": args.t_start, "t_end": args.t_end, "decimate": args.decimate}
    say = progress("identify", args.quiet)
    name, pres = resolve(models[model])(args.file, list(args.validate or []), window,
                                        model, say)
    folder = P.write(pres, out, None, {}, False, sys.argv)
    print(f"identify {name}: {pres.status} - {pres.message} -> {folder}")
    return 0 if pres.success else 1


def add(sub) -> None:
    p = sub.add_parser("identify", help="identify model parameters from a measured CSV "
                       "(columns t, q1, q2, u)")
    p.add_argument("file", help="CSV with columns t, q1, q2, u (SI units)")
    p.add_argument("--model", help="model family (a registered identification pipeline; "
                   "default: the only one)")
    p.add_argument("--validate", action="append", metavar="FILE.csv",
                   help="held-out record of the same kind (repeatable)")
    p.add_argument("--out", help="results folder (default results/identify-STEM)")
    p.add_argument("--t-start", type=float, help="fit only samples with t >= this (s)")
    p.add_argument("--t-end", type=float, help="fit only samples with t <= this (s)")
    p.add_argument("--decimate", type=int, default=1, metavar="N",
                   help="keep every N-th sample (long records)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_identify)
