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
import os
import signal
import sys
import time
from pathlib import Path

from . import problem as P
from .core import InputError, bad, interrupt_signal, note_interrupt, raise_if_interrupted
from .report import EXT, FORMATS, check_parent, check_target, read_manifest, read_stored_tables

RESULTS = Path("results")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, no usage dump
        raise InputError(message)


def _progress(name: str, quiet: bool):
    t0 = time.perf_counter()

    def report(msg: str) -> None:
        raise_if_interrupted()   # an interrupt a native solver swallowed ends the run here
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
        mark = {"passed": "ok  ", "failed": "FAIL", "n/a": "n/a "}[c.outcome]
        extra = ""
        if c.outcome == "failed" and c.note:
            extra = f": {c.note}"
        elif c.outcome == "n/a":
            extra = f" (paper check; overridden: {', '.join(c.overridden)})"
        print(f"  [{mark}] {c.name}{extra}")
    print(f"{res.name}: {res.status} - {res.message} "
          f"({res.timings.get('total', 0):.1f} s) -> {folder}")


def cmd_solve(args) -> int:
    names = list(P.registry()) if args.name == "all" else [args.name]
    if args.name != "all":
        P.get(args.name)
    if args.name == "all" and args.set:
        raise bad("--set", args.set, "no overrides with 'solve all' (they are per problem)")
    base = Path(args.out) if args.out else RESULTS
    outs = ({name: base / name for name in names} if args.name == "all"
            else {args.name: Path(args.out) if args.out else RESULTS / args.name})
    for out in outs.values():
        check_target(out)          # refuse a foreign --out before any work
    ok = True
    for name, out in outs.items():
        ok &= _solve_one(name, args.set, out, args.fast, args.seed, args.quiet, sys.argv)
    return 0 if ok else 1


def _stored(name: str, results: str | None) -> Path:
    P.get(name)
    folder = Path(results) if results else RESULTS / name
    man = read_manifest(folder)
    if man is None:
        raise bad("results folder", str(folder),
                  f"a folder written by 'workbench solve {name}' (run that first)")
    if man.get("problem") != name:
        raise bad("results folder", str(folder),
                  f"results of {name}; it holds results of {man.get('problem')!r}")
    return folder


def cmd_show(args) -> int:
    for text in read_stored_tables(_stored(args.name, args.results), "markdown").values():
        print(text)
    return 0


def _check_export(path: Path, text: str, force: bool) -> None:
    """Refuse an export path that is a folder, lies below a file, or holds a different
    file (unless ``--force``)."""
    if path.is_dir():
        raise bad("--out", str(path), "a file path (this is a folder; end it with '/' "
                  "to write one file per table into it)")
    if path.exists() and not force and path.read_bytes() != text.encode():
        raise bad("--out", str(path), "a new file (it exists with other content; "
                  "pass --force to replace it)")
    check_parent(path)


def _write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


def cmd_export(args) -> int:
    fmt = "markdown" if args.format == "md" else args.format
    tables = read_stored_tables(_stored(args.name, args.results), fmt)
    if args.table:
        if args.table not in tables:
            raise bad("--table", args.table, "one of " + ", ".join(tables))
        tables = {args.table: tables[args.table]}
    if not args.out:
        sys.stdout.write("\n".join(tables.values()))
        return 0
    out = Path(args.out)
    if args.out.endswith(("/", os.sep)) or out.is_dir():
        files = {out / f"{name}.{EXT[fmt]}": text for name, text in tables.items()}
    elif fmt == "csv" and len(tables) > 1:
        raise bad("--out", args.out, f"a folder ending in '/' for {len(tables)} CSV tables "
                  "(one file each), or --table NAME for one")
    else:
        files = {out: "\n".join(tables.values())}
    for path, text in files.items():      # refuse before writing anything
        _check_export(path, text, args.force)
    for path, text in files.items():
        _write_atomic(path, text)
    print(f"wrote {len(tables)} table(s) to {args.out}")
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
    ex.add_argument("--format", required=True, choices=FORMATS + ("md",))
    ex.add_argument("--table", help="one table by name (default: all)")
    ex.add_argument("--out", help="file, or folder ending in '/' for one file per table "
                    "(default: standard output)")
    ex.add_argument("--force", action="store_true",
                    help="replace existing files with other content")
    ex.add_argument("--results", help="results folder (default results/NAME)")
    ex.set_defaults(func=cmd_export)
    for extra in _extensions():
        extra(sub)
    return ap


def _extensions():
    """Sub-commands contributed by other modules (compare, identify)."""
    from . import cli_extra

    return cli_extra.COMMANDS


def _interrupted() -> int:
    sig = interrupt_signal() or signal.SIGINT
    name = "terminated" if sig == signal.SIGTERM else "interrupted"
    print(f"workbench: {name} (previous results left untouched)", file=sys.stderr)
    return 128 + int(sig)


def _on_signal(signum, frame) -> None:
    # raise once: a second delivery (CasADi re-raises a pending SIGINT, or a second
    # Ctrl-C) while the first unwinds must not escape main's handlers
    first = interrupt_signal() is None
    note_interrupt(signum)
    if first:
        raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit status.

    0 success, 1 a failed solve or failed checks (results written), 2 bad input,
    130/143 interrupted by SIGINT/SIGTERM (previous results left untouched), 141 a closed
    output pipe, 3 an internal error (a bug: one line; WORKBENCH_TRACEBACK=1 shows it)."""
    old = {sig: signal.signal(sig, _on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        args = build_parser().parse_args(argv)
        code = int(args.func(args) or 0)
        sys.stdout.flush()           # a closed pipe shows here, inside the handlers
        raise_if_interrupted()
        return code
    except InputError as e:
        print(f"workbench: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return _interrupted()
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except Exception as e:  # a bug, not bad input: one line unless asked for more
        if interrupt_signal() is not None:
            # the interrupt surfaced inside a native call as another error (CasADi:
            # "SystemError: ... returned a result with an exception set")
            return _interrupted()
        if os.environ.get("WORKBENCH_TRACEBACK"):
            raise
        print(f"workbench: internal error: {type(e).__name__}: {e} (a bug; rerun with "
              "WORKBENCH_TRACEBACK=1 for the traceback)", file=sys.stderr)
        return 3
    finally:
        if interrupt_signal() is None:   # after an interrupt keep ours: a late second
            for sig, h in old.items():   # delivery must not kill the exit with a signal
                signal.signal(sig, h)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
