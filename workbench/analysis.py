"""The public analysis calls on any :class:`~workbench.models.base.Model`.

These are the entry points a user's model goes through (the three paper models go
through the same ones)::

    equilibria(model, x0, params)                       Newton from one or more guesses
    hopf_points(model, "mu", (lo, hi), params, x0)      on the equilibrium branch from x0
    continue_equilibria(model, "mu", x0, (lo, hi), params, options)
    continue_cycles(model, "mu", start, (lo, hi), params, options)
    analyse(model, "mu", (lo, hi), params, x0)          all of the above, labelled

``start`` of :func:`continue_cycles` is a Hopf point (:class:`HopfPoint`, or the HB
:class:`SpecialPoint` of an equilibrium branch), a point of a cycle branch (a cycle
:class:`SpecialPoint` or :class:`BranchPoint`) or an :class:`OrbitResult`.

Test functions and the Hopf normal form follow Kuznetsov, *Elements of Applied
Bifurcation Theory* (3rd ed., 2004), Sect. 10.2 (equilibria) and 10.3 (cycles), as
MATCONT and AUTO do; :mod:`workbench.continuation` has the algorithm.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from . import collocation as col
from . import continuation as cn
from . import stability as st
from .core import InputError, Result, bad, jsonable
from .models.base import Model

#: Special-point kinds reported by an analysis (USER and BOUND rows are not reported).
REPORTED = ("HB", "LP", "BP", "LPC", "BPC", "PD", "NS")
#: Statuses with which a branch legitimately ends (a bound, or a homoclinic approach).
ENDS = ("success", "period_blowup", "homoclinic", "hopf_end")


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
    br = cn.equilibrium_branch(model, parameter, eq.x, vals, u=u, direction=1,
                               options=opts, progress=progress)
    pv = model.p_vector(vals)
    k = model.parameters.index(parameter)
    for sp in (s for s in br.specials("HB") if "hopf" not in s.data):  # refined already
        hp = st.refine_hopf(model, k, sp.parameter, pv, sp.point.z[:-1], u)
        if hp is not None:
            sp.data.update(hp.summary(), hopf=hp)
    return br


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
    """A one-parameter analysis: branches and their labelled special points.

    It holds the equilibrium branch from x0, the cycle branches from its Hopf points,
    and their special points labelled by kind and number in the order found (HB1, LPC1).

    ``branches`` is a list of (label, from, BranchResult); :meth:`summary` gives the
    plain ``special_points`` and ``branches`` lists of ``summary.json``.
    """

    model: Model | None = field(default=None, repr=False)
    parameter: str = ""
    interval: tuple = ()
    params: dict = field(default_factory=dict)
    branches: list = field(default_factory=list, repr=False)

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
        out = []
        for lab, _frm, br in self.branches:
            for sp in br.special_points:
                if sp.kind not in REPORTED or not sp.label:
                    continue
                d = {"kind": sp.kind, "label": sp.label, self.parameter: sp.parameter,
                     "branch": lab}
                row = br.rows[sp.index]
                if sp.kind == "HB":
                    d.update({k: sp.data.get(k) for k in ("omega", "period", "l1_kuznetsov",
                                                          "l1_matcont", "criticality")})
                if br.kind == "equilibrium":
                    d["x"] = dict(zip(self.model.states, map(float, row["x"]), strict=False))
                else:
                    d["period"] = row.get("period")
                    d["multipliers"] = [[float(np.real(m)), float(np.imag(m))]
                                        for m in row.get("multipliers", [])]
                out.append(jsonable(d))
        return out

    def summary(self) -> dict:
        """``special_points`` and ``branches`` as written to ``summary.json``."""
        branches = []
        states = self.model.states
        for lab, frm, br in self.branches:
            rows = []
            for r in br.rows:
                row = {self.parameter: r[self.parameter], "stable": r.get("stable")}
                if br.kind == "cycle":
                    row["period"] = r.get("period")
                    row["max"] = {s: r.get(f"{s}_max") for s in states}
                    row["min"] = {s: r.get(f"{s}_min") for s in states}
                    row["multipliers"] = [[float(np.real(m)), float(np.imag(m))]
                                          for m in r.get("multipliers", [])]
                else:
                    row["x"] = dict(zip(states, map(float, r["x"]), strict=False))
                    row["eigenvalues"] = [[float(e.real), float(e.imag)]
                                          for e in r["eigenvalues"]]
                if r.get("special") in REPORTED:
                    row["special"] = r["special"]
                rows.append(row)
            branches.append({"label": lab, "kind": br.kind, "from": frm,
                             "status": str(br.status), "message": br.message,
                             "rows": rows})
        return jsonable({"special_points": self.special_points(), "branches": branches})

    def plot(self, y: str | None = None, ax=None):
        """Plot the bifurcation diagram: every branch in (parameter, y)."""
        from .plotting import plot_analysis

        return plot_analysis(self, y=y, ax=ax)


def analyse(model: Model, parameter: str, interval: Any,
            params: Mapping[str, Any] | None = None, x0: Any = None, *, u: Any = None,
            options: cn.ContinuationOptions | None = None,
            collocation: col.CollocationOptions | None = None,
            progress=None) -> AnalysisResult:
    """Run a whole one-parameter analysis (what ``workbench continue`` does).

    Continue the equilibrium from ``x0`` at ``lo``, locate its HB, LP and BP points,
    continue the cycles from every Hopf point inside the interval, and label every
    special point.

    The status is 'success' when every branch ended on the interval's bound or, for
    cycles, at a homoclinic approach (status 'period_blowup'); otherwise the status of
    the first branch that stopped early, with its message.
    """
    say = progress or (lambda m: None)
    lo, hi = _interval(interval)
    vals = _values(model, params)
    x0 = np.zeros(model.nx) if x0 is None else np.asarray(x0, dtype=float)
    say(f"equilibrium branch in {parameter} from {lo:g} to {hi:g}")
    eq = continue_equilibria(model, parameter, x0, (lo, hi), vals, options, u=u,
                             progress=say)
    branches = [("EQ1", None, eq)]
    counts: dict[str, int] = {}

    def label(br: cn.BranchResult) -> None:
        for sp in br.special_points:
            if sp.kind in REPORTED and not (br.kind == "cycle" and sp.index == 0):
                counts[sp.kind] = counts.get(sp.kind, 0) + 1
                object.__setattr__(sp, "label", f"{sp.kind}{counts[sp.kind]}")

    label(eq)
    skipped = []
    for sp in eq.specials("HB"):
        if "hopf" not in sp.data or not lo < sp.parameter < hi:
            continue
        if not np.isfinite(sp.data["hopf"].l1_kuznetsov) or sp.data["hopf"].l1_kuznetsov == 0:
            say(f"{sp.label}: degenerate Hopf point (l1 = 0), no cycle branch started")
            skipped.append(f"{sp.label} is degenerate (l1 = 0): no cycle branch started "
                           "(the normal form predicts no first orbit)")
            continue
        say(f"cycle branch from {sp.label} ({parameter} = {sp.parameter:.8g})")
        try:
            cy = continue_cycles(model, parameter, sp, (lo, hi), vals, options,
                                 collocation=collocation, u=u, progress=say)
        except InputError as e:   # e.g. not transversal: reported, not raised
            say(f"{sp.label}: {e}")
            skipped.append(f"{sp.label}: no cycle branch ({e})")
            continue
        label(cy)
        branches.append((f"CY{len(branches)}", sp.label, cy))
    bad_branches = [(lab, br) for lab, _f, br in branches if br.status not in ENDS]
    if bad_branches:
        lab, br = bad_branches[0]
        status, msg = f"branch_{br.status}", f"branch {lab} ({br.kind}): {br.message}"
    else:
        n = sum(1 for _ in branches)
        kinds = ", ".join(f"{c} {k}" for k, c in counts.items()) or "no special points"
        status, msg = "success", (f"{n} branch(es) in {parameter} in [{lo:g}, {hi:g}]: "
                                  f"{kinds}")
    if skipped:
        msg += "; " + "; ".join(skipped)
    return AnalysisResult(status=status, message=msg, options=options, model=model,
                          parameter=parameter, interval=(lo, hi), params=vals,
                          branches=branches)
