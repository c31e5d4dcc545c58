"""The public analysis calls on any :class:`~workbench.models.base.Model`.

These are the entry points a user's model goes through (the three paper models go
through the same ones)::

    equilibria(model, x0, params)                       Newton from one or more guesses
    hopf_points(model, "mu", (lo, hi), params, x0)      on the equilibrium branch from x0
    continue_equilibria(model, "mu", x0, (lo, hi), params, options)
    continue_cycles(model, "mu", start, (lo, hi), params, options)
    analyse(model, "mu", (lo, hi), params, x0)          the whole diagram, labelled:
                                                        switching at BP, BPC, PD, cycles
                                                        from every Hopf point, to a depth

``start`` of :func:`continue_cycles` is a Hopf point (:class:`HopfPoint`, or the HB
:class:`SpecialPoint` of an equilibrium branch), a point of a cycle branch (a cycle
:class:`SpecialPoint` or :class:`BranchPoint`) or an :class:`OrbitResult`.

Test functions and the Hopf normal form follow Kuznetsov, *Elements of Applied
Bifurcation Theory* (3rd ed., 2004), Sect. 10.2 (equilibria) and 10.3 (cycles), as
MATCONT and AUTO do; :mod:`workbench.continuation` has the algorithm.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Mapping

import numpy as np

from . import collocation as col
from . import continuation as cn
from . import stability as st
from .branch_table import REPORTED, special_points, summary_rows
from .core import InputError, Result, Status, bad, jsonable
from .models.base import Model

#: Statuses with which a branch legitimately ends: a bound or a user stop ('success'), a
#: homoclinic orbit ('homoclinic'; 'period_blowup' is its older name) or another Hopf
#: point at which the cycles shrink to zero amplitude ('hopf_end').
ENDS = ("success", "homoclinic", "period_blowup", "hopf_end")


def _interval(interval: Any) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in interval)
    except (TypeError, ValueError):
        raise bad("interval", interval, "(lo, hi), two numbers") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise bad("interval", interval, "(lo, hi) with finite lo < hi")
    return lo, hi


def _values(model: Model, params: Mapping[str, Any] | None, **fixed: float) -> dict:
    return model.param_values({**dict(params or {}), **fixed})


@dataclass(frozen=True, eq=False, kw_only=True)
class EquilibriaResult(Result):
    """Distinct equilibria found from the guesses (``points``: EquilibriumResult)."""

    points: list = field(default_factory=list)

    def to_rows(self) -> list[dict]:
        """One plain row per equilibrium: state values, stability, eigenvalues."""
        return [jsonable({"x": p.x, "stable": p.stable, "residual": p.residual,
                          "eigenvalues": [[float(e.real), float(e.imag)]
                                          for e in p.eigenvalues]}) for p in self.points]


def equilibria(model: Model, x0: Any, params: Mapping[str, Any] | None = None, *,
               u: Any = None, options: st.NewtonOptions | None = None) -> EquilibriaResult:
    """Equilibria of ``model`` by Newton from one guess ``x0`` (n,) or several (m, n).

    Returns
    -------
    EquilibriaResult
        ``points``: the distinct converged equilibria (EquilibriumResult, with Jacobian
        and eigenvalues); status 'success' when at least one guess converged.
    """
    guesses = np.atleast_2d(np.asarray(x0, dtype=float))
    if guesses.shape[1] != model.nx or not np.all(np.isfinite(guesses)):
        raise bad("x0", x0, f"{model.nx} finite state values per guess "
                  f"({', '.join(model.states)})")
    pv = model.p_vector(_values(model, params))
    found, failed = [], 0
    for g in guesses:
        r = st.equilibrium(model, g, pv, u=u, options=options)
        if not r.success:
            failed += 1
            continue
        if not any(np.allclose(r.x, q.x, rtol=1e-8, atol=1e-10) for q in found):
            found.append(r)
    msg = (f"{len(found)} distinct equilibri{'um' if len(found) == 1 else 'a'} from "
           f"{len(guesses)} guess(es)" + (f"; {failed} did not converge" if failed else ""))
    return EquilibriaResult(status="success" if found else "not_converged",
                            message=msg if found else msg + "; try other guesses",
                            options=options, points=found)


def continue_equilibria(model: Model, parameter: str, x0: Any, interval: Any,
                        params: Mapping[str, Any] | None = None,
                        options: cn.ContinuationOptions | None = None, *, u: Any = None,
                        progress=None) -> cn.BranchResult:
    """Continue the equilibrium through ``x0`` at ``parameter = lo`` up to ``hi``.

    Hopf (HB), fold (LP) and branch (BP) points are located on the way; each HB point
    carries ``data`` with omega, the period, both first-Lyapunov conventions and the
    criticality (refined on the Hopf defining system, :func:`stability.hopf_points`).
    """
    lo, hi = _interval(interval)
    model.parameters.index(parameter)
    vals = _values(model, params, **{parameter: lo})
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (model.nx,):
        raise bad("x0", x0.tolist(), f"{model.nx} state values ({', '.join(model.states)})")
    eq = st.equilibrium(model, x0, vals, u=u)
    if not eq.success:
        return cn.BranchResult(status="start_failed", kind="equilibrium",
                               parameter=parameter,
                               message=f"no equilibrium near x0 at {parameter} = {lo:g}: "
                               f"{eq.message}")
    opts = (options or cn.ContinuationOptions()).replace(p_min=lo, p_max=hi)
    # every HB point of the branch is refined by the branch itself
    # (EquilibriumProblem.describe: omega, l1, criticality and the HopfPoint)
    return cn.equilibrium_branch(model, parameter, eq.x, vals, u=u, direction=1,
                                 options=opts, progress=progress)


def hopf_points(model: Model, parameter: str, interval: Any,
                params: Mapping[str, Any] | None = None, x0: Any = None, *, u: Any = None,
                options: cn.ContinuationOptions | None = None) -> st.HopfSearchResult:
    """Locate every Hopf point on the equilibrium branch through ``x0``.

    The branch is continued in ``parameter`` over ``interval``, so the equilibrium may
    move with the parameter.

    Returns
    -------
    HopfSearchResult
        ``points``: HopfPoint objects (omega, period, transversality, l1 in Kuznetsov's
        and MATCONT's conventions, criticality); ``scan["branch"]`` the branch.
    """
    x0 = np.zeros(model.nx) if x0 is None else x0
    br = continue_equilibria(model, parameter, x0, interval, params, options, u=u)
    pts = [sp.data["hopf"] for sp in br.specials("HB") if "hopf" in sp.data]
    status = "success" if br.success else br.status
    return st.HopfSearchResult(status=status,
                               message=f"{len(pts)} Hopf point(s) of {parameter} on the "
                               f"equilibrium branch ({br.message})", options=options, points=pts,
                               scan={"branch": br})


def continue_cycles(model: Model, parameter: str, start: Any, interval: Any,
                    params: Mapping[str, Any] | None = None,
                    options: cn.ContinuationOptions | None = None, *,
                    collocation: col.CollocationOptions | None = None, u: Any = None,
                    dlam: float | None = None, direction: int = 1,
                    adapt_every: int | None = None,
                    progress=None) -> cn.BranchResult:
    """Continue periodic orbits in ``parameter`` within ``interval`` from ``start``.

    Parameters
    ----------
    start : HopfPoint, SpecialPoint, BranchPoint or OrbitResult
        A Hopf point (branch switching onto the bifurcating cycles, the first orbit
        predicted from the normal form), a BPC or PD point (branch switching onto the
        other cycles there, or the doubled ones,
        :func:`~workbench.continuation.switch_branch`), or an orbit to continue from.
    dlam : float, optional
        First parameter offset from a Hopf point (default 1e-4 times the interval, its
        sign from the first Lyapunov coefficient).
    direction : {1, -1}
        From an orbit: start towards increasing (1) or decreasing (-1) ``parameter``;
        from a BPC or PD: which of the two senses of the new branch.
    """
    lo, hi = _interval(interval)
    opts = (options or cn.ContinuationOptions()).replace(p_min=lo, p_max=hi)
    copts = collocation or col.CollocationOptions()
    if isinstance(start, cn.SpecialPoint) and start.kind in ("BPC", "PD"):
        if not lo <= start.parameter <= hi:
            raise bad(f"start {parameter}", start.parameter,
                      f"inside the interval [{lo:g}, {hi:g}]")
        return cn.switch_branch(start, opts, direction=direction, adapt_every=adapt_every,
                                progress=progress)
    if isinstance(start, cn.SpecialPoint):
        if start.kind == "HB":
            if "hopf" not in start.data:
                raise bad("start", start.kind, "an HB point located by "
                          "continue_equilibria (it carries the refined Hopf point)")
            start = start.data["hopf"]
        elif start.point is not None and start.point.kind == "cycle":
            start = start.point
        else:
            raise bad("start", start.kind, "a Hopf point or a point of a cycle branch")
    if isinstance(start, cn.BranchPoint):
        start = start.orbit()
    value = (start.value if isinstance(start, st.HopfPoint) else
             start.parameters[model.parameters.index(parameter)]
             if isinstance(start, col.OrbitResult) else None)
    if value is not None and not lo <= value <= hi:
        raise bad(f"start {parameter}", value, f"inside the interval [{lo:g}, {hi:g}]")
    if isinstance(start, st.HopfPoint):
        if start.parameter != parameter:
            raise bad("start", start.parameter, f"a Hopf point in {parameter}")
        if params is not None and start.parameters.size:
            _same_parameters(model, params, parameter, start.parameters, "Hopf point")
        step = dlam if dlam is not None else 1e-4 * (hi - lo)
        return cn.cycle_branch_from_hopf(model, start, _values(model, params), dlam=step,
                                         u=u, collocation=copts, options=opts,
                                         adapt_every=adapt_every, progress=progress)
    if isinstance(start, col.OrbitResult):
        if direction not in (-1, 1):
            raise bad("direction", direction, "+1 or -1")
        if not start.success:
            raise bad("start", start.status, "a converged orbit")
        k = model.parameters.index(parameter)
        if params is not None:
            _same_parameters(model, params, parameter, start.parameters, "orbit")
        ocopts = start.options if isinstance(start.options, col.CollocationOptions) \
            else copts
        prob = cn.CycleProblem(model, parameter, start.parameters, start.w, start.mesh,
                               ocopts.replace(ntst=len(start.mesh) - 1), start.u,
                               opts.param_scale, adapt_every=adapt_every)
        z0 = np.concatenate([start.w, [start.parameters[k]]])
        t0 = np.zeros_like(z0)
        t0[-1] = float(direction)
        t0 = cn.tangent(prob, z0, t0, prob.weights(z0))
        return cn.continue_branch(prob, z0, t0, opts, progress)
    raise bad("start", type(start).__name__,
              "a HopfPoint, an HB or cycle SpecialPoint, a BranchPoint or an OrbitResult")


def _same_parameters(model: Model, params: Mapping[str, Any], parameter: str,
                     carried: np.ndarray, what: str) -> None:
    """Refuse ``params`` that differ from the values a start carries.

    The continued ``parameter`` is exempt; other values are refused by name, never
    ignored.
    """
    k = model.parameters.index(parameter)
    asked = model.p_vector(_values(model, params, **{parameter: float(carried[k])}))
    diff = [n for n, a, b in zip(model.parameters.names, asked, carried, strict=True)
            if not np.isclose(a, b, rtol=1e-12, atol=0.0)]
    if diff:
        raise bad("params", {n: params.get(n) for n in diff},
                  f"the values the {what} was computed at (or params=None): "
                  + ", ".join(f"{n} = {carried[model.parameters.index(n)]:g}" for n in diff))


# ----------------------------------------------------------------- a whole analysis
@dataclass(frozen=True, eq=False, kw_only=True)
class AnalysisResult(Result):
    """A one-parameter bifurcation diagram: branches and their labelled special points.

    It holds the equilibrium branch through x0, the branches started at its special
    points (BP: the other equilibria; HB: the cycles; BPC, PD: the other cycles) down to
    ``depth`` levels, and their special points labelled by kind and number in the order
    found (HB1, LPC1; user points UZ1); a point met on two branches is labelled once.

    ``branches`` is a list of (label, from, BranchResult) with labels EQ1, EQ2, CY3, ...
    numbered in the order computed and ``from`` the label of the special point the branch
    started at (None for the first); :meth:`summary` gives the plain ``special_points``
    and ``branches`` lists of ``summary.json``.
    """

    model: Model | None = field(default=None, repr=False)
    parameter: str = ""
    interval: tuple = ()
    params: dict = field(default_factory=dict)
    branches: list = field(default_factory=list, repr=False)
    depth: int = 2

    def branch(self, label: str) -> cn.BranchResult:
        """Return the branch with this label (``EQ1``, ``CY2``, ...)."""
        for lab, _frm, br in self.branches:
            if lab == label:
                return br
        raise bad("branch label", label, "one of " + ", ".join(b[0] for b in self.branches))

    def special_points(self) -> list[dict]:
        """Return the special points as plain dicts.

        Each has its kind, label, parameter value (under the parameter's own name) and
        branch, plus omega, l1 and the criticality at HB points and the period at cycle
        points.
        """
        return special_points(self.branches, self.parameter, self.model.states)

    def summary(self) -> dict:
        """``special_points`` and ``branches`` as written to ``summary.json``."""
        branches = []
        for lab, frm, br in self.branches:
            rows = summary_rows(br, self.model.states)
            entry = {"label": lab, "kind": br.kind, "from": frm,
                     "status": str(br.status), "message": br.message, "rows": rows}
            if br.kind == "cycle":
                entry["inaccurate_rows"] = sum(
                    1 for r in br.rows[1:] if not r.get("accurate", r.get(
                        "trivial_error", 0.0) < 1e-6))
            branches.append(entry)
        return jsonable({"special_points": self.special_points(), "branches": branches})

    def plot(self, y: str | None = None, ax=None):
        """Plot the bifurcation diagram: every branch in (parameter, y)."""
        from .plotting import plot_analysis

        return plot_analysis(self, y=y, ax=ax)


#: Special points from which an analysis starts new branches (contract 6 of issue 22).
SPAWN = {"equilibrium": ("BP", "HB"), "cycle": ("BPC", "PD")}
#: Relative tolerance within which two special points of one kind are the same point
#: (the parameter, and the state: x for equilibria; the period and the extrema of every
#: state for cycles, which do not depend on the orbit's phase).
SAME_POINT_RTOL = 1e-6


def _signature(br: cn.BranchResult, sp: cn.SpecialPoint) -> np.ndarray:
    # the phase-free coordinates of a special point: its parameter value and state
    row = br.rows[sp.index]
    if br.kind == "equilibrium":
        return np.concatenate([[sp.parameter], np.asarray(row["x"], float)])
    ext = [row.get(k) for k in sorted(row) if k.endswith(("_max", "_min"))]
    return np.array([sp.parameter, row.get("period") or np.nan]
                    + [np.nan if v is None else v for v in ext], dtype=float)


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    if a.shape != b.shape:
        return False
    scale = max(1.0, float(np.nanmax(np.abs(np.concatenate([a, b])))))
    return bool(np.all(np.abs(a - b) <= SAME_POINT_RTOL * scale))


def _specials(branches: list):
    for _lab, _frm, br, _lvl in branches:
        yield from br.special_points


def _ended_at(branches: list, sp: cn.SpecialPoint, x: np.ndarray) -> str | None:
    # the label of a cycle branch that already ended at the Hopf point sp (its family
    # shrank onto it: status 'hopf_end'), so the family is not followed twice
    for lab, _frm, br, _lvl in branches:
        if br.kind != "cycle" or str(br.status) != "hopf_end" or len(br.rows) < 2:
            continue
        last = br.rows[-1]
        if abs(last[br.parameter] - sp.parameter) > 1e-3 * max(1.0, abs(sp.parameter)):
            continue
        states = br.problem.model.states
        lo = np.array([last.get(f"{s}_min", np.nan) for s in states], float)
        hi = np.array([last.get(f"{s}_max", np.nan) for s in states], float)
        tol = 1e-3 * max(1.0, float(np.max(np.abs(x))))
        if np.all(~np.isfinite(lo) | (lo - tol <= x)) and \
                np.all(~np.isfinite(hi) | (x <= hi + tol)):
            return lab
    return None


def _finite_start(model: Model, x0: np.ndarray, vals: dict, parameter: str, at: float,
                  u: Any) -> None:
    # the right-hand side and its Jacobian must be numbers at the start guess: 1/x at
    # x = 0, sqrt(-1 - x^2), log(x) at x = 0 are refused by name, not met as a crash
    pv = model.p_vector({**vals, parameter: at})
    where = f"at {parameter} = {at:g}"
    with np.errstate(all="ignore"):
        f = model.rhs_numeric(x0, u, pv)
        J = st.jacobian(model, x0, pv, u)
    for what, arr in (("right-hand side", f), ("Jacobian", J)):
        if not np.all(np.isfinite(arr)):
            flat = np.asarray(arr, float).ravel()
            i = int(np.flatnonzero(~np.isfinite(flat))[0])
            row = model.states[i // model.nx if what == "Jacobian" else i]
            raise bad("x0", x0.tolist(), f"a start where the model is finite: its {what} "
                      f"is {flat[i]} {where} (in the equation of {row}'); give another "
                      "--x0 or --range")


def analyse(model: Model, parameter: str, interval: Any,
            params: Mapping[str, Any] | None = None, x0: Any = None, *, u: Any = None,
            options: cn.ContinuationOptions | None = None,
            collocation: col.CollocationOptions | None = None, depth: int = 2,
            start: float | None = None, adapt_every: int | None = None,
            progress=None) -> AnalysisResult:
    """Build the one-parameter bifurcation diagram (what ``workbench continue`` does).

    Level 0 is the equilibrium branch through ``x0`` (an equilibrium guess at
    ``parameter = start``, default ``lo``; from an interior start both directions are
    followed; when no equilibrium is found near ``x0`` at ``lo`` the branch starts at
    ``hi`` instead).  A branch of level L < ``depth`` starts level L+1 branches: at
    every BP of an equilibrium branch the other equilibrium branch (both senses,
    :func:`~workbench.continuation.switch_branch`), at every HB of an equilibrium branch
    the cycles (:func:`continue_cycles`), at every BPC of a cycle branch the other cycles
    (both senses) and at every PD the doubled ones (one sense: the other is the same
    family shifted by half its period).  Branches of level ``depth`` are continued and
    their special points reported, but nothing starts from them.

    A special point met again on another branch (a BP reached from the switched branch,
    the same kind at the same parameter value and state within :data:`SAME_POINT_RTOL`)
    is reported and followed once; a Hopf point at which a cycle family already ended
    ('hopf_end') starts no second copy of it.  Every reported special point gets one
    label (HB1, LP1, BP1, LPC1, BPC1, PD1, NS1; user points UZ1, ...) in the order found,
    and every branch one (EQ1, EQ2, CY3, ...).

    Parameters
    ----------
    depth : int
        How many levels of branches start from special points (default 2; 0: the
        equilibrium branch only).
    start : float, optional
        The parameter value at which ``x0`` is an equilibrium guess (default ``lo``).
    adapt_every : int, optional
        Mesh adaptation of the cycle branches every this many steps (None: the default
        of :func:`continue_cycles`).

    Returns
    -------
    AnalysisResult
        Status 'success' when every branch ended legitimately (a bound of the interval,
        a user stop, a homoclinic orbit, another Hopf point); otherwise ``branch_<status>``
        of the first branch that stopped early, with its message.  The options used are
        ``options`` (None: the defaults of :class:`ContinuationOptions`).
    """
    say = progress or (lambda m: None)
    lo, hi = _interval(interval)
    depth = int(depth)
    if depth < 0:
        raise bad("depth", depth, "an integer >= 0")
    vals = _values(model, params)
    model.parameters.index(parameter)
    x0 = np.zeros(model.nx) if x0 is None else np.asarray(x0, dtype=float)
    if x0.shape != (model.nx,) or not np.all(np.isfinite(x0)):
        raise bad("x0", np.asarray(x0).tolist(),
                  f"{model.nx} finite state values ({', '.join(model.states)})")
    a0 = lo if start is None else float(start)
    if not lo <= a0 <= hi:
        raise bad(f"start {parameter}", a0, f"inside the interval [{lo:g}, {hi:g}]")
    opts = (options or cn.ContinuationOptions()).replace(p_min=lo, p_max=hi)
    branches: list = []        # (label, from, BranchResult, level)
    counts: dict[str, int] = {}
    seen: list = []            # (kind, signature, label) of every labelled point
    notes: list[str] = []
    adapt = {} if adapt_every is None else {"adapt_every": int(adapt_every)}
    queue: list = []           # (level, from label, what, callable returning a branch)

    def _equilibrium(at: float):
        try:
            return st.equilibrium(model, x0, {**vals, parameter: at}, u=u)
        except (ArithmeticError, ValueError, np.linalg.LinAlgError, RuntimeError) as e:
            return st.EquilibriumResult(status="not_converged", message=f"Newton failed "
                                        f"({type(e).__name__}: {e})")

    def _start(at: float, direction_list) -> bool:
        eq = _equilibrium(at)
        if not eq.success:
            return False
        for d in direction_list:
            queue.append((0, None, f"equilibrium branch from {parameter} = {at:g}",
                          lambda d=d, eq=eq, at=at: cn.equilibrium_branch(
                              model, parameter, eq.x, {**vals, parameter: at}, u=u,
                              direction=d, options=opts, progress=say)))
        return True

    dirs = [1] if a0 == lo else [-1] if a0 == hi else [1, -1]
    _finite_start(model, x0, vals, parameter, a0, u)
    if not _start(a0, dirs):
        first = _equilibrium(a0)
        if start is not None or not _start(hi, [-1]):
            br = cn.BranchResult(status="start_failed", kind="equilibrium",
                                 parameter=parameter, options=opts,
                                 message=f"no equilibrium near x0 at {parameter} = "
                                 f"{a0:g}: {first.message}")
            return AnalysisResult(status="branch_start_failed",
                                  message=f"branch EQ1 (equilibrium): {br.message}; give "
                                  f"--x0 (an equilibrium guess at {parameter} = {a0:g})",
                                  options=options, model=model, parameter=parameter,
                                  interval=(lo, hi), params=vals,
                                  branches=[("EQ1", None, br)])
        notes.append(f"no equilibrium near x0 at {parameter} = {lo:g}; the branch starts "
                     f"at {parameter} = {hi:g}")

    def label(br: cn.BranchResult, switched: bool) -> tuple[cn.BranchResult, list]:
        """Label the new special points of ``br``.

        Returns the branch with its special points labelled (new frozen objects, nothing
        mutated) and those a branch may start at.
        """
        new, labelled = [], []
        for sp in br.special_points:
            labelled.append(sp)
            if sp.index == 0 and switched:          # the point the branch started at
                continue
            if sp.kind == "USER":
                counts["UZ"] = counts.get("UZ", 0) + 1
                labelled[-1] = replace(sp, label=f"UZ{counts['UZ']}")
                continue
            if sp.kind not in REPORTED:
                continue
            sig = _signature(br, sp)
            twin = next((lab for kind, s, lab in seen if kind == sp.kind and _same(s, sig)),
                        None)
            if twin is not None:
                labelled[-1] = replace(sp, data={**sp.data, "same_as": twin})
                continue
            counts[sp.kind] = counts.get(sp.kind, 0) + 1
            labelled[-1] = sp = replace(sp, label=f"{sp.kind}{counts[sp.kind]}")
            seen.append((sp.kind, sig, sp.label))
            new.append(sp)
        return replace(br, special_points=labelled), new

    def spawn(level: int, br: cn.BranchResult, sp: cn.SpecialPoint) -> None:
        if sp.kind not in SPAWN[br.kind] or not lo < sp.parameter < hi:
            return
        if not sp.located and sp.kind != "HB":    # bracketed only: no switching
            notes.append(f"{sp.label} was bracketed, not located: no branch started")
            return
        if sp.kind == "HB":
            hp = sp.data.get("hopf")
            if hp is None:
                notes.append(f"{sp.label}: not refined on the Hopf system (a neutral "
                             "saddle?): no cycle branch started")
                return
            if not np.isfinite(hp.l1_kuznetsov) or hp.l1_kuznetsov == 0:
                say(f"{sp.label}: degenerate Hopf point (l1 = 0), no cycle branch started")
                notes.append(f"{sp.label} is degenerate (l1 = 0): no cycle branch started "
                             "(the normal form predicts no first orbit)")
                return
            queue.append((level + 1, sp.label, f"cycle branch from {sp.label}",
                          lambda: continue_cycles(model, parameter, sp, (lo, hi), vals,
                                                  options, collocation=collocation, u=u,
                                                  progress=say, **adapt)))
        elif sp.kind == "BP":
            for d in (1, -1):
                queue.append((level + 1, sp.label, f"equilibrium branch from {sp.label}",
                              lambda d=d: cn.switch_branch(sp, opts, direction=d,
                                                           progress=say)))
        else:
            for d in ((1, -1) if sp.kind == "BPC" else (1,)):
                queue.append((level + 1, sp.label, f"cycle branch from {sp.label}",
                              lambda d=d: continue_cycles(model, parameter, sp, (lo, hi),
                                                          None, options, direction=d,
                                                          progress=say, **adapt)))

    while queue:
        level, frm, what, run = queue.pop(0)
        if what.startswith("cycle") and frm.startswith("HB"):
            sp = next(s for s in _specials(branches) if s.label == frm)
            end = _ended_at(branches, sp, sp.data["hopf"].x)
            if end is not None:
                notes.append(f"{frm}: its cycles are branch {end}, which ends there")
                continue
        say(f"{what} ({parameter} in [{lo:g}, {hi:g}], level {level})")
        try:
            br = run()
        except InputError as e:       # e.g. not transversal: reported, not raised
            say(f"{frm}: {e}")
            notes.append(f"{frm}: no branch ({e})")
            continue
        lab = f"{'EQ' if br.kind == 'equilibrium' else 'CY'}{len(branches) + 1}"
        br, new = label(br, switched=frm is not None)
        branches.append((lab, frm, br, level))
        if level < depth:
            for sp in new:
                spawn(level, br, sp)
    out = [(lab, frm, br) for lab, frm, br, _lvl in branches]
    bad_branches = [(lab, br) for lab, _f, br in out if br.status not in ENDS]
    if bad_branches:
        lab, br = bad_branches[0]
        status = f"branch_{br.status}"
        if status not in {str(m) for m in Status}:   # a branch status without a run twin
            status = Status.ERROR
        msg = f"branch {lab} ({br.kind}): {br.message} (status {br.status})"
    else:
        kinds = ", ".join(f"{c} {k}" for k, c in counts.items()) or "no special points"
        status, msg = "success", (f"{len(out)} branch(es) in {parameter} in [{lo:g}, "
                                  f"{hi:g}]: {kinds}")
    if notes:
        msg += "; " + "; ".join(notes)
    return AnalysisResult(status=status, message=msg, options=options, model=model,
                          parameter=parameter, interval=(lo, hi), params=vals,
                          branches=out, depth=depth)
