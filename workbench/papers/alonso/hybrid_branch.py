"""The anticontrol cycle of the plant with its dead zone and Coulomb friction, continued
in k1 (Alonso, Robbio, Paolini, Moiola; Sects. 3.2, 5.1 and 5.3).

The plant (6) on the reduced state (q1, q3, q4) (q2 is cyclic) with

- the true asymmetric dead zone (5) in command units, v+ = ``vdz_plus``, v- =
  ``vdz_minus``, so that the net disk drive is p3 v - tdz = p3 dz(v) (module doc of
  :mod:`workbench.papers.alonso.model`);
- the feedforward compensation (7)-(8) as applied in Sect. 5.1, with one nominal
  v_dz = ``vdz``: v = u + v_dz sgn(u).  The drive is then

      p3 dz(u + v_dz sgn u) = p3 (u + v_dz - v+)   for u > max(0, v+ - v_dz),
                              0                    between (a residual dead zone),
                              p3 (u - v_dz + v-)   for u < min(0, v_dz - v-),

  a jump at u = 0 unless v_dz = v+ = v- (exact compensation, model (9));
- the Coulomb term tau_cf = sigma_c2 sgn q4 of Sect. 3.2 at the disk joint, entering (6)
  as +sigma_c2 sgn q4 in q3' and -(1 + rho) sigma_c2 sgn q4 in q4' (the Coulomb analysis
  of Sect. 5.1 identified sigma_c2 (1 + rho) = 40 1/s^2, ``sigma_c2_rho``);
- the anticontrol feedback u = k1 q3 + k2 q3^3 (Sect. 5.3).

The rolling friction sigma_a1 |cos q1| q3 has a kink at q1 = +-pi/2 that the large
cycles cross; it is a switching surface too (cos q1 = 0), so that every segment is
smooth and the collocation keeps its order.

The modes are the products (sign of cos q1) x (sign of q4) x (region of u), the surfaces
``cos`` (cos q1), ``q4``, ``u`` (u = 0) and ``u-a`` (u = v+ - v_dz) or ``u+b``
(u = v_dz - v-) where a residual dead zone is (the structure follows the numbers:
v+ > v_dz gives ``u-a``, v- > v_dz gives ``u+b``).

Sticking of the disk (q4 = 0 held by the Coulomb friction, |applied torque| below
sigma_c2) is a sliding motion on ``q4`` (Filippov); it is detected as the branch's
SLIDING event (the flow after the switch points straight back across q4 = 0) and, with
``sliding`` in :func:`nonsmooth_branch`, followed: a sticking segment (the sliding mode
of :meth:`workbench.hybrid.HybridModel.sliding_mode`, q4 = 0 and the drive balanced by
the friction) is inserted where it starts, and the stick-slip cycles are continued.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import casadi as ca
import numpy as np

from ... import hybrid as hy
from ...core import Result, Status, bad

#: The parameters of the hybrid model, in order (those of ``alonso.anticontrol()`` that
#: enter the reduced field, then the compensation's v_dz and the Coulomb level).
NAMES = ("p1", "p2", "p3", "rho", "sigma_a1", "sigma_b1", "sigma_v1", "vdz_plus",
         "vdz_minus", "k1", "k2", "vdz", "sigma_c2_rho")
STATES = ("q1", "q3", "q4")
#: the largest step (s) of the simulations that find an orbit: a pass of q1 beyond
#: pi / 2 shorter than a step would go unseen (about 0.1 rad at the default steps)
SIM_STEP = 0.01
#: the branch events that end a segment sequence (SLIDING: the disk sticks)
_ENDS = ("SLIDING", "SEGMENT", "GRAZING", "TRANSVERSAL")


def _u_regions(values: Mapping[str, float], u, s) -> tuple[list, dict, list]:
    """The regions of u with their drives / p3, the surfaces and the transitions between
    neighbouring regions (low to high: transition upward on rising, downward falling)."""
    a, b = s["vdz_plus"] - s["vdz"], s["vdz_minus"] - s["vdz"]
    regions = [("neg", u - s["vdz"] + s["vdz_minus"])]
    surfaces: dict = {}
    if values["vdz_minus"] > values["vdz"]:        # residual dead zone below 0
        surfaces["u+b"] = u + b
        regions.append(("dz-", 0 * u))
    surfaces["u"] = u
    if values["vdz_plus"] > values["vdz"]:         # residual dead zone above 0
        regions.append(("dz+", 0 * u))
        surfaces["u-a"] = u - a
    regions.append(("pos", u + s["vdz"] - s["vdz_plus"]))
    names = list(surfaces)
    return regions, surfaces, names


def plant_model(values: Mapping[str, float]) -> hy.HybridModel:
    """The anticontrolled plant with dead zone, compensation and Coulomb friction as a
    :class:`workbench.hybrid.HybridModel` (module notes); ``values`` gives every name of
    :data:`NAMES`."""
    x = ca.SX.sym("x", 3)
    p = ca.SX.sym("p", len(NAMES))
    s = {k: p[i] for i, k in enumerate(NAMES)}
    q1, q3, q4 = x[0], x[1], x[2]
    u = s["k1"] * q3 + s["k2"] * q3 ** 3                          # Sect. 5.3
    r1 = 1 + s["rho"]
    sc2 = s["sigma_c2_rho"] / r1                                  # Sect. 5.1
    regions, usurf, unames = _u_regions(values, u, s)
    fields, trs = {}, []
    for cs in (1, -1):                 # sign of cos q1: |cos q1| = cs cos q1
        for ws in (1, -1):             # sign of q4: Coulomb sgn q4
            for i, (rname, dz) in enumerate(regions):
                mode = _mode(cs, ws, rname)
                tf1 = (s["sigma_a1"] * cs * ca.cos(q1) * q3 + s["sigma_v1"] * q3
                       + s["sigma_b1"] * q3 ** 3)                  # Sect. 3.1
                drive = s["p3"] * dz                               # (5), (7)-(8)
                coul = sc2 * ws                                    # Sect. 3.2
                fields[mode] = ca.vertcat(                         # (6) on (q1, q3, q4)
                    q3,
                    -s["p1"] * ca.sin(q1) - tf1 + s["p2"] * q4 - drive + coul,
                    s["p1"] * ca.sin(q1) + tf1 - s["p2"] * r1 * q4 + r1 * drive - r1 * coul)
                trs.append(hy.Transition(mode, "cos", _mode(-cs, ws, rname), -cs))
                trs.append(hy.Transition(mode, "q4", _mode(cs, -ws, rname), -ws))
                if i > 0:
                    trs.append(hy.Transition(mode, unames[i - 1],
                                             _mode(cs, ws, regions[i - 1][0]), -1))
                if i < len(regions) - 1:
                    trs.append(hy.Transition(mode, unames[i],
                                             _mode(cs, ws, regions[i + 1][0]), 1))
    surfaces = {"cos": ca.cos(q1), "q4": q4, **usurf}
    return hy.HybridModel("alonso_anticontrol_nonsmooth", x, p, STATES, NAMES,
                          {k: values[k] for k in NAMES}, fields, surfaces, trs,
                          reference="Alonso et al., (5)-(8), Sects. 3.2, 5.1, 5.3")


def _mode(cs: int, ws: int, region: str) -> str:
    return f"{'c+' if cs > 0 else 'c-'} {'w+' if ws > 0 else 'w-'} {region}"


def mode_of(values: Mapping[str, float], x) -> str:
    """The mode of the state x = (q1, q3, q4) (on no surface)."""
    q1, q3, q4 = (float(v) for v in x)
    u = values["k1"] * q3 + values["k2"] * q3 ** 3
    a, b = values["vdz_plus"] - values["vdz"], values["vdz_minus"] - values["vdz"]
    if u > 0:
        region = "dz+" if a > 0 and u < a else "pos"
    else:
        region = "dz-" if b > 0 and u > -b else "neg"
    return _mode(1 if np.cos(q1) > 0 else -1, 1 if q4 > 0 else -1, region)


# ------------------------------------------------------------------------ the branch
@dataclass(frozen=True, eq=False, kw_only=True)
class NonsmoothBranch(Result):
    """The branch of anticontrol cycles of the nonsmooth plant in k1.

    ``rows`` (one per regular orbit, increasing k1: k1, period, omega, amplitude_rad
    (max q1), q1_min, q4_max, n_segments, stable, multipliers (non-trivial, [re, im]),
    sliding_test (the smallest stiction margin over the q4 switches, 1/s^2 in q4': zero
    at the onset of sticking), n_stick (the sticking segments: sliding on q4 = 0),
    stick_fraction (their time over the period) and, when re-checked, sim_switch_time_error,
    sim_period_error (s), sim_same_sequence and fd_multiplier_error),
    ``special_points`` (dicts kind, k1, note: SEQUENCE where the segment sequence
    changes and the branch was restarted by simulation, SLIDING, GRAZING, LPC, PD, BOUND;
    SEQUENCE and SLIDING with amplitude_rad and period of the orbit located there),
    ``pieces`` (the :class:`workbench.continuation.BranchResult` of each sequence) and
    ``end`` (why the branch ended).
    """

    rows: list = field(default_factory=list)
    special_points: list = field(default_factory=list)
    pieces: list = field(default_factory=list, repr=False)
    orbits: list = field(default_factory=list, repr=False)
    end: str = ""
    #: at a SLIDING end: whether the disk sticks (:func:`sticks`) in a simulation from
    #: the orbit located there, ``restart_step`` before and after it in k1; None otherwise
    sticks: tuple | None = None

    def to_summary(self) -> dict:
        """The ``nonsmooth_branch`` entry of the problem's summary."""
        from ...core import jsonable

        keys = ("k1", "period", "omega", "amplitude_rad", "stable", "multipliers",
                "n_segments", "sliding_test", "n_stick", "stick_fraction", "smooth_period",
                "smooth_amplitude_rad",
                "amplitude_difference_pct", "period_difference_pct",
                "sim_switch_time_error", "sim_period_error", "fd_multiplier_error")
        return jsonable({"parameter": "k1",
                         "rows": [{k: r[k] for k in keys if k in r} for r in self.rows],
                         "special_points": self.special_points, "end": self.end})


def hybrid_values(values: Mapping[str, float]) -> dict[str, float]:
    """The hybrid model's parameter values from the problem's (every name of
    :data:`NAMES`)."""
    missing = [k for k in NAMES if k not in values]
    if missing:
        raise bad("values", sorted(values), "a value for " + ", ".join(missing))
    return {k: float(values[k]) for k in NAMES}


def start_orbit(values: Mapping[str, float], x0, *, t_transient: float,
                options: hy.HybridOptions | None = None) -> hy.HybridOrbit:
    """The nonsmooth cycle at ``values`` from an event-driven simulation started at x0 =
    (q1, q3, q4) (a point of the smooth cycle: the friction moves the cycle, the
    simulation settles on the nonsmooth one), the segment sequence read off its last
    period and solved by multi-segment collocation."""
    vals = hybrid_values(values)
    m = plant_model(vals)
    x0 = np.asarray(x0, dtype=float)
    # a rough return (1 % of the state's size) is enough: Newton converges the guess
    return hy.orbit_from_simulation(m, x0, mode_of(vals, x0), m.p_vector(),
                                    t_transient=t_transient, periods_max=16, rtol=1e-2,
                                    options=options, max_step=SIM_STEP)


def _n_stick(o: hy.HybridOrbit) -> int:
    """The number of sticking (sliding) segments of an orbit."""
    return sum(tr.source in o.segments.model.sliding for tr in o.sequence)


def _n_q4(o: hy.HybridOrbit) -> int:
    """The number of reversals of q4 (crossings of q4 = 0 or sticking) of an orbit."""
    return sum(tr.surface == "q4" for tr in o.sequence)


def _row(o: hy.HybridOrbit, k1: float, recheck_periods: int) -> dict:
    _t, X = o.states()
    # the crossings of q4 = 0 (an entry into sticking has no margin: infinite)
    slide = [s["slide_margin"] for tr, s in zip(o.sequence, o.switches, strict=True)
             if tr.surface == "q4" and np.isfinite(s["slide_margin"])]
    sticking = [T for tr, T in zip(o.sequence, o.durations, strict=True)
                if tr.source in o.segments.model.sliding]
    row = {"k1": float(k1), "period": float(o.period), "omega": float(2 * np.pi / o.period),
           "amplitude_rad": float(X[:, 0].max()), "q1_min": float(X[:, 0].min()),
           "q4_max": float(np.abs(X[:, 2]).max()), "n_segments": len(o.sequence),
           "stable": bool(o.stable),
           "multipliers": [[float(m.real), float(m.imag)] for m in o.nontrivial],
           "sliding_test": float(min(slide)) if slide else None,
           "n_stick": len(sticking), "stick_fraction": float(sum(sticking) / o.period),
           "sequence": " | ".join(tr.source for tr in o.sequence)}
    if recheck_periods:
        h = _max_step(o)
        chk = hy.recheck(o, periods=recheck_periods, max_step=h)
        row.update(sim_same_sequence=bool(chk["same_sequence"]),
                   sim_switch_time_error=float(chk["switch_time_error"]),
                   sim_period_error=float(chk["period_error"]))
        if any(T == 0 for T in sticking):
            # at the onset of sticking (a sticking segment of zero length) the return
            # map is only piecewise smooth (a perturbation sticks or not): no derivative
            row["fd_multiplier_error"] = None
        else:
            fd = hy.poincare_multipliers(o, max_step=h)
            row["fd_multiplier_error"] = float(np.max(np.abs(fd - o.nontrivial)))
    return row


def _where(o: hy.HybridOrbit) -> dict:
    """The amplitude (max q1) and period of the orbit at a located point."""
    _t, X = o.states()
    return {"amplitude_rad": float(X[:, 0].max()), "period": float(o.period)}


def _max_step(o: hy.HybridOrbit) -> float:
    """A quarter of the shortest time between two crossings of the same surface: with
    steps below it no double crossing (near a grazing) is missed inside one step."""
    t = o.switch_times
    gaps: list[float] = []
    for s in {tr.surface for tr in o.sequence}:
        ts = np.sort([t[j] for j, tr in enumerate(o.sequence) if tr.surface == s])
        gaps.extend(np.diff(np.concatenate([ts, [ts[0] + o.period]])))
    return float(min(gaps)) / 4


def nonsmooth_branch(values: Mapping[str, float], x0, *, k1_range: tuple[float, float],
                     t_transient: float = 20.0, options: Any = None,
                     recheck_periods: int = 3, recheck_every: int = 1,
                     max_restarts: int = 6, restart_step: float = 0.02,
                     restart_periods: int = 12, smooth_rows: list | None = None,
                     sliding: bool = False, progress=None) -> NonsmoothBranch:
    """Continue the nonsmooth anticontrol cycle in k1, from k1 = ``values['k1']`` up.

    The start orbit comes from :func:`start_orbit` (x0 a point of the smooth cycle there).
    The branch is continued by :func:`workbench.hybrid.continue_hybrid` with
    ``on_event='switch'``: where its segment sequence ends at a vanishing segment or a
    grazing (a SEQUENCE point: two crossings change order, or a new crossing appears),
    the orbit is found again by simulation from the orbit located there at
    ``restart_step`` beyond it (``restart_periods`` periods of transient) and continued
    with its new sequence (at most ``max_restarts`` changes, onsets of sliding
    included).  The branch ends at
    the onset of sliding (the disk sticks: a SLIDING point, the end reported), at the
    upper end of ``k1_range``, or where a restart fails.  With ``sliding`` it goes on
    through each onset of sliding (:func:`workbench.hybrid.continue_through_sliding`: a
    sticking segment of zero length inserted at the q4 reversal where it starts) into
    the stick-slip cycles, and ends there at a fold of those cycles (or as above).

    Every ``recheck_every``-th regular orbit (and the last) is re-checked by
    event-driven simulation over ``recheck_periods`` periods and by a
    finite-difference Poincare map (:func:`workbench.hybrid.recheck`,
    :func:`workbench.hybrid.poincare_multipliers`); ``recheck_periods = 0``: none.
    ``smooth_rows`` (rows k1, period, amplitude_rad, stable of the smooth model's branch):
    each row gains the smooth branch at its k1 (:func:`compare_smooth`).

    Parameters
    ----------
    values : mapping
        Every name of :data:`NAMES`; ``k1`` is where the branch starts.
    x0 : array_like, shape (3,)
        (q1, q3, q4) to start the simulation from (a point of the smooth cycle at k1).
    k1_range : (float, float)
        lo <= k1 < hi; the branch runs up to hi.
    t_transient : float
        Simulated time (s) before the start orbit's sequence is read.
    options : ContinuationOptions, optional
        Default ds 0.1, ds_max 0.5, param_scale 1, 300 s per piece (p_min, p_max set from
        ``k1_range``).
    recheck_periods, recheck_every, max_restarts, restart_step, restart_periods,
    smooth_rows, sliding, progress
        As above; ``progress`` gets one line per continuation step.

    Returns
    -------
    NonsmoothBranch
        Status 'success' with at least one orbit (the end in ``end`` and the message),
        else the start's failure.
    """
    from ...continuation import ContinuationOptions

    lo, hi = (float(v) for v in k1_range)
    vals = hybrid_values(values)
    if not lo <= vals["k1"] < hi:
        raise bad("k1_range", k1_range, f"lo <= k1 = {vals['k1']:g} < hi")
    if isinstance(recheck_periods, bool) or not isinstance(recheck_periods, int) \
            or recheck_periods < 0:
        raise bad("recheck_periods", recheck_periods, "an integer >= 0")
    opts = options or ContinuationOptions(ds=0.1, ds_max=0.5, param_scale=1.0,
                                          max_time=300.0)
    opts = opts.replace(p_min=lo, p_max=hi)
    o = start_orbit(vals, x0, t_transient=t_transient)
    if o.status != "success":
        return NonsmoothBranch(status=o.status, message=f"no nonsmooth cycle at k1 = "
                               f"{vals['k1']:g}: {o.message}", end="no start orbit")
    sw = hy.SwitchOptions(restart_step=restart_step, restart_periods=restart_periods,
                          periods_max=16, rtol=1e-2, max_step=SIM_STEP,
                          max_pieces=max_restarts + 1, sliding=sliding)
    fam = hy.continue_hybrid(o, "k1", options=opts, progress=progress, on_event="switch",
                             switching=sw)
    pieces: list = []
    orbits: list[hy.HybridOrbit] = []
    specials: list[dict] = []
    rows: list[dict] = []
    end = ""
    at_slide = None
    for ip, br in enumerate(fam.pieces):
        pieces.append(br)
        # the first event along the branch (by row: past a fold k1 runs back)
        endpts = sorted((sp for sp in br.special_points if sp.kind in _ENDS),
                        key=lambda sp: sp.index)
        k_end = endpts[0].parameter if endpts else np.inf
        i_end = endpts[0].index if endpts else len(br.rows)
        last = None
        for i, (r, pt) in enumerate(zip(br.rows, br.points, strict=True)):
            if pt is None or r.get("special") or r["status"] != "success" or \
                    r["sliding"] or i > i_end or \
                    (rows and r["k1"] <= rows[-1]["k1"] + 1e-12):
                continue
            last = pt.orbit()
            orbits.append(last)
            rows.append(_row(last, r["k1"], 0))
        # the points up to where the sequence ends (past it the driver follows orbits
        # of the assumed sequence with a vanishing segment: a fold there is no fold)
        for sp in br.special_points:
            if sp.index <= i_end:
                specials.append({"kind": sp.kind, "k1": float(sp.parameter),
                                 "note": sp.note})
        if endpts and endpts[0].kind == "SLIDING":
            if endpts[0].point is not None and at_slide is None:
                at_slide = endpts[0].point.orbit()
            if not sliding:
                end = (f"onset of sliding at k1 = {k_end:.8g}: the disk sticks (q4 = 0 held "
                       "by the Coulomb friction, both vector fields point into the surface);"
                       " the stick-slip cycles beyond are not followed")
                break
            # the grazing-sliding transition: the toolkit went on with a sticking
            # segment of zero length (hybrid.continue_through_sliding)
            if ip >= len(fam.events):
                on = fam.end.get("orbit")
                end = (f"onset of sliding at k1 = {k_end:.8g}, not continued on the sequence "
                       f"with sticking: {on.message if on is not None else fam.end['message']}")
                break
            on = fam.events[ip]["start"]
            sl = next(s_ for s_ in reversed(specials) if s_["kind"] == "SLIDING")
            sl["note"] = (f"the disk starts to stick at a reversal of q4 ({_n_stick(on)} of "
                          f"{_n_q4(on)}): continued with a sliding segment")
            sl.update(_where(on), k1_onset=float(on.parameters[NAMES.index("k1")]))
            continue
        folds = [sp for sp in br.special_points if sp.kind == "LPC" and sp.index <= i_end]
        if sliding and folds and any(t.source in br.problem.model.sliding
                                     for t in br.problem.seg.seq):
            end = (f"fold of the stick-slip cycles at k1 = {folds[0].parameter:.8g}: the "
                   "stable cycle meets an unstable one (a multiplier through 1); beyond "
                   "it this family has no cycle")
            break
        if br.status != "structure_mismatch" or not endpts or last is None:
            end = br.message
            break
        if ip < len(fam.events):
            # the sequence ended (a vanishing segment, a grazing) and the toolkit found
            # the orbit again by simulation from the orbit located there
            ev = fam.events[ip]
            specials.append({"kind": "SEQUENCE", "k1": float(k_end),
                             "note": _change(last.sequence, ev["start"].sequence)
                             + f"; continued from k1 = {ev['restart']:.6g} (found by "
                             "simulation)", **_where(ev["orbit"])})
            continue
        why = fam.end
        if why["reason"] == "range":
            end = f"the segment sequence changes at k1 = {k_end:.8g}, at the range's end"
        elif why["reason"] in ("no_orbit", "same_sequence"):
            end = (f"the segment sequence ends at k1 = {k_end:.8g} and no orbit of "
                   f"another sequence was found at k1 = {why['restart']:.8g}: "
                   f"{why['orbit'].message}")
        elif why["reason"] == "max_pieces":
            end = f"stopped after {max_restarts} changes of the segment sequence"
        else:
            end = why["message"]
        break
    if recheck_periods:
        pick = set(range(0, len(rows), max(1, recheck_every))) | {len(rows) - 1}
        for i in sorted(pick):
            rows[i] = _row(orbits[i], rows[i]["k1"], recheck_periods)
    # a SEQUENCE point stands for the vanishing segment or grazing that located it
    specials = [s for s in specials if s["kind"] not in _ENDS[1:] or not any(
        t["kind"] == "SEQUENCE" and abs(t["k1"] - s["k1"]) < 1e-6 for t in specials)]
    if smooth_rows:
        rows = compare_smooth(rows, smooth_rows)
    slide = [sp["k1"] for sp in specials if sp["kind"] == "SLIDING"]
    stick = None
    if slide and at_slide is not None:
        next(sp for sp in specials if sp["kind"] == "SLIDING").update(_where(at_slide))
        # a second method for the onset: simulations from the orbit located there,
        # restart_step before and after it in k1
        stick = (sticks(at_slide, slide[0] - restart_step),
                 sticks(at_slide, slide[0] + restart_step))
    status = Status.SUCCESS if rows else Status.NOT_CONVERGED
    msg = (f"{len(rows)} orbits for k1 in [{rows[0]['k1']:.6g}, {rows[-1]['k1']:.6g}], "
           f"{sum(s['kind'] == 'SEQUENCE' for s in specials)} changes of the segment "
           f"sequence; end: {end}") if rows else end
    return NonsmoothBranch(status=status, message=msg, rows=rows, special_points=specials,
                           pieces=pieces, orbits=orbits, end=end, sticks=stick)


def sticks(orbit: hy.HybridOrbit, k1: float, periods: int = 2) -> bool:
    """Whether the disk sticks within ``periods`` periods of an event-driven simulation
    from the orbit's x0 at k1: the simulation stops with status 'zeno' on q4 = 0 (a
    sliding motion: both vector fields point into q4 = 0 at the simulated state)."""
    pv = orbit.parameters.copy()
    pv[NAMES.index("k1")] = float(k1)
    sim = hy.simulate(orbit.segments.model, orbit.x0, orbit.sequence[0].source, pv,
                      t_final=periods * orbit.period, max_events=periods * 4 * len(
                          orbit.sequence), rtol=1e-10, atol=1e-12)
    return bool(sim.status == "zeno" and "'q4'" in sim.message)


def _change(old, new) -> str:
    """What changed between two segment sequences, in words."""
    from collections import Counter

    a, b = Counter(t.surface for t in old), Counter(t.surface for t in new)
    diff = [f"crossings of {k!r} {a[k]} -> {b[k]}" for k in sorted(set(a) | set(b))
            if a[k] != b[k]]
    return (f"{len(old)} -> {len(new)} segments: "
            + (", ".join(diff) if diff else "two crossings change order"))


def compare_smooth(rows: list, smooth_rows: list) -> list:
    """Add the smooth branch (model (9)) at each row's k1: ``smooth_period``,
    ``smooth_amplitude_rad`` by cubic interpolation in the smooth branch's rows (None
    outside them) and the differences in per cent of the smooth value."""
    from scipy.interpolate import CubicSpline

    sm = sorted((r["k1"], r["period"], r["amplitude_rad"]) for r in smooth_rows
                if r.get("stable") is not None)
    k = np.array([s[0] for s in sm])
    keep = np.concatenate([[True], np.diff(k) > 1e-12])
    k, T, A = (np.array([s[i] for s in sm])[keep] for i in range(3))
    fT, fA = CubicSpline(k, T), CubicSpline(k, A)
    out = []
    for r in rows:
        r = dict(r)
        # the branch's bound rows sit within rounding of k1_end
        if k[0] - 1e-9 <= r["k1"] <= k[-1] + 1e-9:
            Ts, As = float(fT(r["k1"])), float(fA(r["k1"]))
            r.update(smooth_period=Ts, smooth_amplitude_rad=As,
                     period_difference_pct=100 * (r["period"] - Ts) / Ts,
                     amplitude_difference_pct=100 * (r["amplitude_rad"] - As) / As)
        else:
            r.update(smooth_period=None, smooth_amplitude_rad=None,
                     period_difference_pct=None, amplitude_difference_pct=None)
        out.append(r)
    return out
