"""Sub-commands on the named problems: list, solve, show, export, compare."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from .. import problem as P
from ..core import bad
from ..report import (
    EXT,
    FORMATS,
    check_parent,
    check_target,
    is_results_folder,
    read_manifest,
    read_stored_tables,
)
from .common import RESULTS, printable, progress, report


def cmd_list(args) -> int:
    reg = P.registry()
    width = max(len(n) for n in reg) if reg else 0
    for name, spec in reg.items():
        print(f"{name:<{width}}  {spec.description}")
    return 0


def _solve_one(name: str, sets, out: Path, fast: bool, seed, quiet: bool, argv):
    spec = P.get(name)
    overrides = P.parse_sets(sets, spec)
    rep = progress(name, quiet)
    rep("start" + (" (fast mode)" if fast else ""))
    res = P.solve(name, overrides, fast=fast, seed=seed, progress=rep)
    rep("writing results")
    folder = P.write(res, out, spec, overrides, fast, argv)
    report(res, folder)
    return res


def cmd_solve(args) -> int:
    if getattr(args, "style", "ieee") != "ieee":
        from ..plotting import use_style
        use_style(args.style)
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
    ok, checks = True, [0, 0]
    for name, out in outs.items():
        res = _solve_one(name, args.set, out, args.fast, args.seed, args.quiet, sys.argv)
        ok &= res.success
        checks[0] += sum(c.outcome == "passed" for c in res.checks)
        checks[1] += sum(c.applicable for c in res.checks)
    if args.name == "all":
        from ..browse import write_report

        rep = write_report(base)
        _skipped(rep)
        ok &= not rep.skipped
        solved = sum(1 for n in outs if (read_manifest(outs[n]) or {}).get("status")
                     == "success")
        print(f"solved {solved} of {len(outs)} problems, {checks[0]} of {checks[1]} "
              f"applicable checks passed; report: {rep.index}")
    return 0 if ok else 1


def cmd_report(args) -> int:
    """The browsable HTML report of a results folder (index.html and a page each)."""
    from ..browse import write_report

    rep = write_report(Path(args.results) if args.results else RESULTS)
    _skipped(rep)
    print(f"{rep.message}; open {rep.index}")
    return 0 if not rep.skipped else 1


def _skipped(rep) -> None:
    """One line per results folder the report left out, with the reason."""
    for folder, why in rep.skipped:
        print(f"workbench: skipped {printable(folder)}: {printable(why)}", file=sys.stderr)


def _stored(name: str, results: str | None) -> Path:
    """The results folder of ``name``: a named problem's (``results/NAME`` or
    ``--results``), or any workbench results folder by name under ``results/``
    (``compare-tracking``, ``identify-STEM``) or by path."""
    reg = P.registry()
    if name in reg:
        folder = Path(results) if results else RESULTS / name
        man = read_manifest(folder)
        if man is None:
            raise bad("results folder", str(folder),
                      f"a folder written by 'workbench solve {name}' (run that first)")
        if man.get("problem") != name:
            raise bad("results folder", str(folder),
                      f"results of {name}; it holds results of {man.get('problem')!r}")
        return folder
    folder = Path(results) if results else next(
        (f for f in (RESULTS / name, Path(name)) if f.is_dir()), RESULTS / name)
    if not is_results_folder(folder):
        have = sorted(f.name for f in RESULTS.iterdir() if is_results_folder(f)) \
            if RESULTS.is_dir() else []
        raise bad("name", name, "a named problem or a results folder ("
                  + (", ".join(have) if have else "none under results/ yet") + ")")
    return folder


def cmd_show(args) -> int:
    for text in read_stored_tables(_stored(args.name, args.results), "markdown").values():
        print(text)
    return 0


def _check_export(path: Path, text: str, force: bool) -> None:
    """Refuse an export path that is a folder, lies below a file, or holds a different
    file (unless ``--force``), or that the OS would refuse (:func:`check_parent`)."""
    check_parent(path)
    if path.is_dir():
        raise bad("--out", str(path), "a file path (this is a folder; end it with '/' "
                  "to write one file per table into it)")
    if path.exists() and not force and path.read_bytes() != text.encode():
        raise bad("--out", str(path), "a new file (it exists with other content; "
                  "pass --force to replace it)")


def _write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


def cmd_export(args) -> int:
    fmt = "markdown" if args.format == "md" else args.format
    if args.tabular_only and fmt != "latex":
        raise bad("--tabular-only", args.format, "--format latex (only LaTeX has a float "
                  "to leave out)")
    tables = read_stored_tables(_stored(args.name, args.results), fmt, args.tabular_only)
    if args.table:
        if args.table not in tables:
            raise bad("--table", args.table, "one of " + ", ".join(tables))
        tables = {args.table: tables[args.table]}
    if not args.out:
        sys.stdout.write("\n".join(tables.values()))
        return 0
    out = Path(args.out)
    check_parent(out)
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


def _names(arg: str, value: str | None, valid: tuple) -> tuple | None:
    if value is None:
        return None
    items = tuple(x.strip() for x in value.split(",") if x.strip())
    wrong = [x for x in items if x not in valid]
    if wrong or not items:
        raise bad(arg, value, "comma-separated names from " + ", ".join(valid))
    return items


def cmd_compare(args) -> int:
    """Every controller on every scenario of a registered comparison's problem (choices:
    the controllers and scenarios)."""
    from ..plugins import registry, resolve

    comparisons = registry().comparisons
    if args.what not in comparisons:
        raise bad("comparison", args.what, "one of " + ", ".join(comparisons))
    comp = comparisons[args.what]
    name = comp.problem
    spec = P.get(name)
    mod = spec.module
    controllers = _names("--controllers", args.controllers, resolve(comp.controllers))
    scenarios = _names("--scenarios", args.scenarios, mod.SCENARIOS)
    overrides = P.parse_sets(args.set, spec)
    out = Path(args.out) if args.out else Path("results") / f"compare-{args.what}"
    check_target(out)
    rep = progress(f"compare {args.what}", args.quiet)
    res = P.solve(name, overrides, fast=args.fast, seed=args.seed, progress=rep,
                  controllers=controllers, scenarios=scenarios)
    folder = P.write(res, out, spec, overrides, args.fast, sys.argv)
    report(res, folder)
    return 0 if res.success else 1


def add_compare(sub) -> None:
    p = sub.add_parser("compare", help="compare controllers on the tracking scenarios")
    p.add_argument("what", help="what to compare: tracking")
    p.add_argument("--controllers", help="comma-separated controller names (lmi, lqr, "
                   "nmpc, ...; default: all)")
    p.add_argument("--scenarios", help="comma-separated scenario names of the "
                   "comparison's problem (default: all)")
    p.add_argument("--seed", type=int, help="seed of the random scenarios (recorded)")
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="override a parameter of the comparison's problem (repeatable)")
    p.add_argument("--out", help="results folder (default results/compare-WHAT)")
    p.add_argument("--fast", action="store_true", help="fast mode (shorter runs)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_compare)


def add(sub) -> None:
    """Register list, solve, show, export and compare."""
    sub.add_parser("list", help="list the named problems").set_defaults(func=cmd_list)

    s = sub.add_parser("solve", help="solve a named problem (or 'all') into results/")
    s.add_argument("name")
    s.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="override a parameter by its paper symbol (repeatable)")
    s.add_argument("--out", help="results folder (default results/NAME)")
    s.add_argument("--fast", action="store_true", help="fast mode (coarser, shorter)")
    s.add_argument("--seed", type=int, help="seed for random scenarios (recorded)")
    s.add_argument("--quiet", action="store_true", help="no progress lines")
    s.add_argument("--style", choices=("ieee", "elsevier"), default="ieee",
                   help="figure widths of the journal (ieee: 3.5/7.16 in, elsevier: "
                   "3.54/7.48 in)")
    s.set_defaults(func=cmd_solve)

    sh = sub.add_parser("show", help="print the stored tables of a problem or results "
                        "folder")
    sh.add_argument("name", help="problem name, or a results folder (compare-tracking, "
                    "identify-STEM, or a path)")
    sh.add_argument("--results", help="results folder (default results/NAME)")
    sh.set_defaults(func=cmd_show)

    ex = sub.add_parser("export", help="write stored tables in one format")
    ex.add_argument("name", help="problem name, or a results folder (compare-tracking, "
                    "identify-STEM, or a path)")
    ex.add_argument("--format", required=True, choices=FORMATS + ("md",))
    ex.add_argument("--table", help="one table by name (default: all)")
    ex.add_argument("--out", help="file, or folder ending in '/' for one file per table "
                    "(default: standard output)")
    ex.add_argument("--tabular-only", action="store_true",
                    help="LaTeX: the tabular without the table float (write your own "
                    "caption)")
    ex.add_argument("--force", action="store_true",
                    help="replace existing files with other content")
    ex.add_argument("--results", help="results folder (default results/NAME)")
    ex.set_defaults(func=cmd_export)
    add_compare(sub)
    rp = sub.add_parser("report", help="write the browsable HTML report of the results "
                        "(results/index.html and a page per results folder)")
    rp.add_argument("--results", help="folder holding the results folders (default "
                    "results/)")
    rp.set_defaults(func=cmd_report)
