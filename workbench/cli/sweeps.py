"""``workbench sweep``: parameter sweeps and Monte-Carlo studies on Dask
(:mod:`workbench.sweeps`)."""

from __future__ import annotations

import json
import re

from ..core import bad
from .common import RESULTS


def _grid(text: str) -> tuple[str, float, float, int]:
    m = re.fullmatch(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*=\s*([^:]+):([^:]+):([^:]+)\s*", text)
    if not m:
        raise bad("--grid", text, "NAME=LO:HI:N")
    try:
        lo, hi, n = float(m[2]), float(m[3]), int(m[4])
    except ValueError:
        raise bad("--grid", text, "NAME=LO:HI:N with numbers LO, HI and an integer N"
                  ) from None
    return m[1], lo, hi, n


def _setting(text: str) -> tuple[str, str]:
    if "=" not in text:
        raise bad("--set", text, "NAME=VALUE")
    k, v = text.split("=", 1)
    return k.strip(), v.strip()


def add(sub) -> None:
    """Register ``sweep``."""
    p = sub.add_parser("sweep", help="parameter sweeps and Monte-Carlo studies on Dask "
                       "(chunked, resumable)")
    p.add_argument("name", nargs="?", help="the sweep (see --list)")
    p.add_argument("--list", action="store_true", help="list the sweeps")
    p.add_argument("--grid", action="append", metavar="P=LO:HI:N",
                   help="a grid axis (repeatable; replaces the default axis of that name)")
    p.add_argument("--samples", type=int, help="random samples (Monte-Carlo sweeps)")
    p.add_argument("--seed", type=int, default=0, help="seed of the samples (0)")
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="a setting or parameter (repeatable)")
    p.add_argument("--scheduler", help="address of a running Dask scheduler "
                   "(tcp://HOST:PORT); default a local cluster")
    p.add_argument("--workers", type=int, help="local worker processes (default: cores)")
    p.add_argument("--chunk", type=int, help="points per chunk (default: the sweep's)")
    p.add_argument("--resume", action="store_true",
                   help="compute only the chunks missing from --out")
    p.add_argument("--fast", action="store_true", help="the sweep's small fast grid")
    p.add_argument("--out", help="results folder (default results/sweep-NAME)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_sweep)


def cmd_sweep(args) -> int:
    from .. import sweeps as S

    if args.list or not args.name:
        if not args.list:
            raise bad("name", None, "a sweep name, or --list")
        for name in S.REGISTRY:
            d = S.definition(name)
            axes = ", ".join(f"{a[0]}={a[1]:g}:{a[2]:g}:{a[3]}" for a in d.axes)
            print(f"{name:22s} {d.description}"
                  + (f" [grid {axes}]" if axes else f" [{d.samples} samples]"))
        return 0
    if args.workers is not None and args.workers < 1:
        raise bad("--workers", args.workers, "a positive integer")
    if args.chunk is not None and args.chunk < 1:
        raise bad("--chunk", args.chunk, "a positive integer")
    settings = dict(_setting(s) for s in (args.set or []))
    spec = S.make_spec(args.name, [_grid(g) for g in (args.grid or [])], args.samples,
                       args.seed, settings, args.fast, args.chunk)
    out = args.out or str(RESULTS / f"sweep-{args.name}")
    res = S.run_sweep(spec, out, scheduler=args.scheduler, workers=args.workers,
                      resume=args.resume, quiet=args.quiet)
    print(json.dumps({k: res.summary[k] for k in ("points_total", "points_computed",
                                                  "points_failed")}))
    print(f"{args.name}: {res.status} - {res.message} -> {res.folder}")
    return 0 if res.success else 1
