"""The branch of two-relay orbits of the pendulum in the design frequency Omega
(Aguilar, Boiko, Fridman, Freidovich; Sect. III), against the describing function.

At each Omega the relays (c1, c2) are redesigned by (13)-(16) for the fixed amplitude A1
(:func:`workbench.papers.aguilar.relay.design`; harmonic balance gives
c1 + j c2 = -pi A1 / (4 W(j Omega)), smooth in Omega across the quadrants).  The relay
orbit of the pendulum (1) under the maps (3) and (5) with u = -c1 sign(y) - c2 sign(y'),
y = eta(q), y' = eta'(q) of (4), is continued in Omega by the hybrid multi-segment
collocation (:mod:`workbench.hybrid`, four segments ++, +-, --, -+) and the
pseudo-arclength driver, with the design rule as the parameter path.  Beside it, at the
same relays: the exact orbit of the linear plant (6) by matrix exponentials
(:func:`workbench.papers.aguilar.relay.exact_orbit`) and the describing-function
prediction (Omega, A1).  Since (3) and (5) linearise (1) exactly where H(q) != 0, the two
orbits must agree (a check of both); the describing-function error is what the design
leaves open.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import casadi as ca
import numpy as np

from ... import hybrid as hy
from ...core import Result, Status, bad
from ...models import aguilar
from . import relay as R

#: thresholds of the describing-function frequency error located along the branch (%)
THRESHOLDS = (1.0, 5.0, 10.0)


def pendulum_relay_model(values: Mapping[str, float]) -> hy.HybridModel:
    """The two-relay loop of the pendulum (1) under (3), (5) as a hybrid model.

    States (q1, q2, q1', q2'); parameters those of the Aguilar model, then c1, c2;
    surfaces ``"y"`` (eta = 0) and ``"dy"`` (eta' = 0) of (4).
    """
    base = aguilar.linearised_loop()
    names = tuple(base.parameters.names) + ("c1", "c2")
    p = ca.SX.sym("p", len(names))
    pb = p[:len(base.parameters)]
    z = ca.SX.sym("z", 4)
    nf = base.functions["normal_form"](z, pb)
    vals = dict(values)
    vals.setdefault("c1", 0.0)
    vals.setdefault("c2", 0.0)
    return hy.two_relay_feedback("aguilar_pendulum_relay", z, p, base.states, names,
                                 {k: vals[k] for k in names},
                                 lambda u: base.f(z, u, pb), nf[0], nf[1], p[-2], p[-1],
                                 reference="Aguilar et al. (1), (3)-(5), (7)")


@dataclass(frozen=True, eq=False, kw_only=True)
class RelayBranch(Result):
    """The relay branch in Omega: ``rows`` (the issue's ``relay_branch`` schema),
    ``special_points`` (the DF-error thresholds and the branch's own events),
    ``branches`` (the two :class:`workbench.continuation.BranchResult` from the start,
    down and up in Omega) and ``max_linear_gap`` (the largest relative difference of the
    pendulum's and the linear plant's orbit frequency)."""

    parameter: str = "Omega"
    A1: float = np.nan
    rows: list = field(default_factory=list)
    special_points: list = field(default_factory=list)
    branches: list = field(default_factory=list, repr=False)
    max_linear_gap: float = np.nan

    def to_summary(self) -> dict:
        """The ``relay_branch`` entry of the problem's summary."""
        from ...core import jsonable

        return jsonable({"parameter": "Omega", "A1": self.A1, "rows": self.rows,
                         "special_points": self.special_points})


def _path(values: Mapping[str, float], names: tuple, A1: float):
    base = np.array([values.get(k, 0.0) for k in names], dtype=float)

    def path(omega: float) -> np.ndarray:
        d = R.design(values, omega, A1)
        pv = base.copy()
        pv[-2], pv[-1] = d.c1, d.c2
        return pv
    return path


def _row(values, A1, omega, orbit: hy.HybridOrbit) -> dict:
    pv = orbit.parameters
    c1, c2 = float(pv[-2]), float(pv[-1])
    w_orb = 2 * np.pi / orbit.period
    # y at the end of the segment ++ (where y' = 0): the amplitude of y
    k = next(i for i, t in enumerate(orbit.sequence) if t.source == "++")
    nf = aguilar.linearised_loop().functions["normal_form"]
    A_orb = float(np.array(nf(orbit.switches[k]["x_minus"], pv[:-2])).ravel()[0])
    lin = R.exact_orbit(values, c1, c2, omega, A1)
    _t, X = orbit.states()
    return {"Omega": float(omega), "c1": c1, "c2": c2, "omega_orbit": float(w_orb),
            "A_orbit": A_orb,
            "omega_linear": float(lin.omega) if lin.status == "success" else None,
            "A_linear": float(lin.amplitude) if lin.status == "success" else None,
            "omega_df": float(omega), "A_df": float(A1),
            "df_error_pct": float(100 * abs(w_orb - omega) / omega),
            "df_amplitude_error_pct": float(100 * abs(A_orb - A1) / A1),
            "stable": bool(orbit.stable),
            "multipliers": [[float(m.real), float(m.imag)] for m in orbit.multipliers],
            # the pendulum's excursion (q1 at the collocation nodes), where (5) needs
            # H(q) != 0, i.e. |q1 - pi| < pi / 2
            "q1_min": float(X[:, 0].min()), "q1_max": float(X[:, 0].max())}


def start_orbit(values: Mapping[str, float], omega: float, A1: float,
                options: hy.HybridOptions | None = None) -> hy.HybridOrbit:
    """The relay orbit of the pendulum at the design (omega, A1), from a simulation
    started near the upright position with the linear plant's exact orbit as the
    pendulum state (its normal-form coordinates mapped back by Newton on (4))."""
    d = R.design(values, omega, A1)
    m = pendulum_relay_model({**values, "c1": d.c1, "c2": d.c2})
    pv = m.p_vector()
    lin = R.exact_orbit(values, d.c1, d.c2, omega, A1)
    nf = aguilar.linearised_loop().functions["normal_form"]
    pb = pv[:-2]
    # q with normal_form(q) = lin.x0 (a 4 x 4 Newton from the upright position)
    q = np.array([np.pi, 0.0, 0.0, 0.0])
    zsym = ca.SX.sym("z", 4)
    F = ca.Function("F", [zsym], [nf(zsym, pb), ca.jacobian(nf(zsym, pb), zsym)])
    target = lin.x0 if lin.status == "success" else np.array([0.0, A1 * omega, 0.0, 0.0])
    for _ in range(30):
        r, J = (np.array(v, dtype=float) for v in F(q))
        r = r.ravel() - target
        if np.max(np.abs(r)) < 1e-15:
            break
        q = q - np.linalg.solve(J, r)
    return hy.orbit_from_simulation(m, q, "++", pv, t_transient=2 * np.pi / omega,
                                    periods_max=4, options=options, start="++")


def relay_branch(values: Mapping[str, float] | None = None, *, A1: float = 0.005,
                 omega0: float = 12.0, omega_range: tuple[float, float] = (5.0, 30.0),
                 options: Any = None, recheck_periods: int = 0,
                 progress=None) -> RelayBranch:
    """Continue the pendulum's relay orbits in the design frequency Omega.

    Over ``omega_range``, started at ``omega0`` and continued both ways, with the linear
    plant's exact orbit and the describing-function prediction at each point (module
    notes).

    Parameters
    ----------
    values : mapping, optional
        The Aguilar model's parameter values (default: its defaults).
    A1 : float
        The design amplitude of y, fixed along the branch.
    omega0 : float
        The design frequency of the start orbit (inside ``omega_range``).
    omega_range : (float, float)
        The range of Omega.
    options : ContinuationOptions, optional
        Default: ``p_min``/``p_max`` the range, ds 0.02, ds_max 0.1, 300 s per direction.
    recheck_periods : int
        When > 0, every orbit is re-checked by event-driven simulation
        (:func:`workbench.hybrid.recheck`) over this many periods; its row gets
        ``sim_same_sequence``, ``sim_switch_time_error`` and ``sim_period_error`` (s).
    progress : callable, optional
        One line per continuation step.

    Returns
    -------
    RelayBranch
        Rows: Omega, c1, c2, omega_orbit, A_orbit, omega_linear, A_linear, omega_df,
        A_df, df_error_pct (frequency), df_amplitude_error_pct, stable, multipliers
        ([re, im]), q1_min, q1_max (and the re-check fields).  Special points:
        ``DF_ERROR_1%``, ``5%``, ``10%`` (linear interpolation between rows) and the
        branch's own (USER, GRAZING, ...); a grazing end is in the message of its
        direction.  Status 'success' when both directions ended at a bound or at a
        located end of the segment sequence (a GRAZING or SLIDING point), else the
        status of the first failed direction.
    """
    from ...continuation import ContinuationOptions

    values = dict(values or aguilar.linearised_loop().param_values())
    lo, hi = (float(v) for v in omega_range)
    if not 0 < lo < omega0 < hi:
        raise bad("omega_range", omega_range, f"0 < lo < omega0 = {omega0:g} < hi")
    if not A1 > 0:
        raise bad("A1", A1, "an amplitude > 0")
    if isinstance(recheck_periods, bool) or not isinstance(recheck_periods, int) \
            or recheck_periods < 0:
        raise bad("recheck_periods", recheck_periods, "an integer >= 0")
    o0 = start_orbit(values, omega0, A1)
    if o0.status != "success":
        return RelayBranch(status=o0.status, message=f"no start orbit at Omega = {omega0:g}:"
                           f" {o0.message}", A1=A1)
    names = o0.segments.model.parameters
    path = _path(values, names, A1)
    opts = options or ContinuationOptions(p_min=lo, p_max=hi, ds=0.02, ds_max=0.1, param_scale=1.0,
                                          max_time=300.0)
    branches, rows = [], {}
    for direction in (-1, 1):
        br = hy.continue_hybrid(o0, "Omega", path=path, value=omega0, direction=direction,
                                options=opts, param_scale=omega0, progress=progress)
        branches.append(br)
        for pt in br.points:
            if pt is None:
                continue
            key = round(pt.value, 12)
            if key in rows:         # the start, in both directions
                continue
            o = pt.orbit()
            rows[key] = _row(values, A1, pt.value, o)
            if recheck_periods:
                chk = hy.recheck(o, periods=recheck_periods)
                rows[key].update(sim_same_sequence=bool(chk["same_sequence"]),
                                 sim_switch_time_error=float(chk["switch_time_error"]),
                                 sim_period_error=float(chk["period_error"]))
    table = [rows[k] for k in sorted(rows)]
    specials = _thresholds(table)
    for br in branches:
        for s in br.special_points:
            if s.kind not in ("BOUND",):
                specials.append({"kind": s.kind, "Omega": float(s.parameter),
                                 "note": s.note})
    gaps = [abs(r["omega_orbit"] - r["omega_linear"]) / r["omega_linear"] for r in table
            if r["omega_linear"]]
    gap = float(max(gaps)) if gaps else np.nan
    bad_br = [b for b in branches if b.status not in ("success", "structure_mismatch")]
    status = bad_br[0].status if bad_br else Status.SUCCESS
    msg = (f"{len(table)} orbits for Omega in [{table[0]['Omega']:.4g}, "
           f"{table[-1]['Omega']:.4g}]; DF frequency error "
           f"{min(r['df_error_pct'] for r in table):.3g}..."
           f"{max(r['df_error_pct'] for r in table):.3g} %; pendulum vs linear plant "
           f"{gap:.1e}; ends: " + "; ".join(b.message for b in branches))
    return RelayBranch(status=status, message=msg, A1=A1, rows=table,
                       special_points=specials, branches=branches, max_linear_gap=gap)


def _thresholds(table: list) -> list:
    """Where df_error_pct passes each of :data:`THRESHOLDS` between two rows (linear
    interpolation in Omega)."""
    out = []
    for thr in THRESHOLDS:
        for a, b in zip(table[:-1], table[1:], strict=True):
            ea, eb = a["df_error_pct"] - thr, b["df_error_pct"] - thr
            if ea * eb < 0:
                s = ea / (ea - eb)
                out.append({"kind": f"DF_ERROR_{thr:g}%", "Omega": float(
                    a["Omega"] + s * (b["Omega"] - a["Omega"])),
                    "note": f"describing-function frequency error passes {thr:g} %"})
    return out
