"""The public analysis calls on any :class:`~workbench.models.base.Model`.

Every call takes its arguments in one order (see :mod:`workbench`)::

    call(model, parameter, start, interval, params=None, *, options=None, ...)

``parameter`` is the continued parameter (for a curve in two parameters: the second
one, beside the start's own); ``start`` is where the computation starts (a state guess,
a Hopf point, a special point or an orbit); ``interval`` is the parameter range, the only
place a range comes from; ``params`` are the other parameter values (defaults where
absent; refused when they differ from the values a start point carries); everything
after ``*`` is a keyword.  A call without a parameter or a range drops that argument
and keeps the order::

    equilibria(model, start, params)                    Newton from one or more guesses
    hopf_points(model, "mu", start, (lo, hi), params)   on the equilibrium branch
    continue_equilibria(model, "mu", start, (lo, hi), params, options=...)
    continue_cycles(model, "mu", start, (lo, hi), params, options=...)
    switch_branch(model, "mu", bp, (lo, hi), params)    the other branch at BP, BPC, PD
    hopf_curve(model, "beta", hopf, (lo, hi), params)   Hopf points in (mu, beta)
    cycle_curve(model, "beta", lpc, (lo, hi), params)   LPC or BPC points in (mu, beta)
    recheck_fold(model, "mu", orbit, (lo, hi), params)  the one-parameter branch through
                                                        a fold of cycles, both ways
    analyse(model, "mu", start, (lo, hi), params)       the whole diagram, labelled:
                                                        switching at BP, BPC, PD, cycles
                                                        from every Hopf point, to a depth

``direction="both"`` (continue_equilibria, continue_cycles from an orbit, a BP, BPC or
PD, switch_branch, hopf_curve, cycle_curve) continues both ways from the start and joins
the two halves into one :class:`TwoWayResult` (its rows run from the end of the
backward half through the start to the end of the forward half).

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
from . import cycle_curves as cyc
from . import stability as st
from .branch_table import REPORTED, special_points, summary_rows
from .core import InputError, Result, Status, bad, check_choice, jsonable
from .models.base import Model

#: Statuses with which a branch legitimately ends: a bound or a user stop ('success'), a
#: homoclinic orbit ('homoclinic'; 'period_blowup' is its older name) or another Hopf
#: point at which the cycles shrink to zero amplitude ('hopf_end'), or another period
#: doubling of its parent at which a doubled family meets the double cover ('pd_end').
ENDS = (Status.SUCCESS, Status.HOMOCLINIC, Status.PERIOD_BLOWUP, Status.HOPF_END,
        Status.PD_END)


def _interval(interval: Any, name: str = "interval") -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in interval)
    except (TypeError, ValueError):
        raise bad(name, interval, "(lo, hi), two numbers") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise bad(name, interval, "(lo, hi) with finite lo < hi")
    return lo, hi


def _intervals(interval: Any, parameter: str, own: str) -> tuple[tuple, tuple]:
    # the ranges of a two-parameter curve: ``interval`` is (lo, hi) of ``parameter``
    # (the start's own parameter ``own`` then unbounded) or a mapping naming both
    if isinstance(interval, Mapping):
        unknown = sorted(set(interval) - {parameter, own})
        if unknown or parameter not in interval:
            raise bad("interval", dict(interval), f"(lo, hi) of {parameter}, or "
                      f"{{{parameter!r}: (lo, hi), {own!r}: (lo, hi)}}")
        ranges = (_interval(interval[parameter], f"interval[{parameter!r}]"),
                  _interval(interval[own], f"interval[{own!r}]") if own in interval
                  else (-np.inf, np.inf))
        return ranges
    return _interval(interval), (-np.inf, np.inf)


def _ranged(options: cn.ContinuationOptions | None, lo: float, hi: float
            ) -> cn.ContinuationOptions:
    # ``options`` bounded by the interval; a different range in the options is refused
    # (the range comes from ``interval`` only)
    opts = options or cn.ContinuationOptions()
    for name, v in (("p_min", lo), ("p_max", hi)):
        given = float(getattr(opts, name))
        if np.isfinite(given) and given != v:
            raise bad(f"options.{name}", given, f"unset (the range comes from the interval "
                      f"[{lo:g}, {hi:g}])")
    # (the parameter's arclength scale then follows the range: ContinuationOptions.scale)
    return opts.replace(p_min=lo, p_max=hi)


def _directions(direction: Any, both: bool = True) -> tuple[int, ...]:
    if isinstance(direction, (int, np.integer)) and not isinstance(direction, bool) \
            and direction in (-1, 1):
        return (int(direction),)
    if both and isinstance(direction, str) and direction == "both":
        return (-1, 1)
    raise bad("direction", direction, "+1, -1 or 'both'" if both else "+1 or -1")


def _values(model: Model, params: Mapping[str, Any] | None, **fixed: float) -> dict:
    return model.param_values({**dict(params or {}), **fixed})


def _state(model: Model, start: Any) -> np.ndarray:
    x0 = np.zeros(model.nx) if start is None else np.asarray(start, dtype=float)
    if x0.shape != (model.nx,) or not np.all(np.isfinite(x0)):
        raise bad("start", np.asarray(start).tolist(),
                  f"{model.nx} finite state values ({', '.join(model.states)})")
    return x0


def _same_model(model: Model, carried: Model | None) -> None:
    if carried is not None and carried is not model and carried.name != model.name:
        raise bad("model", model.name, f"the model the start was computed on "
                  f"({carried.name})")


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


# ------------------------------------------------------------------ both directions
@dataclass(frozen=True, eq=False, kw_only=True)
class TwoWayResult(cn.BranchResult):
    """A branch continued both ways from one start, the two halves joined.

    ``rows``, ``points`` and ``special_points`` run from the end of ``backward`` (the
    half started with direction -1) through the start (once) to the end of ``forward``
    (direction +1); special-point indices refer to the joined rows.  The status is
    'success' when both halves are, else the first half's that is not; the message
    gives both.
    """

    backward: cn.BranchResult | None = field(default=None, repr=False)
    forward: cn.BranchResult | None = field(default=None, repr=False)

    @property
    def halves(self) -> tuple:
        """(backward, forward)."""
        return (self.backward, self.forward)


def both_ways(backward: cn.BranchResult, forward: cn.BranchResult) -> TwoWayResult:
    """Join two halves continued from the same start (row 0 of each) into one branch."""
    nb = len(backward.rows)
    skip = 1 if nb else 0          # the start, row 0 of both halves, once

    def moved(points, index):
        return [replace(s, index=index(s.index)) for s in points]

    rows = backward.rows[::-1] + forward.rows[skip:]
    points = backward.points[::-1] + forward.points[skip:]
    specials = (moved(backward.special_points, lambda i: nb - 1 - i)
                + moved([s for s in forward.special_points if s.index >= skip],
                        lambda i: i + nb - skip))
    guesses = (moved(backward.guesses, lambda i: nb - 1 - i)
               + moved([s for s in forward.guesses if s.index >= skip],
                       lambda i: i + nb - skip))
    first = next((h for h in (backward, forward) if not h.success), forward)
    return TwoWayResult(status=first.status,
                        message=f"direction -1: {backward.message}; direction +1: "
                        f"{forward.message}", options=forward.options,
                        kind=forward.kind or backward.kind,
                        parameter=forward.parameter or backward.parameter, rows=rows,
                        special_points=specials, points=points, problem=forward.problem,
                        guesses=guesses, backward=backward, forward=forward)


def _run(run, directions: tuple[int, ...]) -> cn.BranchResult:
    halves = [run(d) for d in directions]
    return halves[0] if len(halves) == 1 else both_ways(*halves)


# ----------------------------------------------------------------------- equilibria
@dataclass(frozen=True, eq=False, kw_only=True)
class EquilibriaResult(Result):
    """Distinct equilibria found from the guesses (``points``: EquilibriumResult)."""

    points: list = field(default_factory=list)

    def to_rows(self) -> list[dict]:
        """One plain row per equilibrium: state values, stability, eigenvalues."""
        return [jsonable({"x": p.x, "stable": p.stable, "residual": p.residual,
                          "eigenvalues": [[float(e.real), float(e.imag)]
                                          for e in p.eigenvalues]}) for p in self.points]


def equilibria(model: Model, start: Any, params: Mapping[str, Any] | None = None, *,
               options: st.NewtonOptions | None = None, u: Any = None) -> EquilibriaResult:
    """Equilibria of ``model`` by Newton from one guess or several.

    Parameters
    ----------
    model : Model
    start : array_like, shape (n,) or (m, n)
        One state guess or ``m`` of them.
    params : mapping, optional
        Parameter values (defaults where absent).
    options : NewtonOptions, optional
    u : array_like, optional
        Constant inputs (default zeros).

    Returns
    -------
    EquilibriaResult
        ``points``: the distinct converged equilibria (EquilibriumResult, with Jacobian
        and eigenvalues); status 'success' when at least one guess converged.
    """
    guesses = np.atleast_2d(np.asarray(start, dtype=float))
    if guesses.shape[1] != model.nx or not np.all(np.isfinite(guesses)):
        raise bad("start", start, f"{model.nx} finite state values per guess "
                  f"({', '.join(model.states)})")
    pv = model.p_vector(_values(model, params))
    found: list = []
    failed = 0
    for g in guesses:
        r = st.equilibrium(model, g, pv, u=u, options=options)
        if not r.success:
            failed += 1
            continue
        if not any(np.allclose(r.x, q.x, rtol=1e-8, atol=1e-10) for q in found):
            found.append(r)
    msg = (f"{len(found)} distinct equilibri{'um' if len(found) == 1 else 'a'} from "
           f"{len(guesses)} guess(es)" + (f"; {failed} did not converge" if failed else ""))
    return EquilibriaResult(status=Status.SUCCESS if found else Status.NOT_CONVERGED,
                            message=msg if found else msg + "; try other guesses",
                            options=options, points=found)


def continue_equilibria(model: Model, parameter: str, start: Any, interval: Any,
                        params: Mapping[str, Any] | None = None, *,
                        options: cn.ContinuationOptions | None = None, u: Any = None,
                        at: float | None = None, direction: int | str | None = None,
                        progress=None) -> cn.BranchResult:
    """Continue the equilibrium through ``start`` in ``parameter`` within ``interval``.

    Hopf (HB), fold (LP) and branch (BP) points are located on the way; each HB point
    carries ``data`` with omega, the period, both first-Lyapunov conventions and the
    criticality (refined on the Hopf defining system).

    Parameters
    ----------
    model : Model
    parameter : str
        The continued parameter.
    start : array_like, shape (n,)
        An equilibrium guess at ``parameter = at`` (Newton-corrected first).
    interval : (lo, hi)
        The range of ``parameter``; the branch ends on its bounds.
    params : mapping, optional
        The other parameter values (defaults where absent).
    options : ContinuationOptions, optional
        Step control, detection, stops (its ``p_min``/``p_max`` must be unset or equal
        the interval's bounds).
    u : array_like, optional
        Constant inputs.
    at : float, optional
        Where the branch starts (default ``lo``).
    direction : {1, -1, 'both'}, optional
        Towards increasing or decreasing ``parameter``, or both ways (a
        :class:`TwoWayResult`); default: away from the bound it starts on, both ways
        from inside.
    progress : callable, optional
        Called with one line per branch event.

    Returns
    -------
    BranchResult
        Status 'start_failed' when Newton finds no equilibrium near ``start``.
    """
    lo, hi = _interval(interval)
    model.parameters.index(parameter)
    a0 = lo if at is None else float(at)
    if not lo <= a0 <= hi:
        raise bad("at", a0, f"inside the interval [{lo:g}, {hi:g}]")
    if direction is None:
        direction = 1 if a0 == lo else -1 if a0 == hi else "both"
    dirs = _directions(direction)
    vals = _values(model, params, **{parameter: a0})
    x0 = _state(model, start)
    opts = _ranged(options, lo, hi)
    eq = st.equilibrium(model, x0, vals, u=u)
    if not eq.success:
        return cn.BranchResult(status=Status.START_FAILED, kind="equilibrium",
                               parameter=parameter, options=opts,
                               message=f"no equilibrium near the start at {parameter} = "
                               f"{a0:g}: {eq.message}")
    # every HB point of the branch is refined by the branch itself
    # (EquilibriumProblem.describe: omega, l1, criticality and the HopfPoint)
    return _run(lambda d: cn.equilibrium_branch(model, parameter, eq.x, vals, u=u,
                                                direction=d, options=opts,
                                                progress=progress), dirs)


def hopf_points(model: Model, parameter: str, start: Any, interval: Any,
                params: Mapping[str, Any] | None = None, *,
                options: cn.ContinuationOptions | None = None, u: Any = None,
                at: float | None = None, direction: int | str | None = None,
                ) -> st.HopfSearchResult:
    """Locate every Hopf point on the equilibrium branch through ``start``.

    The branch is continued in ``parameter`` over ``interval`` (:func:`continue_equilibria`,
    both ways from an interior ``at``), so the equilibrium may move with the parameter;
    :func:`workbench.hurwitz_scan` scans a fixed equilibrium instead.

    Parameters
    ----------
    start : array_like, shape (n,) or None
        An equilibrium guess at ``parameter = at`` (None: the origin).
    interval, params, options, u, at, direction
        As for :func:`continue_equilibria`.

    Returns
    -------
    HopfSearchResult
        ``points``: HopfPoint objects (omega, period, transversality, l1 in Kuznetsov's
        and MATCONT's conventions, criticality); ``scan["branch"]`` the branch.
    """
    br = continue_equilibria(model, parameter, start, interval, params, options=options,
                             u=u, at=at, direction=direction)
    pts = [sp.data["hopf"] for sp in br.specials("HB") if "hopf" in sp.data]
    status = Status.SUCCESS if br.success else Status.of(br.status)
    return st.HopfSearchResult(status=status,
                               message=f"{len(pts)} Hopf point(s) of {parameter} on the "
                               f"equilibrium branch ({br.message})", options=options, points=pts,
                               scan={"branch": br})


def continue_cycles(model: Model, parameter: str, start: Any, interval: Any,
                    params: Mapping[str, Any] | None = None, *,
                    options: cn.ContinuationOptions | None = None,
                    collocation: col.CollocationOptions | None = None, u: Any = None,
                    amplitude: float | None = None, dlam: float | None = None,
                    direction: int | str = 1, adapt_every: int | None = None,
                    on_event: str = "stop", switching: Any = None,
                    progress=None) -> cn.BranchResult:
    """Continue periodic orbits in ``parameter`` within ``interval`` from ``start``.

    Parameters
    ----------
    model : Model
    parameter : str
        The continued parameter.
    start : HopfPoint, SpecialPoint, BranchPoint, OrbitResult or HybridOrbit
        A Hopf point (branch switching onto the bifurcating cycles, the first orbit
        predicted from the normal form), a BPC or PD point (branch switching onto the
        other cycles there, or the doubled ones, :func:`switch_branch`), or an orbit to
        continue from.  A :class:`workbench.hybrid.HybridOrbit` (``model`` its
        :class:`~workbench.hybrid.HybridModel`) is continued by
        :func:`workbench.hybrid.continue_hybrid` with its segment sequence (the branch
        ends where the sequence does: grazing, sliding, a vanishing segment);
        ``collocation``, ``u``, ``amplitude``, ``dlam`` and ``adapt_every`` do not apply
        to it.
    interval : (lo, hi)
        The range of ``parameter``; the start must lie in it.
    params : mapping, optional
        The other parameter values; refused where they differ from the start's own.
    options : ContinuationOptions, optional
        Its ``p_min``/``p_max`` must be unset or equal the interval's bounds.
    collocation : CollocationOptions, optional
        The mesh and degree of the cycles started at a Hopf point.
    amplitude, dlam : float, optional
        From a Hopf point, the first orbit's amplitude (|z| with |q| = 1) or its
        parameter offset (its sign from the first Lyapunov coefficient); at most one
        (default: ``dlam`` = 1e-4 times the interval).
    direction : {1, -1, 'both'}
        From an orbit: start towards increasing (1) or decreasing (-1) ``parameter`` or
        both ways (a :class:`TwoWayResult`); from a BPC or PD: which of the two senses
        of the new branch.  From a Hopf point only 1 (the normal form gives the side).
    adapt_every : int, optional
        Mesh adaptation every this many steps (0: never).
    on_event : {'stop', 'switch'}
        A hybrid start only: where the segment sequence changes (grazing, a vanishing
        segment, the onset of sliding) the branch ends ('stop') or goes on with the new
        sequence ('switch': :func:`workbench.hybrid.continue_hybrid`, the pieces joined
        by :meth:`workbench.hybrid.HybridFamily.as_branch`).
    switching : SwitchOptions, optional
        With ``on_event='switch'``: how (:class:`workbench.hybrid.SwitchOptions`).
    progress : callable, optional

    Returns
    -------
    BranchResult
    """
    check_choice("on_event", on_event, ("stop", "switch"))
    if on_event != "stop" and type(start).__name__ != "HybridOrbit":
        raise bad("on_event", on_event, "'stop' for a smooth start (sequence changes are "
                  "events of orbits with switching)")
    if switching is not None and on_event != "switch":
        raise bad("switching", type(switching).__name__, "None unless on_event='switch'")
    lo, hi = _interval(interval)
    opts = _ranged(options, lo, hi)
    copts = collocation or col.CollocationOptions()
    if type(start).__name__ == "HybridOrbit":        # no import of hybrid otherwise
        return _continue_hybrid(model, parameter, start, (lo, hi), params, opts,
                                direction, progress, on_event, switching)
    if isinstance(start, cn.SpecialPoint) and start.kind in ("BPC", "PD"):
        return switch_branch(model, parameter, start, (lo, hi), params, options=opts,
                             direction=direction, adapt_every=adapt_every,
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
        _directions(direction, both=False)
        if direction != 1:
            raise bad("direction", direction, "1 from a Hopf point (the first Lyapunov "
                      "coefficient gives the side of the cycles)")
        if params is not None and start.parameters.size:
            _same_parameters(model, params, parameter, start.parameters, "Hopf point")
        if amplitude is not None and dlam is not None:
            raise bad("amplitude", amplitude, "None when dlam is given (one of the two)")
        size = ({"amplitude": float(amplitude)} if amplitude is not None else
                {"dlam": dlam if dlam is not None else 1e-4 * (hi - lo)})
        return cn.cycle_branch_from_hopf(model, start, _values(model, params), u=u,
                                         collocation=copts, options=opts,
                                         adapt_every=adapt_every, progress=progress,
                                         **size)
    if isinstance(start, col.OrbitResult):
        dirs = _directions(direction)
        if not start.success:
            raise bad("start", start.status, "a converged orbit")
        _same_model(model, start.model)
        k = model.parameters.index(parameter)
        if params is not None:
            _same_parameters(model, params, parameter, start.parameters, "orbit")
        ocopts = start.options if isinstance(start.options, col.CollocationOptions) \
            else copts
        orbit = start

        def run(d: int) -> cn.BranchResult:
            prob = cn.CycleProblem(model, parameter, orbit.parameters, orbit.w, orbit.mesh,
                                   ocopts.replace(ntst=len(orbit.mesh) - 1), orbit.u,
                                   opts.scale(), adapt_every=adapt_every)
            z0 = np.concatenate([orbit.w, [orbit.parameters[k]]])
            t0 = np.zeros_like(z0)
            t0[-1] = float(d)
            t0 = cn.tangent(prob, z0, t0, prob.weights(z0))
            return cn.continue_branch(prob, z0, t0, opts, progress)

        return _run(run, dirs)
    raise bad("start", type(start).__name__,
              "a HopfPoint, an HB or cycle SpecialPoint, a BranchPoint or an OrbitResult")


def _continue_hybrid(model: Any, parameter: str, start: Any, interval: tuple,
                     params: Mapping[str, Any] | None, opts: cn.ContinuationOptions,
                     direction: int | str, progress,
                     on_event: str = "stop", switching: Any = None) -> cn.BranchResult:
    """Continue a hybrid orbit for :func:`continue_cycles`.

    :func:`workbench.hybrid.continue_hybrid` in the one convention.
    """
    from . import hybrid as hy

    lo, hi = interval
    if not isinstance(model, hy.HybridModel):
        raise bad("model", type(model).__name__, "the HybridModel of the hybrid start")
    if start.segments is None or start.status != "success":
        raise bad("start", start.status, "a converged hybrid orbit")
    carried = start.segments.model
    if carried is not model and carried.name != model.name:
        raise bad("model", model.name, f"the model the start was computed on "
                  f"({carried.name})")
    if parameter not in model.parameters:
        raise bad("parameter", parameter, "one of " + ", ".join(model.parameters))
    k = model.parameters.index(parameter)
    value = float(start.parameters[k])
    if not lo <= value <= hi:
        raise bad(f"start {parameter}", value, f"inside the interval [{lo:g}, {hi:g}]")
    if params is not None:
        asked = model.p_vector({**dict(params), parameter: value})
        diff = [n for n, a, b in zip(model.parameters, asked, start.parameters,
                                     strict=True) if not np.isclose(a, b, rtol=1e-12,
                                                                    atol=0.0)]
        if diff:
            raise bad("params", {n: params.get(n) for n in diff},
                      "the values the hybrid orbit was computed at (or params=None): "
                      + ", ".join(f"{n} = {start.parameters[model.parameters.index(n)]:g}"
                                  for n in diff))
    dirs = _directions(direction)

    def run(d: int) -> cn.BranchResult:
        res = hy.continue_hybrid(start, parameter, direction=d, options=opts,
                                 param_scale=opts.scale(), progress=progress,
                                 on_event=on_event, switching=switching)
        return res.as_branch() if isinstance(res, hy.HybridFamily) else res

    return _run(run, dirs)


def switch_branch(model: Model, parameter: str, start: cn.SpecialPoint, interval: Any,
                  params: Mapping[str, Any] | None = None, *,
                  options: cn.ContinuationOptions | None = None,
                  direction: int | str = 1, ds: float | None = None,
                  adapt_every: int | None = None, progress=None) -> cn.BranchResult:
    """Switch onto the other branch at a branch point and continue it.

    Parameters
    ----------
    model : Model
        The model of the branch ``start`` lies on.
    parameter : str
        The continued parameter (the branch's).
    start : SpecialPoint
        A located BP (equilibria), BPC (cycles: a pitchfork or transcritical branch
        point of cycles) or PD (period doubling: the switch is made on the orbit
        traversed twice, where the doubled branch meets the old one at a simple
        branch point).
    interval : (lo, hi)
        The range of ``parameter``; the point must lie in it.
    params : mapping, optional
        Refused where they differ from the values the point was computed at.
    options : ContinuationOptions, optional
        Its ``p_min``/``p_max`` must be unset or equal the interval's bounds.
    direction : {1, -1, 'both'}
        Which of the two senses of the new branch (the new direction is the null
        vector of :func:`workbench.continuation.null_direction`; the senses are the
        mirror images at a symmetry-breaking pitchfork), or both (a
        :class:`TwoWayResult` through the point).
    ds : float, optional
        Distance of the first point from the branch point (default ``options.ds``).
    adapt_every : int, optional
        Mesh adaptation of a cycle branch every this many steps.
    progress : callable, optional

    Returns
    -------
    BranchResult
        Row 0 is the branch point itself; status 'start_failed' when no point of the
        new branch is found at distance ``ds``.
    """
    if not isinstance(start, cn.SpecialPoint) or start.kind not in ("BP", "BPC", "PD") \
            or start.point is None or "tangent" not in start.data:
        raise bad("start", getattr(start, "kind", type(start).__name__),
                  "a BP, BPC or PD point located on a branch")
    lo, hi = _interval(interval)
    _same_model(model, start.point.model)
    if start.point.parameter != parameter:
        raise bad("parameter", parameter, f"the parameter of the branch the point lies "
                  f"on ({start.point.parameter})")
    if not lo <= start.parameter <= hi:
        raise bad(f"start {parameter}", start.parameter,
                  f"inside the interval [{lo:g}, {hi:g}]")
    if params is not None:
        _same_parameters(model, params, parameter, start.point.parameters,
                         f"{start.kind} point")
    dirs = _directions(direction)
    opts = _ranged(options, lo, hi)
    return _run(lambda d: cn.switch_at(start, opts, direction=d, ds=ds,
                                       adapt_every=adapt_every, progress=progress), dirs)


def hopf_curve(model: Model, parameter: str, start: Any, interval: Any,
               params: Mapping[str, Any] | None = None, *,
               options: cn.ContinuationOptions | None = None, direction: int | str = 1,
               u: Any = None, progress=None) -> cn.BranchResult:
    """Continue a Hopf point in two parameters: its own and ``parameter``.

    Parameters
    ----------
    model : Model
    parameter : str
        The second parameter (not the Hopf point's own).
    start : HopfPoint or SpecialPoint
        A Hopf point (or the HB point of an equilibrium branch, which carries one).
    interval : (lo, hi) or mapping
        The range of ``parameter``; or ``{parameter: (lo, hi), own: (lo, hi)}`` to bound
        the Hopf point's own parameter too (default unbounded).
    params : mapping, optional
        The values of the other parameters; refused where they differ from those the
        Hopf point carries (the point's own parameter is exempt).
    options : ContinuationOptions, optional
        Its ``p_min``/``p_max`` must be unset or equal the bounds of ``parameter``.
    direction : {1, -1, 'both'}
        Start towards increasing or decreasing ``parameter``, or both ways.
    u : array_like, optional
    progress : callable, optional

    Returns
    -------
    BranchResult
        Rows hold both parameters, omega, the equilibrium, the eigenvalues and l1
        (Kuznetsov); row ``i`` is a Hopf point of the model at
        ``(rows[i][own], rows[i][parameter])``; GH (l1 = 0), BT (omega -> 0) and ZH (a
        zero eigenvalue) points are located
        (:class:`~workbench.continuation.HopfCurveProblem`).
    """
    if isinstance(start, cn.SpecialPoint) and start.kind == "HB" and "hopf" in start.data:
        start = start.data["hopf"]
    if not isinstance(start, st.HopfPoint):
        raise bad("start", getattr(start, "kind", type(start).__name__), "a HopfPoint or "
                  "an HB SpecialPoint located by continue_equilibria")
    own = start.parameter
    kb = model.parameters.index(parameter)
    if parameter == own:
        raise bad("parameter", parameter, f"a parameter other than the Hopf point's own "
                  f"({own})")
    (lo, hi), bounds = _intervals(interval, parameter, own)
    if start.parameters is not None and np.size(start.parameters):
        pv = np.asarray(start.parameters, dtype=float)
        if params is not None:
            _same_parameters(model, params, own, pv, "Hopf point")
    else:
        pv = model.p_vector(_values(model, params, **{own: start.value}))
    if not lo <= pv[kb] <= hi:
        raise bad(f"start {parameter}", float(pv[kb]), f"inside the interval "
                  f"[{lo:g}, {hi:g}]")
    dirs = _directions(direction)
    opts = _ranged(options, lo, hi)
    return _run(lambda d: cn.hopf_curve_branch(model, start, parameter, pv, bounds=bounds,
                                               options=opts, direction=d, u=u,
                                               progress=progress), dirs)


def cycle_curve(model: Model, parameter: str, start: cn.SpecialPoint, interval: Any,
                params: Mapping[str, Any] | None = None, *,
                options: cn.ContinuationOptions | None = None, direction: int | str = 1,
                amplitude_min: float | None = None, progress=None) -> cn.BranchResult:
    """Continue a fold (LPC) or a symmetric branch point (BPC) of cycles in two parameters.

    The two parameters are the branch's and ``parameter``.

    Parameters
    ----------
    model : Model
    parameter : str
        The second parameter (not the branch's).
    start : SpecialPoint
        An LPC or BPC point located on a cycle branch.
    interval : (lo, hi) or mapping
        The range of ``parameter``; or ``{parameter: (lo, hi), own: (lo, hi)}`` to bound
        the branch's parameter too (default unbounded).
    params : mapping, optional
        Refused where they differ from the values the point was computed at.
    options : ContinuationOptions, optional
        Its ``p_min``/``p_max`` must be unset or equal the bounds of ``parameter``.
    direction : {1, -1, 'both'}
        Start towards increasing or decreasing ``parameter``, or both ways.
    amplitude_min : float, optional
        The curve ends when the cycles shrink below it (default 1 % of the first
        amplitude: a fold curve ends at a generalised Hopf point).
    progress : callable, optional

    Returns
    -------
    BranchResult
        Rows hold both parameters, the period, the multipliers, the state extremes and,
        on fold curves, the normal-form coefficient whose zero is the cusp of cycles
        (CPC, located; :mod:`workbench.cycle_curves` has the extended system);
        ``result.orbit(i)`` is the orbit.
    """
    if not isinstance(start, cn.SpecialPoint) or start.kind not in ("LPC", "BPC") \
            or start.point is None or start.point.kind != "cycle":
        raise bad("start", getattr(start, "kind", type(start).__name__),
                  "an LPC or BPC point located on a cycle branch")
    pt = start.point
    _same_model(model, pt.model)
    if parameter not in model.parameters or parameter == pt.parameter:
        raise bad("parameter", parameter, f"a parameter of {model.name} other than "
                  f"{pt.parameter}: one of {', '.join(model.parameters.names)}")
    (lo, hi), bounds = _intervals(interval, parameter, pt.parameter)
    if params is not None:
        _same_parameters(model, params, pt.parameter, pt.parameters, f"{start.kind} point")
    value = float(pt.parameters[model.parameters.index(parameter)])
    if not lo <= value <= hi:
        raise bad(f"start {parameter}", value, f"inside the interval [{lo:g}, {hi:g}]")
    dirs = _directions(direction)
    opts = _ranged(options, lo, hi)
    return _run(lambda d: cyc.cycle_curve_branch(start, parameter, options=opts,
                                                 bounds=bounds, direction=d,
                                                 amplitude_min=amplitude_min,
                                                 progress=progress), dirs)


def recheck_fold(model: Model, parameter: str, start: col.OrbitResult, interval: Any,
                 params: Mapping[str, Any] | None = None, *,
                 options: cn.ContinuationOptions | None = None, seed: int = 0,
                 progress=None) -> cn.BranchResult:
    """Continue the cycles through an orbit at (or near) a fold in one parameter, both ways.

    The second method for a point of a fold curve (:func:`cycle_curve`): the branch in
    ``parameter`` through its orbit, with the fold located by its own test function
    (the tangent's parameter component) instead of the extended system.  Fixed-parameter
    solves are singular at a fold and so is the tangent bordered by the parameter
    direction; pseudo-arclength is regular there: the tangent comes from a bordered
    solve with a random border, a first point is corrected ``options.ds`` along it, and
    the branch is continued both ways from that point (Keller's pseudo-arclength,
    :mod:`workbench.continuation`).

    Parameters
    ----------
    model : Model
    parameter : str
        The continued parameter.
    start : OrbitResult
        An orbit at (or near) a fold of cycles; its mesh and options are kept, without
        mesh adaptation.
    interval : (lo, hi)
        The range of ``parameter``.
    params : mapping, optional
        Refused where they differ from the orbit's own parameter values.
    options : ContinuationOptions, optional
        Its ``p_min``/``p_max`` must be unset or equal the interval's bounds.
    seed : int
        Seed of the random border.
    progress : callable, optional

    Returns
    -------
    TwoWayResult or BranchResult
        The joined branch (``specials("LPC")``: the fold re-located); a BranchResult
        with status 'start_failed' and no rows when the first point does not converge.
    """
    if not isinstance(start, col.OrbitResult) or not start.success:
        raise bad("start", getattr(start, "status", type(start).__name__),
                  "a converged OrbitResult")
    _same_model(model, start.model)
    k = model.parameters.index(parameter)
    lo, hi = _interval(interval)
    value = float(start.parameters[k])
    if not lo <= value <= hi:
        raise bad(f"start {parameter}", value, f"inside the interval [{lo:g}, {hi:g}]")
    if params is not None:
        _same_parameters(model, params, parameter, start.parameters, "orbit")
    opts = _ranged(options, lo, hi)
    prob = cn.CycleProblem(model, parameter, start.parameters, start.w, start.mesh,
                           start.parts()[1], start.u, opts.scale(), adapt_every=0)
    z0 = np.r_[start.w, value]
    W = prob.weights(z0)
    t = prob.tangent_solve(z0, np.random.default_rng(seed).standard_normal(z0.size))[0]
    t /= np.sqrt(np.sum(W * t * t))
    rep = prob.correct(z0 + opts.ds * t, W * t, opts.tol, opts.max_newton)
    if not rep.converged:
        return cn.BranchResult(status=Status.START_FAILED, message=f"no point of the "
                               f"branch {opts.ds:g} from the orbit (residual "
                               f"{rep.residual:.1e})", options=opts, kind="cycle",
                               parameter=parameter, problem=prob)
    prob.accept(rep.w)          # a regular point beside the fold, then both ways
    return _run(lambda d: cn.continue_branch(prob, rep.w, d * t, opts, progress), (-1, 1))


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
        return special_points(self.branches, self.parameter, self._states())

    def _states(self) -> list[str]:
        return [] if self.model is None else list(self.model.states)

    def summary(self) -> dict:
        """``special_points`` and ``branches`` as written to ``summary.json``."""
        branches = []
        for lab, frm, br in self.branches:
            rows = summary_rows(br, self._states())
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
    # shrank onto it: status 'hopf_end'), so the family is not followed twice.  The
    # family ends when its amplitude is below 5 % of its largest (CycleProblem.ended),
    # which near a Hopf point is a parameter distance of order (0.05)^2 of the family's
    # extent, not a fixed 1e-3: sp is its end when sp is, of all the Hopf points found
    # other than the family's own start, the one nearest to its last orbit, the last
    # orbit's box [min, max] holds sp's equilibrium, its period is near 2 pi / omega
    # there, and the distance is small against the family's parameter extent.
    hopfs = [s for s in _specials(branches) if s.kind == "HB" and s.label
             and s.data.get("hopf") is not None]
    for lab, frm, br, _lvl in branches:
        if br.kind != "cycle" or str(br.status) != "hopf_end" or len(br.rows) < 2:
            continue
        ps = np.array([r[br.parameter] for r in br.rows], float)
        p_end = ps[-1]
        span = float(np.max(ps) - np.min(ps))
        tol = max(1e-3 * max(1.0, abs(sp.parameter)), 0.1 * span)
        if abs(p_end - sp.parameter) > tol:
            continue
        last = br.rows[-1]
        if not _in_box(br, last, x):
            continue
        omega = getattr(sp.data["hopf"], "omega", None) if sp.data.get("hopf") else None
        T = last.get("period")
        if omega and T and abs(T - 2 * np.pi / omega) > 0.1 * (2 * np.pi / omega):
            continue
        closer = [h for h in hopfs if h is not sp and h.label != frm
                  and abs(h.parameter - p_end) < abs(sp.parameter - p_end)
                  and _in_box(br, last, h.data["hopf"].x)]
        if not closer:
            return lab
    return None


def _pd_ended_at(branches: list, sp: cn.SpecialPoint) -> str | None:
    # the label of a doubled family that already ended at the PD point sp (status
    # 'pd_end': it shrank onto the double cover there), so the family is not followed
    # again from its other end: its last orbit within a tenth of the family's parameter
    # extent of sp, with twice sp's period to 5 %
    pt = sp.point
    T = float(pt.z[-2]) if pt is not None and pt.kind == "cycle" else None
    for lab, _frm, br, _lvl in branches:
        if br.kind != "cycle" or str(br.status) != "pd_end" or len(br.rows) < 2:
            continue
        ps = np.array([r[br.parameter] for r in br.rows], float)
        tol = max(1e-3 * max(1.0, abs(sp.parameter)), 0.1 * float(np.ptp(ps)))
        Tl = br.rows[-1].get("period")
        if abs(ps[-1] - sp.parameter) <= tol and (
                not T or not Tl or abs(Tl - 2 * T) <= 0.05 * 2 * T):
            return lab
    return None


def _in_box(br: cn.BranchResult, row, x: np.ndarray) -> bool:
    # x inside the orbit's [min, max] per state (1e-3 of the state's size slack)
    states = br.problem.model.states
    lo = np.array([row.get(f"{s}_min", np.nan) for s in states], float)
    hi = np.array([row.get(f"{s}_max", np.nan) for s in states], float)
    tol = 1e-3 * max(1.0, float(np.max(np.abs(x))))
    return bool(np.all(~np.isfinite(lo) | (lo - tol <= x))
                and np.all(~np.isfinite(hi) | (x <= hi + tol)))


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
            raise bad("start", x0.tolist(), f"a start where the model is finite: its {what} "
                      f"is {flat[i]} {where} (in the equation of {row}'); give another "
                      "--x0 or --range")


def analyse(model: Model, parameter: str, start: Any, interval: Any,
            params: Mapping[str, Any] | None = None, *,
            options: cn.ContinuationOptions | None = None, u: Any = None,
            collocation: col.CollocationOptions | None = None, depth: int = 2,
            at: float | None = None, adapt_every: int | None = None,
            progress=None) -> AnalysisResult:
    """Build the one-parameter bifurcation diagram (what ``workbench continue`` does).

    Level 0 is the equilibrium branch through ``start`` (an equilibrium guess at
    ``parameter = at``, default ``lo``; from an interior ``at`` both directions are
    followed; when no equilibrium is found near ``start`` at ``lo`` the branch starts at
    ``hi`` instead).  A branch of level L < ``depth`` starts level L+1 branches: at
    every BP of an equilibrium branch the other equilibrium branch (both senses,
    :func:`switch_branch`), at every HB of an equilibrium branch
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
    model : Model
    parameter : str
        The continued parameter.
    start : array_like, shape (n,) or None
        An equilibrium guess at ``parameter = at`` (None: the origin).
    interval : (lo, hi)
        The range of ``parameter``, of every branch.
    params : mapping, optional
        The other parameter values (defaults where absent).
    options : ContinuationOptions, optional
        Of every branch (its ``p_min``/``p_max`` must be unset or equal the interval's).
    u : array_like, optional
        Constant inputs.
    collocation : CollocationOptions, optional
        Of the cycles started at Hopf points.
    depth : int
        How many levels of branches start from special points (default 2; 0: the
        equilibrium branch only).
    at : float, optional
        The parameter value at which ``start`` is an equilibrium guess (default ``lo``).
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
    x0 = _state(model, start)
    a0 = lo if at is None else float(at)
    if not lo <= a0 <= hi:
        raise bad("at", a0, f"inside the interval [{lo:g}, {hi:g}]")
    opts = _ranged(options, lo, hi)
    branches: list = []        # (label, from, BranchResult, level)
    counts: dict[str, int] = {}
    seen: list = []            # (kind, signature, label) of every labelled point
    notes: list[str] = []
    adapt: dict[str, Any] = {} if adapt_every is None else {"adapt_every": int(adapt_every)}
    queue: list = []           # (level, from label, what, callable returning a branch)

    def _equilibrium(at: float):
        try:
            return st.equilibrium(model, x0, {**vals, parameter: at}, u=u)
        except (ArithmeticError, ValueError, np.linalg.LinAlgError, RuntimeError) as e:
            return st.EquilibriumResult(status=Status.NOT_CONVERGED, message=f"Newton failed "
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
        if at is not None or not _start(hi, [-1]):
            br = cn.BranchResult(status=Status.START_FAILED, kind="equilibrium",
                                 parameter=parameter, options=opts,
                                 message=f"no equilibrium near x0 at {parameter} = "
                                 f"{a0:g}: {first.message}")
            return AnalysisResult(status=Status.BRANCH_START_FAILED,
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
                                                  options=opts, collocation=collocation,
                                                  u=u, progress=say, **adapt)))
        elif sp.kind == "BP":
            for d in (1, -1):
                queue.append((level + 1, sp.label, f"equilibrium branch from {sp.label}",
                              lambda d=d: cn.switch_at(sp, opts, direction=d,
                                                       progress=say)))
        else:
            for d in ((1, -1) if sp.kind == "BPC" else (1,)):
                queue.append((level + 1, sp.label, f"cycle branch from {sp.label}",
                              lambda d=d: continue_cycles(model, parameter, sp, (lo, hi),
                                                          None, options=opts, direction=d,
                                                          progress=say, **adapt)))

    while queue:
        level, frm, what, run = queue.pop(0)
        if what.startswith("cycle") and frm.startswith("HB"):
            sp = next(s for s in _specials(branches) if s.label == frm)
            end = _ended_at(branches, sp, sp.data["hopf"].x)
            if end is not None:
                notes.append(f"{frm}: its cycles are branch {end}, which ends there")
                continue
        if what.startswith("cycle") and frm.startswith("PD"):
            sp = next(s for s in _specials(branches) if s.label == frm)
            end = _pd_ended_at(branches, sp)
            if end is not None:
                notes.append(f"{frm}: its doubled cycles are branch {end}, which ends there")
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
        status = Status.of(br.status).for_run()
        msg = f"branch {lab} ({br.kind}): {br.message} (status {br.status})"
    else:
        kinds = ", ".join(f"{c} {k}" for k, c in counts.items()) or "no special points"
        status, msg = Status.SUCCESS, (f"{len(out)} branch(es) in {parameter} in [{lo:g}, "
                                  f"{hi:g}]: {kinds}")
    if notes:
        msg += "; " + "; ".join(notes)
    return AnalysisResult(status=status, message=msg, options=options, model=model,
                          parameter=parameter, interval=(lo, hi), params=vals,
                          branches=out, depth=depth)
