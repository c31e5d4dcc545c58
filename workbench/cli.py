"""Command-line interface: a thin layer over :mod:`workbench.problem` and friends.

    workbench list
    workbench solve NAME|all [--set name=value ...] [--out DIR] [--fast] [--seed N]
    workbench show NAME [--results DIR]
    workbench export NAME --format latex|markdown|csv [--table T] [--out FILE]

Bad input prints one line ``workbench: error: ...`` and exits with status 2.  A problem
whose solve or checks fail still writes its results and exits with status 1.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from . import problem as P
from .core import InputError, bad
from .report import FORMATS, read_stored_tables

RESULTS = Path("results")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, no usage dump
        raise InputError(message)


def _progress(name: str, quiet: bool):
    t0 = time.perf_counter()

    def report(msg: str) -> None:
        if not quiet:
            print(f"[{name} {time.perf_counter() - t0:6.1f}s] {msg}", file=sys.stderr,
                  flush=True)

    return report


def cmd_list(args) -> int:
    reg = P.registry()
    width = max(len(n) for n in reg) if reg else 0
    for name, spec in reg.items():
        print(f"{name:<{width}}  {spec.description}")
    return 0


def _solve_one(name: str, sets, out: Path, fast: bool, seed, quiet: bool, argv) -> bool:
    spec = P.get(name)
    overrides = P.parse_sets(sets, spec)
    rep = _progress(name, quiet)
    rep("start" + (" (fast mode)" if fast else ""))
    res = P.solve(name, overrides, fast=fast, seed=seed, progress=rep)
    rep("writing results")
    folder = P.write(res, out, spec, overrides, fast, argv)
    _report(res, folder)
    return res.success


def _report(res, folder: Path) -> None:
    """The checks and the one-line status of a written result."""
    for c in res.checks:
        mark = "ok  " if c.passed else "FAIL"
        print(f"  [{mark}] {c.name}" + (f": {c.note}" if c.note and not c.passed else ""))
    print(f"{res.name}: {res.status} - {res.message} "
          f"({res.timings.get('total', 0):.1f} s) -> {folder}")


def cmd_solve(args) -> int:
    names = list(P.registry()) if args.name == "all" else [args.name]
    if args.name != "all":
        P.get(args.name)
    if args.name == "all" and args.set:
        raise bad("--set", args.set, "no overrides with 'solve all' (they are per problem)")
    ok = True
    for name in names:
        if args.name == "all":
            out = (Path(args.out) if args.out else RESULTS) / name
        else:
            out = Path(args.out) if args.out else RESULTS / name
        ok &= _solve_one(name, args.set, out, args.fast, args.seed, args.quiet, sys.argv)
    return 0 if ok else 1


def _stored(name: str, results: str | None) -> Path:
    P.get(name)
    folder = Path(results) if results else RESULTS / name
    if not (folder / "manifest.json").exists():
        raise bad("results folder", str(folder),
                  f"a folder written by 'workbench solve {name}' (run that first)")
    return folder


def cmd_show(args) -> int:
    for text in read_stored_tables(_stored(args.name, args.results), "markdown").values():
        print(text)
    return 0


def cmd_export(args) -> int:
    tables = read_stored_tables(_stored(args.name, args.results), args.format)
    if args.table:
        if args.table not in tables:
            raise bad("--table", args.table, "one of " + ", ".join(tables))
        tables = {args.table: tables[args.table]}
    text = "\n".join(tables.values())
    if args.out:
        Path(args.out).write_text(text)
        print(f"wrote {len(tables)} table(s) to {args.out}")
    else:
        sys.stdout.write(text)
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="workbench", description="iwp-workbench: named IWP problems")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sub.add_parser("list", help="list the named problems").set_defaults(func=cmd_list)

    s = sub.add_parser("solve", help="solve a named problem (or 'all') into results/")
    s.add_argument("name")
    s.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="override a parameter by its paper symbol (repeatable)")
    s.add_argument("--out", help="results folder (default results/NAME)")
    s.add_argument("--fast", action="store_true", help="fast mode (coarser, shorter)")
    s.add_argument("--seed", type=int, help="seed for random scenarios (recorded)")
    s.add_argument("--quiet", action="store_true", help="no progress lines")
    s.set_defaults(func=cmd_solve)

    sh = sub.add_parser("show", help="print the stored tables of a problem")
    sh.add_argument("name")
    sh.add_argument("--results", help="results folder (default results/NAME)")
    sh.set_defaults(func=cmd_show)

    ex = sub.add_parser("export", help="write stored tables in one format")
    ex.add_argument("name")
    ex.add_argument("--format", required=True, choices=FORMATS)
    ex.add_argument("--table", help="one table by name (default: all)")
    ex.add_argument("--out", help="file (default: standard output)")
    ex.add_argument("--results", help="results folder (default results/NAME)")
    ex.set_defaults(func=cmd_export)
    for extra in _extensions():
        extra(sub)
    return ap


def _extensions():
    """Sub-commands contributed by other modules (compare, identify)."""
    from . import cli_extra

    return cli_extra.COMMANDS


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return int(args.func(args) or 0)
    except InputError as e:
        print(f"workbench: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("workbench: interrupted (previous results left untouched)", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
