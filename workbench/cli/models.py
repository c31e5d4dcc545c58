"""``workbench continue``: a one-parameter bifurcation analysis of a user's model file.

    workbench continue FILE.py --param mu --range LO HI [--x0 0,0] [--set name=value ...]
                       [--depth N] [--at mu=V1,V2] [--stop-period T] [--stop-state x=LO:HI]
                       [--adapt|--no-adapt] [--ntst N] [--degree D] [--ds S] [--ds-max S]
                       [--max-steps N] [--no-figures] [--out DIR]

Every numerical option defaults to None, which means the default of its option class
(:class:`~workbench.continuation.ContinuationOptions`,
:class:`~workbench.collocation.CollocationOptions`): the command and
``workbench.analyse(model, p, x0, (lo, hi), params)`` give the same answer, and the
manifest records the values used.

The file defines ``model()`` returning a :class:`~workbench.models.base.Model` (see
``examples/bautin.py``), or a :class:`~workbench.hybrid.HybridModel` with switching
surfaces (``examples/relay_first_order.py``): its first periodic orbit from a simulation
(``--x0``, ``--mode``, ``--transient`` or the file's ``start()``) or the file's guess, its
branch continued both ways in ``--param`` (:func:`cmd_continue_hybrid`).  For a smooth
model the command is :func:`workbench.analysis.analyse` plus
:func:`continuation_result`, which turns the analysis into a results folder like a
named problem's (tables, bifurcation diagram, summary.json, manifest.json).
"""

from __future__ import annotations

import argparse
import hashlib
import sys
import time
from pathlib import Path
from typing import Any, Mapping

from ..core import InputError, as_float, bad, check_int, check_positive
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
                        timings: Mapping[str, float] | None = None, figures: bool = True):
    """A :class:`~workbench.problem.ProblemResult` of an analysis: special-point and
    branch tables, the bifurcation diagram, summary and method checks."""
    from ..branch_table import branch_table, special_points_table
    from ..notation import literal, math
    from ..problem import ProblemResult, standard_checks_message

    par = analysis.parameter
    model = analysis.model
    mname = literal(model.name)        # a user's name: its $ are not math
    punit = model.parameters[par].unit if par in model.parameters else ""
    checks = list(checks or []) + method_checks(analysis)
    tables = [special_points_table(analysis.special_points(), par, punit,
                                   f"Special points of {mname} in {math(par)}")]
    tables += [branch_table(lab, frm, br, model, mname) for lab, frm, br in analysis.branches]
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
        tables=tables,
        figures={"bifurcation_diagram": lambda: _diagram(analysis)} if figures else {},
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


def _diagram(analysis):
    """The bifurcation diagram as a bare matplotlib Figure (saved, never shown: no
    pyplot import)."""
    from ..plotting import plot_analysis

    return plot_analysis(analysis, managed=False).figure


def _accurate(row: dict) -> bool:
    """A cycle row's own accuracy: CollocationOptions' ``accurate`` flag (trivial
    multiplier and mesh error within tolerance) where the branch records it, else the
    trivial multiplier within 1e-6 of 1."""
    if "accurate" in row:
        return bool(row["accurate"])
    return bool(row.get("trivial_error", 0.0) < 1e-6)


def _first_period(br) -> float:
    """The period of a cycle family from a Hopf point, extrapolated to it.

    Near the Hopf point both the period and the parameter are smooth in the squared
    amplitude, so the period is linear in the parameter there: the first two orbits
    extrapolate to the Hopf point's parameter value with an error of the order of the
    step squared.  A family that grows fast (near a homoclinic orbit, the period can
    change by a percent within the first step) thus still checks its start; where the
    first two orbits do not move the same way from the Hopf point, the first orbit's
    own period is used."""
    par = br.parameter
    p0 = br.rows[0][par]
    T1 = br.rows[1]["period"]
    if len(br.rows) < 3:
        return T1
    p1, p2, T2 = br.rows[1][par], br.rows[2][par], br.rows[2]["period"]
    if (p1 - p0) * (p2 - p1) <= 0:
        return T1
    return T1 + (T2 - T1) / (p2 - p1) * (p0 - p1)


def method_checks(analysis) -> list:
    """Residual checks that hold for any model: equilibria solve F = 0, each HB point has
    a pair +-i omega on the axis, no special point of a cycle branch lies on a row that
    is not accurate (the count of such rows is reported), and cycles from a Hopf point
    start at its period."""
    import numpy as np

    from ..problem import Check

    out = []
    for lab, _frm, br in analysis.branches:
        if br.kind == "equilibrium" and br.rows:
            res = max((float(np.max(np.abs(p.equilibrium().residual)))
                       for p in br.points if p is not None), default=0.0)
            out.append(Check(f"{lab}: equilibria solve F(x) = 0", res < 1e-8, res, 0.0,
                             1e-8))
        if br.kind == "cycle" and len(br.rows) > 1:
            rows = br.rows[1:]
            bad_rows = sum(1 for r in rows if not _accurate(r))
            # a fold (LPC) needs its orbit resolved on the mesh, the multiplier events
            # (BPC, PD, NS) the multipliers too: the rule of CycleProblem.comparable
            fit = getattr(br.problem, "comparable", None)
            on_bad = [sp.label for sp in br.special_points
                      if sp.label and sp.index > 0 and sp.kind != "USER"
                      and not (fit(br.rows[sp.index], sp.kind) if fit else
                               _accurate(br.rows[sp.index]))]
            out.append(Check(
                f"{lab}: every special point on a row accurate enough for its test",
                not on_bad, len(on_bad), 0, 0,
                f"{bad_rows} of {len(rows)} rows with multipliers beyond tolerance "
                "(trivial multiplier, |M| or mesh error)" + (
                    f"; special points on rows too inaccurate for them: {', '.join(on_bad)}"
                    if on_bad else "")))
            if br.rows[0].get("special") == "HB":
                T0, T1 = br.rows[0]["period"], _first_period(br)
                out.append(Check(f"{lab}: first orbits' period tends to 2 pi / omega of "
                                 "its Hopf point", abs(T1 / T0 - 1) < 1e-2, T1, T0, 1e-2,
                                 "the period of the first orbits, extrapolated to the Hopf "
                                 "point's parameter value"))
        for sp in br.specials("HB"):
            hp = sp.data.get("hopf")
            if hp is None or not sp.label:
                continue
            lam = hp.eigenvalues
            j = int(np.argmin(np.abs(lam - 1j * hp.omega)))
            err = float(abs(lam[j] - 1j * hp.omega))
            out.append(Check(f"{sp.label}: eigenvalue pair +-i omega on the axis", err < 1e-8,
                             err, 0.0, 1e-8, f"omega = {hp.omega:.10g}"))
    return out


def _continue_options(args, model, lo: float, hi: float) -> tuple[dict, dict, dict]:
    """The option values the user gave (nothing else: contract 1 of issue 22, the
    defaults live in the option classes), and the keywords of ``analyse``."""
    cont: dict[str, Any] = {}
    coll: dict[str, Any] = {}
    extra: dict[str, Any] = {}
    if args.ntst is not None:
        coll["ntst"] = check_int("--ntst", args.ntst, 2, 10000)
    if args.degree is not None:
        coll["degree"] = check_int("--degree", args.degree, 1, 7)
    for flag, key in (("ds", "ds"), ("ds_max", "ds_max")):
        if getattr(args, flag) is not None:
            cont[key] = check_positive(f"--{flag.replace('_', '-')}", getattr(args, flag))
    if args.max_steps is not None:
        cont["max_steps"] = check_int("--max-steps", args.max_steps, 1, 1_000_000)
    if args.depth is not None:
        extra["depth"] = check_int("--depth", args.depth, 0, 20)
    if args.stop_period is not None:
        cont["period_max"] = check_positive("--stop-period", args.stop_period)
    if args.at:
        stops = []
        for item in args.at:
            name, eq, values = str(item).partition("=")
            if not eq or name.strip() != args.param:
                raise bad("--at", item, f"{args.param}=V1,V2,... (values of the continued "
                          f"parameter {args.param})")
            for v in values.split(","):
                x = as_float("--at", v.strip())
                if not lo <= x <= hi:
                    raise bad("--at", item, f"values inside --range [{lo:g}, {hi:g}]")
                stops.append(x)
        cont["stops"] = tuple(sorted(set(stops)))
    if args.stop_state:
        bounds = []
        for item in args.stop_state:
            name, eq, box = str(item).partition("=")
            a, colon, b = box.partition(":")
            if not eq or not colon or name.strip() not in model.states:
                raise bad("--stop-state", item, "NAME=LO:HI with NAME one of "
                          + ", ".join(model.states) + " (an empty LO or HI: no bound)")
            lo_s = as_float("--stop-state", a) if a.strip() else -float("inf")
            hi_s = as_float("--stop-state", b) if b.strip() else float("inf")
            if not lo_s < hi_s:
                raise bad("--stop-state", item, "NAME=LO:HI with LO < HI")
            bounds.append((name.strip(), lo_s, hi_s))
        cont["state_bounds"] = tuple(bounds)
    if args.adapt is not None:
        from dataclasses import fields

        from ..collocation import CollocationOptions

        if "adapt_every" in {f.name for f in fields(CollocationOptions)}:
            default = CollocationOptions().adapt_every
            coll["adapt_every"] = (default or 5) if args.adapt else 0
        else:          # adaptation is a keyword of continue_cycles (every 5 steps)
            extra["adapt_every"] = 5 if args.adapt else 0
    return cont, coll, extra


def cmd_continue(args) -> int:
    from .. import analysis as A
    from ..collocation import CollocationOptions
    from ..continuation import ContinuationOptions
    from ..models.base import Model, load_model
    from ..problem import write

    t0 = time.perf_counter()
    model = load_model(args.file, hybrid=True)
    if not isinstance(model, Model):            # a model with switching surfaces
        return cmd_continue_hybrid(args, model, t0)
    model.parameters.index(args.param)
    for flag, v in (("--mode", args.mode), ("--transient", args.transient),
                    ("--on-event", args.on_event)):
        if v is not None:
            raise bad(flag, v, "not given: it applies to a model with switching surfaces "
                      "only")
    lo, hi = (as_float("--range", v) for v in args.range)
    if not lo < hi:
        raise bad("--range", f"{args.range[0]} {args.range[1]}", "LO HI with LO < HI")
    for v in (lo, hi):
        model.parameters[args.param].validate(v)
    sets = parse_model_sets(args.set, model, args.param)
    x0 = _floats("--x0", args.x0, model.nx, model.states) if args.x0 else [0.0] * model.nx
    cont, coll, extra = _continue_options(args, model, lo, hi)
    if "ds_max" in cont and "ds" not in cont:     # a smaller --ds-max lowers the first step
        cont["ds"] = min(ContinuationOptions().ds, cont["ds_max"])
    copts = CollocationOptions(**coll)
    opts = ContinuationOptions(**cont)
    folder_name = safe_name(f"continue-{model.name}")
    out = Path(args.out) if args.out else RESULTS / folder_name
    derived = "" if args.out or folder_name == f"continue-{model.name}" else (
        f"folder name derived from the model name {model.name!r}")
    check_target(out)
    say = progress(f"continue {model.name}", args.quiet)
    vals = model.param_values(sets)
    try:
        an = A.analyse(model, args.param, x0, (lo, hi), vals, options=opts,
                       collocation=copts, progress=say, **extra)
    except InputError as e:        # the API names the state guess start; here it is --x0
        if str(e).startswith("start = "):
            raise InputError(f"--x0{str(e)[len('start'):]}") from None
        raise
    src = Path(args.file).read_bytes()
    settings = {"file": str(args.file), "file_sha256": hashlib.sha256(src).hexdigest(),
                "param": args.param, "range": [lo, hi], "x0": x0, "depth": an.depth,
                "given": {**cont, **coll, **extra},
                "collocation": copts.to_dict(), "continuation": opts.to_dict()}
    if "adapt_every" in extra:
        settings["adapt_every"] = extra["adapt_every"]
    res = continuation_result(an, settings=settings, figures=not args.no_figures,
                              timings={"total": time.perf_counter() - t0})
    folder = write(res, out, None, sets, False, sys.argv, figures=not args.no_figures)
    report(res, folder, derived)
    return 0 if res.success else 1


# ------------------------------------------------------------- models with switching
def _hybrid_sets(items, model, continued: str) -> dict[str, float]:
    """``--set name=value`` against a hybrid model's parameter names."""
    out = {}
    for item in items or []:
        name, eq, val = str(item).partition("=")
        name = name.strip()
        if not eq or name not in model.parameters:
            raise bad("--set", item, "NAME=VALUE with NAME one of "
                      + ", ".join(model.parameters))
        if name == continued:
            raise bad("--set", item, f"no value: {continued} is the continued parameter; "
                      "give its interval with --range LO HI")
        out[name] = as_float("--set", val)
    return out


def _hybrid_start(args, model) -> dict:
    """Where the first hybrid orbit comes from, validated: the file's ``start()`` (a
    simulation or a guess), ``--x0``, ``--mode`` and ``--transient`` overriding the
    simulation's."""
    build = getattr(model, "file_start", None)
    spec = dict(build() or {}) if callable(build) else {}
    given = args.x0 is not None or args.mode is not None or args.transient is not None
    if "sequence" in spec and not given:          # a guess: no simulation
        seq = []
        for k in spec["sequence"]:
            key = tuple(k)
            if key not in model.transitions:
                raise bad("start()['sequence']", list(k), "(mode, surface) pairs of the "
                          "model's transitions: " + ", ".join(map(str, model.transitions)))
            seq.append(model.transitions[key])
        return {"from": "guess", "sequence": seq, "durations": list(spec["durations"]),
                "x": spec["x"]}
    x0 = (_floats("--x0", args.x0, model.nx, model.states) if args.x0 is not None else
          [float(v) for v in spec.get("x0", [0.0] * model.nx)])
    mode = args.mode if args.mode is not None else spec.get("mode", model.modes[0])
    if mode not in model.modes:
        raise bad("--mode", mode, "one of " + ", ".join(model.modes))
    t_tr = (check_positive("--transient", args.transient) if args.transient is not None
            else float(spec.get("t_transient", 50.0)))
    return {"from": "simulation", "x0": x0, "mode": mode, "t_transient": t_tr}


def _first_orbit(model, start: dict, pv, hopts):
    """The first hybrid orbit from :func:`_hybrid_start`'s answer, and its record."""
    from .. import hybrid as hy

    if start["from"] == "guess":
        o = hy.orbit_from_guess(model, start["sequence"], start["durations"], start["x"],
                                pv, hopts)
        return o, {"from": "guess", "sequence": [[t.source, t.surface]
                                                 for t in start["sequence"]],
                   "durations": start["durations"]}
    o = hy.orbit_from_simulation(model, start["x0"], start["mode"], pv,
                                 t_transient=start["t_transient"], options=hopts)
    return o, dict(start)


def cmd_continue_hybrid(args, model, t0: float) -> int:
    """``workbench continue`` on a model file whose ``model()`` is a HybridModel: the
    first orbit from a simulation or the file's guess, its branch in ``--param``
    (:func:`workbench.analysis.continue_cycles` with a hybrid start), every orbit
    re-checked by event-driven simulation, the branch table and a figure."""
    from .. import hybrid as hy
    from ..analysis import continue_cycles
    from ..continuation import ContinuationOptions
    from ..problem import write

    if args.param not in model.parameters:
        raise bad("--param", args.param, "a parameter of the model: "
                  + ", ".join(model.parameters))
    lo, hi = (as_float("--range", v) for v in args.range)
    if not lo < hi:
        raise bad("--range", f"{args.range[0]} {args.range[1]}", "LO HI with LO < HI")
    for flag, v in (("--depth", args.depth), ("--stop-period", args.stop_period),
                    ("--stop-state", args.stop_state), ("--adapt", args.adapt)):
        if v is not None:
            raise bad(flag, v, "not given: it does not apply to a model with switching "
                      "surfaces")
    sets = _hybrid_sets(args.set, model, args.param)
    cont: dict[str, Any] = {}
    for flag, key in (("ds", "ds"), ("ds_max", "ds_max")):
        if getattr(args, flag) is not None:
            cont[key] = check_positive(f"--{flag.replace('_', '-')}", getattr(args, flag))
    if "ds_max" in cont and "ds" not in cont:
        cont["ds"] = min(ContinuationOptions().ds, cont["ds_max"])
    if args.max_steps is not None:
        cont["max_steps"] = check_int("--max-steps", args.max_steps, 1, 1_000_000)
    if args.at:
        stops = []
        for item in args.at:
            name, eq, values = str(item).partition("=")
            if not eq or name.strip() != args.param:
                raise bad("--at", item, f"{args.param}=V1,V2,...")
            for v in values.split(","):
                x = as_float("--at", v.strip())
                if not lo <= x <= hi:
                    raise bad("--at", item, f"values inside --range [{lo:g}, {hi:g}]")
                stops.append(x)
        cont["stops"] = tuple(sorted(set(stops)))
    hk = {}
    if args.ntst is not None:
        hk["ntst"] = check_int("--ntst", args.ntst, 1, 10000)
    if args.degree is not None:
        hk["degree"] = check_int("--degree", args.degree, 1, 8)
    hopts = hy.HybridOptions(**hk)
    opts = ContinuationOptions(**cont)
    folder_name = safe_name(f"continue-{model.name}")
    out = Path(args.out) if args.out else RESULTS / folder_name
    check_target(out)
    start = _hybrid_start(args, model)
    say = progress(f"continue {model.name}", args.quiet)
    default = model.values[args.param]
    value0 = default if lo <= default <= hi else lo
    pv = model.p_vector({**sets, args.param: value0})
    say(f"first orbit at {args.param} = {value0:g} (from a {start['from']})")
    orbit, how = _first_orbit(model, start, pv, hopts)
    br = None
    if orbit.status == "success":
        direction = "both" if lo < value0 < hi else (1 if value0 == lo else -1)
        br = continue_cycles(model, args.param, orbit, (lo, hi), options=opts,
                             direction=direction, on_event=args.on_event or "stop",
                             switching=hy.SwitchOptions(back=True) if args.on_event == "switch"
                             else None, progress=say)
    src = Path(args.file).read_bytes()
    settings = {"file": str(args.file), "file_sha256": hashlib.sha256(src).hexdigest(),
                "param": args.param, "range": [lo, hi], "start": how,
                "start_value": value0, "on_event": args.on_event or "stop",
                "given": {**cont, **hk},
                "hybrid": hopts.to_dict(), "continuation": opts.to_dict()}
    res = hybrid_result(model, args.param, (lo, hi), orbit, br, sets, settings,
                        figures=not args.no_figures,
                        timings={"total": time.perf_counter() - t0})
    folder = write(res, out, None, sets, False, sys.argv, figures=not args.no_figures)
    report(res, folder, "")
    return 0 if res.success else 1


#: orbits with a segment shorter than this fraction of the period are not re-checked by
#: simulation (its step must stay below the shortest segment)
SHORT = 1e-3


def hybrid_result(model, par: str, interval, orbit, br, params, settings, *,
                  figures: bool = True, timings=None, recheck_periods: int = 3):
    """A :class:`~workbench.problem.ProblemResult` of a hybrid branch.

    Parameters
    ----------
    model : HybridModel
    par : str
        The continued parameter.
    interval : (float, float)
    orbit : HybridOrbit
        The first orbit.
    br : BranchResult or None
        Its branch (None when the first orbit failed).
    params : mapping
        The parameter values given.
    settings : mapping
        Recorded in the manifest.
    figures : bool
        Record the figure.
    timings : mapping, optional
    recheck_periods : int
        Every orbit is re-checked by event-driven simulation over this many periods.

    Returns
    -------
    ProblemResult
    """
    import numpy as np

    from .. import hybrid as hy
    from ..core import jsonable
    from ..floquet import nontrivial
    from ..notation import literal, math
    from ..problem import Check, ProblemResult, standard_checks_message
    from ..report import Column, Table

    mname = literal(model.name)
    checks, rows, specials, sim = [], [], [], []
    n_short = 0
    if br is not None:
        rows = br.rows
        specials = [s for s in br.special_points if s.kind != "BOUND"]
        for pt in br.points:
            o = pt.orbit() if pt is not None else None
            # a step below the shortest segment: a short excursion across a surface
            # (next to a grazing) falls between two step ends otherwise; an orbit with
            # a segment below SHORT of its period is not simulated (too many steps)
            shortest = float(np.min(o.durations)) if o is not None else 0.0
            short = o is not None and shortest < SHORT * o.period
            n_short += bool(short)
            sim.append(hy.recheck(o, periods=recheck_periods, max_step=shortest / 2)
                       if o is not None and not short else None)
    done = [s for s in sim if s is not None]
    if done:
        same = all(s["same_sequence"] for s in done)
        t_err = max(s["switch_time_error"] for s in done)
        p_err = max(s["period_error"] for s in done)
        checks += [
            Check(f"every orbit re-checked by event-driven simulation over "
                  f"{recheck_periods} periods: same switching sequence and switching "
                  "times", same and t_err <= 1e-8, t_err, 0.0, 1e-8,
                  f"{len(done)} orbits; largest switching-time error"
                  + (f"; {n_short} orbit(s) with a segment shorter than {SHORT:g} of the "
                     "period (next to a grazing) not simulated" if n_short else "")),
            Check("every orbit's period by simulation", same and p_err <= 1e-8, p_err,
                  0.0, 1e-8, "largest |T_sim - T|")]
        triv = max(float(r.get("trivial_error", np.inf)) for r in rows)
        checks.append(Check("trivial multiplier of every orbit at 1 (saltation "
                            "monodromy)", triv <= 1e-6, triv, 0.0, 1e-6))
    bt = Table("branch", f"Periodic orbits of {mname} with switching in {math(par)}",
               [Column(par, "", ".10g"), Column("period", "", ".10g"),
                Column("segments")]
               + [Column(f"{s} {e}", "", ".8g") for s in model.states
                  for e in ("max", "min")]
               + [Column("max |mu|", "", ".6g", tex=r"$\max|\mu|$ nontrivial"),
                  Column("stable"), Column("sim. switch time error", "", ".2g"),
                  Column("point")],
               notes="Each orbit by multi-segment collocation (one mesh per smooth "
               "segment, the switches as events); multipliers of the monodromy matrix "
               "with saltation matrices; the last numeric column: event-driven "
               f"simulation over {recheck_periods} periods against the orbit.")
    for r, s in zip(rows, sim, strict=True):
        nt = nontrivial(np.asarray(r["multipliers"]))
        bt.add(r[par], r["period"], len(r["durations"]),
               *[r.get(f"{st}_{e}") for st in model.states for e in ("max", "min")],
               float(np.max(np.abs(nt))) if nt.size else None, r.get("stable"),
               s["switch_time_error"] if s else None, r.get("special") or "")
    sp = Table("special_points", f"Special points of {mname} in {math(par)}",
               [Column("kind"), Column(par, "", ".10g"), Column("note")])
    for s in specials:
        sp.add(s.kind, s.parameter, s.note)
    if br is None:
        status, message = orbit.status, f"no first orbit: {orbit.message}"
    else:
        status, message = br.status, br.message
        if status in ("success", "structure_mismatch"):   # an end the branch located
            st_, msg = standard_checks_message(checks)
            status, message = st_, f"{br.message}; {msg}"
        else:
            message += "; " + standard_checks_message(checks)[1]
    summary = jsonable({
        "model": model.name, "parameter": par, "range": list(interval),
        "start": {"status": orbit.status, "period": orbit.period,
                  "sequence": [[t.source, t.surface] for t in orbit.sequence]},
        "branch_status": br.status if br is not None else None,
        "rows": [{par: r[par], "period": r["period"], "durations": r["durations"],
                  "multipliers": [[float(m.real), float(m.imag)]
                                  for m in np.asarray(r["multipliers"])],
                  "stable": r["stable"],
                  **{f"{st}_{e}": r[f"{st}_{e}"] for st in model.states
                     for e in ("max", "min")}} for r in rows],
        "special_points": [{"kind": s.kind, par: s.parameter, "note": s.note}
                           for s in specials]})
    figs, caps = {}, {}
    if figures and rows:
        shown = _shown_state(model, rows)
        figs["branch"] = lambda: _hybrid_figure(model, par, rows, specials, shown)
        caps["branch"] = (f"Periodic orbits of {mname} with switching in {math(par)}: (a) "
                          f"the period, (b) the maximum and minimum of {math(shown)}"
                          " over the orbit; stable solid, unstable dashed, special points "
                          "marked with their kind.")
    return ProblemResult(
        status=status, message=message, name=f"continue-{model.name}", summary=summary,
        tables=[sp, bt], figures=figs, captions=caps, checks=checks,
        params=dict(model.values) | dict(params), settings=dict(settings),
        conventions={"multipliers": "of the monodromy matrix with saltation matrices; "
                     "the trivial one included", "stable": "all non-trivial |mu| < 1"},
        tolerances={"newton": settings.get("hybrid", {}).get("tol")},
        timings=dict(timings or {}))


def _shown_state(model, rows) -> str:
    """The state drawn in a hybrid branch's panel (b): the one whose maximum and minimum
    move most along the branch relative to its range (the first on a tie)."""
    import numpy as np

    def spread(s):
        hi, lo = (np.array([r[f"{s}_{e}"] for r in rows]) for e in ("max", "min"))
        size = max(float(hi.max() - lo.min()), 1e-300)
        return float(max(np.ptp(hi), np.ptp(lo))) / size

    return max(model.states, key=lambda s: (spread(s), -model.states.index(s)))


def _hybrid_figure(model, par, rows, specials, s0: str):
    """The period and one state's range (``s0``) along a hybrid branch."""
    from ..branch_table import drawing_stability
    from ..plotting import figure, mark_point, plot_segments

    fig, ax = figure(1, 2, "page", 2.4)
    # one curve per segment sequence (a family across sequence changes: rows' 'piece')
    pieces = sorted({r.get("piece", 0) for r in rows})
    for k in pieces:
        rk = [r for r in rows if r.get("piece", 0) == k]
        x, st = [r[par] for r in rk], drawing_stability(rk)
        lab = k == pieces[0]
        plot_segments(ax[0, 0], x, [r["period"] for r in rk], st,
                      label="period" if lab else "")
        plot_segments(ax[0, 1], x, [r[f"{s0}_max"] for r in rk], st,
                      label="max" if lab else "")
        plot_segments(ax[0, 1], x, [r[f"{s0}_min"] for r in rk], st,
                      label="min" if lab else "", lw=0.8)
    for s in specials:
        r = rows[s.index]
        mark_point(ax[0, 0], r[par], r["period"], s.kind, s.kind)
    for a, ylab, title in ((ax[0, 0], "period", "(a) period"),
                           (ax[0, 1], s0, f"(b) {s0} over the orbit")):
        a.set_xlabel(par)
        a.set_ylabel(ylab)
        a.set_title(title)
    ax[0, 1].legend(loc="best", fontsize=6)
    return fig


def add(sub) -> None:
    """Register ``continue``."""
    p = sub.add_parser("continue", help="the bifurcation diagram of a model file: "
                       "equilibria, branch switching, cycles (Hopf, fold, branch points; "
                       "folds, branch points, period doublings of cycles)")
    p.add_argument("file", help="a .py file defining model() (see examples/bautin.py; "
                   "with switching surfaces examples/relay_first_order.py)")
    p.add_argument("--param", required=True, help="the parameter to continue")
    p.add_argument("--range", required=True, nargs=2, metavar=("LO", "HI"),
                   help="its interval")
    p.add_argument("--x0", help="equilibrium guess at LO, comma-separated (default zeros)")
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="another parameter's value (repeatable)")
    p.add_argument("--depth", type=int, help="levels of branches started from special "
                   "points: BP, HB, then BPC, PD (default 2; 0: the equilibrium branch only)")
    p.add_argument("--at", action="append", metavar="P=V1,V2",
                   help="user points: values of the continued parameter located on every "
                   "branch (labelled UZ1, ...)")
    p.add_argument("--stop-period", type=float, metavar="T",
                   help="a cycle branch ends where its period exceeds T")
    p.add_argument("--stop-state", action="append", metavar="NAME=LO:HI",
                   help="a branch ends where the state leaves [LO, HI] (repeatable)")
    p.add_argument("--adapt", action=argparse.BooleanOptionalAction, default=None,
                   help="mesh adaptation of the cycle branches (default: that of "
                   "CollocationOptions)")
    p.add_argument("--ntst", type=int, help="collocation intervals (default: "
                   "CollocationOptions)")
    p.add_argument("--degree", type=int, help="collocation degree (default: "
                   "CollocationOptions)")
    p.add_argument("--ds", type=float, help="first arclength step (default: "
                   "ContinuationOptions)")
    p.add_argument("--ds-max", type=float, help="largest arclength step (default: "
                   "ContinuationOptions)")
    p.add_argument("--max-steps", type=int, help="points per branch (default: "
                   "ContinuationOptions)")
    p.add_argument("--mode", help="a model with switching surfaces: the mode the first "
                   "simulation starts in (default: the file's start() or the first mode)")
    p.add_argument("--transient", type=float, metavar="T", help="a model with switching "
                   "surfaces: simulated time before the orbit is read off (default: the "
                   "file's start() or 50)")
    p.add_argument("--on-event", choices=("stop", "switch"), help="a model with switching "
                   "surfaces: where the segment sequence changes (grazing, a vanishing "
                   "segment, the onset of sliding) the branch ends (stop, the default) or "
                   "goes on with the new sequence (switch)")
    p.add_argument("--no-figures", action="store_true", help="write no figures (faster)")
    p.add_argument("--out", help="results folder (default results/continue-MODEL)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_continue)
