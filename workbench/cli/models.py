"""``workbench continue``: a one-parameter bifurcation analysis of a user's model file.

    workbench continue FILE.py --param mu --range LO HI [--x0 0,0] [--set name=value ...]
                       [--ntst N] [--degree D] [--ds-max S] [--max-steps N] [--out DIR]

The file defines ``model()`` returning a :class:`~workbench.models.base.Model` (see
``examples/bautin.py``).  The command is :func:`workbench.analysis.analyse` plus
:func:`continuation_result`, which turns the analysis into a results folder like a
named problem's (tables, bifurcation diagram, summary.json, manifest.json).
"""

from __future__ import annotations

import hashlib
import sys
import time
from pathlib import Path
from typing import Any, Mapping

from ..core import as_float, bad, check_int
from ..report import check_target, safe_name
from .common import RESULTS, progress, report


def _floats(arg: str, text: str, n: int, names) -> list[float]:
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) != n:
        raise bad(arg, text, f"{n} comma-separated numbers ({', '.join(names)})")
    return [as_float(arg, p) for p in parts]


def parse_model_sets(items, model, continued: str) -> dict[str, float]:
    """``--set name=value`` against a model's parameters (the continued one refused)."""
    from ..problem import parse_set_items

    raw = parse_set_items(items, model.parameters, model.name, {
        continued: f"no value: {continued} is the continued parameter; give its interval "
        "with --range LO HI"})
    return {k: model.parameters[k].validate(v) for k, v in raw.items()}


def continuation_result(analysis, *, checks=None, settings: Mapping[str, Any] | None = None,
                        timings: Mapping[str, float] | None = None):
    """A :class:`~workbench.problem.ProblemResult` of an analysis: special-point and
    branch tables, the bifurcation diagram, summary and method checks."""
    import numpy as np

    from ..notation import literal, math, symbol
    from ..problem import ProblemResult, standard_checks_message
    from ..report import Column, Table

    par = analysis.parameter
    model = analysis.model
    mname = literal(model.name)        # a user's name: its $ are not math
    unit = {s: u for s, u in zip(model.states, model.state_units, strict=True)}
    punit = model.parameters[par].unit if par in model.parameters else ""

    def env(s: str, e: str) -> Column:      # the max or min of a state over a cycle
        sym = symbol(s)
        return Column(f"{s} {e}", unit.get(s, ""), ".8g",
                      tex=f"${sym}^{{\\{e}}}$" if sym else None)

    checks = list(checks or []) + method_checks(analysis)
    sp = Table("special_points", f"Special points of {mname} in {math(par)}",
               [Column("label"), Column("kind"), Column("branch"), Column(par, punit, ".10g"),
                Column("omega", "", ".10g"), Column("period", "", ".10g"),
                Column("l1 (Kuznetsov)", "", ".6g", tex=r"$\ell_1$ (Kuznetsov)"),
                Column("criticality")],
               notes=r"$\ell_1$ in Kuznetsov's convention ($\|q\| = 1$); MATCONT's is "
                     r"$\omega$ times it")
    for d in analysis.special_points():
        sp.add(d["label"], d["kind"], d["branch"], d[par], d.get("omega"), d.get("period"),
               d.get("l1_kuznetsov"), d.get("criticality"))
    tables = [sp]
    for lab, frm, br in analysis.branches:
        if br.kind == "cycle":
            cols = [Column(par, punit, ".10g"), Column("period", "", ".10g")] + [
                env(s, e) for s in model.states for e in ("max", "min")
            ] + [Column("max |mu|", "", ".6g", tex=r"$\max|\mu|$"), Column("stable"),
                 Column("point")]
            t = Table(f"branch_{lab}", f"Cycle branch {lab} of {mname} (from {frm})",
                      cols)
            for r in br.rows:
                mu = np.asarray(r.get("multipliers", []))
                from ..collocation import nontrivial

                nt = nontrivial(mu) if mu.size else mu
                t.add(r[par], r.get("period"),
                      *[r.get(f"{s}_{e}") for s in model.states for e in ("max", "min")],
                      float(np.max(np.abs(nt))) if nt.size else None, r.get("stable"),
                      r.get("special", ""))
        else:
            cols = [Column(par, punit, ".10g")] + [Column(s, unit.get(s, ""), ".8g")
                                                   for s in model.states] \
                + [Column("max Re lambda", "", ".6g", tex=r"$\max\,\mathrm{Re}\,\lambda$"),
                   Column("stable"), Column("point")]
            t = Table(f"branch_{lab}", f"Equilibrium branch {lab} of {mname}", cols)
            for r in br.rows:
                t.add(r[par], *map(float, r["x"]), float(np.max(r["eigenvalues"].real)),
                      r.get("stable"), r.get("special", ""))
        tables.append(t)
    status, message = analysis.status, analysis.message
    if status == "success":
        st, msg = standard_checks_message(checks)
        status, message = st, (message + "; " + msg if st == "success" else msg)
    else:
        message += "; " + standard_checks_message(checks)[1]
    summary = {"model": model.name, "parameter": par, "range": list(analysis.interval),
               **analysis.summary()}
    return ProblemResult(
        status=status, message=message, name=f"continue-{model.name}", summary=summary,
        tables=tables, figures={"bifurcation_diagram": lambda: analysis.plot().figure},
        captions={"bifurcation_diagram": (
            f"Bifurcation diagram of {mname} in {math(par)}: equilibria and cycle "
            "branches (for cycles the maximum and minimum of the first state), stable solid, "
            "unstable dashed, special points labelled with their kind and value.")},
        checks=checks,
        params=dict(analysis.params), settings=dict(settings or {}),
        conventions={"l1": "Kuznetsov (|q| = 1, <p, q> = 1); l1_matcont = omega * l1",
                     "multipliers": "Floquet multipliers as [re, im]; the trivial one "
                     "included", "stable": "equilibria: all Re lambda < 0; cycles: all "
                     "non-trivial |mu| < 1"},
        tolerances={"corrector": (analysis.options.tol if analysis.options else 1e-10)},
        timings=dict(timings or {}))


def method_checks(analysis) -> list:
    """Residual checks that hold for any model: equilibria solve F = 0, each HB point has
    a pair +-i omega on the axis, cycles keep their trivial multiplier at 1 and start at
    the Hopf period."""
    import numpy as np

    from ..problem import Check

    out = []
    for lab, _frm, br in analysis.branches:
        if br.kind == "equilibrium" and br.rows:
            res = max(float(np.max(np.abs(br.point(i).residual)))
                      for i in range(len(br.rows)))
            out.append(Check(f"{lab}: equilibria solve F(x) = 0", res < 1e-8, res, 0.0,
                             1e-8))
        if br.kind == "cycle" and len(br.rows) > 1:
            triv = max(r["trivial_error"] for r in br.rows[1:])
            out.append(Check(f"{lab}: trivial multiplier within 1e-6 of 1", triv < 1e-6,
                             triv, 0.0, 1e-6))
            T0, T1 = br.rows[0]["period"], br.rows[1]["period"]
            out.append(Check(f"{lab}: first orbit's period near 2 pi / omega of its Hopf "
                             "point", abs(T1 / T0 - 1) < 1e-2, T1, T0, 1e-2,
                             "the first orbit is a small step from the Hopf point"))
        for sp in br.specials("HB"):
            hp = sp.data.get("hopf")
            if hp is None:
                continue
            lam = hp.eigenvalues
            j = int(np.argmin(np.abs(lam - 1j * hp.omega)))
            err = float(abs(lam[j] - 1j * hp.omega))
            out.append(Check(f"{sp.label}: eigenvalue pair +-i omega on the axis", err < 1e-8,
                             err, 0.0, 1e-8, f"omega = {hp.omega:.10g}"))
    return out


def cmd_continue(args) -> int:
    from .. import analysis as A
    from ..collocation import CollocationOptions
    from ..continuation import ContinuationOptions
    from ..models.base import load_model
    from ..problem import write

    t0 = time.perf_counter()
    model = load_model(args.file)
    model.parameters.index(args.param)
    lo, hi = (as_float("--range", v) for v in args.range)
    if not lo < hi:
        raise bad("--range", f"{args.range[0]} {args.range[1]}", "LO HI with LO < HI")
    for v in (lo, hi):
        model.parameters[args.param].validate(v)
    sets = parse_model_sets(args.set, model, args.param)
    x0 = _floats("--x0", args.x0, model.nx, model.states) if args.x0 else [0.0] * model.nx
    copts = CollocationOptions(ntst=check_int("--ntst", args.ntst, 4, 400),
                               degree=check_int("--degree", args.degree, 2, 7))
    opts = ContinuationOptions(ds=min(0.01, args.ds_max), ds_max=as_float("--ds-max",
                                                                          args.ds_max),
                               max_steps=check_int("--max-steps", args.max_steps, 1, 10000))
    folder_name = safe_name(f"continue-{model.name}")
    out = Path(args.out) if args.out else RESULTS / folder_name
    derived = "" if args.out or folder_name == f"continue-{model.name}" else (
        f"folder name derived from the model name {model.name!r}")
    check_target(out)
    say = progress(f"continue {model.name}", args.quiet)
    vals = model.param_values(sets)
    an = A.analyse(model, args.param, (lo, hi), vals, x0, options=opts, collocation=copts,
                   progress=say)
    src = Path(args.file).read_bytes()
    settings = {"file": str(args.file), "file_sha256": hashlib.sha256(src).hexdigest(),
                "param": args.param, "range": [lo, hi], "x0": x0,
                "collocation": copts.to_dict(), "continuation": opts.to_dict()}
    res = continuation_result(an, settings=settings,
                              timings={"total": time.perf_counter() - t0})
    folder = write(res, out, None, sets, False, sys.argv)
    report(res, folder, derived)
    return 0 if res.success else 1


def add(sub) -> None:
    """Register ``continue``."""
    p = sub.add_parser("continue", help="continue equilibria and cycles of a model file "
                       "(Hopf, fold, branch points; folds, period doublings of cycles)")
    p.add_argument("file", help="a .py file defining model() (see examples/bautin.py)")
    p.add_argument("--param", required=True, help="the parameter to continue")
    p.add_argument("--range", required=True, nargs=2, metavar=("LO", "HI"),
                   help="its interval")
    p.add_argument("--x0", help="equilibrium guess at LO, comma-separated (default zeros)")
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="another parameter's value (repeatable)")
    p.add_argument("--ntst", type=int, default=20, help="collocation intervals (20)")
    p.add_argument("--degree", type=int, default=4, help="collocation degree (4)")
    p.add_argument("--ds-max", type=float, default=0.1, help="largest arclength step (0.1)")
    p.add_argument("--max-steps", type=int, default=400, help="points per branch (400)")
    p.add_argument("--out", help="results folder (default results/continue-MODEL)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_continue)

